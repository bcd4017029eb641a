#!/usr/bin/env python3
"""Fault injection: the arm stays safe when its controller dies, the simulator restarts, or a
client commands too slowly, in bursts or with old stamps (docs/safety_faults.md). The clumsy
clients (tests c-f) meet the real FCI's communication rules (``fci_timing``).

The test owns the simulator and the controller (child processes: it SIGKILLs and restarts
them); the simulator runs in lockstep, so figures are in simulated time and do not depend on
the machine's load. ``PANDA_SIM_LONG=1`` runs each scenario longer.
"""
import os
import signal
import sys
import time
import unittest

import actionlib
import numpy as np
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fault_procs import ArmWatch, RawClient, ee_path_length_m, kill, start_node  # noqa: E402

from panda_sim.experiments.plan import CTRL, SIM  # noqa: E402
from panda_sim.msg import ErrorRecoveryAction, ErrorRecoveryGoal, RobotState  # noqa: E402
from panda_sim.ros.sim_services import SimulatorServices, checked  # noqa: E402

LONG = os.environ.get("PANDA_SIM_LONG") == "1"
#: simulated seconds each scenario watches
WATCH_S = 3.0 if LONG else 1.0
MOVE, IDLE, REFLEX = RobotState.ROBOT_MODE_MOVE, RobotState.ROBOT_MODE_IDLE, \
    RobotState.ROBOT_MODE_REFLEX

#: the controller scenarios: lockstep waits long enough for a loaded machine's controller
#: the default realistic plant: its drives' static friction keeps a zero-torque client's arm
#: where it is (docs/plants.md)
PLANT = "realistic"
SIM_PARAMS = dict(lockstep=True, lockstep_timeout_s=0.5, plant=PLANT)
#: for the clumsy clients (tests c-f): the FCI's rules (old stamps refused, the last command
#: reused, the 20th missed cycle in a row a communication reflex); lockstep steps on after
#: 50 ms of wall time without an answer, so that a client skipping states costs little time
SIM_PARAMS_CLIENTS = dict(lockstep=True, lockstep_timeout_s=0.05, fci_timing=True, plant=PLANT)
#: the main job's law (main.launch): on the realistic plant the thesis's PD rests centimetres
#: off the circle and barely moves along it (docs/plants.md)
CTRL_PARAMS = dict(goal_source="path", path_type="cubic_circle", rate_hz=1000.0,
                   profile="tuned", marker_enabled=False, console_period_s=0.0, law="pd")


class FaultsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_faults")          # wall clock for the test's own waits
        rospy.set_param("/use_sim_time", True)  # the nodes it starts run on the sim's clock
        cls.sim = start_node("panda_simulator", "panda_simulator", SIM_PARAMS)
        cls.sim_params = SIM_PARAMS
        cls.ctrl = None
        cls.watch = ArmWatch()
        cls.diag = {}
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls._on_diag)
        cls.watch.wait_for(lambda s: True, 120.0, "the simulator's first state")
        cls.recovery = actionlib.SimpleActionClient("/franka_control/error_recovery",
                                                    ErrorRecoveryAction)
        cls.services = SimulatorServices(SIM)   # plain proxies: they outlive a restart

    @classmethod
    def tearDownClass(cls):
        kill(cls.ctrl)
        kill(cls.sim, signal.SIGINT)

    @classmethod
    def _on_diag(cls, msg):
        for st in msg.status:
            cls.diag = {kv.key: kv.value for kv in st.values}
        cls.diag_count = getattr(cls, "diag_count", 0) + 1

    def _fresh_diag(self):
        """The simulator's next /diagnostics figures (published once per wall second)."""
        n = getattr(FaultsTest, "diag_count", 0)
        deadline = time.monotonic() + 20.0
        while getattr(FaultsTest, "diag_count", 0) <= n + 1 and time.monotonic() < deadline:
            time.sleep(0.1)
        return {k: float(v) for k, v in FaultsTest.diag.items()
                if k.endswith("_total") or k == "command_success_rate"}

    def _assert_reflex_or_hold(self, before, name):
        """The promise for a client at a fraction of the rate or in bursts: a communication
        reflex, or (when lockstep on a loaded machine lets the simulator run ahead of the client,
        so its answers are too old) its commands not taken: late answers or refused stamps."""
        rs = self.watch.robot_state
        after = self._fresh_diag()
        delta = {k: after.get(k, 0.0) - before.get(k, 0.0) for k in after}
        reflex = rs.robot_mode == REFLEX and rs.current_errors.communication_constraints_violation
        print(f"{name}: {'communication reflex' if reflex else 'held'}; counters "
              + ", ".join(f"{k} +{v:g}" for k, v in sorted(delta.items()) if k.endswith("_total")))
        self.assertTrue(reflex or delta.get("late_answer_commands_total", 0) > 0
                        or delta.get("stale_stamp_commands_total", 0) > 0, delta)
        self.assertFalse(rs.current_errors.joint_velocity_violation)
        return reflex

    def _start_controller(self):
        n = len(self.watch.logged(CTRL.rstrip("/"), "started at EE"))
        FaultsTest.ctrl = start_node("panda_controller", "panda_controller", CTRL_PARAMS)
        self.watch.wait_for(lambda s: len(self.watch.logged(CTRL.rstrip("/"), "started at EE"))
                            > n, 120.0, "the controller's start")

    def _fresh_arm(self):
        """No controller, no reflex, the arm reset to the neutral pose and resting; the
        simulator with the clients' short lockstep timeout."""
        kill(FaultsTest.ctrl)
        FaultsTest.ctrl = None
        if FaultsTest.sim_params is not SIM_PARAMS_CLIENTS:
            kill(FaultsTest.sim, signal.SIGINT)
            t = time.monotonic()
            FaultsTest.sim = start_node("panda_simulator", "panda_simulator", SIM_PARAMS_CLIENTS)
            FaultsTest.sim_params = SIM_PARAMS_CLIENTS
            self.watch.wait_for(lambda s: s[-1][0] > t, 120.0, "the restarted simulator")
        self.recovery.wait_for_server(rospy.Duration(30))
        self.recovery.send_goal_and_wait(ErrorRecoveryGoal(), rospy.Duration(10))
        self.services.wait(30)
        checked("reset", self.services.reset_arm([]))
        self.watch.wait_sim_seconds(0.3)

    # -- the controller dies mid-motion -----------------------------------------------------
    def test_a_controller_sigkill_mid_path_then_restart(self):
        self._start_controller()
        self.watch.wait_for(lambda s: self.watch.logged(CTRL.rstrip("/"), "path started"), 300.0,
                            "the path to start")
        self.watch.wait_sim_seconds(WATCH_S)
        before = self.watch.latest()
        speed_before = float(np.linalg.norm(before[3][:3]))
        self.assertEqual(before[4], MOVE)
        self.assertGreater(speed_before, 0.02)   # it really is moving along the circle
        t_kill = time.monotonic()
        kill(FaultsTest.ctrl)                    # SIGKILL: no goodbye
        FaultsTest.ctrl = None
        states = self.watch.wait_sim_seconds(1.0)
        after = [before] + [s for s in states if s[0] >= t_kill]
        travelled = ee_path_length_m(after)
        p = np.array([s[2] for s in after])
        if os.environ.get("PANDA_SIM_FAULTS_DUMP"):
            np.savetxt(os.environ["PANDA_SIM_FAULTS_DUMP"],
                       [[s[0] - t_kill, s[1], *s[2], *s[3][:3], s[4]] for s in after])
        last = after[-1]
        rest = [s for s in after if s[1] >= last[1] - 0.3]
        drift = float(np.linalg.norm(rest[-1][2] - rest[0][2]))
        gaps = np.diff([s[0] for s in after])
        print(f"\nSIGKILL at {speed_before:.3f} m/s: the EE travelled {travelled * 1e3:.2f} mm "
              f"(ended {np.linalg.norm(p[-1] - p[0]) * 1e3:.2f} mm from the kill pose); "
              f"then drift {drift * 1e3:.3f} mm in 0.3 s; final speed "
              f"{np.linalg.norm(last[3][:3]) * 1e3:.2f} mm/s; robot_mode {last[4]}; lockstep's "
              f"longest wall gap after the kill {gaps.max() * 1e3 if gaps.size else 0:.0f} ms")
        self.assertLess(travelled, 0.01)         # comes to rest within 1 cm
        self.assertLess(drift, 2e-4)             # and holds: no fall, no creep
        # at rest: on the realistic plant the hold closes its last tenth of a millimetre
        # through the drives' stick-slip, about 1.6 mm/s a second after the kill
        self.assertLess(float(np.linalg.norm(last[3][:3])), 3e-3)
        self.assertEqual(last[4], IDLE)          # timed out into the hold, no reflex
        self.assertFalse(self.watch.robot_state.current_errors.joint_reflex)
        # restart: the new controller starts from the arm's pose, not from the old path point
        here = self.watch.latest()[2]
        t_start = time.monotonic()
        self._start_controller()
        msg = self.watch.logged(CTRL.rstrip("/"), "started at EE")[-1]
        start = np.array([float(v) for v in msg.split("[")[1].split("]")[0].split(",")])
        self.assertLess(np.linalg.norm(start - here), 1e-3, msg)
        self.watch.wait_for(lambda s: s[-1][4] == MOVE, 300.0, "the new controller's commands")
        states = self.watch.wait_sim_seconds(0.5)
        resumed = [s for s in states if s[0] >= t_start]
        peak = max(float(np.linalg.norm(s[3][:3])) for s in resumed)
        print(f"restart: started {np.linalg.norm(start - here) * 1e3:.2f} mm from the rest "
              f"pose; peak EE speed in its first 0.5 s {peak:.3f} m/s")
        self.assertLess(peak, 0.2)
        self.assertGreater(np.mean([s[4] == MOVE for s in resumed[-100:]]), 0.5)

    # -- the simulator restarts under a running controller ----------------------------------
    def test_b_simulator_restart_under_a_running_controller(self):
        if FaultsTest.ctrl is None:
            self._start_controller()
        self.watch.wait_sim_seconds(0.3)
        t_kill = time.monotonic()
        kill(FaultsTest.sim)
        time.sleep(1.5)                           # no state for a while
        FaultsTest.sim = start_node("panda_simulator", "panda_simulator", SIM_PARAMS)
        self.watch.wait_for(lambda s: s[-1][0] > t_kill + 1.5 and s[-1][4] == MOVE, 300.0,
                            "the controller to command the new simulator")
        states = self.watch.wait_sim_seconds(WATCH_S)
        back = [s for s in states if s[0] > t_kill + 1.5]
        ctrl = CTRL.rstrip("/")
        self.assertIsNone(FaultsTest.ctrl.poll(), "the controller died")
        self.assertTrue(self.watch.logged(ctrl, "no robot state for"))
        self.assertTrue(self.watch.logged(ctrl, "robot time went back"))
        peak = max(float(np.linalg.norm(s[3][:3])) for s in back)
        modes = {s[4] for s in back}
        print(f"\nsimulator restart: the controller resumed; peak EE speed {peak:.3f} m/s, "
              f"modes {sorted(modes)}")
        self.assertNotIn(REFLEX, modes)
        self.assertLess(peak, 0.2)
        self.assertFalse(self.watch.logged(ctrl, "internal error"))

    # -- clumsy and hostile clients ---------------------------------------------------------
    def _run_client(self, policy, seconds):
        client = RawClient()
        deadline = time.monotonic() + 30.0   # the simulator takes a while on a loaded machine
        # both ways connected: the simulator hears the client, the client hears the states
        while (client.pub.get_num_connections() == 0 or client.states_seen == 0) \
                and time.monotonic() < deadline:
            time.sleep(0.1)
        self.assertGreater(client.pub.get_num_connections(), 0, "the simulator did not connect")
        self.assertGreater(client.states_seen, 0, "the client received no state")
        time.sleep(0.3)
        t0 = time.monotonic()
        client.policy = policy
        try:
            states = self.watch.wait_sim_seconds(seconds)
        finally:
            client.stop()
        return [s for s in states if s[0] >= t0], client

    @staticmethod
    def _j7_torque(nm):
        e = np.zeros(7)
        e[6] = nm
        return e

    def _assert_no_jump(self, states, name):
        p = np.array([s[2] for s in states])
        moved = float(np.max(np.linalg.norm(p - p[0], axis=1)))
        rs = self.watch.robot_state
        print(f"{name}: EE moved at most {moved * 1e3:.2f} mm; modes "
              f"{sorted({s[4] for s in states})}")
        self.assertLess(moved, 5e-3)
        self.assertFalse(rs.current_errors.joint_velocity_violation)
        return moved

    def test_c_old_stamps_are_refused(self):
        self._fresh_arm()
        effort = self._j7_torque(0.05)

        def old(i, snap):
            if snap.time_s <= 0.6:
                return None
            return effort, snap.stamp - rospy.Duration(0.5)
        states, client = self._run_client(old, WATCH_S)
        self.assertGreater(client.sent, 5)
        self._assert_no_jump(states, "stamps 0.5 s old")
        self.assertNotIn(MOVE, {s[4] for s in states})   # never taken
        self.assertTrue(self.watch.logged(SIM.rstrip("/"), "stale_stamp"))

    def test_d_slow_client_is_a_communication_reflex(self):
        self._fresh_arm()
        effort = self._j7_torque(0.05)   # reused for 0.5 s it would reach 3.7 rad/s

        def slow(i, snap):   # one answer per 25 ms of robot time (the robot expects 1 ms)
            slot = int(snap.time_s * 40.0)
            if slot == slow.last:
                return None
            slow.last = slot
            return effort, snap.stamp
        slow.last = None
        before = self._fresh_diag()
        states, _ = self._run_client(slow, max(WATCH_S, 1.5))
        self._assert_no_jump(states, "one answer per 25 ms")
        if self._assert_reflex_or_hold(before, "one answer per 25 ms"):
            self.recovery.send_goal_and_wait(ErrorRecoveryGoal(), rospy.Duration(10))
            self.watch.wait_sim_seconds(0.1)
            self.assertEqual(self.watch.robot_state.robot_mode, IDLE)
            self.assertTrue(self.watch.robot_state.last_motion_errors.
                            communication_constraints_violation)

    def test_e_bursts_are_a_communication_reflex(self):
        self._fresh_arm()
        effort = self._j7_torque(0.05)

        def bursts(i, snap):   # 20 ms answered, 80 ms silent (shorter than the timeout)
            return (effort, snap.stamp) if (snap.time_s % 0.1) < 0.02 else None
        before = self._fresh_diag()
        states, _ = self._run_client(bursts, max(WATCH_S, 1.5))
        self._assert_no_jump(states, "20 ms bursts every 100 ms")
        self._assert_reflex_or_hold(before, "20 ms bursts every 100 ms")

    def test_f_a_good_client_is_not_a_fault_and_diagnostics_count(self):
        self._fresh_arm()

        def good(i, snap):
            return np.zeros(7), rospy.Time()   # stamp 0, as the thesis's scripts send
        states, _ = self._run_client(good, WATCH_S)
        moving = np.mean([s[4] == MOVE for s in states])
        print(f"every state answered: MOVE in {moving:.0%} of the states")
        self.assertGreater(moving, 0.5)   # lockstep may step on without a late answer
        self._assert_no_jump(states, "every state answered, stamp 0")
        # (once it stops, the FCI's rules stop the arm too: judged while it answered)
        self.assertNotIn(REFLEX, {s[4] for s in states})
        d = self._fresh_diag()
        print("diagnostics: " + ", ".join(f"{k} {d.get(k)}" for k in (
            "command_success_rate", "stale_command_holds_total", "stale_stamp_commands_total",
            "communication_reflexes_total")))
        self.assertGreaterEqual(d["stale_stamp_commands_total"], 1)          # test c's
        self.assertGreaterEqual(d["communication_reflexes_total"]
                                + d["stale_command_holds_total"], 1)         # d's and e's


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "faults", FaultsTest)
