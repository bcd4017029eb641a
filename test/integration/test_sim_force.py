#!/usr/bin/env python3
"""Estimated external force vs the wrench applied with /gazebo/apply_body_wrench."""
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import WrenchStamped

from panda_sim.msg import EndPointState, RobotState
from panda_sim.ros.sim_services import SimulatorServices
from panda_sim.srv import ApplyBodyWrenchRequest

NS = "/panda_simulator/"
SC = NS + "custom_franka_state_controller/"
SETTLE_STEPS = 300  # 0.3 s after onset


def wrench_of(msg):
    f, t = msg.wrench.force, msg.wrench.torque
    return np.array([f.x, f.y, f.z, t.x, t.y, t.z])


class Latest:
    def __init__(self, topic, cls):
        self.msg = None
        self.lock = threading.Lock()
        rospy.Subscriber(topic, cls, self._cb, queue_size=10, tcp_nodelay=True)

    def _cb(self, msg):
        with self.lock:
            self.msg = msg

    def after(self, sim_time_s, timeout_s=30.0):  # wall clock: generous on a loaded machine
        """The latest message stamped at or after ``sim_time_s``."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with self.lock:
                m = self.msg
            if m is not None and m.header.stamp.to_sec() >= sim_time_s - 1e-9:
                return m
            time.sleep(0.01)
        raise AssertionError(f"no message stamped at t >= {sim_time_s}")


class SimForceTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_sim_force")
        cls.sign = 1.0 if rospy.get_param("~force_sign") == "environment_on_robot" else -1.0
        sim = SimulatorServices(NS)
        sim.wait(60)
        cls.pause, cls.step, cls.reset = sim.pause, sim.step, sim.reset_arm
        cls.apply, cls.clear = sim.apply_wrench, sim.clear_wrenches
        cls.tip = Latest(SC + "tip_state", EndPointState)
        cls.rs = Latest(SC + "robot_state", RobotState)
        cls.truth = Latest(NS + "applied_wrench", WrenchStamped)
        cls.pause()
        time.sleep(0.3)

    def setUp(self):
        self.clear("panda::panda_link7")
        self.reset([])

    def settle(self, steps):
        t = self.step(steps).sim_time
        return self.tip.after(t), self.truth.after(t), self.rs.after(t)

    def push(self, force, body="panda::panda_link7", duration_s=-1.0):
        req = ApplyBodyWrenchRequest(body_name=body)
        req.wrench.force.x, req.wrench.force.y, req.wrench.force.z = force
        req.duration = rospy.Duration.from_sec(duration_s)
        res = self.apply(req)
        self.assertTrue(res.success, res.status_message)

    def test_estimate_matches_the_applied_force_along_each_axis(self):
        # within what the torque limits resist at the link7 centre of mass (neutral pose)
        for force in ([100.0, 0, 0], [0, 100.0, 0], [0, -100.0, 0], [0, 0, -80.0], [0, 0, 100.0]):
            self.reset([])
            self.push(force)
            tip, truth, _ = self.settle(SETTLE_STEPS)
            applied = wrench_of(truth)[:3]
            np.testing.assert_allclose(applied, force, atol=1e-9)  # the ground truth topic
            est = self.sign * wrench_of(tip.O_F_ext_hat_K)[:3]
            big = np.linalg.norm(force)
            err = np.linalg.norm(est - applied)
            self.assertLess(err, 0.02 * big, f"{force}: estimate {est.round(2)}")
            self.clear("panda::panda_link7")

    def test_a_body_wrench_in_the_hand_frame_reads_in_both_frames(self):
        self.reset([])
        self.push([0, 0, -50.0])
        tip, _, rs = self.settle(SETTLE_STEPS)
        o = self.sign * wrench_of(tip.O_F_ext_hat_K)[:3]
        k = self.sign * wrench_of(tip.K_F_ext_hat_K)[:3]
        R = np.asarray(tip.O_T_EE).reshape(4, 4, order="F")[:3, :3]
        # the estimate is of the state one step earlier than O_T_EE: allow that rotation
        np.testing.assert_allclose(R @ k, o, atol=0.05)
        self.assertEqual(rs.cartesian_contact[2], 1.0)     # 50 N > 20 N contact threshold
        self.assertEqual(max(rs.cartesian_collision), 0.0)  # < 300 N collision threshold
        self.assertGreater(max(abs(v) for v in rs.tau_ext_hat_filtered), 1.0)
        self.clear("panda::panda_link7")

    def test_clear_and_durations(self):
        self.reset([])
        self.push([0, 0, -40.0], duration_s=-1.0)
        self.settle(100)
        self.clear("panda::panda_link7")
        tip, truth, _ = self.settle(SETTLE_STEPS)
        self.assertEqual(np.abs(wrench_of(truth)).max(), 0.0)
        self.assertLess(np.linalg.norm(wrench_of(tip.O_F_ext_hat_K)[:3]), 0.5)
        self.push([0, 0, -40.0], duration_s=0.2)     # ends by itself
        _, truth, _ = self.settle(100)
        self.assertAlmostEqual(wrench_of(truth)[2], -40.0)
        _, truth, _ = self.settle(150)
        self.assertEqual(wrench_of(truth)[2], 0.0)

    def test_residual_at_rest(self):
        self.reset([])
        tip, _, _ = self.settle(SETTLE_STEPS)
        residual = wrench_of(tip.O_F_ext_hat_K)[:3]
        print(f"at-rest residual, model error off: {residual.round(4).tolist()} N")
        self.assertLess(np.linalg.norm(residual), 0.1)

    def test_bad_wrench_requests_are_refused(self):
        for req in (ApplyBodyWrenchRequest(body_name="panda::elbow"),
                    ApplyBodyWrenchRequest(body_name="panda::panda_link7", reference_frame="kitchen")):
            req.duration = rospy.Duration(1)
            res = self.apply(req)
            self.assertFalse(res.success)
            self.assertTrue(res.status_message)
        req = ApplyBodyWrenchRequest(body_name="panda::panda_link7")
        req.wrench.force.x = float("nan")
        req.duration = rospy.Duration(1)
        self.assertFalse(self.apply(req).success)
        _, truth, _ = self.settle(10)
        self.assertEqual(np.abs(wrench_of(truth)).max(), 0.0)


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "sim_force", SimForceTest)
