<?xml version="1.0"?>
<package format="3">
  <name>panda_sim</name>
  <version>0.1.0</version>
  <description>
    A PyBullet simulation of the Franka Emika Panda behind panda_simulator's ROS 1 interface
    (franka_core_msgs-compatible RobotState, EndPointState and JointCommand), and the cobot
    features of Gessato's thesis "Features for non-collaborative robots" as clean rospy nodes.
  </description>
  <maintainer email="dev@panda-sim.local">panda_sim developers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>actionlib_msgs</depend>
  <depend>trajectory_msgs</depend>
  <depend>dynamic_reconfigure</depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>interactive_markers</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>rosservice</exec_depend>
  <exec_depend>tf2_geometry_msgs</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rviz</exec_depend>
  <test_depend>rostest</test_depend>
</package>
