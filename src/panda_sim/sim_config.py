"""The simulator node's parameters and their defaults (also in config/sim.yaml and as
launch/sim.launch args; a unit test keeps the three equal)."""
from panda_sim.panda_model import NEUTRAL_Q_RAD
from panda_sim.simulated_robot import RobotParams

SIM_DEFAULTS = dict(
    robot_namespace="panda_simulator",
    gui=False,
    physics_rate_hz=1000.0,
    publish_rate_hz=1000.0,
    real_time_factor=1.0,
    max_catch_up_s=0.5,
    lockstep=False,
    lockstep_timeout_s=0.05,
    initial_joint_positions=NEUTRAL_Q_RAD.tolist(),
    ee_frame="hand",
    finger_opening_m=0.04,
    command_timeout_s=RobotParams().command_timeout_s,
    lift_limits_unphysical=False,
    hold_stiffness_nmprad=RobotParams().hold_stiffness_nmprad.tolist(),
    hold_damping_nmsprad=RobotParams().hold_damping_nmsprad.tolist(),
    start_paused=False,
    diagnostics_period_s=1.0,
    robots=[],
    force_sign="environment_on_robot",
    observer_gain_per_s=100.0,
    observer_filter_s=0.005,
    estimator_mass_error_fraction=0.0,
    estimator_mass_error_pattern="alternating",
    joint_contact_threshold_nm=20.0,
    joint_collision_threshold_nm=300.0,
    cartesian_contact_threshold_n=20.0,
    cartesian_contact_threshold_nm=20.0,
    cartesian_collision_threshold_n=300.0,
    cartesian_collision_threshold_nm=300.0,
    collision_reflex=False,
)
