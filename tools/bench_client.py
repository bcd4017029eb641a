#!/usr/bin/env python3
"""Benchmark torque client: answers every robot state with tau = J^T F (thesis gains, holding
the start pose), echoing the state's stamp so the simulator can time the loop.

Topics are relative (``panda_simulator/...``): run it with ``__ns:=/robot1`` for a robot of a
several-robot world. ``_stats_path:=FILE`` writes, on shutdown, the count of states answered
sampled against the monotonic clock (JSON ``{"samples": [[t_s, count], ...]}``), so the
benchmark can tell the rate each robot's loop kept without subscribing to it itself.
"""
import json
import time

import rospy

from panda_sim.model.interface_names import JOINT_COMMANDS, SIMULATOR_NAMESPACE, in_namespace
from panda_sim.msg import JointCommand
from panda_sim.model.panda_model import ARM_JOINT_NAMES
from panda_sim.ros.robot_state_listener import RobotStateListener
from panda_sim.features.task_space_control import TaskSpaceController

SAMPLE_PERIOD_S = 0.25


def main():
    rospy.init_node("bench_client")
    stats_path = rospy.get_param("~stats_path", "")
    ctrl = TaskSpaceController()
    pub = rospy.Publisher(in_namespace(SIMULATOR_NAMESPACE, JOINT_COMMANDS), JointCommand,
                          queue_size=1, tcp_nodelay=True)
    msg = JointCommand(mode=JointCommand.TORQUE_MODE, names=list(ARM_JOINT_NAMES))
    answered = [0]
    samples = [[time.monotonic(), 0]]

    def on_state(snap):
        msg.effort = ctrl.torques(snap.T_base_ee, snap.twist, snap.jacobian).tolist()
        msg.header.stamp = snap.stamp
        pub.publish(msg)
        answered[0] += 1
        now = time.monotonic()
        if now - samples[-1][0] >= SAMPLE_PERIOD_S:
            samples.append([now, answered[0]])

    RobotStateListener(on_state, robot_namespace=SIMULATOR_NAMESPACE)
    rospy.spin()
    if stats_path:
        samples.append([time.monotonic(), answered[0]])
        with open(stats_path, "w") as f:
            json.dump({"samples": samples}, f)


if __name__ == "__main__":
    main()
