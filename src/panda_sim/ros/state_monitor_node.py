"""A console view of the simulated robot, for headless runs (``scripts/state_monitor``).

Parameters: :mod:`panda_sim.ros.state_monitor_parameters`.
"""
import time

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped

from panda_sim.model import robot_modes
from panda_sim.model.interface_names import ROBOT_STATE, TIP_STATE, in_namespace
from panda_sim.msg import EndPointState, RobotState
from panda_sim.ros.params import read_private
from panda_sim.ros.state_monitor_parameters import STATE_MONITOR_PARAMETERS

MODE_NAMES = {number: name for name, number in robot_modes.BY_NAME.items()}


def _position_m(O_T_EE_16):
    """The translation of a column-major 4x4 pose (franka_core_msgs' O_T_EE layout)."""
    return np.asarray(O_T_EE_16, dtype=float).reshape(4, 4, order="F")[:3, 3]


class StateMonitor:
    def __init__(self):
        p = read_private(STATE_MONITOR_PARAMETERS)
        self.period_s = p["period_s"]
        ns = p["robot_namespace"]
        self.count = 0
        self.last = None
        self.last_tip = None
        self.t0 = time.monotonic()
        rospy.Subscriber(in_namespace(ns, ROBOT_STATE), RobotState, self._on_state, queue_size=1,
                         tcp_nodelay=True)
        rospy.Subscriber(in_namespace(ns, TIP_STATE), EndPointState, self._on_tip, queue_size=1,
                         tcp_nodelay=True)
        rospy.loginfo("state_monitor: waiting for %s", in_namespace(ns, ROBOT_STATE))
        self.last_goal = None
        goal_topic = p["goal_topic"]
        if goal_topic:
            rospy.Subscriber(goal_topic, PoseStamped, self._on_goal, queue_size=1)

    def _on_state(self, msg):
        self.count += 1
        self.last = msg

    def _on_tip(self, msg):
        self.last_tip = msg

    def _on_goal(self, msg):
        p = msg.pose.position
        self.last_goal = np.array([p.x, p.y, p.z])

    def spin(self):
        if not (np.isfinite(self.period_s) and self.period_s > 0.0):
            rospy.loginfo("state_monitor: ~period_s %s: printing nothing", self.period_s)
            rospy.spin()
            return
        while not rospy.is_shutdown():
            time.sleep(self.period_s)
            msg, n = self.last, self.count
            self.count = 0
            rate = n / max(time.monotonic() - self.t0, 1e-9)
            self.t0 = time.monotonic()
            if msg is None:
                rospy.loginfo("state_monitor: no robot state yet")
                continue
            # measured pose from tip_state; RobotState's O_T_EE_d is the command's desired one
            tip = self.last_tip
            x = _position_m(tip.O_T_EE) if tip is not None else np.full(3, np.nan)
            x_d = _position_m(msg.O_T_EE_d)
            errors = [s for s in msg.current_errors.__slots__ if getattr(msg.current_errors, s)]
            goal = self.last_goal
            tracking = "" if goal is None else \
                "  goal |e| %.1f mm" % (1e3 * float(np.linalg.norm(x - goal)))
            rospy.loginfo("t=%8.3f s  state %6.1f Hz  EE [%.4f %.4f %.4f] m (desired "
                          "[%.4f %.4f %.4f])%s  mode %s%s",
                          msg.time, rate, x[0], x[1], x[2], x_d[0], x_d[1], x_d[2], tracking,
                          MODE_NAMES.get(msg.robot_mode, msg.robot_mode),
                          ("  errors: " + ", ".join(errors)) if errors else "")


def main():
    rospy.init_node("state_monitor")
    try:
        monitor = StateMonitor()
    except ValueError as exc:
        rospy.logfatal("state_monitor: bad parameter: %s", exc)
        raise SystemExit(1)
    monitor.spin()
