<?xml version="1.0"?>
<!-- The main job (make run): the thesis's circle path (launch/path.launch, appendix A.3) with
     the tuned task-space law (profile:=thesis: the thesis's PD), RViz when rviz:=true, and a
     console monitor that prints the robot's state and its tracking error every few seconds. launch/all_features.launch adds compliance and the workspace
     sphere (best in lockstep:=true on a loaded machine: see docs/nodes.md). -->
<launch>
  <arg name="rviz" default="true"/>
  <!-- real time by default; lockstep:=true waits for the controller after every state
       (deterministic, as fast as the machine: for experiments and tests) -->
  <arg name="lockstep" default="false"/>
  <arg name="lockstep_timeout_s" default="0.5"/>
  <arg name="monitor_period_s" default="2.0"/>
  <!-- 1 kHz: with the identified joint-7 inertia (0.0067 kg m^2) the thesis's orientation
       damping (1 Nm s/rad) held for 10 ms between 100 Hz commands is unstable in real time -->
  <arg name="rate_hz" default="1000.0"/>
  <!-- tuned (default): operational-space control (docs/tuned_profile.md), which follows the
       circle on the default realistic plant; thesis: the PD with the thesis's gains, which on
       that plant rests centimetres off its goals (the drives' static friction, the model's
       gravity error; docs/plants.md: the node says so at start-up) -->
  <arg name="profile" default="tuned"/>
  <arg name="plant" default="realistic" doc="the simulated arm (launch/sim.launch): 'realistic', 'identified' or 'gazebo'"/>
  <!-- the tuned profile's gains in real time: omega_n 15 rad/s, critically damped, instead of
       its 40 rad/s (docs/tuned_profile.md: 16 ms of loop delay). On a loaded 2-core machine the
       state-to-command delay of two Python nodes reaches 10-30 ms; at 40 rad/s that is a wrist
       velocity reflex within a second (test/unit/system/test_real_time_delay.py), at 15 rad/s the
       circle stays within a few millimetres of its path. lockstep:=true has no such delay:
       pass the profile's own gains (osc_kp_pos_per_s2:=1600 ...) there if wanted. -->
  <arg name="osc_kp_pos_per_s2" default="225.0"/>
  <arg name="osc_kd_pos_per_s" default="30.0"/>
  <arg name="osc_kp_ori_per_s2" default="225.0"/>
  <arg name="osc_kd_ori_per_s" default="30.0"/>
  <!-- every arg above, and any other arg of path.launch, sim.launch and controller.launch
       given on the command line, passes through -->
  <include file="$(find panda_sim)/launch/path.launch" pass_all_args="true"/>
  <node name="state_monitor" pkg="panda_sim" type="state_monitor" output="screen">
    <param name="period_s" value="$(arg monitor_period_s)"/>
  </node>
</launch>
