#!/usr/bin/env python3
"""Two Pandas in one world: own namespaces, own frames, own commands, shared wrench services."""
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros

from panda_sim.msg import JointCommand
from panda_sim.model.panda_model import ARM_JOINT_NAMES
from panda_sim.ros.robot_state_listener import RobotStateListener
from panda_sim.ros.sim_services import APPLY_BODY_WRENCH, ServiceRefused, SimulatorServices


class Robot:
    def __init__(self, name):
        self.ns = f"/{name}/panda_simulator"
        self.pub = rospy.Publisher(self.ns + "/motion_controller/arm/joint_commands", JointCommand,
                                   queue_size=1, tcp_nodelay=True)
        self.effort = np.zeros(7)
        self.snaps = []
        self.listener = RobotStateListener(self._on_state, robot_namespace=self.ns)

    def _on_state(self, snap):
        self.snaps.append(snap)
        self.pub.publish(JointCommand(mode=JointCommand.TORQUE_MODE, names=list(ARM_JOINT_NAMES),
                                      effort=self.effort.tolist()))


def wait_until(pred, timeout_s=60.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and not pred():
        time.sleep(0.05)
    return pred()


class TwoRobotsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_two_robots")
        cls.r1, cls.r2 = Robot("robot1"), Robot("robot2")
        assert wait_until(lambda: cls.r1.snaps and cls.r2.snaps)

    def test_each_robot_answers_to_its_own_commands(self):
        n1, n2 = len(self.r1.snaps), len(self.r2.snaps)
        p1, p2 = self.r1.snaps[-1].position_m, self.r2.snaps[-1].position_m
        self.r1.effort = np.array([0, 0, 0, 0, 0, 0, 0.0])
        self.r2.effort = np.array([2.0, 0, 0, 0, 0, 0, 0])  # robot2 turns about its base
        self.assertTrue(wait_until(lambda: len(self.r2.snaps) > n2 + 500 and len(self.r1.snaps) > n1 + 500))
        self.r2.effort = np.zeros(7)
        moved1 = np.linalg.norm(self.r1.snaps[-1].position_m - p1)
        moved2 = np.linalg.norm(self.r2.snaps[-1].position_m - p2)
        self.assertLess(moved1, 1e-3)
        self.assertGreater(moved2, 5e-3)
        # both advance in one world, one clock
        self.assertAlmostEqual(self.r1.snaps[-1].time_s, self.r2.snaps[-1].time_s, delta=0.01)

    def test_frames_are_prefixed_and_placed(self):
        buf = tf2_ros.Buffer()
        tf2_ros.TransformListener(buf)
        t = buf.lookup_transform("world", "robot2/panda_link0", rospy.Time(0), rospy.Duration(20))
        self.assertAlmostEqual(t.transform.translation.y, 1.0)
        buf.lookup_transform("robot1/panda_link0", "robot1/panda_hand", rospy.Time(0), rospy.Duration(20))

    def test_wrench_service_names_each_robots_bodies(self):
        # not sim.wait(): in this world each robot's reset is /robotN/panda_simulator/reset
        sim = SimulatorServices()
        rospy.wait_for_service(APPLY_BODY_WRENCH, timeout=20)
        self.assertTrue(sim.push((0.0, 0.0, -30.0), 0.5, body="robot2::panda_link7").success)
        with self.assertRaises(ServiceRefused):
            sim.push((0.0, 0.0, 0.0), 0.0, body="panda::panda_link7")


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "two_robots", TwoRobotsTest)
