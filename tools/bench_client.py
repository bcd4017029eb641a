#!/usr/bin/env python3
"""Benchmark torque client: answers every robot state with tau = J^T F (thesis gains, holding
the start pose), echoing the state's stamp so the simulator can time the loop."""
import rospy

from panda_sim.msg import JointCommand
from panda_sim.panda_model import ARM_JOINT_NAMES
from panda_sim.ros.robot_state_listener import RobotStateListener
from panda_sim.task_space_control import TaskSpaceController


def main():
    rospy.init_node("bench_client")
    ctrl = TaskSpaceController()
    pub = rospy.Publisher("/panda_simulator/motion_controller/arm/joint_commands", JointCommand,
                          queue_size=1, tcp_nodelay=True)
    msg = JointCommand(mode=JointCommand.TORQUE_MODE, names=list(ARM_JOINT_NAMES))

    def on_state(snap):
        msg.effort = ctrl.torques(snap.T_base_ee, snap.twist, snap.jacobian).tolist()
        msg.header.stamp = snap.stamp
        pub.publish(msg)

    RobotStateListener(on_state)
    rospy.spin()


if __name__ == "__main__":
    main()
