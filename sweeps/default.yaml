# The committed robustness sweep (make sweep; docs/robustness.md): both profiles on the circle
# and the 5 N stiffness test, the force estimate, on arms drawn around the realistic plant.
# Each distribution is uniform: a number b draws from [-b, b] per link or joint, [lo, hi] once
# per arm (docs/sweep.md).
arms: 100
root_seed: 2026
experiments: [path, stiffness, force_detection]
controllers: [tuned, thesis]
distributions:
  mass_fraction: 0.05
  com_offset_m: 0.005
  inertia_fraction: 0.2
  torque_bias_nm: 0.15
  friction_scale: [0.7, 1.3]
  static_friction_scale: [0.5, 1.5]
  torque_noise_std_nm: [0.02, 0.05]
  velocity_noise_std_radps: [0.0005, 0.002]
  payload_kg: [0.0, 0.3]
  command_latency_states: [0, 1]
targets:
  path.tracking_rms_mm: {max: 2.0}
  stiffness.deviation_max_mm: {max: 2.0}
  force_detection.ratio_pct: {min: 95.0, max: 105.0}
