"""A torque client for tests against the simulator in lockstep: one command per state."""
import threading
import time

import rospy
from rosgraph_msgs.msg import Log

from panda_sim.msg import JointCommand
from panda_sim.model.panda_model import ARM_JOINT_NAMES
from panda_sim.ros.robot_state_listener import RobotStateListener
from panda_sim.ros.sim_services import SimulatorServices

NS = "/panda_simulator/"


class LockstepClient:
    """Answers every robot state with ``policy(snapshot)`` (7 efforts, or None: no command)."""

    def __init__(self):
        self.pub = rospy.Publisher(NS + "motion_controller/arm/joint_commands", JointCommand,
                                   queue_size=1, tcp_nodelay=True)
        self.policy = None
        self.snapshots = []
        self.recording = False
        self._cond = threading.Condition()
        self.listener = RobotStateListener(self._on_snapshot)
        self.sim = SimulatorServices(NS)
        self.pause, self.resume, self.step = self.sim.pause, self.sim.resume, self.sim.step
        self.reset_srv = self.sim.reset_arm
        self.logs = []
        rospy.Subscriber("/rosout", Log, self.logs.append)
        self.sim.wait(60, wrenches=False)
        deadline = time.monotonic() + 30
        while self.pub.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)

    def command(self, effort, mode=JointCommand.TORQUE_MODE, names=ARM_JOINT_NAMES, **fields):
        msg = JointCommand(mode=mode, names=list(names), effort=list(effort), **fields)
        self.pub.publish(msg)

    def _on_snapshot(self, snap):
        policy = self.policy
        if policy is not None:
            effort = policy(snap)
            if effort is not None:
                self.command(effort)
        with self._cond:
            if self.recording:
                self.snapshots.append(snap)
            self._cond.notify_all()

    def reset(self, q=(), policy=None):
        """Pause, reset the arm, install ``policy``, clear the record, resume."""
        self.pause()
        time.sleep(0.1)  # let answers to the last state arrive while paused
        self.policy = policy
        with self._cond:
            self.snapshots = []
            self.recording = True
        res = self.reset_srv(list(q))
        assert res.success, res.message
        self.resume()

    def run_for(self, sim_seconds, timeout_s=120.0):
        """Wait until ``sim_seconds`` of simulated time were recorded; return the snapshots."""
        deadline = time.monotonic() + timeout_s
        with self._cond:
            while time.monotonic() < deadline:
                if self.snapshots and self.snapshots[-1].time_s - self.snapshots[0].time_s >= sim_seconds:
                    return list(self.snapshots)
                self._cond.wait(0.5)
        raise AssertionError(f"{sim_seconds} s of simulated time did not pass in {timeout_s} s")

    def errors_logged(self, needle):
        return [m for m in self.logs if m.name == "/panda_simulator" and m.level >= Log.ERROR
                and needle in m.msg]
