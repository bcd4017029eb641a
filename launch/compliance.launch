<?xml version="1.0"?>
<!-- Appendix A.4: compliance control (thesis 4.3.2; docs/compliance_state_machine.md) around the
     task-space PD: the arm holds the marker's goal (stiffness mode, the PD plus a k_smoothen share
     of the external force); a force above 20 N for 0.3 s switches to force mode (the arm follows
     the operator, k_force 1.2, damped and speed limited in the default profile); on release it
     returns to the goal; 200 N is a latched safety stop (clear it with ~clear_stop).
     compliance_profile: damped (default) | thesis_text | appendix_code.
     Hand guiding confined to a region (thesis chapter 6, "conditional compliance"):
     workspace_enabled:=true (the virtual wall keeps the EE in workspace_region while the
     operator guides it; wall_stiffness_npm 10000 here, so a 40 N push stops within 4 mm of
     the boundary).

     1 kHz control by default: the damped force mode (D = 400 N s/m) needs D dt / m < 2 on the
     lightest Cartesian direction (about 1 kg), so not 100 Hz; the node warns if it is not met.
     Every arg of launch/sim.launch and launch/controller.launch passes through (pass_all_args).

     Simulator thresholds relied on: its external wrench estimate in tip_state.O_F_ext_hat_K
     (base frame; momentum observer, observer_gain_per_s 100 and observer_filter_s 0.005, so
     it follows a push within about 15 ms, far inside the 0.3 s detection delay), with noise
     below the 2 N drift threshold; its ~force_sign (default environment_on_robot): the arg
     force_sign sets the simulator's and this node's together, keep them equal; collision_reflex
     false (its Cartesian collision threshold, 300 N, is above the 200 N security threshold, so
     the safety stop acts first when the reflex is on); the 1 kHz state rate (rate 1000); the
     torque limits 87/12 Nm (k_force 1.2 x 45 N asks about 55 N at the flange, about 45 Nm on the
     shoulder) and 1000 Nm/s; the joint velocity limits (a fast 200 N push on the free arm can
     trip the joint velocity reflex before the estimate reaches 200 N); command_timeout_s 0.2 s.
     Pushes for experiments: /gazebo/apply_body_wrench (body panda::panda_link7). -->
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
  <arg name="goal_source" default="marker"/>
  <arg name="compliance_profile" default="damped"/>
  <arg name="force_sign" default="environment_on_robot" doc="the estimate's sign: the simulator's and the controller's"/>
  <arg name="workspace_enabled" default="false" doc="true: hand guiding confined to the region"/>
  <arg name="workspace_region" default="{type: sphere, center: start, radius: 0.5}"/>
  <arg name="wall_stiffness_npm" default="10000.0" doc="stiff enough for an operator's push"/>

  <include file="$(find panda_sim)/launch/sim.launch" pass_all_args="true"/>
  <include file="$(find panda_sim)/launch/controller.launch" pass_all_args="true"/>
</launch>
