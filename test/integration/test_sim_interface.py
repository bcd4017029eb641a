#!/usr/bin/env python3
"""The simulator's graph matches panda_simulator's: names, types, md5sums, latching, TF."""
import threading
import time
import unittest

import numpy as np
import rosgraph
import rospy
import rostest
import tf2_ros
from sensor_msgs.msg import JointState

from panda_sim.msg import EndPointState, JointCommand, JointLimits, RobotState
from panda_sim.model.kinematics import T_base_ee
from waiting import wait_for

NS = "/panda_simulator/"
SC = NS + "custom_franka_state_controller/"
#: md5sums of franka_core_msgs (franka_ros_interface v0.7.1-dev, franka_msgs 0.7.1), from the
#: reference sheet: what a client written for franka_core_msgs checks when it connects.
FRANKA_MD5 = {"RobotState": "5b1c24f59317c607d71ccadfc0800957",
              "EndPointState": "157e46b2d97e94a67549f0fd8090f80c",
              "JointCommand": "766f72e801d6180a86db23dbf2c2a56f",
              "JointLimits": "c4c445eb2c9324525a704c84ca1e7598"}
EXPECTED_PUBLISHED = {SC + "robot_state": "panda_sim/RobotState",
                      SC + "tip_state": "panda_sim/EndPointState",
                      SC + "joint_states": "sensor_msgs/JointState",
                      "/joint_states": "sensor_msgs/JointState",
                      NS + "joint_limits": "panda_sim/JointLimits",
                      "/tf": "tf2_msgs/TFMessage"}
EXPECTED_SUBSCRIBED = {NS + "motion_controller/arm/joint_commands": "panda_sim/JointCommand",
                       NS + "motion_controller/arm/joint_command_timeout": "std_msgs/Float64"}


