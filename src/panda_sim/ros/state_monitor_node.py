"""A console view of the simulated robot, for headless runs (``scripts/state_monitor``).

Parameters: :mod:`panda_sim.sim.state_monitor_parameters`.
"""
import time

import numpy as np
import rospy

from panda_sim.msg import RobotState
from panda_sim.ros.params import read_private
from panda_sim.sim.state_monitor_parameters import STATE_MONITOR_PARAMETERS

MODE_NAMES = {0: "OTHER", 1: "IDLE", 2: "MOVE", 3: "GUIDING", 4: "REFLEX", 5: "USER_STOPPED",
              6: "AUTOMATIC_ERROR_RECOVERY"}


class StateMonitor:
    def __init__(self):
        p = read_private(STATE_MONITOR_PARAMETERS)
        self.period_s = p["period_s"]
        ns = p["robot_namespace"].rstrip("/")
        self.count = 0
        self.last = None
        self.t0 = time.monotonic()
        rospy.Subscriber(ns + "/custom_franka_state_controller/robot_state", RobotState,
                         self._on_state, queue_size=1, tcp_nodelay=True)
        rospy.loginfo("state_monitor: waiting for %s/custom_franka_state_controller/robot_state", ns)

    def _on_state(self, msg):
        self.count += 1
        self.last = msg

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
            T = np.asarray(msg.O_T_EE_d).reshape(4, 4, order="F")
            errors = [s for s in msg.current_errors.__slots__ if getattr(msg.current_errors, s)]
            rospy.loginfo("t=%8.3f s  state %6.1f Hz  EE [%.4f %.4f %.4f] m  mode %s%s",
                          msg.time, rate, T[0, 3], T[1, 3], T[2, 3],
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
