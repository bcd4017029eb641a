<?xml version="1.0"?>
<!-- The simulated Panda as franka_ros 0.7.1 users start a real one: franka_control.launch's
     arguments and a controller, so that scripts and habits carry over (docs/franka_ros.md).

     franka_control.launch's robot_ip is accepted and ignored (there is no robot to reach);
     load_gripper is accepted (the hand is always simulated: franka_gripper's actions are
     served). The simulator (launch/sim.launch) serves franka_ros's names beside
     panda_simulator's; franka_control's defaults are set as franka_control_node.yaml sets them:
     the collision reflex on at 20 Nm / 20 N / 25 Nm (the simulator's thresholds are one value
     per kind: the smallest joint threshold of that file, 12 Nm, is not modelled), the end
     effector at franka's TCP. controller:=cartesian_impedance_example_controller (the default)
     runs franka_example_controllers' law on the controller node (law:=cartesian_impedance);
     controller:=none starts no controller. The args below pass through to sim.launch and
     controller.launch (pass_all_args), and so do their other args from the command line. -->
<launch>
  <arg name="robot_ip" default="" doc="accepted and ignored: the robot is simulated"/>
  <arg name="load_gripper" default="true" doc="accepted: the hand is always simulated"/>
  <arg name="controller" default="cartesian_impedance_example_controller"
       doc="cartesian_impedance_example_controller or none"/>
  <arg name="rviz" default="false"/>
  <arg name="lockstep" default="true" doc="wait for the controller after every state: franka's law at 1 kHz is stable on this arm with one tick of latency, not with the several ms a loaded machine gives in real time (docs/franka_ros.md)"/>
  <arg name="lockstep_timeout_s" default="0.1"/>
  <arg name="plant_payload_kg" default="0.0" doc="a payload the robot's model knows only from set_load"/>
  <arg name="ee_frame" default="tcp"/>
  <arg name="collision_reflex" default="true"/>
  <arg name="joint_contact_threshold_nm" default="20.0"/>
  <arg name="joint_collision_threshold_nm" default="20.0"/>
  <arg name="cartesian_contact_threshold_n" default="20.0"/>
  <arg name="cartesian_collision_threshold_n" default="20.0"/>
  <arg name="cartesian_contact_threshold_nm" default="25.0"/>
  <arg name="cartesian_collision_threshold_nm" default="25.0"/>
  <arg name="franka_controller" value="$(arg controller)"/>
  <arg name="law" value="cartesian_impedance"/>
  <arg name="node_name" value="$(arg controller)"/>

  <include file="$(find panda_sim)/launch/sim.launch" pass_all_args="true"/>
  <include if="$(eval arg('controller') != 'none')" file="$(find panda_sim)/launch/controller.launch"
           pass_all_args="true"/>
</launch>
