#!/usr/bin/env python3
"""A seeded fuzzer against the simulator and the controller (launch/compliance.launch, lockstep).

Families of bad input, each a bounded number of random messages: JointCommands (NaN/inf,
empty, oversized and mismatched arrays, unknown/repeated/missing joints, unknown modes,
positions beyond the limits; and finite but extreme torques, which are valid and shaped by the
drives), joint_command_timeout and set_speed_ratio (NaN/inf, and huge values, which are
clamped), reset (bad joint vectors), /gazebo/apply_body_wrench (NaN, huge, unknown bodies and
frames, negative durations with bad wrenches) and clear_body_wrenches (unknown bodies),
interactive-marker feedback (NaN/inf/huge poses, zero and NaN quaternions, unknown frames, drags
to NaN), dynamic_reconfigure updates (NaN/inf, negative, beyond the sane maxima, thresholds out
of order).

Promises checked: both nodes survive and keep publishing; the arm never leaves a safe envelope
(joints inside their limits plus the end stops' 0.05 rad, EE speed under the Panda's 1.7 m/s,
no jump between consecutive states); every rejection is counted in /diagnostics
(``rejected/<kind>``; service requests exactly, topic messages up to what the subscriber's
queue of one dropped) and logged throttled per kind (one line per kind per 2 s); every
refused reconfigure leaves the value the node uses unchanged (a 15 N push, which a security
threshold of 10 N or a minimum force of 1 N would have turned into a mode change, leaves
the controller in stiffness mode).
"""
import math
import os
import random
import sys
import threading
import time
import unittest

import dynamic_reconfigure.client
import numpy as np
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Point, Vector3, Wrench
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String
from visualization_msgs.msg import InteractiveMarkerFeedback, InteractiveMarkerInit

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from controller_client import CTRL, SIM, ControllerClient, start_pose  # noqa: E402

from panda_sim.msg import JointCommand, RobotState  # noqa: E402
from panda_sim.model.panda_model import ARM_JOINT_NAMES, PANDA_LIMITS  # noqa: E402
from panda_sim.features.controller.controller_config import SANE_MAXIMA  # noqa: E402
from panda_sim.ros.sim_services import BODY  # noqa: E402

NAMES = list(ARM_JOINT_NAMES)
NAN, INF = float("nan"), float("inf")
END_STOP_RAD = 0.05       # mechanical end stops behind the software limits
EE_SPEED_MAX_MPS = 1.7    # the Panda's Cartesian speed limit
THROTTLE_PERIOD_S = 2.0   # panda_sim.model.throttle period of both nodes


def bad_float(rng):
    return rng.choice([NAN, INF, -INF])


def huge(rng):
    return rng.choice([-1.0, 1.0]) * 10.0 ** rng.uniform(5.0, 300.0)