class StateRecorder:
    """RobotState, tip_state and joint_states by stamp: the three messages of one instant.
    Queues long enough for every state: a loaded machine delivers them late but in full (a
    shorter queue drops different states on each topic)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.seen = {"rs": {}, "tip": {}, "js": {}}
        self.subs = [rospy.Subscriber(SC + topic, cls, self._keep(kind), queue_size=20000,
                                      tcp_nodelay=True)
                     for topic, cls, kind in (("robot_state", RobotState, "rs"),
                                              ("tip_state", EndPointState, "tip"),
                                              ("joint_states", JointState, "js"))]

    def _keep(self, kind):
        def callback(msg):
            with self.lock:
                self.seen[kind][msg.header.stamp.to_nsec()] = msg
        return callback

    def clear(self):
        with self.lock:
            for states in self.seen.values():
                states.clear()

    def instants(self, robot_mode=None):
        """(RobotState, EndPointState, JointState) of each stamp seen on all three topics, in
        order; only those of ``robot_mode`` if given."""
        with self.lock:
            rs, tip, js = (self.seen[k] for k in ("rs", "tip", "js"))
            return [(rs[k], tip[k], js[k]) for k in sorted(set(rs) & set(tip) & set(js))
                    if robot_mode is None or rs[k].robot_mode == robot_mode]

    def counts(self):
        with self.lock:
            return {kind: len(states) for kind, states in self.seen.items()}

    def close(self):
        for sub in self.subs:
            sub.unregister()


class SimInterfaceTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_sim_interface")
        rospy.wait_for_message(SC + "robot_state", RobotState, timeout=60)

    def test_topics_have_panda_simulators_names_and_types(self):
        master = rosgraph.Master("/test_sim_interface")
        pubs = dict(wait_for(lambda: all(t in dict(master.getPublishedTopics(""))
                                         for t in EXPECTED_PUBLISHED)
                             and master.getPublishedTopics("")))
        for topic, typ in EXPECTED_PUBLISHED.items():
            self.assertEqual(pubs.get(topic), typ, topic)
        _, subs, _ = master.getSystemState()
        topic_types = dict(master.getTopicTypes())
        subscribed = {t for t, _nodes in subs}
        for topic, typ in EXPECTED_SUBSCRIBED.items():
            self.assertIn(topic, subscribed)
            self.assertEqual(topic_types.get(topic), typ)

    def test_md5sums_are_franka_core_msgs(self):
        for cls in (RobotState, EndPointState, JointCommand, JointLimits):
            self.assertEqual(cls._md5sum, FRANKA_MD5[cls.__name__], cls.__name__)

    def test_joint_limits_are_latched(self):
        msg = rospy.wait_for_message(NS + "joint_limits", JointLimits, timeout=10)
        self.assertEqual(msg.joint_names, [f"panda_joint{i}" for i in range(1, 8)])
        self.assertAlmostEqual(msg.position_upper[3], -0.0698)
        self.assertEqual(list(msg.effort), [87.0] * 4 + [12.0] * 3)

    def test_state_rate_is_about_1khz(self):
        n = [0]
        sub = rospy.Subscriber(SC + "robot_state", RobotState, lambda m: n.__setitem__(0, n[0] + 1),
                               tcp_nodelay=True)
        time.sleep(0.5)
        n[0] = 0
        time.sleep(3.0)
        sub.unregister()
        # 1 kHz nominal; a loaded 2-core machine delivers fewer to a Python subscriber (272 Hz
        # seen with two test runs and an apt install sharing the 2 cores): the promise checked
        # is "well above panda_simulator's 100 Hz"; the benchmark measures the rate itself
        self.assertGreater(n[0] / 3.0, 150.0)

    def test_robot_state_is_consistent(self):
        recorder = StateRecorder()
        instants = wait_for(recorder.instants, 10.0)
        recorder.close()
        self.assertTrue(instants, f"no instant on all three topics; seen {recorder.counts()}")
        rs, tip, js = instants[-1]   # the three messages of one instant
        M = np.asarray(rs.mass_matrix).reshape(7, 7, order="F")
        np.testing.assert_allclose(M, M.T, atol=1e-9)
        self.assertGreater(np.linalg.eigvalsh(M).min(), 0.0)
        self.assertGreater(abs(rs.gravity[1]) + abs(rs.gravity[3]), 5.0)
        q = np.asarray(js.position[:7])
        T = np.asarray(tip.O_T_EE).reshape(4, 4, order="F")
        np.testing.assert_allclose(T, T_base_ee(q), atol=1e-4)
        F_T_EE = np.asarray(rs.F_T_EE).reshape(4, 4, order="F")
        np.testing.assert_allclose(F_T_EE[:2, :2], [[np.cos(-np.pi / 4), np.sin(np.pi / 4)],
                                                     [np.sin(-np.pi / 4), np.cos(-np.pi / 4)]],
                                   atol=1e-9)
        self.assertEqual(rs.robot_mode, RobotState.ROBOT_MODE_IDLE)  # holding, no commands
        # holding: the desired pose is the held one, where the arm is
        np.testing.assert_allclose(np.asarray(rs.O_T_EE_d).reshape(4, 4, order="F"), T,
                                   atol=5e-3)
        self.assertEqual(len(js.name), 9)
        self.assertAlmostEqual(rs.m_ee, 0.76)

    def test_tf_has_every_link_and_matches_the_state(self):
        buf = tf2_ros.Buffer()
        tf2_ros.TransformListener(buf)
        tr = buf.lookup_transform("panda_link0", "panda_hand", rospy.Time(0), rospy.Duration(10))
        tip = rospy.wait_for_message(SC + "tip_state", EndPointState, timeout=10)
        T = np.asarray(tip.O_T_EE).reshape(4, 4, order="F")
        p = tr.transform.translation
        np.testing.assert_allclose([p.x, p.y, p.z], T[:3, 3], atol=2e-3)
        for link in [f"panda_link{i}" for i in range(1, 9)] + ["panda_leftfinger", "panda_rightfinger"]:
            buf.lookup_transform("panda_link0", link, rospy.Time(0), rospy.Duration(5))

    def test_services_exist(self):
        for name in ("pause", "resume", "step", "reset"):
            rospy.wait_for_service(NS + name, timeout=10)

    def test_z_position_command_reports_its_desired_pose(self):
        """O_T_EE_d is the EE pose of the commanded joint positions, O_T_EE (tip_state) the
        measured pose, both of the instant the state's stamp names. Runs last: it moves the
        arm."""
        recorder = StateRecorder()
        pub = rospy.Publisher(NS + "motion_controller/arm/joint_commands", JointCommand,
                              queue_size=1, tcp_nodelay=True)
        self.assertTrue(wait_for(lambda: pub.get_num_connections() > 0, 10.0))
        js = rospy.wait_for_message(SC + "joint_states", JointState, timeout=10)
        q_cmd = np.asarray(js.position[:7]) + [0.0, 0.0, 0.0, 0.4, 0.0, -0.3, 0.0]
        msg = JointCommand(mode=JointCommand.POSITION_MODE,
                           names=[f"panda_joint{i}" for i in range(1, 8)],
                           position=q_cmd.tolist())
        recorder.clear()
        end = time.monotonic() + 0.5   # 100 Hz for 0.5 s: the arm is on its way, not there
        while time.monotonic() < end:
            msg.header.stamp = rospy.Time.now()
            pub.publish(msg)
            time.sleep(0.01)

        move = RobotState.ROBOT_MODE_MOVE
        wait_for(lambda: len(recorder.instants(move)) > 100, 30.0)
        recorder.close()
        moving = recorder.instants(move)
        self.assertGreater(len(moving), 100, f"states of the move on all three topics; states "
                           f"seen: {recorder.counts()}")
        T_cmd = T_base_ee(q_cmd)
        for rs, tip, js in moving:
            T_d = np.asarray(rs.O_T_EE_d).reshape(4, 4, order="F")
            T = np.asarray(tip.O_T_EE).reshape(4, 4, order="F")
            np.testing.assert_allclose(T_d, T_cmd, atol=1e-4)
            np.testing.assert_allclose(T, T_base_ee(np.asarray(js.position[:7])), atol=1e-4)
        # the arm moved towards the command but was not there yet
        first = np.asarray(moving[0][1].O_T_EE).reshape(4, 4, order="F")
        self.assertLess(np.linalg.norm(T[:3, 3] - T_d[:3, 3]),
                        np.linalg.norm(first[:3, 3] - T_d[:3, 3]) - 0.01)
        self.assertGreater(np.linalg.norm(T[:3, 3] - T_d[:3, 3]), 0.01)


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "sim_interface", SimInterfaceTest)
