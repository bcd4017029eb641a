"""The simulator node's parameters (``scripts/panda_simulator``, private ``~name``).

The one declaration: ``config/sim.yaml``, the args of ``launch/sim.launch`` and the simulator's
table in ``docs/parameters.md`` are rendered from :data:`SIMULATOR_PARAMETERS`
(``python3 tools/render_parameters.py``). Defaults that belong to a library object are taken
from it.
"""
from panda_sim.sim.command_watchdog import WatchdogParams
from panda_sim.sim.external_force_estimator import MASS_ERROR_PATTERNS
from panda_sim.model import interface_names as names
from panda_sim.model.force_sign import ENVIRONMENT_ON_ROBOT, FORCE_SIGN_NAMES
from panda_sim.model.panda_model import NEUTRAL_Q_RAD
from panda_sim.model.parameter_table import Parameter, ParameterTable
from panda_sim.sim.plants import PLANT_NAMES
from panda_sim.sim.simulated_robot import RobotParams

_ROBOT = RobotParams()
_N = len(NEUTRAL_Q_RAD)

_WORLD = "robot and world"
_PACING = "pacing"
_COMMANDS = "commands"
_ESTIMATE = ("external force estimate (a generalized-momentum observer on the measured joint "
             "torques, with the estimator's own copy of the model; never read back from the "
             "applied wrench)")
_CONTACT = "contact and collision flags (franka's setCollisionBehavior)"
_JOINT = "joint-space modes, friction and sensor noise"