class Fuzzer:
    """Random bad messages; counts what each kind should be rejected as."""

    def __init__(self, rng):
        self.rng = rng
        self.expected = {}       # simulator rejection kind -> how many were sent
        self.accepted_extreme = 0

    def _expect(self, kind):
        self.expected[kind] = self.expected.get(kind, 0) + 1

    def joint_command(self):
        r = self.rng
        ok = [0.0] * 7
        case = r.randrange(11)
        if case == 0:
            e = [r.uniform(-5, 5) for _ in range(7)]
            e[r.randrange(7)] = bad_float(r)
            kind, msg = "not_finite", JointCommand(mode=3, names=NAMES, effort=e)
        elif case == 1:
            n = r.choice([0, 1, 6, 8, r.randrange(9, 5000)])     # empty ... oversized
            kind, msg = "wrong_length", JointCommand(mode=3, names=NAMES, effort=[1.0] * n)
        elif case == 2:
            names = list(NAMES)
            names[r.randrange(7)] = r.choice(["elbow", "", "panda_joint8", "PANDA_JOINT1",
                                              "panda_joint1 ", "x" * 1000])
            kind, msg = "unknown_joint", JointCommand(mode=3, names=names, effort=ok)
        elif case == 3:
            names = list(NAMES)
            names[r.randrange(1, 7)] = names[0]
            kind, msg = "duplicate_joint", JointCommand(mode=3, names=names, effort=ok)
        elif case == 4:
            n = r.randrange(0, 7)
            kind, msg = "missing_joint", JointCommand(mode=3, names=NAMES[:n], effort=[0.0] * n)
        elif case == 5:
            kind, msg = "unknown_mode", JointCommand(mode=r.choice([0, 5, 6, 42, 255]),
                                                     names=NAMES, effort=ok)
        elif case == 6:
            q = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
            i = r.randrange(7)
            q[i] = (PANDA_LIMITS.q_max_rad[i] + r.uniform(0.01, 100.0)) * r.choice([1, -1])
            q[i] = q[i] if abs(q[i]) > PANDA_LIMITS.q_max_rad[i] + 0.01 else 1e3
            mode = r.choice([JointCommand.POSITION_MODE, JointCommand.IMPEDANCE_MODE])
            kind, msg = "position_limits", JointCommand(mode=mode, names=NAMES, position=q,
                                                        velocity=ok)
        elif case == 7:   # mismatched lengths in IMPEDANCE_MODE
            q = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
            kind, msg = "wrong_length", JointCommand(mode=4, names=NAMES, position=q,
                                                     velocity=[0.0] * r.choice([0, 3, 8]))
        elif case == 8:
            kind, msg = "not_finite", JointCommand(mode=2, names=NAMES,
                                                   velocity=[bad_float(r)] * 7)
        elif case == 9:   # names and arrays both oversized
            kind, msg = "duplicate_joint", JointCommand(mode=3, names=NAMES * 200,
                                                        effort=[0.0] * 1400)
        else:             # finite but extreme torques: valid; the drives clip and rate-limit
            self.accepted_extreme += 1
            return None, JointCommand(mode=3, names=NAMES, effort=[huge(r) for _ in range(7)])
        kind = "joint_command/" + kind
        self._expect(kind)
        return kind, msg

    def timeout_value(self):
        if self.rng.random() < 0.6:
            self._expect("joint_command_timeout")
            return bad_float(self.rng)
        return self.rng.choice([-1.0, 1e9, -1e300, 0.5])   # clamped to [0, 1]

    def speed_ratio_value(self):
        if self.rng.random() < 0.6:
            self._expect("set_speed_ratio")
            return bad_float(self.rng)
        return self.rng.choice([-1.0, 1e9, 7.0, 0.0])      # clamped to [0, 1]

    def reset_vector(self):
        r = self.rng
        self._expect("reset")
        case = r.randrange(4)
        q = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
        if case == 0:
            return q[:r.choice([1, 6])] if r.random() < 0.5 else q + [0.0] * r.randrange(1, 500)
        if case == 1:
            q[r.randrange(7)] = bad_float(r)
        elif case == 2:
            i = r.randrange(7)
            q[i] = PANDA_LIMITS.q_max_rad[i] + r.uniform(0.01, 3.0)
        else:
            q[r.randrange(7)] = huge(r)
        return q

    def wrench_request(self):
        r = self.rng
        self._expect("apply_body_wrench")
        body, frame = BODY, "world"
        force, torque, point = [r.uniform(-20, 20) for _ in range(3)], [0.0] * 3, [0.0] * 3
        duration = r.choice([-1.0, -1e9, 0.5, 1e9])        # negative: until cleared
        case = r.randrange(6)
        if case == 0:
            force[r.randrange(3)] = bad_float(r)
        elif case == 1:
            force[r.randrange(3)] = huge(r)
        elif case == 2:
            body = r.choice(["panda::panda_link99", "robot9::panda_link7", "", "::", "panda::"])
        elif case == 3:
            frame = r.choice(["panda::nowhere", "odom", "x" * 300])
        elif case == 4:
            point = [huge(r), 0.0, 0.0]
        else:
            torque[r.randrange(3)] = r.choice([bad_float(r), huge(r)])
        w = Wrench(force=Vector3(*force), torque=Vector3(*torque))
        return dict(body_name=body, reference_frame=frame, reference_point=Point(*point),
                    wrench=w, start_time=rospy.Time(0),
                    duration=rospy.Duration.from_sec(max(-1e9, min(duration, 1e9))))

    def clear_body(self):
        self._expect("clear_body_wrenches")
        return self.rng.choice(["panda::panda_link99", "", "nothing::here"])

    def marker_feedback(self, x0, q0):
        """(feedback fields) for an invalid goal; the marker server passes them on."""
        r = self.rng
        position, quat, frame = list(x0), list(q0), "panda_link0"
        event = InteractiveMarkerFeedback.MOUSE_UP
        case = r.randrange(7)
        if case == 0:
            position[r.randrange(3)] = bad_float(r)
        elif case == 1:
            position[r.randrange(3)] = huge(r)           # beyond the arm's reach
        elif case == 2:
            quat = [0.0, 0.0, 0.0, 0.0]
        elif case == 3:
            quat[r.randrange(4)] = bad_float(r)
        elif case == 4:
            position = [p + 0.05 for p in position]
            # frames tf2 does not know (a known frame is a valid goal: tf2 transforms it)
            frame = r.choice(["map", "odom", "panda_link99", "x" * 200])
        elif case == 5:   # dragging to NaN: the server stores it, the node puts it back
            event = InteractiveMarkerFeedback.POSE_UPDATE
            position[r.randrange(3)] = bad_float(r)
        else:             # an event the node ignores, with a NaN pose
            event = r.choice([InteractiveMarkerFeedback.MENU_SELECT,
                              InteractiveMarkerFeedback.BUTTON_CLICK,
                              InteractiveMarkerFeedback.MOUSE_DOWN])
            position[0] = NAN
        return position, quat, frame, event

    def reconfigure_change(self, current):
        """One update the node must refuse."""
        r = self.rng
        name = r.choice(sorted(current))
        case = r.randrange(5)
        if case == 0:
            return {name: bad_float(r)}
        if case == 1 and name in SANE_MAXIMA:
            return {name: SANE_MAXIMA[name] * r.uniform(1.5, 1e6)}
        if case == 2:
            return {"security_threshold_n": r.uniform(0.0, current["minimum_force_n"] - 0.1)}
        if case == 3:
            return {"minimum_force_n": r.uniform(0.0, current["drift_threshold_n"])}
        negative_refused = ("p_pos", "p_ori", "d_pos", "d_ori", "wall_stiffness_npm",
                            "wall_damping_nspm", "null_space_stiffness_nmprad",
                            "null_space_damping_nmsprad", "k_force", "force_damping_nspm",
                            "speed_limit_mps", "release_delay_s", "return_speed_mps",
                            "brake_damping_nspm", "drift_threshold_n", "detection_delay_s",
                            "keep_fraction")
        return {r.choice(negative_refused): -r.uniform(1e-3, 1e6)}


