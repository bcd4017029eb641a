#!/usr/bin/env python3
"""`rosbag record -a` loses no message of the running graph (counted from header.seq).

The bag holds every topic for ~record_s of wall time; then, read back from the file alone, each
numbered stream (topic, publisher) must be contiguous from its first to its last message (how
many messages came depends on the machine's load and is only logged). Which rate this
machine sustains is measured by `tools/benchmark.py --bag`; this test runs below it.
"""
import os
import shutil
import signal
import tempfile
import time
import unittest

import rospy
import rostest

from panda_sim.msg import EndPointState
from panda_sim.ros.bag_sequences import bag_sequences
from panda_sim.ros import processes
from panda_sim.ros.experiment_bags import wait_for_closed_bag

STATE_TOPICS = [f"/panda_simulator/custom_franka_state_controller/{t}"
                for t in ("robot_state", "tip_state", "joint_states")] + ["/joint_states"]
COMMANDS = "/panda_simulator/motion_controller/arm/joint_commands"


class BagNoLossTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_bag_no_loss")
        cls.record_s = float(rospy.get_param("~record_s", 10.0))
        cls.tmp = tempfile.mkdtemp(prefix="panda_sim_bag_test_")
        cls.bag = os.path.join(cls.tmp, "all.bag")
        rospy.wait_for_message(STATE_TOPICS[1], EndPointState, timeout=120)
        rospy.wait_for_message(COMMANDS, rospy.AnyMsg, timeout=120)  # the controller answers
        rec = processes.start(["rosbag", "record", "-a", "-O", cls.bag, "--quiet"])
        deadline = time.monotonic() + 60
        while not os.path.exists(cls.bag + ".active") and time.monotonic() < deadline:
            time.sleep(0.1)
        time.sleep(1.0)   # rosbag subscribes to what -a finds once it runs
        time.sleep(cls.record_s)
        processes.signal_group(rec, signal.SIGINT)
        rec.wait(timeout=60)
        wait_for_closed_bag(cls.bag)
        cls.topics = bag_sequences(cls.bag)
        cls.by_topic = {}
        for f in cls.topics.values():
            cls.by_topic.setdefault(f.topic, []).append(f)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_the_state_streams_are_in_the_bag_and_numbered(self):
        # (the commands are checked for loss below when present: a controller starved of CPU
        # may be held or, with fci_timing, trip the communication reflex and stop commanding)
        for topic in STATE_TOPICS:
            self.assertIn(topic, self.by_topic, f"{topic} is not in the bag")
            for f in self.by_topic[topic]:
                self.assertIsNotNone(f.loss, f"{topic} has no header")
                self.assertTrue(f.loss.numbered, f"{topic} from {f.publisher}: no sequence numbers")
                self.assertGreaterEqual(f.messages, 2, f"{topic}: {f.messages} messages")

    def test_no_message_is_lost(self):
        lost = {f"{f.topic} ({f.publisher})": f"{f.lost} of {f.loss.expected}"
                for f in self.topics.values() if f.lost}
        for f in self.topics.values():
            if f.loss is not None and f.loss.numbered:
                self.assertEqual(f.loss.duplicates, 0, f"{f.topic}: duplicates")
        self.assertEqual(lost, {}, f"messages lost in the bag: {lost}")
        states = self.by_topic[STATE_TOPICS[0]][0]
        rospy.loginfo("bag_no_loss: %d robot states in the bag (%.0f Hz), %d streams, none lost",
                      states.messages, states.rate_hz, len(self.topics))


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "bag_no_loss", BagNoLossTest)
