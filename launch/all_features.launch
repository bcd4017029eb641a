<?xml version="1.0"?>
<!-- Everything together, the two use cases the thesis argues for in one run:
     * a path with compliance on (thesis 4.2.3, gluing or painting): the arm runs the path (A.3's
       circle by default); an operator's push above 20 N for 0.3 s switches to force mode, the
       path's clock stops and the arm follows the operator; after the release it returns to the
       point where the path stopped and the path resumes from there;
     * hand guiding confined to a region (chapter 6, "conditional compliance"): in force mode the
       virtual wall keeps the EE inside the workspace (the thesis's sphere, 0.5 m around the start),
       so the operator cannot take it out; wall_stiffness_npm 10000 (a 40 N push stops within
       4 mm of the boundary).
     The marker sets the goal orientation. Change the composition with the args below (for
     example goal_source:=marker for hand guiding without a path).

     Every arg of launch/sim.launch and launch/controller.launch passes through (pass_all_args).

     Simulator thresholds relied on: those of compliance.launch (the external wrench estimate in
     tip_state.O_F_ext_hat_K, following a push within about 15 ms, noise below 2 N; force_sign
     environment_on_robot, set for both by the force_sign arg; collision_reflex false or its
     300 N threshold above the 200 N security threshold; 1 kHz states; torque limits 87/12 Nm and
     1000 Nm/s; joint velocity reflexes; command_timeout_s 0.2 s) and the wall's 100 N cap at the
     flange, inside the torque limits. -->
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
  <arg name="profile" default="thesis" doc="task-space law: thesis (PD, thesis gains) or tuned (operational-space control, 1 kHz; docs/tuned_profile.md)"/>
  <arg name="rate_hz" default="1000.0" doc="control rate: 1 kHz for the damped force mode"/>
  <arg name="law" default="compliance"/>
  <arg name="goal_source" default="path"/>
  <arg name="path_type" default="cubic_circle"/>
  <arg name="path_params" default="{}"/>
  <arg name="path_time_scale" default="1.0"/>
  <arg name="compliance_profile" default="damped"/>
  <arg name="force_sign" default="environment_on_robot" doc="the estimate's sign: the simulator's and the controller's"/>
  <arg name="workspace_enabled" default="true"/>
  <arg name="workspace_mode" default="enforce"/>
  <arg name="workspace_region" default="{type: sphere, center: start, radius: 0.5}"/>
  <arg name="wall_stiffness_npm" default="10000.0" doc="stiff enough for an operator's push"/>

  <include file="$(find panda_sim)/launch/sim.launch" pass_all_args="true"/>
  <include file="$(find panda_sim)/launch/controller.launch" pass_all_args="true"/>
</launch>
