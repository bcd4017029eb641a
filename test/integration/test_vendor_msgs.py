#!/usr/bin/env python3
"""A client written for panda_simulator, importing only the vendors' packages (franka_core_msgs,
gazebo_msgs) and standard types, works against panda_sim in real time: it receives the states,
commands torques at 100 Hz, and applies and clears a wrench through Gazebo's services."""
import sys
import threading
import time
import unittest

import rospy
import rostest
from franka_core_msgs.msg import EndPointState, JointCommand, RobotState
from gazebo_msgs.srv import ApplyBodyWrench, ApplyBodyWrenchRequest, BodyRequest
from waiting import wait_for

NS = "/panda_simulator/"
SC = NS + "custom_franka_state_controller/"
JOINTS = [f"panda_joint{i}" for i in range(1, 8)]


class VendorMsgsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_vendor_msgs")
        cls.lock = threading.Lock()
        cls.modes = []   # robot_mode of each state received while recording
        cls.recording = False
        rospy.Subscriber(SC + "robot_state", RobotState, cls._on_state, queue_size=1)
        cls.pub = rospy.Publisher(NS + "motion_controller/arm/joint_commands", JointCommand,
                                  queue_size=1, tcp_nodelay=True)
        rospy.wait_for_message(SC + "robot_state", RobotState, timeout=60)

    @classmethod
    def _on_state(cls, msg):
        with cls.lock:
            if cls.recording:
                cls.modes.append(msg.robot_mode)

    def test_a_states_arrive_as_franka_core_msgs(self):
        rs = rospy.wait_for_message(SC + "robot_state", RobotState, timeout=30)
        self.assertEqual(rs._type, "franka_core_msgs/RobotState")
        self.assertEqual(len(rs.mass_matrix), 49)
        self.assertEqual(rs.current_errors._type, "franka_msgs/Errors")
        tip = rospy.wait_for_message(SC + "tip_state", EndPointState, timeout=30)
        self.assertEqual(tip._type, "franka_core_msgs/EndPointState")
        self.assertGreater(tip.O_T_EE[14], 0.3)   # the hand is above the base (z, column-major)

    def test_b_torque_commands_at_100hz_move_the_robot(self):
        self.assertTrue(wait_for(lambda: self.pub.get_num_connections() > 0),
                        "the simulator did not connect to the franka_core_msgs/JointCommand publisher")
        with self.lock:
            self.modes.clear()
            type(self).recording = True
        deadline = time.monotonic() + 3.0
        while time.monotonic() < deadline:
            cmd = JointCommand(mode=JointCommand.TORQUE_MODE, names=JOINTS, effort=[0.0] * 7)
            cmd.header.stamp = rospy.Time.now()
            self.pub.publish(cmd)
            time.sleep(0.01)
        time.sleep(0.2)
        with self.lock:
            type(self).recording = False
            modes = list(self.modes)
        self.assertGreater(len(modes), 0, "no robot_state during the command stream")
        self.assertIn(RobotState.ROBOT_MODE_MOVE, modes, f"robot modes seen: {sorted(set(modes))}")
        self.assertNotIn(RobotState.ROBOT_MODE_REFLEX, modes)

    def test_c_gazebo_wrench_services(self):
        # its own proxies, not panda_sim.ros.sim_services: test_d asserts no panda_sim import
        rospy.wait_for_service("/gazebo/apply_body_wrench", timeout=30)
        rospy.wait_for_service("/gazebo/clear_body_wrenches", timeout=30)
        apply = rospy.ServiceProxy("/gazebo/apply_body_wrench", ApplyBodyWrench)
        clear = rospy.ServiceProxy("/gazebo/clear_body_wrenches", BodyRequest)
        req = ApplyBodyWrenchRequest(body_name="panda::panda_link7")
        req.wrench.force.x = 5.0
        req.duration = rospy.Duration(-1)   # until cleared
        resp = apply(req)
        self.assertTrue(resp.success, resp.status_message)
        clear(body_name="panda::panda_link7")   # an empty response: no exception is success

    def test_d_no_panda_sim_module_was_imported(self):
        self.assertFalse([m for m in sys.modules if m == "panda_sim" or m.startswith("panda_sim.")])


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "vendor_msgs", VendorMsgsTest)
