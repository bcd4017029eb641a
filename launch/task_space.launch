<?xml version="1.0"?>
<!-- Appendix A.1, the thesis's base script: a task-space PD (F = P e - D v, tau = J^T F, thesis
     gains P 50/25, D 10/1) holds the end effector at the pose of the RViz interactive marker
     "basic_control" (6-DoF MOVE_ROTATE_3D, at the start pose); the goal is taken on MOUSE_UP
     (goal_on_drag:=true follows while dragging). Control at 1 kHz (rate_hz): the thesis's
     100 Hz (its publish_rate) is unstable on the identified arm's light wrist (D_ori T / I =
     1 x 0.01 / 0.008 with one sample of delay; test/unit/system/test_thesis_gains.py); it was tuned
     on panda_simulator's arm, whose joint damping keeps it stable: rate_hz:=100 plant:=gazebo
     runs it as the thesis did.

     Every arg of launch/sim.launch (lockstep, rate, gui, ee_frame, ...) and of
     launch/controller.launch (gains p_pos..., rate_hz, ...) can be given on the command line:
     both are included with pass_all_args.

     Simulator thresholds relied on: command_timeout_s 0.2 s (the node answers every state, so
     the hold never takes over while it runs); the torque limits 87/12 Nm and the 1000 Nm/s
     torque rate limit (a 0.5 m goal jump asks 25 N at the flange, about 20 Nm on the shoulder,
     reached in about 20 ms); the joint limits and their reflex (a goal outside the arm's reach
     ends in a REFLEX: clear it with /franka_control/error_recovery). -->
<launch>
  <arg name="rviz" default="true"/>
  <arg name="rviz_config" default="$(find panda_sim)/rviz/features.rviz"/>
  <!-- the simulator's most used args; every other arg of sim.launch and controller.launch
       passes through too (from the command line, or from an include with pass_all_args) -->
  <arg name="lockstep" default="false" doc="wait for a command after each state (deterministic)"/>
  <arg name="lockstep_timeout_s" default="0.05"/>
  <arg name="rate" default="1000.0" doc="the simulator's state rate (Hz)"/>
  <arg name="gui" default="false" doc="PyBullet GUI window"/>
  <arg name="ee_frame" default="hand"/>
  <arg name="lift_limits_unphysical" default="false"/>
  <arg name="profile" default="tuned" doc="task-space law: tuned (operational-space control, 1 kHz; docs/tuned_profile.md: reaches a dropped marker on the default plant) or thesis (PD, thesis gains: on the default realistic plant it rests centimetres short, docs/plants.md)"/>
  <arg name="rate_hz" default="1000.0" doc="control rate (the thesis's publish_rate is 100: stable only on plant:=gazebo)"/>
  <!-- the tuned profile's gains in real time beside RViz: omega_n 15 rad/s (launch/main.launch
       says why) -->
  <arg name="osc_kp_pos_per_s2" default="225.0"/>
  <arg name="osc_kd_pos_per_s" default="30.0"/>
  <arg name="osc_kp_ori_per_s2" default="225.0"/>
  <arg name="osc_kd_ori_per_s" default="30.0"/>
  <arg name="law" default="pd"/>
  <arg name="goal_source" default="marker"/>

  <include file="$(find panda_sim)/launch/sim.launch" pass_all_args="true"/>
  <include file="$(find panda_sim)/launch/controller.launch" pass_all_args="true"/>
</launch>
