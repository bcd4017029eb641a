#!/usr/bin/env python3
"""A 100 Hz TORQUE client, as panda_simulator's clients are (the thesis's scripts,
franka_ros_interface), against the simulator's default command rules in real time: its
arm stays in MOVE (more than 98 % of the states, no communication reflex) and its torque is
applied in more than 90 % of the steps, whatever its stamps, also when the machine delivers
the commands late (beside a busy core); when it stops, the arm is held once the torque window
(three of its periods, or 1.5 of its late intervals) has passed (a stale hold, still MOVE)
and is IDLE at the command timeout (docs/simulator.md, *Command timing*).

Asserts shares of states, the window and counters, with generous waits; the figures (hold
window, gaps) are printed.
"""
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray

from panda_sim.msg import JointCommand, RobotState
from panda_sim.model.panda_model import ARM_JOINT_NAMES

NS = "/panda_simulator/"
MOVE, IDLE, REFLEX = RobotState.ROBOT_MODE_MOVE, RobotState.ROBOT_MODE_IDLE, \
    RobotState.ROBOT_MODE_REFLEX
#: wall seconds each stamp policy streams
PHASE_S = 3.0
#: the simulator's physics step (s)
STEP_S = 0.001


class Client100Hz:
    """Zero-effort TORQUE_MODE commands at 100 Hz of ROS time, stamped by ``stamp()``."""

    def __init__(self):
        self.pub = rospy.Publisher(NS + "motion_controller/arm/joint_commands", JointCommand,
                                   queue_size=1, tcp_nodelay=True)
        self.stamp = None          # None: send nothing
        self.last_sent = None      # ROS time of the last command (s)
        self.sent = 0
        self.sent_at = []          # ROS times of the commands (s)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self):
        msg = JointCommand(mode=JointCommand.TORQUE_MODE, names=list(ARM_JOINT_NAMES),
                           effort=[0.0] * 7)
        rate = rospy.Rate(100.0)
        while not self._stop.is_set() and not rospy.is_shutdown():
            stamp = self.stamp
            if stamp is not None:
                msg.header.stamp = stamp()
                self.pub.publish(msg)
                self.last_sent = rospy.get_time()
                self.sent_at.append(self.last_sent)
                self.sent += 1
            try:
                rate.sleep()
            except rospy.ROSInterruptException:
                return

    def close(self):
        self._stop.set()
        self._thread.join(2.0)


class ClientRateTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_client_rate")
        cls.lock = threading.Lock()
        cls.states = []   # (stamp (s), robot_mode, communication error flag)
        cls.diag = {}
        cls.diag_count = 0
        rospy.Subscriber(NS + "custom_franka_state_controller/robot_state", RobotState,
                         cls._on_state, queue_size=1, tcp_nodelay=True)
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls._on_diag)
        rospy.wait_for_message(NS + "custom_franka_state_controller/robot_state", RobotState,
                               timeout=120)
        cls.client = Client100Hz()
        deadline = time.monotonic() + 30.0
        while cls.client.pub.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.1)

    @classmethod
    def tearDownClass(cls):
        cls.client.close()

    @classmethod
    def _on_state(cls, msg):
        with cls.lock:
            cls.states.append((msg.header.stamp.to_sec(), msg.robot_mode,
                               msg.current_errors.communication_constraints_violation))

    @classmethod
    def _on_diag(cls, msg):
        for st in msg.status:
            with cls.lock:
                cls.diag = {kv.key: kv.value for kv in st.values}
                cls.diag_count += 1

    def _fresh_diag(self):
        """The simulator's next /diagnostics figures (published once per wall second)."""
        with self.lock:
            n = self.diag_count
        deadline = time.monotonic() + 20.0
        while time.monotonic() < deadline:
            with self.lock:
                if self.diag_count > n:
                    figures = {k: float(v) for k, v in self.diag.items()
                               if k.endswith(("_total", "_s", "_hz", "_factor", "_ms"))}
                    figures["received_wall_s"] = time.monotonic()
                    return figures
            time.sleep(0.01)
        self.fail("no /diagnostics for 20 s")

    def _states_between(self, t0, t1):
        with self.lock:
            return [s for s in self.states if t0 <= s[0] <= t1]

    def test_a_100hz_client_moves_with_any_stamp_and_is_held_once_it_stops(self):
        self.assertGreater(self.client.pub.get_num_connections(), 0, "the simulator did not connect")
        before = self._fresh_diag()
        policies = {"stamp 0": rospy.Time,
                    "stamp rospy.Time.now()": rospy.Time.now,
                    "stamp 0.5 s old": lambda: rospy.Time.now() - rospy.Duration(0.5)}
        held_before = 0.0
        start = before
        for name, stamp in policies.items():
            self.client.stamp = stamp
            t0 = rospy.get_time()
            time.sleep(PHASE_S)
            states = self._states_between(t0 + 0.3, rospy.get_time())
            diag = self._fresh_diag()
            # simulated s per wall s over the phase: the simulator measures the client's
            # period in simulated time, so a simulator behind real time sees a shorter one
            sim_per_wall = (diag["sim_time_s"] - start["sim_time_s"]) / (
                diag["received_wall_s"] - start["received_wall_s"])
            start_phase, start = start, diag
            modes = [s[1] for s in states]
            sent = np.diff([t for t in self.client.sent_at if t >= t0]) * 1e3
            print(f"\nthe client's intervals: p50 {np.median(sent):.1f} ms, p90 "
                  f"{np.percentile(sent, 90):.1f} ms, max {sent.max():.1f} ms")
            moving = float(np.mean([m == MOVE for m in modes])) if modes else 0.0
            steps = (diag["sim_time_s"] - start_phase["sim_time_s"]) / STEP_S
            stale_share = (diag["stale_command_steps_total"]
                           - start_phase["stale_command_steps_total"]) / max(steps, 1.0)
            print(f"\n100 Hz client, {name}: {len(states)} states received, MOVE in {moving:.1%}; "
                  f"simulator: {diag.get('state_rate_hz', 0):.0f} states/s, real-time factor "
                  f"{diag.get('real_time_factor', 0):.2f}; "
                  f"estimated command period {diag.get('command_period_s', 0) * 1e3:.1f} ms, "
                  f"torque held {diag.get('torque_hold_s', 0) * 1e3:.1f} ms; stale holds so far "
                  f"{diag.get('stale_command_holds_total', 0) - before.get('stale_command_holds_total', 0):g}; "
                  f"its torque held, not applied, in {stale_share:.1%} of the steps")
            idle = []   # durations of the episodes not in MOVE
            for (ta, ma, _), (tb, mb, _) in zip(states, states[1:]):
                if ma != MOVE:
                    if idle and idle[-1][1] == ta:
                        idle[-1][1] = tb
                    else:
                        idle.append([ta, tb])
            print("not in MOVE: " + ", ".join(f"{(b - a) * 1e3:.0f}" for a, b in idle[:30])
                  + " ms")
            self.assertGreater(len(states), 10, name)
            self.assertNotIn(REFLEX, modes, name)
            self.assertFalse(any(s[2] for s in states), name)
            # a late command costs a short hold, not the arm's MOVE (only the timeout does)
            self.assertGreater(moving, 0.98, name)
            # the FCI's rules would hold a 100 Hz client's torque half of every period; the
            # default window covers its late commands (held only until it is seen to be late)
            self.assertLess(stale_share, 0.1, name)
            # the window is three of this client's periods (in simulated time), or 1.5 late
            # intervals of at most ten periods: not a 1 kHz client's, not the timeout
            period_sim_s = np.median(sent) * 1e-3 * min(sim_per_wall, 1.0)
            print(f"simulated s per wall s {sim_per_wall:.2f}: the client's period is "
                  f"{period_sim_s * 1e3:.1f} ms of simulated time")
            self.assertTrue(1.5 * period_sim_s < diag["torque_hold_s"] < 0.1,
                            (diag["torque_hold_s"], period_sim_s))
            self.assertTrue(3.0 * diag["command_period_s"] - 1e-6 <= diag["torque_hold_s"]
                            <= min(15.0 * diag["command_period_s"], 0.2) + 1e-6,
                            (diag["torque_hold_s"], diag["command_period_s"]))
            # the old rules held every one of its commands (after 5 ms of its 10)
            held = diag["stale_command_holds_total"] - before["stale_command_holds_total"]
            self.assertLess(held - held_before, 0.3 * sum(1 for t in self.client.sent_at
                                                          if t >= t0))
            held_before = held
        # it stops, just after a /diagnostics snapshot
        at_stop = self._fresh_diag()
        self.client.stamp = None
        time.sleep(0.05)
        t_last = self.client.last_sent
        time.sleep(1.5)
        after = self._fresh_diag()
        states = self._states_between(t_last, rospy.get_time())
        first_idle = next((s[0] for s in states if s[1] == IDLE), None)
        print(f"stopped: torque window {at_stop['torque_hold_s'] * 1e3:.0f} ms; first IDLE state received "
              f"{(first_idle - t_last) * 1e3 if first_idle else float('nan'):.0f} ms after "
              f"the last command; stale holds +{after['stale_command_holds_total'] - at_stop['stale_command_holds_total']:g}")
        self.assertIsNotNone(first_idle, "the arm was not held after the client stopped")
        self.assertEqual(states[-1][1], IDLE)
        # IDLE at the 0.2 s timeout (in simulated time: plus the last command's and a state's
        # way, and a simulator behind real time: 0.1 s), not at the torque window
        self.assertGreater(first_idle - t_last, 0.15)
        self.assertLess(first_idle - t_last, 0.3)
        # and held as stale before that (a few periods after the last command)
        self.assertGreaterEqual(after["stale_command_holds_total"],
                                at_stop["stale_command_holds_total"] + 1)
        self.assertEqual(after["communication_reflexes_total"],
                         before["communication_reflexes_total"])
        self.assertEqual(after["stale_stamp_commands_total"], before["stale_stamp_commands_total"])


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "client_rate", ClientRateTest)
