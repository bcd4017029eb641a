<?xml version="1.0"?>
<!-- The controller node alone (scripts/panda_controller), against a running simulator (or any
     robot on panda_simulator's topics). Every parameter of config/controller.yaml is an arg here
     with the same default; the feature launch files (task_space, workspace_limit, path,
     compliance, all_features) include this file with pass_all_args. -->
<launch>
  <arg name="node_name" default="panda_controller" doc="the node's name; its topics are ~goal, ~path, ..."/>
  <arg name="output" default="screen"/>
  <arg name="robot_namespace" default="panda_simulator" doc="&lt;ns&gt;/custom_franka_state_controller/{robot_state,tip_state}, &lt;ns&gt;/motion_controller/arm/joint_commands"/>
  <arg name="base_frame" default="panda_link0" doc="frame_id of everything published"/>
  <arg name="rate_hz" default="1000.0" doc="control rate (thesis: 100); states in between get the held command; 0 = every state"/>
  <arg name="law" default="pd" doc="pd (A.1-A.3: F = P e - D v, tau = J^T F), compliance (A.4 state machine around the PD) or admittance (hand guiding: a virtual mass-damper driven by the force, tracked by the tuned OSC)"/>
  <arg name="profile" default="thesis" doc="task-space law: thesis (the PD, thesis gains) or tuned (operational-space control: inertia shaping, feed-forward; needs 1 kHz; docs/tuned_profile.md)"/>
  <arg name="goal_source" default="marker" doc="marker (RViz, basic_control), path, or fixed"/>
  <arg name="marker_enabled" default="true" doc="goal_source path: run the marker too; it sets the goal orientation (as in A.3)"/>
  <arg name="goal_on_drag" default="false" doc="false: the goal is taken on MOUSE_UP (A.1); true: it follows while dragging"/>
  <arg name="marker_scale_m" default="0.2" doc="interactive marker size"/>
  <arg name="fixed_goal_position_m" default="[]" doc="goal_source fixed: [x, y, z]; [] = the start position"/>
  <arg name="fixed_goal_orientation_xyzw" default="[]" doc="goal_source fixed: [x, y, z, w]; [] = the start orientation"/>
  <arg name="workspace_enabled" default="false" doc="limit the EE to workspace_region"/>
  <arg name="workspace_mode" default="enforce" doc="enforce: goals clamped AND a virtual wall during motion; goal_only: goals clamped (A.2)"/>
  <arg name="workspace_region" default="{center: start, radius: 0.5, type: sphere}" doc="thesis 5.1; types sphere/box/cylinder/polytope/union (panda_sim.features.workspace.region_from_params); center 'start' = the start EE position"/>
  <arg name="workspace_goal_policy" default="clamp" doc="a goal outside: clamp it onto the region (A.2) or reject it (previous goal kept)"/>
  <arg name="wall_activation_margin_m" default="0.05" doc="virtual wall (stiffness/damping: dynamic_reconfigure): braking zone depth"/>
  <arg name="wall_approach_speed_mps" default="0.5" doc="virtual wall: outward speed allowed at the braking zone's inner edge"/>
  <arg name="wall_force_ramp_m" default="0.002" doc="virtual wall: the outward command is faded out over this"/>
  <arg name="wall_max_force_n" default="100.0" doc="virtual wall: cap of spring + brake"/>
  <arg name="waypoint_tolerance_m" default="0.01" doc="union regions: a waypoint counts as reached this close"/>
  <arg name="path_type" default="cubic_circle" doc="linear_round_trip, sinusoidal_sweep, cubic_circle, helicoidal_sweep, true_circle"/>
  <arg name="path_params" default="{}" doc="the path's fields (panda_sim.features.paths.path_from_params); missing = the thesis's"/>
  <arg name="path_time_scale" default="1.0" doc="&gt; 1 slows the path down"/>
  <arg name="path_loop" default="true" doc="at the end, approach the start again and rerun (the thesis loops)"/>
  <arg name="path_approach_tolerance_m" default="0.005" doc="the path's clock starts once the EE is this close to its start"/>
  <arg name="path_check" default="warn" doc="feasibility check against the Panda's limits and the PD's tracking: warn or refuse"/>
  <arg name="path_max_contour_error_m" default="0.01" doc="the check's tolerance on the predicted shape error"/>
  <arg name="compliance_profile" default="damped" doc="damped (default), thesis (the prose), appendix_code (A.4's constants)"/>
  <arg name="compliance_release" default="return_to_reference" doc="or stay_where_released"/>
  <arg name="force_source" default="estimate" doc="estimate: tip_state.O_F_ext_hat_K; applied_wrench: the simulator's ground truth &lt;ns&gt;/applied_wrench (experiments)"/>
  <arg name="force_sign" default="environment_on_robot" doc="how the estimate is signed (the simulator's ~force_sign; libfranka: robot_on_environment)"/>
  <arg name="force_lowpass_time_constant_s" default="0.0" doc="first-order low-pass on the force; 0 = off"/>
  <arg name="torque_limit_scaling" default="true" doc="scale the whole command so that no drive clips it (keeps its direction); false with lift_limits_unphysical"/>
  <arg name="status_rate_hz" default="50.0" doc="~goal, ~force/detected, ~force/filtered (robot time)"/>
  <arg name="marker_rate_hz" default="10.0" doc="the MarkerArray"/>
  <arg name="markers_topic" default="/panda_sim/markers" doc="rviz/panda.rviz and rviz/features.rviz show it"/>
  <arg name="force_arrow_m_per_n" default="0.005" doc="force arrows: metres per newton"/>
  <arg name="console_period_s" default="2.0" doc="a one-line summary on the console every so often (robot time); 0 = off"/>
  <arg name="osc_max_speed_mps" default="0.15" doc="tuned profile: a step goal's reference moves at most this fast (also the cap of the position correction: no fast catch-up after a stall)"/>
  <arg name="osc_max_acceleration_mps2" default="1.0" doc="tuned profile: ... accelerating / braking at most this much"/>
  <arg name="osc_max_angular_speed_radps" default="0.5" doc="tuned profile: ... turning at most this fast (also the cap of the orientation correction)"/>
  <arg name="p_pos" default="50.0" doc="N/m (thesis)"/>
  <arg name="p_ori" default="25.0" doc="Nm per unit of sin(theta/2) (thesis)"/>
  <arg name="d_pos" default="10.0" doc="N s/m (thesis)"/>
  <arg name="d_ori" default="1.0" doc="Nm s/rad (thesis)"/>
  <arg name="wall_stiffness_n_per_m" default="3000.0" doc="virtual wall spring"/>
  <arg name="wall_damping_n_s_per_m" default="150.0" doc="virtual wall braking"/>
  <arg name="null_space_stiffness_nmprad" default="10.0" doc="posture spring to the start joints, in J's null space (not in the thesis: keeps the elbow from drifting into a limit)"/>
  <arg name="null_space_damping_nmsprad" default="2.0" doc="joint damping in J's null space"/>
  <arg name="k_force" default="profile" doc="force-mode gain (1.2)"/>
  <arg name="k_smoothen" default="profile" doc="share of the force added in stiffness mode (+0.1; code -0.1)"/>
  <arg name="force_damping_nspm" default="profile" doc="force-mode damping (damped 400, thesis 0)"/>
  <arg name="speed_limit_mps" default="profile" doc="force-mode speed limit (damped 0.25; 0 = none)"/>
  <arg name="release_delay_s" default="profile" doc="(damped 0.1, thesis 0)"/>
  <arg name="return_speed_mps" default="profile" doc="return ramp speed (damped 0.1; 0 = jump)"/>
  <arg name="brake_damping_nspm" default="profile" doc="safety stop brake (400)"/>
  <arg name="drift_threshold_n" default="profile" doc="2 N"/>
  <arg name="minimum_force_n" default="profile" doc="20 N"/>
  <arg name="security_threshold_n" default="profile" doc="200 N"/>
  <arg name="detection_delay_s" default="profile" doc="0.3 s (appendix code: 0)"/>
  <arg name="keep_fraction" default="profile" doc="dominant-axis filter share (damped 0.3, thesis 0.2)"/>
  <arg name="osc_kp_pos_per_s2" default="1600.0" doc="tuned profile: position stiffness per unit mass (1/s^2; omega_n 40 rad/s)"/>
  <arg name="osc_kd_pos_per_s" default="80.0" doc="tuned profile: position damping per unit mass (1/s; critical: 2 sqrt(Kp))"/>
  <arg name="osc_kp_ori_per_s2" default="1600.0" doc="tuned profile: orientation stiffness per unit inertia (1/s^2)"/>
  <arg name="osc_kd_ori_per_s" default="80.0" doc="tuned profile: orientation damping per unit inertia (1/s)"/>
  <arg name="admittance_mass_kg" default="8.0" doc="admittance: virtual mass M_v (kg)"/>
  <arg name="admittance_damping_nspm" default="50.0" doc="admittance: virtual damping D_v (N s/m); steady speed F / D_v"/>
  <arg name="admittance_dead_band_n" default="3.0" doc="admittance: forces below this are ignored (N)"/>
  <arg name="admittance_force_time_constant_s" default="0.02" doc="admittance: low-pass on the force (s); 0 = off"/>
  <arg name="admittance_max_speed_mps" default="0.25" doc="admittance: reference speed cap (m/s; ISO 10218-1 hand guiding at reduced speed, as the damped compliance)"/>

  <node name="$(arg node_name)" pkg="panda_sim" type="panda_controller" output="$(arg output)" required="true">
    <!-- Debian's OpenBLAS (pthreads) spins a worker thread after every LAPACK call: one
         thread, or a 100 Hz controller burns half a core on a loaded machine -->
    <env name="OPENBLAS_NUM_THREADS" value="1"/>
    <param name="robot_namespace" type="str" value="$(arg robot_namespace)"/>
    <param name="base_frame" type="str" value="$(arg base_frame)"/>
    <param name="rate_hz" value="$(arg rate_hz)"/>
    <param name="law" type="str" value="$(arg law)"/>
    <param name="profile" type="str" value="$(arg profile)"/>
    <param name="goal_source" type="str" value="$(arg goal_source)"/>
    <param name="marker_enabled" value="$(arg marker_enabled)"/>
    <param name="goal_on_drag" value="$(arg goal_on_drag)"/>
    <param name="marker_scale_m" value="$(arg marker_scale_m)"/>
    <rosparam param="fixed_goal_position_m" subst_value="true">$(arg fixed_goal_position_m)</rosparam>
    <rosparam param="fixed_goal_orientation_xyzw" subst_value="true">$(arg fixed_goal_orientation_xyzw)</rosparam>
    <param name="workspace_enabled" value="$(arg workspace_enabled)"/>
    <param name="workspace_mode" type="str" value="$(arg workspace_mode)"/>
    <rosparam param="workspace_region" subst_value="true">$(arg workspace_region)</rosparam>
    <param name="workspace_goal_policy" type="str" value="$(arg workspace_goal_policy)"/>
    <param name="wall_activation_margin_m" value="$(arg wall_activation_margin_m)"/>
    <param name="wall_approach_speed_mps" value="$(arg wall_approach_speed_mps)"/>
    <param name="wall_force_ramp_m" value="$(arg wall_force_ramp_m)"/>
    <param name="wall_max_force_n" value="$(arg wall_max_force_n)"/>
    <param name="waypoint_tolerance_m" value="$(arg waypoint_tolerance_m)"/>
    <param name="path_type" type="str" value="$(arg path_type)"/>
    <rosparam param="path_params" subst_value="true">$(arg path_params)</rosparam>
    <param name="path_time_scale" value="$(arg path_time_scale)"/>
    <param name="path_loop" value="$(arg path_loop)"/>
    <param name="path_approach_tolerance_m" value="$(arg path_approach_tolerance_m)"/>
    <param name="path_check" type="str" value="$(arg path_check)"/>
    <param name="path_max_contour_error_m" value="$(arg path_max_contour_error_m)"/>
    <param name="compliance_profile" type="str" value="$(arg compliance_profile)"/>
    <param name="compliance_release" type="str" value="$(arg compliance_release)"/>
    <param name="force_source" type="str" value="$(arg force_source)"/>
    <param name="force_sign" type="str" value="$(arg force_sign)"/>
    <param name="force_lowpass_time_constant_s" value="$(arg force_lowpass_time_constant_s)"/>
    <param name="torque_limit_scaling" value="$(arg torque_limit_scaling)"/>
    <param name="status_rate_hz" value="$(arg status_rate_hz)"/>
    <param name="marker_rate_hz" value="$(arg marker_rate_hz)"/>
    <param name="markers_topic" type="str" value="$(arg markers_topic)"/>
    <param name="force_arrow_m_per_n" value="$(arg force_arrow_m_per_n)"/>
    <param name="console_period_s" value="$(arg console_period_s)"/>
    <param name="osc_max_speed_mps" value="$(arg osc_max_speed_mps)"/>
    <param name="osc_max_acceleration_mps2" value="$(arg osc_max_acceleration_mps2)"/>
    <param name="osc_max_angular_speed_radps" value="$(arg osc_max_angular_speed_radps)"/>
    <param name="p_pos" value="$(arg p_pos)"/>
    <param name="p_ori" value="$(arg p_ori)"/>
    <param name="d_pos" value="$(arg d_pos)"/>
    <param name="d_ori" value="$(arg d_ori)"/>
    <param name="wall_stiffness_n_per_m" value="$(arg wall_stiffness_n_per_m)"/>
    <param name="wall_damping_n_s_per_m" value="$(arg wall_damping_n_s_per_m)"/>
    <param name="null_space_stiffness_nmprad" value="$(arg null_space_stiffness_nmprad)"/>
    <param name="null_space_damping_nmsprad" value="$(arg null_space_damping_nmsprad)"/>
    <param name="k_force" value="$(arg k_force)"/>
    <param name="k_smoothen" value="$(arg k_smoothen)"/>
    <param name="force_damping_nspm" value="$(arg force_damping_nspm)"/>
    <param name="speed_limit_mps" value="$(arg speed_limit_mps)"/>
    <param name="release_delay_s" value="$(arg release_delay_s)"/>
    <param name="return_speed_mps" value="$(arg return_speed_mps)"/>
    <param name="brake_damping_nspm" value="$(arg brake_damping_nspm)"/>
    <param name="drift_threshold_n" value="$(arg drift_threshold_n)"/>
    <param name="minimum_force_n" value="$(arg minimum_force_n)"/>
    <param name="security_threshold_n" value="$(arg security_threshold_n)"/>
    <param name="detection_delay_s" value="$(arg detection_delay_s)"/>
    <param name="keep_fraction" value="$(arg keep_fraction)"/>
    <param name="osc_kp_pos_per_s2" value="$(arg osc_kp_pos_per_s2)"/>
    <param name="osc_kd_pos_per_s" value="$(arg osc_kd_pos_per_s)"/>
    <param name="osc_kp_ori_per_s2" value="$(arg osc_kp_ori_per_s2)"/>
    <param name="osc_kd_ori_per_s" value="$(arg osc_kd_ori_per_s)"/>
    <param name="admittance_mass_kg" value="$(arg admittance_mass_kg)"/>
    <param name="admittance_damping_nspm" value="$(arg admittance_damping_nspm)"/>
    <param name="admittance_dead_band_n" value="$(arg admittance_dead_band_n)"/>
    <param name="admittance_force_time_constant_s" value="$(arg admittance_force_time_constant_s)"/>
    <param name="admittance_max_speed_mps" value="$(arg admittance_max_speed_mps)"/>
  </node>
</launch>
