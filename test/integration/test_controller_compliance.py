#!/usr/bin/env python3
"""launch/compliance.launch (appendix A.4) in lockstep, pushed through the Gazebo-style wrench
service and sensed only through the simulator's external wrench estimate.

Expected figures from the gains and thresholds (docs/compliance_state_machine.md):

* 5 N for 2 s: below the 20 N minimum, so STIFFNESS throughout; the arm yields
  ``(1 + k_smoothen) f / P_pos`` (the push acts physically, plus the k_smoothen share);
* 40 N for 0.7 s: FORCE after the 0.3 s detection delay, the damped force mode's steady speed
  ``(1 + k_force) f / D`` (0.22 m/s, under the 0.25 m/s limit); RETURNING after the release
  delay; STIFFNESS again within 5 mm of the start;
* a staircase to 220 N within 18 ms: SAFETY_STOP as the estimate reaches the security
  threshold (80 N; before the detection delay could start force mode), latched until
  ~clear_stop;
* 40 N towards the box's +y face: the wall stops the arm ``f / k_wall`` beyond it (4 mm);
* after a safety stop the arm holds the pose of the stop: a push ramped to 100 N over 0.2 s
  (a human push ramps; the drives resist it) moves it by millimetres, and it is back on the
  pose after the release; a push ramped to 250 N (beyond what the 12 Nm wrist holds) ends in
  the simulator's joint reflex.

Fails at once, with the reading, if the simulator's external wrench estimate does not read a
push.
"""
import os
import re
import sys
import unittest

import dynamic_reconfigure.client
import numpy as np
import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from controller_client import CTRL, ControllerClient, check_estimator  # noqa: E402
from panda_sim.msg import RobotState  # noqa: E402
from panda_sim.experiments.plan import trapezoid_layers  # noqa: E402
from panda_sim.ros.sim_services import BODY  # noqa: E402

REFLEX = RobotState.ROBOT_MODE_REFLEX
#: how far from its reference the PD (P 400 N/m, no integral) may come to rest after a push
#: on the realistic plant: the drives' static friction and the gravity-compensation error
#: hold it up to about 3 N short (docs/plants.md), 7.5 mm at 400 N/m (measured 4.7-5.8 mm)
REST_M = 8e-3



def event_time(events, needle, after_s=-1.0):
    """Robot time of the first event containing ``needle`` after ``after_s`` (None if none)."""
    for e in events:
        m = re.match(r"\[t=([\d.]+) s\] (.*)", e)
        if m and needle in m.group(2) and float(m.group(1)) > after_s:
            return float(m.group(1))
    return None


class ComplianceTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_controller_compliance")
        cls.client = ControllerClient()
        cls.p = {n: rospy.get_param(CTRL + n) for n in (
            "p_pos", "k_smoothen", "k_force", "force_damping_nspm", "speed_limit_mps",
            "detection_delay_s", "release_delay_s", "security_threshold_n",
            "wall_stiffness_npm", "return_speed_mps")}
        cls.region = rospy.get_param(CTRL + "workspace_region")
        check_estimator(cls.client)

    def setUp(self):
        self.client.restart()
        self.x0 = self.client.position_m

    def _push_and_watch(self, force_n, duration_s, watch_s):
        c = self.client
        t0 = c.now_s
        c.push(force_n, duration_s)
        states = c.run_for(watch_s)
        return t0, states

    def test_a_a_5_n_push_for_2_s_stays_in_stiffness_mode(self):
        c, p = self.client, self.p
        t0, states = self._push_and_watch([0.0, 0.0, 5.0], 2.0, 2.0)
        pushed = [x for t, x, _ in states if t0 + 1.5 <= t <= t0 + 2.0]
        dz = float(np.mean([x[2] for x in pushed]) - self.x0[2])
        expected = (1.0 + p["k_smoothen"]) * 5.0 / p["p_pos"]
        c.run_for(1.0)
        back = np.linalg.norm(c.position_m - self.x0)
        print(f"\n5 N for 2 s: modes {c.mode_sequence()}, yield {dz * 1e3:.2f} mm (expected "
              f"(1 + k_smoothen) f / P = {expected * 1e3:.2f} mm), back to {back * 1e3:.2f} mm")
        self.assertEqual(set(c.mode_sequence()), {"stiffness"})
        self.assertAlmostEqual(dz, expected, delta=0.3 * expected)
        self.assertLess(back, REST_M)

    def test_b_a_40_n_push_switches_to_force_mode_and_the_arm_returns(self):
        c, p = self.client, self.p
        push_s = 0.7
        t0, states = self._push_and_watch([0.0, -40.0, 0.0], push_s, push_s + 0.2)
        t_force = event_time(c.events, "-> FORCE", t0)
        t_release = event_time(c.events, "FORCE -> RETURNING", t0)
        self.assertIsNotNone(t_force, c.events)
        v_expected = min((1.0 + p["k_force"]) * 40.0 / p["force_damping_nspm"],
                         p["speed_limit_mps"])
        window = [(t, x) for t, x, _ in states if t_force + 0.1 <= t <= t0 + push_s - 0.02]
        v = abs(window[-1][1][1] - window[0][1][1]) / (window[-1][0] - window[0][0])
        distance = np.linalg.norm(c.position_m - self.x0)
        c.run_for(distance / p["return_speed_mps"] + 1.0)
        back = np.linalg.norm(c.position_m - self.x0)
        print(f"\n40 N for {push_s} s: FORCE {t_force - t0:.3f} s after the push (delay "
              f"{p['detection_delay_s']} s), speed {v:.3f} m/s (expected (1 + k_force) f / D = "
              f"{v_expected:.3f}), RETURNING {t_release - t0 if t_release else float('nan'):.3f} s "
              f"after, {distance * 1e3:.0f} mm away, back to {back * 1e3:.2f} mm; "
              f"modes {c.mode_sequence()}")
        self.assertAlmostEqual(t_force - t0, p["detection_delay_s"], delta=0.05)
        self.assertAlmostEqual(v, v_expected, delta=0.2 * v_expected)
        self.assertIsNotNone(t_release)
        self.assertAlmostEqual(t_release - t0, push_s + p["release_delay_s"], delta=0.06)
        self.assertEqual(c.mode_sequence()[-4:], ["stiffness", "force", "returning", "stiffness"])
        self.assertLess(back, 5e-3)

    def test_c_a_force_staircase_to_220_n_is_a_latched_safe_stop(self):
        c, p = self.client, self.p
        # along -x, the arm's heaviest direction (about 11 kg), fast: a free arm pushed with
        # 200 N for long reaches its joint velocity limits (a reflex) before any brake acts
        t0 = c.now_s + 0.05
        steps, step_n, every_s, end_s = 10, 22.0, 0.002, 0.06   # 22 ... 220 N within 18 ms
        for k in range(steps):
            c.push([-step_n, 0.0, 0.0], end_s - k * every_s, start_s=t0 + k * every_s)
        c.run_for(0.6)
        t_stop = event_time(c.events, "SAFETY_STOP", t0)
        self.assertIsNotNone(t_stop, c.events)
        crossing = t0 + (np.ceil(p["security_threshold_n"] / step_n) - 1) * every_s
        reflex = self.client.robot_mode() == 4
        print(f"\nstaircase to 220 N: SAFETY_STOP {(t_stop - crossing) * 1e3:.1f} ms after the "
              f"applied force reached {p['security_threshold_n']:.0f} N; modes "
              f"{c.mode_sequence()}; simulator reflex: {reflex}")
        self.assertGreaterEqual(t_stop, crossing - 1e-3)
        self.assertLess(t_stop - crossing, 0.04)  # the estimate's lag (1/K_O = 10 ms + filter)
        self.assertEqual(c.mode, "safety_stop")      # latched after the push ended
        self.assertNotIn("force", c.mode_sequence())
        if reflex:
            self.client.recover()
        self.assertTrue(c.clear_stop().success)
        c.run_for(2.0)
        self.assertEqual(c.mode_sequence()[-2:], ["returning", "stiffness"])

    def test_d_hand_guiding_stops_at_the_region_boundary(self):
        c, p = self.client, self.p
        face_y = self.region["max"][1]
        t0, states = self._push_and_watch([0.0, 40.0, 0.0], 1.5, 1.5)
        ys = np.array([x[1] for t, x, _ in states])
        final_beyond = float(np.mean([x[1] for t, x, _ in states if t > t0 + 1.0])) - face_y
        expected = 40.0 / p["wall_stiffness_npm"]
        print(f"\n40 N towards the +y face: modes {c.mode_sequence()}, held "
              f"{final_beyond * 1e3:+.2f} mm from the face (expected f / k_wall = "
              f"{expected * 1e3:.2f} mm), at most {(ys.max() - face_y) * 1e3:+.2f} mm")
        self.assertIn("force", c.mode_sequence())
        self.assertLess(abs(final_beyond), 5e-3)
        self.assertAlmostEqual(final_beyond, expected, delta=2e-3)
        c.run_for(2.0)
        self.assertLess(np.linalg.norm(c.position_m - self.x0), REST_M)

    def _ramped_push(self, force_n, ramp_s, hold_s, start_s):
        """A trapezoid push (a hand's): ``ramp_s`` up, ``hold_s`` at ``force_n`` (3,), down."""
        f = np.asarray(force_n, dtype=float)
        for start, duration, share in trapezoid_layers(1.0, start_s, hold_s, ramp_s):
            self.client.push(f * share, duration, start_s=start)
        return start_s + 2.0 * ramp_s + hold_s

    def test_e_after_a_safety_stop_the_arm_holds_its_pose(self):
        c = self.client
        # the stop, with the arm nearly at rest: the stiffness law here (PD 400 N/m, the
        # thesis's soft orientation gains) lets a push of 80 N carry the arm off at ~1 m/s or
        # spin the wrist before the estimate reaches 80 N, so the stop is set off by a light
        # 30 N tap (40 ms, up) against a threshold lowered to 25 N for it
        # (the last test: it leaves the threshold lowered and the arm in the simulator's
        # reflex, whose own hold lets the arm swing after a push that big)
        dr = dynamic_reconfigure.client.Client("/panda_controller", timeout=30)
        dr.update_configuration({"security_threshold_n": 25.0})
        t0 = c.now_s + 0.05
        c.push([0.0, 0.0, 30.0], 0.04, start_s=t0)
        c.run_for(0.8)
        t_stop = event_time(c.events, "SAFETY_STOP", t0)
        self.assertIsNotNone(t_stop, c.events)
        self.assertEqual(c.mode, "safety_stop")
        self.assertNotEqual(c.robot_mode(), REFLEX)
        held = c.position_m
        # a push ramped to 100 N along +y over 0.2 s, held 0.3 s: the drives resist it
        t1 = c.now_s + 0.05
        end = self._ramped_push([0.0, 100.0, 0.0], 0.2, 0.3, t1)
        states = c.run_for(end - t1 + 0.6)
        pushed = [np.linalg.norm(x - held) for t, x, _ in states if t1 <= t <= end]
        back = np.linalg.norm(c.position_m - held)
        f_peak = max(np.linalg.norm(f) for t, _, f in states if t1 <= t <= end)
        print(f"\nsafety stop {t_stop - t0:.3f} s into a 30 N tap (threshold lowered to 25 N);"
              f" then 100 N ramped in 0.2 s (estimate peak "
              f"{f_peak:.1f} N): the held arm moved at most {max(pushed) * 1e3:.2f} mm, "
              f"{back * 1e3:.3f} mm from the stop pose after the release")
        self.assertGreater(f_peak, 90.0)                 # the push was there
        self.assertLess(max(pushed), 5e-3)                # millimetres, not centimetres
        self.assertLess(back, 1e-3)
        self.assertEqual(c.mode, "safety_stop")
        self.assertNotEqual(c.robot_mode(), REFLEX)
        # beyond what the wrist holds (at link 7's centre of mass along y it gives way near
        # 190 N): 250 N ramped up in 0.2 s, the joint reflex is the stop; the hold kept the arm
        # until the wrist gave way (the reflex's own hold afterwards is the simulator's)
        t2 = c.now_s + 0.05
        end = self._ramped_push([0.0, 250.0, 0.0], 0.2, 0.0, t2)
        states = c.run_for(end - t2)
        reflex = c.robot_mode() == REFLEX
        t_reflex = next((t for t, x, _ in states if np.linalg.norm(x - held) > 0.02), None)
        at_peak = [np.linalg.norm(x - held) for t, x, _ in states if t <= t2 + 0.2]
        print(f"250 N ramped in 0.2 s: reflex {reflex}; the held arm moved "
              f"{max(at_peak) * 1e3:.1f} mm until the push peaked, 20 mm reached "
              f"{'never' if t_reflex is None else f'{t_reflex - t2:.3f} s into the push'}")
        self.assertTrue(reflex)
        c.clear_wrenches(BODY)


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "controller_compliance", ComplianceTest)
