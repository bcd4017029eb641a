<?xml version="1.0"?>
<!-- Appendix A.3: the task-space PD follows a cubic-law path (thesis 4.2): by default the
     appendix's circle in the plane x = 0.311 m (centre z 0.70 m, radius 0.15 m, 10 s a lap),
     looping as the thesis does. The arm first approaches the path's start (5 mm), then runs it on
     the robot's clock. The marker sets the goal orientation, as in A.3.
       path_type: linear_round_trip | sinusoidal_sweep | cubic_circle | helicoidal_sweep | true_circle
       path_params: the path's fields as YAML, e.g. "{radius_m: 0.1, lap_duration_s: 6.0, laps: 2}"
         or "{thesis_first_lap_bug: true}" (missing fields: the thesis's values)
       path_time_scale: > 1 slows it down
     The feasibility check (Panda limits, predicted tracking with the gains) is logged at the
     start; path_check:=refuse holds the start pose instead of running an infeasible path.

     Every arg of launch/sim.launch and launch/controller.launch passes through (pass_all_args).

     Simulator thresholds relied on: as task_space.launch (command_timeout_s 0.2 s, torque limits
     87/12 Nm, 1000 Nm/s); the Cartesian limits 1.7 m/s and 13 m/s^2 are checked by the
     feasibility check, not by the simulator (it has joint velocity reflexes only). -->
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
  <arg name="plant" default="realistic" doc="the simulated arm (launch/sim.launch): 'realistic', 'identified' or 'gazebo'"/>
  <arg name="profile" default="thesis" doc="task-space law: thesis (PD, thesis gains) or tuned (operational-space control, 1 kHz; docs/tuned_profile.md)"/>
  <arg name="rate_hz" default="$(eval 1000.0 if arg('profile') == 'tuned' else 100.0)" doc="control rate; the thesis's publish_rate is 100 (profile tuned: 1000)"/>
  <arg name="law" default="pd"/>
  <arg name="goal_source" default="path"/>
  <arg name="path_type" default="cubic_circle"/>
  <arg name="path_params" default="{}"/>
  <arg name="path_time_scale" default="1.0"/>

  <include file="$(find panda_sim)/launch/sim.launch" pass_all_args="true"/>
  <include file="$(find panda_sim)/launch/controller.launch" pass_all_args="true"/>
</launch>
