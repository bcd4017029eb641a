<?xml version="1.0"?>
<!-- Appendix A.2: the task-space PD of A.1 with the end effector limited to a region: by default
     the thesis's sphere of radius 0.5 m centred on the start EE position (thesis 5.1). A marker
     goal outside is clamped onto the surface along the ray from the centre (A.2;
     workspace_goal_policy:=reject refuses it instead). By default the region is also enforced
     during motion by a stiff, damped virtual wall (the PD's overshoot does not cross the
     surface); workspace_mode:=goal_only is the thesis's goal-only clamping.
     Other regions: workspace_region:="{type: box, min: [0.2, -0.3, 0.3], max: [0.6, 0.3, 0.8]}",
     cylinder, polytope, union (see panda_sim.features.workspace.region_from_params).

     Every arg of launch/sim.launch and launch/controller.launch passes through (pass_all_args).

     Simulator thresholds relied on: as task_space.launch (command_timeout_s 0.2 s, torque
     limits 87/12 Nm, 1000 Nm/s); the wall's force is capped at wall_max_force_n 100 N at the
     flange, about 80 Nm on the shoulder at full reach, inside the 87 Nm limit. -->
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
  <arg name="rate_hz" default="$(eval 1000.0 if arg('profile') == 'tuned' else 100.0)" doc="control rate; the thesis's publish_rate is 100 (profile tuned: 1000)"/>
  <arg name="law" default="pd"/>
  <arg name="goal_source" default="marker"/>
  <arg name="workspace_enabled" default="true"/>
  <arg name="workspace_mode" default="enforce" doc="enforce (wall during motion + goals) or goal_only (A.2)"/>
  <arg name="workspace_region" default="{type: sphere, center: start, radius: 0.5}"/>

  <include file="$(find panda_sim)/launch/sim.launch" pass_all_args="true"/>
  <include file="$(find panda_sim)/launch/controller.launch" pass_all_args="true"/>
</launch>
