# Parameters of the controller node (scripts/panda_controller), private to it (~name).
# Every one is an arg of launch/controller.launch with the same default (a unit test keeps the
# code defaults in panda_sim.features.controller_params, this file and the launch args equal).
# Frames: the robot base frame panda_link0; lengths m, times s, forces N.

# -- robot and pacing
robot_namespace: panda_simulator   # <ns>/custom_franka_state_controller/{robot_state,tip_state}, <ns>/motion_controller/arm/joint_commands
base_frame: panda_link0            # frame_id of everything published
rate_hz: 1000.0                    # control rate (thesis: 100); states in between get the held command; 0 = every state

# -- composition
law: pd                            # pd (A.1-A.3: F = P e - D v, tau = J^T F), compliance (A.4 state machine around the PD) or admittance (hand guiding: a virtual mass-damper driven by the force, tracked by the tuned OSC)
profile: thesis                    # task-space law: thesis (the PD above, thesis gains) or tuned (operational-space control: inertia shaping, feed-forward; docs/tuned_profile.md)
goal_source: marker                # marker (RViz, basic_control), path, or fixed
marker_enabled: true               # goal_source path: run the marker too; it sets the goal orientation (as in A.3)
goal_on_drag: false                # false: the goal is taken on MOUSE_UP (A.1); true: it follows while dragging
marker_scale_m: 0.2                # interactive marker size
fixed_goal_position_m: []          # goal_source fixed: [x, y, z]; [] = the start position
fixed_goal_orientation_xyzw: []    # goal_source fixed: [x, y, z, w]; [] = the start orientation

# -- workspace limitation (A.2)
workspace_enabled: false           # limit the EE to workspace_region
workspace_mode: enforce            # enforce: goals clamped AND a virtual wall during motion; goal_only: goals clamped (A.2)
workspace_region: {type: sphere, center: start, radius: 0.5}   # thesis 5.1; types sphere/box/cylinder/polytope/union (panda_sim.features.workspace.region_from_params); center 'start' = the start EE position
workspace_goal_policy: clamp       # a goal outside: clamp it onto the region (A.2) or reject it (previous goal kept)
wall_activation_margin_m: 0.05     # virtual wall (stiffness/damping: dynamic_reconfigure): braking zone depth
wall_approach_speed_mps: 0.5       # virtual wall: outward speed allowed at the braking zone's inner edge
wall_force_ramp_m: 0.002           # virtual wall: the outward command is faded out over this
wall_max_force_n: 100.0            # virtual wall: cap of spring + brake
waypoint_tolerance_m: 0.01         # union regions: a waypoint counts as reached this close

# -- path (A.3)
path_type: cubic_circle            # linear_round_trip, sinusoidal_sweep, cubic_circle, helicoidal_sweep, true_circle
path_params: {}                    # the path's fields (panda_sim.features.paths.path_from_params); missing = the thesis's
path_time_scale: 1.0               # > 1 slows the path down
path_loop: true                    # at the end, approach the start again and rerun (the thesis loops)
path_approach_tolerance_m: 0.005   # the path's clock starts once the EE is this close to its start
path_check: warn                   # feasibility check against the Panda's limits and the PD's tracking: warn or refuse
path_max_contour_error_m: 0.01     # the check's tolerance on the predicted shape error

# -- compliance (A.4); its gains and thresholds are dynamic_reconfigure parameters below
compliance_profile: damped         # damped (default), thesis (the prose), appendix_code (A.4's constants)
compliance_release: return_to_reference   # or stay_where_released
force_source: estimate             # estimate: tip_state.O_F_ext_hat_K; applied_wrench: the simulator's ground truth <ns>/applied_wrench (experiments)
force_sign: environment_on_robot   # how the estimate is signed (the simulator's ~force_sign; libfranka: robot_on_environment)
force_lowpass_time_constant_s: 0.0 # first-order low-pass on the force; 0 = off
torque_limit_scaling: true         # scale the whole command so that, with the simulator's gravity share, no joint exceeds its torque limit (per-joint clipping by the drives would turn a brake into a spin); false with lift_limits_unphysical

# -- what it shows
status_rate_hz: 50.0               # ~goal, ~force/detected, ~force/filtered (robot time)
marker_rate_hz: 10.0               # the MarkerArray
markers_topic: /panda_sim/markers  # rviz/panda.rviz and rviz/features.rviz show it
force_arrow_m_per_n: 0.005         # force arrows: metres per newton
console_period_s: 2.0              # a one-line summary on the console every so often (robot time); 0 = off

# -- tuned profile (OSC): how a step goal's reference moves (a path's points are tracked directly)
osc_max_speed_mps: 0.15            # at most this fast (also the cap of the position correction: no fast catch-up after a stall)
osc_max_acceleration_mps2: 1.0     # accelerating / braking at most this much
osc_max_angular_speed_radps: 0.5   # turning at most this fast (also the cap of the orientation correction)

# -- dynamic_reconfigure (cfg/Controller.cfg): start values; the callback validates every update
p_pos: 50.0                        # N/m (thesis)
p_ori: 25.0                        # Nm per unit of sin(theta/2) (thesis)
d_pos: 10.0                        # N s/m (thesis)
d_ori: 1.0                         # Nm s/rad (thesis)
wall_stiffness_n_per_m: 3000.0     # virtual wall spring
wall_damping_n_s_per_m: 150.0      # virtual wall braking
null_space_stiffness_nmprad: 10.0  # posture spring to the start joints, in J's null space (not in the thesis: keeps the elbow from drifting into a limit)
null_space_damping_nmsprad: 2.0    # joint damping in J's null space
# 'profile': the value of ~compliance_profile; or a number
k_force: profile                   # force-mode gain (1.2)
k_smoothen: profile                # share of the force added in stiffness mode (+0.1; code -0.1)
force_damping_nspm: profile        # force-mode damping (damped 400, thesis 0)
speed_limit_mps: profile           # force-mode speed limit (damped 0.25; 0 = none)
release_delay_s: profile           # (damped 0.1, thesis 0)
return_speed_mps: profile          # return ramp speed (damped 0.1; 0 = jump)
brake_damping_nspm: profile        # safety stop brake (400)
drift_threshold_n: profile         # 2 N
minimum_force_n: profile           # 20 N
security_threshold_n: profile      # 200 N
detection_delay_s: profile         # 0.3 s (appendix code: 0)
keep_fraction: profile             # dominant-axis filter share (damped 0.3, thesis 0.2)
# tuned profile (OSC): per-axis gains of the shaped loop ddx = a_d + Kd (v_d - v) + Kp e
osc_kp_pos_per_s2: 1600.0          # 1/s^2 (omega_n 40 rad/s)
osc_kd_pos_per_s: 80.0             # 1/s (critically damped: 2 sqrt(Kp))
osc_kp_ori_per_s2: 1600.0          # 1/s^2
osc_kd_ori_per_s: 80.0             # 1/s
# admittance (law admittance): M_v a + D_v v = F_h; security_threshold_n and brake_damping_nspm as compliance
admittance_mass_kg: 8.0            # virtual mass M_v (kg)
admittance_damping_nspm: 50.0      # virtual damping D_v (N s/m): steady speed F / D_v
admittance_dead_band_n: 3.0        # forces below this are ignored (N)
admittance_force_time_constant_s: 0.02   # first-order low-pass on the force (s); 0 = off
admittance_max_speed_mps: 0.25     # reference speed cap (m/s; ISO 10218-1 hand guiding at reduced speed, as the damped compliance)