SIMULATOR_PARAMETERS = ParameterTable("panda_simulator", summary=(
    "Parameters of the simulator node (scripts/panda_simulator), private to it (~name); "
    "each is an arg of launch/sim.launch."), parameters=[
    Parameter("robot_namespace", names.SIMULATOR_NAMESPACE, "",
              "topics go under <ns>/..., as panda_simulator's", section=_WORLD),
    Parameter("gui", False, "", "PyBullet GUI window (needs a display)", section=_WORLD),
    Parameter("plant", "realistic", "",
              "the simulated arm: realistic (perturbed inertials, friction, sensor noise and "
              "offsets; the model is the nominal arm: a plant that is not its model), "
              "identified (Gaz et al. inertials; the robot's model is the same arm: unit-level "
              "checks) or gazebo (panda_simulator's arm as the thesis ran it: its description's "
              "inertials, viscous joint damping, no dry friction; the model is the same arm)",
              choices=tuple(PLANT_NAMES), section=_WORLD),
    Parameter("plant_seed", 0, "", "the realistic plant's perturbation and noise seed",
              minimum=0, section=_WORLD),
    Parameter("plant_payload_kg", 0.0, "kg",
              "realistic plant: a payload at the hand the model does not know",
              minimum=0.0, section=_WORLD),
    Parameter("plant_file", "", "",
              "a drawn realistic arm as numbers (a sweep's plant file, JSON: "
              "docs/robustness.md), in place of plant, plant_seed and plant_payload_kg; "
              "empty: those", section=_WORLD),
    Parameter("physics_rate_hz", 1000.0, "Hz", "physics step rate; the Panda's FCI runs at 1 kHz",
              minimum=0.0, minimum_exclusive=True, section=_PACING),
    Parameter("publish_rate_hz", 1000.0, "Hz", "state topics rate (panda_simulator: 100 Hz)",
              minimum=0.0, minimum_exclusive=True, arg="rate", section=_PACING),
    Parameter("tf_joint_states_rate_hz", 100.0, "Hz",
              f"/{names.TF_JOINT_STATES} rate: the JointState robot_state_publisher turns into "
              f"TF for RViz (its publish_frequency); /{names.JOINT_STATES} and the state topics "
              "stay at the state rate", minimum=0.0, maximum=1000.0, minimum_exclusive=True,
              section=_PACING),
    Parameter("real_time_factor", 1.0, "", "simulated s per wall s in real-time mode",
              minimum=0.0, minimum_exclusive=True, section=_PACING),
    Parameter("max_catch_up_s", 0.5, "s", "largest backlog made up after a machine stall",
              minimum=0.0, section=_PACING),
    Parameter("lockstep", False, "", "wait for a command after each state (deterministic tests)",
              section=_PACING),
    Parameter("lockstep_timeout_s", 0.05, "s",
              "wall-clock wait for that command before stepping anyway",
              minimum=0.0, section=_PACING),
    Parameter("initial_joint_positions", NEUTRAL_Q_RAD.tolist(), "rad",
              "start pose (and reset with an empty list): panda_simulator's neutral pose "
              "(config/panda_simulator.yaml)", length=_N, section=_WORLD),
    Parameter("ee_frame", "hand", "",
              "hand (panda_hand, panda_simulator's tip) or tcp (+0.1034 m)",
              choices=("hand", "tcp"), section=_WORLD),
    Parameter("finger_opening_m", 0.04, "m",
              "each finger's distance from the hand centre at the start (the gripper then "
              "moves them: docs/gripper.md)", minimum=0.0, maximum=0.04, section=_WORLD),
    Parameter("franka_state_publish_rate_hz", 30.0, "Hz",
              "franka_ros's franka_state_controller topics (franka_states, F_ext, joint_states, "
              "joint_states_desired, the panda_EE and panda_K frames): their rate (franka_ros's "
              "publish_rate default); states of one instant, taken from the published RobotState's",
              minimum=0.0, maximum=1000.0, minimum_exclusive=True, section=_WORLD),
    Parameter("franka_controller", "none", "",
              "the ros_control controller (franka_example_controllers' name) that the controller "
              "manager reports for torque commands, run only while started: once "
              "switch_controller stopped it, torque commands are refused until it is started "
              "(none: panda_simulator's controllers only; launch/franka_sim.launch sets its "
              "controller arg)",
              choices=("none", "cartesian_impedance_example_controller"), section=_WORLD),
    Parameter("gripper_publish_rate_hz", 30.0, "Hz",
              f"/{names.GRIPPER_JOINT_STATES} rate (franka_gripper's publish_rate default)",
              minimum=0.0, maximum=1000.0, minimum_exclusive=True, section=_WORLD),
    Parameter("command_timeout_s", _ROBOT.command_timeout_s, "s",
              "hold when no command came for this long (sim time)",
              minimum=0.0, maximum=1.0, section=_COMMANDS),
    Parameter("fci_timing", _ROBOT.fci_timing, "",
              "the FCI's documented rules (frankaemika docs): the last command reused for a "
              "cycle (a published state) without a fresh one, the fci_missed_cycles_max-th "
              "missed cycle in a row a communication_constraints_violation, old stamps refused; "
              "false: panda_simulator's, any client rate, any stamp (docs/simulator.md)",
              section=_COMMANDS),
    Parameter("command_hold_periods", _ROBOT.command_hold_periods, "",
              "without fci_timing: a TORQUE command is applied this many of its client's "
              "observed command periods after its reception, or 1.5 of its late intervals "
              "where it is late again and again (at most command_timeout_s), then the arm "
              "holds", minimum=1.0, maximum=100.0, section=_COMMANDS),
    Parameter("fci_missed_cycles_max", WatchdogParams().missed_cycles_max, "",
              "fci_timing only: this missed cycle in a row stops the arm with "
              "communication_constraints_violation (libfranka.rst: '>= 20 in a row'; "
              "requirements.rst says 'more than 20')", minimum=1, section=_COMMANDS),
    Parameter("fci_rate_limiting", _ROBOT.fci_rate_limiting, "",
              "fci_timing only: the torque rate is limited to 1000 Nm/s (libfranka's "
              "limit_rate, franka_control's rate_limiting default); false: a TORQUE command "
              "faster than that is a controller_torque_discontinuity reflex",
              section=_COMMANDS),
    Parameter("lift_limits_unphysical", False, "",
              "UNPHYSICAL: no torque/rate limits, no reflexes (thesis runs)", section=_COMMANDS),
    Parameter("hold_stiffness_nmprad", _ROBOT.hold_stiffness_nmprad.tolist(), "Nm/rad",
              "hold / brake spring per joint", length=_N, minimum=0.0, section=_COMMANDS),
    Parameter("hold_damping_nmsprad", _ROBOT.hold_damping_nmsprad.tolist(), "Nm s/rad",
              "hold / brake damper per joint", length=_N, minimum=0.0, section=_COMMANDS),
    Parameter("hold_integral_gain_nmpradps", _ROBOT.hold_integral_gain_nmpradps.tolist(),
              "Nm/(rad s)",
              "integral gain Ki of the joint position loop (hold, POSITION, VELOCITY, "
              "trajectories), as a joint PID's: it removes the static error of a model that is "
              "not the plant (docs/fri.md); 0 = off; the defaults are the hold stiffness / 0.2 s "
              "on joints 1-4 and / 0.05 s on the wrist (which frees a wrist joint stuck by its "
              "static friction), and the loop is stable at every pose up to about twice these",
              length=_N, minimum=0.0, section=_COMMANDS),
    Parameter("hold_integral_limit_nm", _ROBOT.hold_integral_limit_nm.tolist(), "Nm",
              "anti-windup clamp of the integral torque per joint", length=_N, minimum=0.0,
              section=_COMMANDS),
    Parameter("hold_integral_speed_radps", _ROBOT.hold_integral_speed_radps, "rad/s",
              "a joint integrates fully while it and its reference rest, not at all from this "
              "speed of either on", minimum=0.0, minimum_exclusive=True, section=_COMMANDS),
    Parameter("hold_integral_decay_s", _ROBOT.hold_integral_decay_s, "s",
              "the integral's forgetting time constant while the joint moves that fast",
              minimum=0.0, minimum_exclusive=True, section=_COMMANDS),
    Parameter("start_paused", False, "", "start paused (use the step/resume services)",
              section=_PACING),
    Parameter("diagnostics_period_s", 1.0, "s",
              f"{names.DIAGNOSTICS} period: rate, real-time factor, latency, rejections",
              minimum=0.0, section=_PACING),
    Parameter("robots", [], "",
              "[] one robot at the root; or [{name: robot1, base_position: [x, y, z]}, ...] "
              "(launch/two_robots.launch)", section=_WORLD),
    Parameter("obstacles", [], "m",
              "boxes the arm can hit: [{name: wall, position: [x, y, z], "
              "size: [sx, sy, sz], orientation_xyzw: [0, 0, 0, 1]}, ...] (world frame; "
              f"panda_sim.sim.obstacles, shown on {names.OBSTACLES}); optional mass_kg "
              "(default 0: static; > 0, at most 100 kg: an object the hand can grasp) and "
              "friction (lateral friction coefficient, [0, 10], default PyBullet's 0.5)",
              section=_WORLD),
    Parameter("force_sign", ENVIRONMENT_ON_ROBOT, "",
              "sign of the estimated wrench: the force the environment applies to the robot "
              "(panda_simulator's, as in the thesis), or robot_on_environment (libfranka's "
              "documented sign)", choices=FORCE_SIGN_NAMES, section=_ESTIMATE),
    Parameter("observer_gain_per_s", 100.0, "1/s",
              "observer gain K_O: the estimate's time constant is 1/K_O",
              minimum=0.0, minimum_exclusive=True, section=_ESTIMATE),
    Parameter("observer_filter_s", 0.005, "s",
              "low-pass of tau_ext_hat_filtered and of the wrench", minimum=0.0,
              section=_ESTIMATE),
    Parameter("estimator_mass_error_fraction", 0.0, "",
              "model error: the estimator's link masses off by this fraction (0 = ideal; 0.1 "
              "gives the real Panda's 1.4-1.7 N at rest)", minimum=-1.0, maximum=1.0,
              minimum_exclusive=True, maximum_exclusive=True, section=_ESTIMATE),
    Parameter("estimator_mass_error_pattern", "alternating", "",
              "alternating (+, -, + ... per link), uniform or random",
              choices=tuple(MASS_ERROR_PATTERNS), section=_ESTIMATE),
    Parameter("joint_contact_threshold_nm", 20.0, "Nm", "contact flag on abs(tau_ext)",
              minimum=0.0, minimum_exclusive=True, section=_CONTACT),
    Parameter("joint_collision_threshold_nm", 300.0, "Nm",
              "collision flag on abs(tau_ext); not below the contact threshold",
              minimum=0.0, minimum_exclusive=True, section=_CONTACT),
    Parameter("cartesian_contact_threshold_n", 20.0, "N",
              "contact flag on the estimated force", minimum=0.0, minimum_exclusive=True,
              section=_CONTACT),
    Parameter("cartesian_contact_threshold_nm", 20.0, "Nm",
              "contact flag on the estimated torque", minimum=0.0, minimum_exclusive=True,
              section=_CONTACT),
    Parameter("cartesian_collision_threshold_n", 300.0, "N",
              "collision flag on the estimated force (above the compliance feature's 200 N "
              "security threshold)", minimum=0.0, minimum_exclusive=True, section=_CONTACT),
    Parameter("cartesian_collision_threshold_nm", 300.0, "Nm",
              "collision flag on the estimated torque", minimum=0.0, minimum_exclusive=True,
              section=_CONTACT),
    Parameter("collision_reflex", False, "",
              "a collision flag starts a reflex (franka's default is on at 20 N, which would "
              "stop every intended push)", section=_CONTACT),
    Parameter("impedance_stiffness_nmprad", _ROBOT.impedance_stiffness_nmprad.tolist(),
              "Nm/rad", "IMPEDANCE_MODE spring per joint (franka_ros joint impedance example)",
              length=_N, minimum=0.0, section=_JOINT),
    Parameter("impedance_damping_nmsprad", _ROBOT.impedance_damping_nmsprad.tolist(),
              "Nm s/rad", "IMPEDANCE_MODE damper per joint", length=_N, minimum=0.0,
              section=_JOINT),
    Parameter("impedance_effort_feedforward", _ROBOT.impedance_effort_feedforward, "",
              "IMPEDANCE_MODE adds the command's effort as a feed-forward torque; false: the "
              "effort is ignored, as on panda_simulator", section=_JOINT),
    Parameter("speed_ratio", _ROBOT.speed_ratio, "",
              "POSITION_MODE speed, share of the joint velocity limits (also the "
              f"{names.SET_SPEED_RATIO} topic)", minimum=0.0, maximum=1.0, section=_JOINT),
    Parameter("friction", False, "",
              "the identified joint friction of Gaz et al. 2019 (the thesis: none)",
              section=_JOINT),
    Parameter("torque_sensor_noise_std_nm", 0.0, "Nm",
              "Gaussian noise on the measured joint torques (0.02-0.05 is plausible); 0: the "
              "plant's own", minimum=0.0, section=_JOINT),
    Parameter("torque_sensor_noise_seed", 0, "", "seed of that noise (+1 per further robot)",
              minimum=0, section=_JOINT),
])

#: name -> default of every simulator parameter.
SIM_DEFAULTS = SIMULATOR_PARAMETERS.defaults()

__all__ = ["SIMULATOR_PARAMETERS", "SIM_DEFAULTS"]
