"""Test-side helpers for the fault-injection rostests: start, SIGKILL and restart the simulator
and the controller as child processes, and watch the arm (wall-clock waits; the nodes run on
the simulator's clock)."""
import os
import signal
import subprocess
import threading
import time

import numpy as np
import rospkg
import rospy
from rosgraph_msgs.msg import Log

from panda_sim.experiments.plan import SIM
from panda_sim.msg import JointCommand, RobotState
from panda_sim.model.panda_model import ARM_JOINT_NAMES
from panda_sim.ros import processes
from panda_sim.ros.robot_state_listener import RobotStateListener


def start_node(executable, name, params):
    """``panda_sim/scripts/<executable> __name:=<name>`` with its private params set first
    (not rosrun: the workspace's build tree holds copies it would ask about)."""
    rospy.delete_param("/" + name) if rospy.has_param("/" + name) else None
    for key, value in params.items():
        rospy.set_param(f"/{name}/{key}", value)
    script = os.path.join(rospkg.RosPack().get_path("panda_sim"), "scripts", executable)
    return subprocess.Popen([script, f"__name:={name}"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


def kill(proc, sig=signal.SIGKILL, timeout_s=20.0):
    """Signal a child started by :func:`start_node` (its whole session)."""
    processes.stop(proc, ((sig, timeout_s), (signal.SIGKILL, 5.0)))


class ArmWatch:
    """Records every paired state ``(wall_s, t_s, position (3,), twist (6,), robot_mode)``, the
    newest RobotState (error flags) and the simulator's and controller's /rosout lines."""

    def __init__(self):
        self._cond = threading.Condition()
        self.states = []
        self.robot_state = None
        self.logs = []
        self.listener = RobotStateListener(self._on_snap)
        rospy.Subscriber(SIM + "custom_franka_state_controller/robot_state", RobotState,
                         self._on_rs, queue_size=1, tcp_nodelay=True)
        rospy.Subscriber("/rosout", Log, self.logs.append, queue_size=200)

    def _on_snap(self, snap):
        with self._cond:
            self.states.append((time.monotonic(), snap.time_s, snap.position_m.copy(),
                                snap.twist.copy(), snap.robot_mode))
            self._cond.notify_all()

    def _on_rs(self, msg):
        self.robot_state = msg

    def wait_for(self, predicate, timeout_s, what):
        """Wait (wall time) until ``predicate(states)`` is true; returns the states."""
        deadline = time.monotonic() + timeout_s
        with self._cond:
            while time.monotonic() < deadline:
                if self.states and predicate(self.states):
                    return list(self.states)
                self._cond.wait(0.2)
        raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")

    def latest(self):
        with self._cond:
            return self.states[-1] if self.states else None

    def since(self, wall_s):
        with self._cond:
            return [s for s in self.states if s[0] >= wall_s]

    def wait_sim_seconds(self, seconds, timeout_s=300.0):
        t0 = self.wait_for(lambda s: True, timeout_s, "a state")[-1][1]
        return self.wait_for(lambda s: s[-1][1] >= t0 + seconds, timeout_s,
                             f"{seconds} s of simulated time")

    def logged(self, node, needle):
        return [m.msg for m in list(self.logs) if m.name == node and needle in m.msg]


class RawClient:
    """A hostile or clumsy torque client: answers the states with ``policy(i, snap)`` -> None
    (no command) or ``(effort (7,), stamp)``."""

    def __init__(self):
        self.pub = rospy.Publisher(SIM + "motion_controller/arm/joint_commands", JointCommand,
                                   queue_size=1, tcp_nodelay=True)
        self.policy = None
        self.count = 0
        self.sent = 0
        self.states_seen = 0   # before and while a policy runs: the state stream is connected
        self.listener = RobotStateListener(self._on_snap)

    def _on_snap(self, snap):
        self.states_seen += 1
        policy = self.policy
        if policy is None:
            return
        out = policy(self.count, snap)
        self.count += 1
        if out is None:
            return
        effort, stamp = out
        msg = JointCommand(mode=JointCommand.TORQUE_MODE, names=list(ARM_JOINT_NAMES),
                           effort=[float(v) for v in effort])
        msg.header.stamp = stamp
        self.pub.publish(msg)
        self.sent += 1

    def stop(self):
        self.policy = None
        self.listener.unregister()
        self.pub.unregister()


def ee_path_length_m(states):
    p = np.array([s[2] for s in states])
    return float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1))) if len(p) > 1 else 0.0
