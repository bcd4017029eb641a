# Parameters of the simulator node (scripts/panda_simulator), loaded as its private params.
# Every one is also a launch argument of launch/sim.launch.
robot_namespace: panda_simulator   # topics go under <ns>/..., as panda_simulator's
gui: false                         # PyBullet GUI window (needs a display)
plant: identified                  # the simulated arm: 'identified' (Gaz et al. inertials; the robot's model is the same arm), 'gazebo' (panda_simulator's heavy, damped arm with joint friction, as the thesis ran it) or 'realistic' (perturbed inertials, friction, sensor noise and offsets; the model is the nominal arm)
plant_seed: 0                      # the realistic plant's perturbation and noise seed (int)
plant_payload_kg: 0.0              # realistic plant: a payload at the hand the model does not know (kg, >= 0)
physics_rate_hz: 1000.0            # physics step rate; the Panda's FCI runs at 1 kHz
publish_rate_hz: 1000.0            # state topics rate (panda_simulator: 100 Hz)
real_time_factor: 1.0              # simulated s per wall s in real-time mode
max_catch_up_s: 0.5                # largest backlog made up after a machine stall
lockstep: false                    # wait for a command after each state (deterministic tests)
lockstep_timeout_s: 0.05           # wall-clock wait for that command before stepping anyway
initial_joint_positions: [-0.017792060227770554, -0.7601235411041661, 0.019782607023391807, -2.342050140544315, 0.029840531355804868, 1.5411935298621688, 0.7534486589746342]  # rad, panda_simulator's neutral pose (config/panda_simulator.yaml)
ee_frame: hand                     # 'hand' (panda_hand, panda_simulator's tip) or 'tcp' (+0.1034 m)
finger_opening_m: 0.04             # each finger's distance from the hand centre at the start, [0, 0.04] m (the gripper then moves them: docs/gripper.md)
gripper_publish_rate_hz: 30.0      # /franka_gripper/joint_states rate, (0, 1000] Hz (franka_gripper's publish_rate default)
command_timeout_s: 0.2             # hold when no command for this long (sim time), [0, 1]
fci_timing: false                  # behave like the real FCI: the two rules below, and old stamps (older than the timeout) refused; false: any client rate, any stamp
command_hold_periods: 3.0          # without fci_timing: a TORQUE command is applied this many of its client's observed command periods after its reception (at most command_timeout_s), then the arm holds, [1, 100]
command_stale_cycles: 5.0          # fci_timing only: a TORQUE command is held, not replayed, once the state it answers is one state period + (this - 1) physics steps old: 5 ms at 1 kHz, 14 ms at 100 Hz (0 = off)
command_success_rate_min: 0.5      # fci_timing only: a command arriving while fewer of the last 0.5 s of states were answered is a communication reflex (0 = off)
lift_limits_unphysical: false      # UNPHYSICAL: no torque/rate limits, no reflexes (thesis runs)
hold_stiffness_nmprad: [600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0]
hold_damping_nmsprad: [50.0, 50.0, 50.0, 40.0, 15.0, 10.0, 4.0]
start_paused: false                # start paused (use the step/resume services)
diagnostics_period_s: 1.0          # /diagnostics: rate, real-time factor, latency, rejections
robots: []                         # [] one robot at the root; or [{name: robot1, base_position: [x, y, z]}, ...]
obstacles: []                      # boxes the arm can hit: [{name: wall, position: [x, y, z], size: [sx, sy, sz]}, ...] (world frame, m); optional mass_kg (default 0: static; > 0, at most 100 kg: an object the hand can grasp) and friction (lateral friction coefficient, [0, 10], default PyBullet's 0.5)
# External force estimate (generalized-momentum observer on the measured joint torques, with
# the estimator's own copy of the model; never read back from the applied wrench)
force_sign: environment_on_robot   # or robot_on_environment (libfranka's documented sign)
observer_gain_per_s: 100.0         # K_O: the estimate's time constant is 1/K_O
observer_filter_s: 0.005           # low-pass of tau_ext_hat_filtered and the wrench
estimator_mass_error_fraction: 0.0 # model error: link masses off by this fraction (0 = ideal)
estimator_mass_error_pattern: alternating  # alternating | uniform | random
# Contact / collision flags (franka's setCollisionBehavior); the collision reflex is off
joint_contact_threshold_nm: 20.0
joint_collision_threshold_nm: 300.0
cartesian_contact_threshold_n: 20.0
cartesian_contact_threshold_nm: 20.0
cartesian_collision_threshold_n: 300.0
cartesian_collision_threshold_nm: 300.0
collision_reflex: false
# Joint-space modes, friction and sensor noise
impedance_stiffness_nmprad: [600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0]  # IMPEDANCE_MODE spring
impedance_damping_nmsprad: [50.0, 50.0, 50.0, 20.0, 20.0, 20.0, 10.0]         # IMPEDANCE_MODE damper
impedance_effort_feedforward: false  # IMPEDANCE_MODE adds the command's effort (Nm) as feed-forward; false: ignored, as on panda_simulator
speed_ratio: 0.3                   # POSITION_MODE speed, share of the joint velocity limits
friction: false                    # identified joint friction (Gaz et al. 2019); the thesis: none
torque_sensor_noise_std_nm: 0.0    # Gaussian noise on the measured joint torques (Nm)
torque_sensor_noise_seed: 0
