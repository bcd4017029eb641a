"""Listening to a Panda's state the way a controller needs it: one consistent snapshot per cycle.

panda_simulator-style robots publish the Jacobian and twist in ``robot_state`` and the pose
and external wrench in ``tip_state``. A controller that mixes the newest of each can combine
two different cycles. :class:`RobotStateListener` pairs the two by header stamp (both carry
the same stamp per cycle) and calls back once per pair with a :class:`RobotSnapshot` of numpy
arrays, so a controller can pace itself off the robot's own state, in real time and in the
simulator's lockstep alike.

``latest_only=True`` (the controller node's choice) calls back from a worker thread with the
newest pair only. A callback slower than the state rate would otherwise be called for every
state in turn, and the states waiting in the sockets' buffers pile up: on a loaded machine a
1 kHz robot's states reached the controller 1-3 s late, so its torques answered states that old
(the simulator refuses them now: ``panda_sim.sim.command_watchdog``). With it, the receiving
threads only store the messages and a late callback skips to the newest state (``skipped``
counts the states passed over).
"""
import threading
from dataclasses import dataclass

import numpy as np
import rospy

from panda_sim.model.interface_names import ROBOT_STATE, TIP_STATE, in_namespace
from panda_sim.msg import EndPointState, RobotState


@dataclass(frozen=True)
class RobotSnapshot:
    """One cycle of robot state, base frame ``panda_link0``, units SI."""

    stamp: rospy.Time
    time_s: float
    T_base_ee: np.ndarray        # 4x4
    jacobian: np.ndarray         # 6x7, linear rows first
    twist: np.ndarray            # (6,) O_dP_EE
    mass_matrix: np.ndarray      # 7x7
    gravity_nm: np.ndarray       # (7,)
    coriolis_nm: np.ndarray      # (7,)
    wrench_ext_o: np.ndarray     # (6,) O_F_ext_hat_K as the robot reports it
    robot_mode: int

    @property
    def position_m(self):
        return self.T_base_ee[:3, 3]


def snapshot_from_messages(robot_state, tip_state):
    w = tip_state.O_F_ext_hat_K.wrench
    return RobotSnapshot(
        stamp=robot_state.header.stamp,
        time_s=robot_state.time,
        T_base_ee=np.asarray(tip_state.O_T_EE, dtype=float).reshape(4, 4, order="F"),
        jacobian=np.asarray(robot_state.O_Jac_EE, dtype=float).reshape(6, 7, order="F"),
        twist=np.asarray(robot_state.O_dP_EE, dtype=float),
        mass_matrix=np.asarray(robot_state.mass_matrix, dtype=float).reshape(7, 7, order="F"),
        gravity_nm=np.asarray(robot_state.gravity, dtype=float),
        coriolis_nm=np.asarray(robot_state.coriolis, dtype=float),
        wrench_ext_o=np.array([w.force.x, w.force.y, w.force.z,
                               w.torque.x, w.torque.y, w.torque.z]),
        robot_mode=robot_state.robot_mode,
    )


class RobotStateListener:
    """Calls ``callback(snapshot)`` once per robot cycle.

    :param robot_namespace: e.g. ``panda_simulator`` (relative names resolve in the node's ns).
    :param latest_only: call back from a worker thread with the newest pair only (see the
        module docstring).
    """

    def __init__(self, callback, robot_namespace="panda_simulator", latest_only=False):
        self._callback = callback
        self._lock = threading.Lock()
        self._robot = None
        self._tip = None
        self.latest = None
        self.skipped = 0
        self._pending = None
        self._wake = threading.Condition(self._lock) if latest_only else None
        if latest_only:
            threading.Thread(target=self._worker, name="robot_state_worker",
                             daemon=True).start()
        self._subs = [
            rospy.Subscriber(in_namespace(robot_namespace, ROBOT_STATE), RobotState,
                             self._on_robot, queue_size=1, tcp_nodelay=True),
            rospy.Subscriber(in_namespace(robot_namespace, TIP_STATE), EndPointState,
                             self._on_tip, queue_size=1, tcp_nodelay=True),
        ]

    def _on_robot(self, msg):
        self._pair(robot=msg)

    def _on_tip(self, msg):
        self._pair(tip=msg)

    def _pair(self, robot=None, tip=None):
        with self._lock:
            if robot is not None:
                self._robot = robot
            if tip is not None:
                self._tip = tip
            if self._robot is None or self._tip is None or \
                    self._robot.header.stamp != self._tip.header.stamp:
                return
            snap = snapshot_from_messages(self._robot, self._tip)
            self._robot = self._tip = None
            self.latest = snap
            if self._wake is not None:
                if self._pending is not None:
                    self.skipped += 1
                self._pending = snap
                self._wake.notify()
                return
        self._callback(snap)

    def _worker(self):
        while not rospy.is_shutdown():
            with self._lock:
                while self._pending is None and not rospy.is_shutdown():
                    self._wake.wait(0.1)
                snap, self._pending = self._pending, None
            if snap is not None:
                self._callback(snap)

    def unregister(self):
        for s in self._subs:
            s.unregister()
