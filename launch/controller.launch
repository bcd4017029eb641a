<?xml version="1.0"?>
<!-- The controller node alone (scripts/panda_controller), against a running simulator (or any
     robot on panda_simulator's topics). Every controller parameter is an arg here with its
     default: the generated blocks come from panda_sim.features.controller.controller_parameters
     (docs/parameters.md); the feature launch files (task_space, workspace_limit, path,
     compliance, all_features) include this file with pass_all_args. -->
<launch>
  <arg name="node_name" default="panda_controller" doc="the node's name; its topics are ~goal, ~path, ..."/>
  <arg name="output" default="screen"/>
  <!-- BEGIN generated args of panda_controller (tools/render_parameters.py; do not edit) -->
  <arg name="robot_namespace" default="panda_simulator" doc="&lt;ns&gt;/custom_franka_state_controller/{robot_state,tip_state}, &lt;ns&gt;/motion_controller/arm/joint_commands"/>
  <arg name="base_frame" default="panda_link0" doc="frame_id of everything published"/>
  <arg name="rate_hz" default="1000.0" doc="control rate (thesis: 100); states in between get the held command; 0 = every state (Hz; &gt;= 0)"/>
  <arg name="law" default="pd" doc="pd (A.1-A.3: F = P e - D v, tau = J^T F), compliance (A.4 state machine around the PD), admittance (hand guiding: a virtual mass-damper driven by the force, tracked by the tuned OSC; docs/tuned_profile.md) or cartesian_impedance (franka_example_controllers' law and interface: docs/franka_ros.md) (pd | compliance | admittance | cartesian_impedance)"/>
  <arg name="profile" default="thesis" doc="task-space law: thesis (the PD, thesis gains) or tuned (operational-space control: inertia shaping, feed-forward; needs 1 kHz; docs/tuned_profile.md) (thesis | tuned)"/>
  <arg name="goal_source" default="marker" doc="marker (RViz, basic_control), path, or fixed (marker | path | fixed)"/>
  <arg name="marker_enabled" default="true" doc="goal_source path: run the marker too; it sets the goal orientation (as in A.3)"/>
  <arg name="goal_on_drag" default="false" doc="false: the goal is taken on MOUSE_UP (A.1); true: it follows while dragging"/>
  <arg name="marker_scale_m" default="0.2" doc="interactive marker size (m; &gt; 0)"/>
  <arg name="fixed_goal_position_m" default="[]" doc="goal_source fixed: [x, y, z] in base_frame; [] = the start position (m)"/>
  <arg name="fixed_goal_orientation_xyzw" default="[]" doc="goal_source fixed: a quaternion [x, y, z, w]; [] = the start orientation"/>
  <arg name="workspace_enabled" default="false" doc="limit the EE to workspace_region"/>
  <arg name="workspace_mode" default="enforce" doc="enforce: goals clamped AND a virtual wall during motion; goal_only: goals clamped (A.2) (enforce | goal_only)"/>
  <arg name="workspace_region" default="{type: sphere, center: start, radius: 0.5}" doc="thesis 5.1; sphere (center, radius), box (min, max), cylinder, polytope (A, b), union (pieces) (panda_sim.features.workspace.region_from_params); center 'start' = the start EE position; union goals go via legal waypoints (m)"/>
  <arg name="workspace_goal_policy" default="clamp" doc="a goal outside: clamp it onto the region (A.2) or reject it (previous goal kept) (clamp | reject)"/>
  <arg name="wall_activation_margin_m" default="0.05" doc="virtual wall (stiffness/damping: live): braking zone depth (m; &gt; 0)"/>
  <arg name="wall_approach_speed_mps" default="0.5" doc="virtual wall: outward speed allowed at the braking zone's inner edge (m/s; &gt;= 0)"/>
  <arg name="wall_force_ramp_m" default="0.002" doc="virtual wall: the outward command is faded out over this (m; &gt; 0)"/>
  <arg name="wall_max_force_n" default="100.0" doc="virtual wall: cap of spring + brake (N; &gt; 0)"/>
  <arg name="waypoint_tolerance_m" default="0.01" doc="union regions: a waypoint counts as reached this close (m; &gt; 0)"/>
  <arg name="path_type" default="cubic_circle" doc="the path (panda_sim.features.paths.path_from_params) (linear_round_trip | sinusoidal_sweep | cubic_circle | helicoidal_sweep | true_circle)"/>
  <arg name="path_params" default="{}" doc="the path's fields (panda_sim.features.paths.path_from_params); missing = the thesis's"/>
  <arg name="path_time_scale" default="1.0" doc="&gt; 1 slows the path down (&gt; 0)"/>
  <arg name="path_loop" default="true" doc="at the end, approach the start again and rerun (the thesis loops)"/>
  <arg name="path_approach_tolerance_m" default="0.005" doc="the path's clock starts once the EE is this close to its start (m; &gt; 0)"/>
  <arg name="path_check" default="warn" doc="feasibility check against the Panda's limits and the PD's tracking: warn, or refuse (hold instead) (warn | refuse)"/>
  <arg name="path_max_contour_error_m" default="0.01" doc="the check's tolerance on the predicted shape error (m; &gt; 0)"/>
  <arg name="compliance_profile" default="damped" doc="damped (default), thesis_text (the prose), appendix_code (A.4's constants) (damped | thesis_text | appendix_code)"/>
  <arg name="compliance_release" default="return_to_reference" doc="after a release: return to the reference, or stay where released (return_to_reference | stay_where_released)"/>
  <arg name="force_source" default="estimate" doc="estimate: tip_state.O_F_ext_hat_K; applied_wrench: the simulator's ground truth &lt;ns&gt;/applied_wrench (experiments) (estimate | applied_wrench)"/>
  <arg name="force_sign" default="environment_on_robot" doc="how the estimate is signed (the simulator's ~force_sign; libfranka: robot_on_environment) (environment_on_robot | robot_on_environment)"/>
  <arg name="force_lowpass_time_constant_s" default="0.0" doc="first-order low-pass on the force; 0 = off (s; &gt;= 0)"/>
  <arg name="torque_limit_scaling" default="true" doc="scale the whole command so that, with the simulator's gravity share, no joint exceeds its torque limit (per-joint clipping by the drives would turn a brake into a spin); false with lift_limits_unphysical"/>
  <arg name="status_rate_hz" default="50.0" doc="~goal, ~force/detected, ~force/filtered (robot time) (Hz; &gt;= 0)"/>
  <arg name="marker_rate_hz" default="10.0" doc="the MarkerArray (Hz; &gt;= 0)"/>
  <arg name="markers_topic" default="/panda_sim/markers" doc="the MarkerArray topic (rviz/panda.rviz and rviz/features.rviz show it)"/>
  <arg name="force_arrow_mpn" default="0.005" doc="force arrows: length per newton (m/N; &gt;= 0)"/>
  <arg name="console_period_s" default="2.0" doc="a one-line summary on the console every so often (robot time); 0 = off (s; &gt;= 0)"/>
  <arg name="osc_max_speed_mps" default="0.15" doc="at most this fast (also the cap of the position correction: no fast catch-up after a stall) (m/s; &gt; 0)"/>
  <arg name="osc_max_acceleration_mps2" default="1.0" doc="accelerating / braking at most this much (m/s^2; &gt; 0)"/>
  <arg name="osc_max_angular_speed_radps" default="0.5" doc="turning at most this fast (also the cap of the orientation correction) (rad/s; &gt; 0)"/>
  <arg name="p_pos" default="50.0" doc="position stiffness P_pos (thesis) (N/m; [0, 10000])"/>
  <arg name="p_ori" default="25.0" doc="orientation stiffness P_ori, per unit of sin(theta/2) (thesis) (Nm; [0, 1000])"/>
  <arg name="d_pos" default="10.0" doc="position damping D_pos (thesis; D dt / m &lt; 2 at 1 kHz on about 1 kg) (N s/m; [0, 2000])"/>
  <arg name="d_ori" default="1.0" doc="orientation damping D_ori (thesis) (Nm s/rad; [0, 200])"/>
  <arg name="wall_stiffness_npm" default="3000.0" doc="virtual wall spring beyond the boundary (N/m; [0, 1e+06])"/>
  <arg name="wall_damping_nspm" default="150.0" doc="virtual wall braking damper (N s/m; [0, 10000])"/>
  <arg name="null_space_stiffness_nmprad" default="10.0" doc="posture spring to the start joint positions, in the Jacobian's null space (not in the thesis: keeps the elbow from drifting into a limit) (Nm/rad; [0, 1000])"/>
  <arg name="null_space_damping_nmsprad" default="2.0" doc="joint damping in the Jacobian's null space (Nm s/rad; [0, 100])"/>
  <arg name="k_force" default="profile" doc="force-mode gain on the operator's force (1.2) ((0, 10] or 'profile')"/>
  <arg name="k_smoothen" default="profile" doc="share of the force added in stiffness mode, signed (thesis +0.1; appendix code -0.1) (within +-1 or 'profile')"/>
  <arg name="force_damping_nspm" default="profile" doc="force-mode damping D (damped 400, thesis 0) (N s/m; [0, 10000] or 'profile')"/>
  <arg name="speed_limit_mps" default="profile" doc="force-mode steady speed limit (damped 0.25); 0 = none (needs D &gt; 0); the Panda's Cartesian limit is 1.7 (m/s; [0, 1.7] or 'profile')"/>
  <arg name="release_delay_s" default="profile" doc="force must stay below the minimum this long to release (damped 0.1, thesis 0) (s; [0, 10] or 'profile')"/>
  <arg name="return_speed_mps" default="profile" doc="speed of the return to the reference (damped 0.1); 0 = jump (m/s; [0, 1.7] or 'profile')"/>
  <arg name="brake_damping_nspm" default="profile" doc="brake damping of a FAULT (non-finite input; a safety stop holds its pose instead) (400) (N s/m; [0, 10000] or 'profile')"/>
  <arg name="drift_threshold_n" default="profile" doc="signal drift: forces at or below are noise (2); drift &lt; minimum &lt; security (N; &gt;= 0 or 'profile')"/>
  <arg name="minimum_force_n" default="profile" doc="a force above this, held for the delay, starts force mode (20) (N; &gt;= 0 or 'profile')"/>
  <arg name="security_threshold_n" default="profile" doc="a force at or above this is a safety stop (damped 80, within what the 12 Nm wrist holds; thesis 200), above the minimum (N; [0, 1000] or 'profile')"/>
  <arg name="detection_delay_s" default="profile" doc="how long a force must persist above the minimum (0.3; appendix code 0); force thresholds and delays change in stiffness mode only (s; [0, 10] or 'profile')"/>
  <arg name="keep_fraction" default="profile" doc="dominant-axis filter: keep components at least this share of the largest (damped 0.3, thesis 0.2) ([0, 1] or 'profile')"/>
  <arg name="osc_kp_pos_per_s2" default="1600.0" doc="position stiffness per unit mass Kp (omega_n 40 rad/s; beyond the maximum unstable at 1 kHz) (1/s^2; [0, 100000])"/>
  <arg name="osc_kd_pos_per_s" default="80.0" doc="position damping per unit mass Kd (critical: 2 sqrt(Kp); Kd dt &lt; 2) (1/s; [0, 1000])"/>
  <arg name="osc_kp_ori_per_s2" default="1600.0" doc="orientation stiffness per unit inertia (1/s^2; [0, 100000])"/>
  <arg name="osc_kd_ori_per_s" default="80.0" doc="orientation damping per unit inertia (1/s; [0, 1000])"/>
  <arg name="admittance_mass_kg" default="8.0" doc="virtual mass M_v (kg; (0, 1000])"/>
  <arg name="admittance_damping_nspm" default="50.0" doc="virtual damping D_v: steady speed F / D_v (N s/m; (0, 10000])"/>
  <arg name="admittance_dead_band_n" default="3.0" doc="forces below this are ignored; below security_threshold_n (N; [0, 100])"/>
  <arg name="admittance_force_time_constant_s" default="0.02" doc="first-order low-pass on the force; 0 = off (s; [0, 10])"/>
  <arg name="admittance_max_speed_mps" default="0.25" doc="reference speed cap (ISO 10218-1 hand guiding at reduced speed, as the damped compliance; the Panda's Cartesian limit is 1.7) (m/s; (0, 1.7])"/>
  <!-- END generated args of panda_controller -->

  <node name="$(arg node_name)" pkg="panda_sim" type="panda_controller" output="$(arg output)" required="true">
    <!-- Debian's OpenBLAS (pthreads) spins a worker thread after every LAPACK call: one
         thread, or a 100 Hz controller burns half a core on a loaded machine -->
    <env name="OPENBLAS_NUM_THREADS" value="1"/>
    <!-- BEGIN generated params of panda_controller (tools/render_parameters.py; do not edit) -->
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
    <param name="force_arrow_mpn" value="$(arg force_arrow_mpn)"/>
    <param name="console_period_s" value="$(arg console_period_s)"/>
    <param name="osc_max_speed_mps" value="$(arg osc_max_speed_mps)"/>
    <param name="osc_max_acceleration_mps2" value="$(arg osc_max_acceleration_mps2)"/>
    <param name="osc_max_angular_speed_radps" value="$(arg osc_max_angular_speed_radps)"/>
    <param name="p_pos" value="$(arg p_pos)"/>
    <param name="p_ori" value="$(arg p_ori)"/>
    <param name="d_pos" value="$(arg d_pos)"/>
    <param name="d_ori" value="$(arg d_ori)"/>
    <param name="wall_stiffness_npm" value="$(arg wall_stiffness_npm)"/>
    <param name="wall_damping_nspm" value="$(arg wall_damping_nspm)"/>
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
    <!-- END generated params of panda_controller -->
  </node>
</launch>