class Recorder:
    """Every joint state and robot state, for the envelope checks."""

    def __init__(self):
        self.lock = threading.Lock()
        self.joints = []   # (t, q)
        self.robot = []    # (t, EE speed, robot_mode)
        self.logs = []
        self.diagnostics = []   # (wall time, {key: value})
        rospy.Subscriber(SIM + "custom_franka_state_controller/joint_states", JointState,
                         self._on_joints, queue_size=5000, tcp_nodelay=True)
        rospy.Subscriber(SIM + "custom_franka_state_controller/robot_state", RobotState,
                         self._on_robot, queue_size=5000, tcp_nodelay=True)
        rospy.Subscriber("/rosout", Log, self._on_log, queue_size=1000)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self._on_diag, queue_size=10)

    def _on_joints(self, msg):
        with self.lock:
            self.joints.append((msg.header.stamp.to_sec(), np.array(msg.position[:7])))

    def _on_robot(self, msg):
        with self.lock:
            self.robot.append((msg.header.stamp.to_sec(),
                               float(np.linalg.norm(msg.O_dP_EE[:3])), msg.robot_mode))

    def _on_log(self, msg):
        with self.lock:
            self.logs.append((time.monotonic(), msg))

    def _on_diag(self, msg):
        values = {kv.key: kv.value for s in msg.status for kv in s.values}
        with self.lock:
            self.diagnostics.append((time.monotonic(), values))

    def rejections_after(self, wall_s, timeout_s=30.0):
        """The rejected/<kind> counters of the first /diagnostics published after wall_s."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with self.lock:
                later = [v for t, v in self.diagnostics if t > wall_s]
            if later:
                return {k[len("rejected/"):]: int(v) for k, v in later[0].items()
                        if k.startswith("rejected/")}
            time.sleep(0.2)
        raise AssertionError("no /diagnostics")

    def lines(self, node, since_s, needle="", level=Log.ERROR):
        with self.lock:
            return [m for t, m in self.logs if t >= since_s and m.name == node
                    and m.level >= level and needle in m.msg]


class HostileInputTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_hostile_input")
        n = int(rospy.get_param("~messages", 400))
        cls.n = n * (10 if os.environ.get("PANDA_SIM_LONG") == "1" else 1)
        cls.rng = random.Random(int(rospy.get_param("~seed", 7)))
        cls.rec = Recorder()
        cls.client = ControllerClient()
        cls.client.wait_for_marker_server()
        cls.dr = dynamic_reconfigure.client.Client(CTRL.strip("/"), timeout=30)
        cls.cmd = rospy.Publisher(SIM + "motion_controller/arm/joint_commands", JointCommand,
                                  queue_size=100)
        cls.timeout = rospy.Publisher(SIM + "motion_controller/arm/joint_command_timeout",
                                      Float64, queue_size=100)
        cls.speed = rospy.Publisher(SIM + "arm/set_speed_ratio", Float64, queue_size=100)
        deadline = time.monotonic() + 30
        while min(p.get_num_connections() for p in (cls.cmd, cls.timeout, cls.speed)) == 0:
            if time.monotonic() > deadline:
                raise AssertionError("the simulator does not subscribe")
            time.sleep(0.05)
        cls.modes = []
        rospy.Subscriber(CTRL + "compliance/mode", String, lambda m: cls.modes.append(m.data))
        cls.profiles = []
        rospy.Subscriber(CTRL + "compliance/profile", String,
                         lambda m: cls.profiles.append(m.data))
        cls._fuzz()

    @classmethod
    def _fuzz(cls):
        c, rng = cls.client, cls.rng
        fz = cls.fuzzer = Fuzzer(rng)
        time.sleep(0.5)
        cls.t_sim0 = c.now_s
        x0, q0 = start_pose()
        cls.x0 = x0
        cls.before = cls.rec.rejections_after(time.monotonic())
        cls.dr_before = cls.dr.get_configuration(timeout=10)
        tuning_names = [k for k in cls.dr_before if k in SANE_MAXIMA or k in (
            "k_smoothen", "drift_threshold_n", "minimum_force_n", "keep_fraction")]
        cls.dr_refusals = []
        cls.dr_kinds = set()
        cls.sent = {"joint_command": 0, "marker": 0, "reconfigure": 0}
        cls.t_wall0 = time.monotonic()
        families = (["joint_command"] * 8 + ["marker"] * 3 + ["timeout", "speed", "reset",
                    "wrench", "wrench", "clear"] + ["reconfigure"])
        for _ in range(cls.n):
            family = rng.choice(families)
            if family == "joint_command":
                _, msg = fz.joint_command()
                cls.cmd.publish(msg)
                cls.sent["joint_command"] += 1
            elif family == "timeout":
                cls.timeout.publish(Float64(fz.timeout_value()))
            elif family == "speed":
                cls.speed.publish(Float64(fz.speed_ratio_value()))
            elif family == "reset":
                res = c.reset_arm(fz.reset_vector())
                assert not res.success, res.message
            elif family == "wrench":
                res = c.apply_wrench(**fz.wrench_request())
                assert not res.success, res.status_message
            elif family == "clear":
                c.clear_wrenches(fz.clear_body())
            elif family == "marker":
                position, quat, frame, event = fz.marker_feedback(x0, q0)
                c.send_goal(position, quat, event=event, frame_id=frame)
                cls.sent["marker"] += 1
            else:
                current = {k: cls.dr_before[k] for k in tuning_names}
                change = fz.reconfigure_change(current)
                after = cls.dr.update_configuration(change)
                cls.dr_refusals.append((change, {k: after[k] for k in change}))
                cls.dr_kinds.add(",".join(sorted(change)))
                cls.sent["reconfigure"] += 1
            time.sleep(0.003)
        cls.t_wall1 = time.monotonic()
        # leave the simulator as it was for the checks below
        cls.timeout.publish(Float64(0.2))
        cls.speed.publish(Float64(0.3))
        c.clear_wrenches(BODY)
        cls.after = cls.rec.rejections_after(cls.t_wall1 + 1.5)
        cls.t_sim1 = c.now_s
        print(f"\nfuzz: {cls.n} messages in {cls.t_wall1 - cls.t_wall0:.1f} s of wall time, "
              f"{cls.t_sim1 - cls.t_sim0:.2f} s of simulated time; per family {cls.sent}; "
              f"{fz.accepted_extreme} extreme but valid torque commands")

    # -- the promises -----------------------------------------------------------------------
    def test_a_both_nodes_survive_and_keep_publishing(self):
        c = self.client
        n_states, n_goals = len(c.states), len(c.goals)
        c.run_for(0.3)
        self.assertGreater(len(c.states), n_states)   # the simulator steps and publishes
        c.wait_until(lambda: len(c.goals) > n_goals, 30)   # the controller still commands
        rs = rospy.wait_for_message(SIM + "custom_franka_state_controller/robot_state",
                                    RobotState, timeout=10)
        self.assertIn(rs.robot_mode, (RobotState.ROBOT_MODE_MOVE, RobotState.ROBOT_MODE_IDLE))
        # the marker server answers, and its marker is where the goal is (finite)
        got = []
        sub = rospy.Subscriber("/basic_control/update_full", InteractiveMarkerInit, got.append)
        c.wait_until(lambda: any(m.markers for m in got), 30)
        sub.unregister()
        p = got[-1].markers[0].pose.position
        goal_m = c.goals[-1][1]   # the controller's goal, not the pose the fuzzing began at
        self.assertLess(np.linalg.norm(np.array([p.x, p.y, p.z]) - goal_m), 2e-3,
                        "the marker was not put back after a drag to NaN")

    def test_b_the_arm_stays_in_a_safe_envelope(self):
        with self.rec.lock:
            joints = [(t, q) for t, q in self.rec.joints if t >= self.t_sim0]
            robot = [(t, v, m) for t, v, m in self.rec.robot if t >= self.t_sim0]
        self.assertGreater(len(joints), 100)
        q = np.array([j[1] for j in joints])
        lo, hi = PANDA_LIMITS.q_min_rad - END_STOP_RAD, PANDA_LIMITS.q_max_rad + END_STOP_RAD
        self.assertTrue(np.all((q >= lo) & (q <= hi)), "a joint left its limits")
        t = np.array([j[0] for j in joints])
        dt = np.maximum(np.diff(t), 1e-3)
        step = np.abs(np.diff(q, axis=0))
        allowed = 1.5 * PANDA_LIMITS.dq_max_radps * dt[:, None] + 1e-6
        worst = float(np.max(step / allowed))
        speed = max(v for _, v, _ in robot)
        moved = float(np.max(np.linalg.norm(np.array([s[1] for s in self.client.states_since(
            self.t_sim0)]) - self.x0, axis=1)))
        modes = sorted({m for _, _, m in robot})
        print(f"\nenvelope over {len(joints)} states: largest joint step {worst:.3f} of 1.5 "
              f"dq_max dt, EE speed max {speed:.4f} m/s, EE at most {moved * 1e3:.2f} mm from "
              f"the start, robot modes seen {modes}")
        self.assertLess(worst, 1.0, "a jump between consecutive states")
        self.assertLess(speed, EE_SPEED_MAX_MPS)

    def test_c_every_rejection_is_counted(self):
        for kind, sent in sorted(self.fuzzer.expected.items()):
            counted = self.after.get(kind, 0) - self.before.get(kind, 0)
            print(f"rejected/{kind}: sent {sent}, counted {counted}")
            if kind.startswith("joint_command/") or kind in ("joint_command_timeout",
                                                              "set_speed_ratio"):
                # topics: the simulator's subscriber queue of one may drop some under load
                self.assertLessEqual(counted, sent, kind)
                self.assertGreaterEqual(counted, max(1, sent // 2), kind)
            else:   # services: every request is answered, so every rejection is counted
                self.assertEqual(counted, sent, kind)

    def test_d_rejections_are_logged_throttled_per_kind(self):
        duration = self.t_wall1 - self.t_wall0 + 2.0
        per_kind_max = 2 + math.ceil(duration / THROTTLE_PERIOD_S)
        sim_lines = self.rec.lines("/panda_simulator", self.t_wall0, "rejected ")
        suppressed_mentioned = False
        for kind, sent in sorted(self.fuzzer.expected.items()):
            lines = [m for m in sim_lines if m.msg.startswith(f"panda_sim: rejected {kind}:")]
            print(f"/panda_simulator {kind}: {sent} rejections, {len(lines)} log lines")
            self.assertGreaterEqual(len(lines), 1, kind)
            self.assertLessEqual(len(lines), per_kind_max, f"{kind}: not throttled")
            suppressed_mentioned |= any("more of this kind" in m.msg for m in lines)
        self.assertTrue(suppressed_mentioned, "no line says how many were suppressed")
        ctrl_lines = self.rec.lines("/panda_controller", self.t_wall0)
        kinds = 4 + len(self.dr_kinds)   # goal/refused, goal/frame, goal/malformed, drag, ...
        sent = self.sent["marker"] + self.sent["reconfigure"]
        print(f"/panda_controller: {sent} bad goals and updates, {len(ctrl_lines)} error lines "
              f"({len(self.dr_kinds)} reconfigure kinds)")
        self.assertGreaterEqual(len(ctrl_lines), 1)
        self.assertLessEqual(len(ctrl_lines), kinds * per_kind_max)

    def test_e_refused_reconfigures_leave_the_values_in_use_unchanged(self):
        self.assertGreater(len(self.dr_refusals), 3)
        for change, after in self.dr_refusals:
            for name, value in after.items():
                self.assertEqual(value, self.dr_before[name], f"{change} was not refused")
        now = self.dr.get_configuration(timeout=10)
        for name in SANE_MAXIMA:
            self.assertEqual(now[name], self.dr_before[name], name)
            self.assertEqual(rospy.get_param(CTRL + name), self.dr_before[name], name)
        self.assertTrue(self.profiles and all(p == self.profiles[0] for p in self.profiles),
                        self.profiles)
        # security_threshold_n 10 N (below the minimum) and minimum_force_n 1 N (below the
        # drift) are refused: a 15 N push for 0.6 s then leaves the node in stiffness mode
        for change in ({"security_threshold_n": 10.0}, {"minimum_force_n": 1.0}):
            self.assertEqual(self.dr.update_configuration(change)[list(change)[0]],
                             self.dr_before[list(change)[0]])
        c = self.client
        c.run_for(0.5)
        n_modes, t0 = len(self.modes), c.now_s
        c.push([0.0, 15.0, 0.0], 0.6)
        states = c.run_for(1.0)
        felt = max(np.linalg.norm(s[2]) for s in states if s[0] >= t0)
        print(f"15 N push after the refused updates: estimate up to {felt:.1f} N, modes "
              f"{self.modes[n_modes:] or [self.modes[-1] if self.modes else None]}")
        self.assertGreater(felt, 10.0)            # the controller saw the push ...
        self.assertEqual(self.modes[n_modes:], [])  # ... and stayed in stiffness mode
        self.assertEqual(self.modes[-1], "stiffness")

    def test_f_a_burst_of_one_bad_goal_or_update_is_one_line(self):
        """A burst logs one line per 2 s throttle period it touches, whatever its size: one or
        two for a burst shorter than the period."""
        c = self.client
        time.sleep(THROTTLE_PERIOD_S + 0.1)   # a fresh period for both kinds
        x0, q0 = start_pose()
        t0 = time.monotonic()
        for _ in range(40):
            c.send_goal([NAN, x0[1], x0[2]], q0)
            time.sleep(0.003)
        t1 = time.monotonic()
        for _ in range(4):                      # a service call each: slower
            self.dr.update_configuration({"p_pos": NAN})
        t2 = time.monotonic()
        time.sleep(0.5)
        goal_lines = self.rec.lines("/panda_controller", t0, "position must be 3 finite")
        dr_lines = self.rec.lines("/panda_controller", t0, "~p_pos must be finite")
        print(f"\nbursts: 40 NaN goals in {t1 - t0:.2f} s -> {len(goal_lines)} lines, 4 NaN "
              f"p_pos updates in {t2 - t1:.2f} s -> {len(dr_lines)} lines")
        for took, lines in ((t1 - t0, goal_lines), (t2 - t1, dr_lines)):
            # one line per throttle period the burst touched: 1 or 2 for a burst shorter
            # than the period (a slow machine's longer burst touches more periods)
            self.assertGreaterEqual(len(lines), 1)
            self.assertLessEqual(len(lines), int(took // THROTTLE_PERIOD_S) + 2, took)


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "hostile_input", HostileInputTest)
