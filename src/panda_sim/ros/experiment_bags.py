"""Read a bag of an experiment (or a user's own ``rosbag record``) into arrays per run.

``reproduce`` publishes JSON markers on ``/reproduce/run`` (``start`` / ``end`` of a run, plus
``trial``, ``window`` and ``profile`` events with their simulated times); a run's data is
everything recorded after the previous run's ``end`` up to its own. A bag without markers
(recorded by a user from the main job) is one run. Times are the messages' header stamps (the
robot's clock), never the bag's receive times.
"""
import json
import os
import time
import numpy as np
import rosbag

from panda_sim.experiments.plan import (APPLIED, EVENTS, GOAL, JOINT_STATES, PATH, ROBOT_STATE,
                                        ROSOUT, RUN_MARKER, TIP_STATE)
from panda_sim.experiments.run_data import RunData
from panda_sim.model.panda_model import ARM_JOINT_NAMES


#: A step back in robot time larger than this starts a new session.
RESTART_JUMP_S = 0.5



def wait_for_closed_bag(path, timeout_s=60.0):
    """Wait until ``rosbag record`` has closed ``path`` (True) or ``timeout_s`` passed (False).

    ``rosbag record`` is a wrapper around the recorder process: after a SIGINT the wrapper can
    exit while the recorder still writes the index and renames ``path.active`` to ``path``.
    """
    deadline = time.monotonic() + timeout_s
    while not os.path.exists(path) or os.path.exists(path + ".active"):
        if time.monotonic() >= deadline:
            return False
        time.sleep(0.1)
    return True

class _Collector:
    def __init__(self):
        self.tip, self.applied, self.goal, self.mode, self.effort = [], [], [], [], []
        self.path, self.events, self.logs, self.markers = None, [], [], []
        self.start = None

    def add(self, topic, msg):
        if topic == TIP_STATE:
            T = msg.O_T_EE
            f = msg.O_F_ext_hat_K.wrench.force
            self.tip.append((msg.header.stamp.to_sec(), T[12], T[13], T[14], f.x, f.y, f.z))
        elif topic == APPLIED:
            f = msg.wrench.force
            self.applied.append((msg.header.stamp.to_sec(), f.x, f.y, f.z))
        elif topic == GOAL:
            p = msg.pose.position
            self.goal.append((msg.header.stamp.to_sec(), p.x, p.y, p.z))
        elif topic == PATH:
            self.path = np.array([[q.pose.position.x, q.pose.position.y, q.pose.position.z]
                                  for q in msg.poses]).reshape(-1, 3)
        elif topic == EVENTS:
            self.events.append(msg.data)
        elif topic == ROSOUT:
            self.logs.append((msg.header.stamp.to_sec(), msg.name, msg.level, msg.msg))
        elif topic == ROBOT_STATE:
            self.mode.append((msg.header.stamp.to_sec(), msg.robot_mode))
        elif topic == JOINT_STATES:
            idx = {n: i for i, n in enumerate(msg.name)}
            if all(n in idx for n in ARM_JOINT_NAMES) and len(msg.effort) == len(msg.name):
                self.effort.append((msg.header.stamp.to_sec(),
                                    *[msg.effort[idx[n]] for n in ARM_JOINT_NAMES]))

    def finish(self, label, meta):
        def arr(rows, width):
            a = np.asarray(rows, float).reshape(-1, width)
            # robot time going back (a simulator restart; or the previous run's nodes still
            # publishing while they shut down): keep the last session only
            back = np.nonzero(np.diff(a[:, 0]) < -RESTART_JUMP_S)[0]
            if back.size:
                a = a[back[-1] + 1:]
            order = np.argsort(a[:, 0], kind="stable")
            return a[order]
        tip = arr(self.tip, 7)
        applied = arr(self.applied, 4)
        goal = arr(self.goal, 4)
        mode = arr(self.mode, 2)
        effort = arr(self.effort, 8)
        return RunData(label=label, meta=meta, markers=self.markers,
                       tip_t=tip[:, 0], tip_position_m=tip[:, 1:4], tip_force_n=tip[:, 4:7],
                       applied_t=applied[:, 0], applied_force_n=applied[:, 1:4],
                       goal_t=goal[:, 0], goal_position_m=goal[:, 1:4],
                       path_m=self.path if self.path is not None else np.zeros((0, 3)),
                       events=self.events, logs=self.logs, mode_t=mode[:, 0],
                       robot_mode=mode[:, 1].astype(int), effort_t=effort[:, 0],
                       effort_nm=effort[:, 1:8])


def read_runs(bag_path, default_label="bag"):
    """The runs of a bag, in order."""
    runs, col, saw_marker = [], _Collector(), False
    with rosbag.Bag(bag_path) as bag:
        for topic, msg, _t in bag.read_messages():
            if topic == RUN_MARKER:
                saw_marker = True
                m = json.loads(msg.data)
                if m.get("event") == "start":
                    col.start = m
                elif m.get("event") == "end":
                    start = col.start or {}
                    runs.append(col.finish(start.get("label", m.get("label", "run")), start))
                    col = _Collector()
                else:
                    col.markers.append(m)
                continue
            col.add(topic, msg)
    if not saw_marker:
        runs.append(col.finish(default_label, {}))
    return runs
