"""The simulated Panda's controller box: what the real robot does between FCI and the motors.

Per 1 ms step, :class:`SimulatedRobot` decides the joint torques from the last command, the
command timeout, the hold, the user stop and the reflexes, then shapes them as the drives would.

Control modes (the JointCommand modes; laws in :mod:`panda_sim.sim.joint_controller`)
    * TORQUE_MODE: the effort is added to the robot's own gravity compensation (as on the real
      Panda: a client sending tau = J^T F with F = 0 holds still).
    * POSITION_MODE: an internal joint reference moves to the commanded position at no more
      than ``speed_ratio`` times the Panda's joint velocity limits (times
      :data:`REFERENCE_SPEED_MARGIN`) and at its acceleration limits, and stops on it without
      overshoot; a low-pass (``reference_smoothing_s``) bounds its jerk. The arm tracks it with
      the model's inverse dynamics (``M ddq_d + c + g``) plus the hold spring-damper
      (``hold_stiffness_nmprad``, ``hold_damping_nmsprad``), so it follows it exactly unless
      pushed. Targets are within the limits (:func:`~panda_sim.sim.joint_command.parse_joint_command`
      rejects others).
    * VELOCITY_MODE: the same, with the reference's velocity going to the commanded velocity
      (clipped to the velocity limits) at the acceleration limits. Driving into a position
      limit is a reflex, as in TORQUE_MODE.
    * IMPEDANCE_MODE: a joint spring-damper ``K (q_d - q) + D (dq_d - dq)``
      (``impedance_stiffness_nmprad``, ``impedance_damping_nmsprad``) on top of gravity and
      Coriolis compensation. The command's ``effort`` is ignored, as panda_simulator and
      franka_ros's joint impedance controller ignore it (a client reusing one message after a
      torque command still carries the old effort), unless ``impedance_effort_feedforward``
      adds it as a feed-forward torque. The reference is
      the commanded position and velocity plus an offset that starts at (arm state - command)
      when the mode is entered and goes to zero like a POSITION_MODE move (``speed_ratio``,
      acceleration limits, smoothing, its acceleration fed forward through the model); once
      it has, ``q_d, dq_d`` are the command and the law is the plain spring-damper. With
      ``speed_ratio`` 0 the offset stays. Under a constant
      external torque ``tau`` a joint settles at ``tau / K`` from the command. Within the mode
      a command that jumps makes the spring jump (the torque-rate limit still applies), as an
      impedance controller does: stream continuous commands.

    Bumpless: a mode's reference starts at the measured joint state (zero spring force, zero
    reference acceleration) whenever that mode is entered, from another mode or from the hold;
    a new command in the same mode carries on from the running reference. Together with the
    drive's torque-rate limit, switching modes does not jerk the arm.

Trajectories
    :meth:`SimulatedRobot.set_trajectory` follows a
    :class:`~panda_sim.sim.joint_trajectory.TrajectoryExecution` (a FollowJointTrajectory goal): its
    reference is sampled every step and tracked like a POSITION_MODE reference (``M ddq_d + c +
    g`` plus the hold spring-damper), reported as POSITION_MODE; its last point is held until
    the next command, trajectory, :meth:`~SimulatedRobot.hold_here`, reflex or user stop, each
    of which ends it. A failed trajectory (path or goal tolerance) holds the arm where it is.

Hold
    Before the first command and whenever commands stop for ``command_timeout_s`` (counted in
    simulated time from when a command was received), the arm holds the pose where the hold
    began with the hold spring-damper.

Integral action
    The joint position loop (the hold, POSITION and VELOCITY tracking, trajectories: one loop
    with the hold gains, as panda_simulator's position controller serves both its hold and its
    trajectories) adds an integral term, as a joint PID's
    (:class:`~panda_sim.sim.joint_controller.JointIntegrator`; ``hold_integral_gain_nmpradps``,
    ``hold_integral_limit_nm``, ``hold_integral_speed_radps``, ``hold_integral_decay_s``):
    without it a model that is not the plant leaves about a milliradian of static error. It
    integrates while reference and joint rest and forgets while they move, is clamped, does not grow
    on a saturated drive, and holds still on a joint whose spring torque exceeds the clamp (a
    push, not a model error). Passing between the hold, POSITION, VELOCITY and a trajectory
    keeps it (bumpless); it restarts at zero whenever that loop does not run for a step
    (TORQUE_MODE, IMPEDANCE_MODE, a reflex or user-stop brake, which is the plain
    spring-damper), on error recovery and on :meth:`SimulatedRobot.reset`. On a plant that is
    not its model a trajectory to a pose ends within 1e-3 rad of it (``test_position_integral``).

Stale torques
    A TORQUE_MODE effort is a torque computed from one state (its damping from that state's
    velocity); replayed for much longer than its client takes to send the next one it is not
    what the client would send now, and on a light joint (joint 7: 0.0067 kg m^2 with the
    thesis's D_ori = 1 Nm s/rad) a few tens of ms of it are a velocity reflex. Once a TORQUE
    command is stale, the arm holds where it is with the hold spring-damper instead
    (``status.command_stale``, counted in ``stale_holds``/``stale_steps``) until the next
    command, which resumes. robot_mode stays MOVE through a stale hold: the client's stream
    still runs (its torque controller is still the running one), and a late command is told
    from a client that stopped by the command timeout, after which the arm is IDLE. When a
    command is stale depends on ``fci_timing``:

    * off (the default; any client rate): counted in simulated time from the state it answers
      when its stamp echoes a published state's (``set_command``'s ``state_time_s``: a torque
      computed from an old state is not applied as if fresh), else from its reception (stamp
      0, ``rospy.Time.now()``, any other stamp: no stamp is refused), a command is applied for
      ``command_hold_periods`` of its stream's own command periods, or 1.5 of its late
      intervals where it is seen to be late again and again
      (:mod:`panda_sim.sim.command_timing`), at most ``command_timeout_s``; while no period is
      known yet, until the timeout. A 100 Hz client's torque holds about 30 ms, a 1 kHz
      client's about 3 ms.
    * on (the FCI's documented rules): never; the last command is reused for every cycle
      without a fresh one, and the command watchdog
      (:mod:`panda_sim.sim.command_watchdog`) stops a stream that misses too many cycles in a
      row. ``fci_rate_limiting`` False: a TORQUE command whose effort changes faster than the
      drives' 1000 Nm/s from the last commanded torque (over one step) is refused with a
      ``controller_torque_discontinuity`` reflex; True (libfranka's default) or without
      ``fci_timing``: it is taken and the drive's rate limit clips it.

    The timeout is unchanged. The other modes are tracked by the robot's own joint controller
    on every step, as the real robot extrapolates a motion generator's missing packets, so
    their commands do not go stale.

Robot modes (``status.robot_mode``) and their transitions
    * IDLE -> MOVE: a fresh command arrives. MOVE -> IDLE: commands time out (hold).
    * IDLE/MOVE -> REFLEX: a joint crosses a position or velocity limit (:meth:`check_limits`):
      braked and held where it is, errors set, commands dropped and ignored.
    * REFLEX -> IDLE: :meth:`clear_reflex` (error recovery); errors move to
      ``last_motion_errors``; the arm holds its current pose, pulled back inside the limits by
      at most its overshoot, and may move away from a limit it crossed.
    * any -> USER_STOPPED: ``set_user_stop(True)``: braked and held where it is, the command
      dropped, new commands ignored, :meth:`clear_reflex` refused. A limit crossing while
      braking records its errors but the mode stays USER_STOPPED.
    * USER_STOPPED -> IDLE: ``set_user_stop(False)``: holding the current pose, with no command
      (nothing from before the stop resumes); to REFLEX instead if errors are pending.
      :meth:`clear_reflex` then succeeds too (as franka_ros clients call error recovery after
      a user stop), until the next command is taken.
    * :meth:`reset` teleports and holds; it clears errors but not an active user stop.

Drives and sensors
    The motor torque (gravity share included) is clipped to the Panda's limits and its rate to
    1000 Nm/s. The link receives the motor torque minus the drives' friction
    (:class:`~panda_sim.sim.joint_friction.DriveFriction`, at the plant's true joint velocities):
    with ``friction=True`` the identified sliding friction
    (:func:`~panda_sim.model.panda_model.friction_torque_nm`, which has the sign of the
    velocity), with ``static_friction`` the stick-slip friction that holds a joint at rest up to
    its breakaway torque; that link torque is what PyBullet gets (``status.tau_applied_nm``). The
    link-side joint torque sensor reads it plus Gaussian noise of
    ``torque_sensor_noise_std_nm`` (``status.tau_measured_nm``); the controllers never read the
    sensor, so noise does not change the motion.

``lift_limits_unphysical=True`` switches off the torque clip, the rate limit and the reflexes:
this is not a Panda any more; it exists only to reproduce the thesis, which ran without them.

Model and plant
    Every model quantity the box computes with (gravity, M, C dq for the inverse dynamics)
    comes from its own model, a :class:`~panda_sim.model.dynamics.PandaDynamics`, evaluated
    once per step at the measured state (:meth:`SimulatedRobot.compute_torques` takes those
    :class:`~panda_sim.model.dynamics.DynamicsTerms`); the arm itself (the plant) is only read
    and driven. Model and plant are the same arm or not, as the simulator is configured.

No ROS here; the physics backend is any object with the :class:`~panda_sim.sim.pybullet_arm.PyBulletArm`
methods used below (``reset``, ``joint_state``, ``apply_joint_torques``).
"""
from dataclasses import dataclass, field, replace
from typing import Optional

import numpy as np

from panda_sim.sim.command_timing import CommandPeriodEstimator, torque_hold_s
from panda_sim.model.dynamics import PandaDynamics
from panda_sim.sim.joint_command import (IMPEDANCE_MODE, MODE_NAMES, POSITION_MODE, REQUIRED_FIELDS,
                                     TORQUE_MODE, VELOCITY_MODE, ParsedCommand)
from panda_sim.sim.joint_controller import (JointIntegrator, SmoothedJointReference,
                                           acceleration_towards_position,
                                           acceleration_towards_velocity,
                                           reference_tracking_torque_nm, spring_damper_torque_nm)
from panda_sim.model import robot_modes
from panda_sim.model.panda_model import N_JOINTS, PANDA_LIMITS
from panda_sim.sim.joint_friction import DriveFriction, StaticFrictionParams
from panda_sim.model.torque_shaping import shape_torque


#: Error flags this simulator sets (names of franka_msgs/Errors fields).
ERROR_JOINT_POSITION = "joint_position_limits_violation"
ERROR_JOINT_VELOCITY = "joint_velocity_violation"
ERROR_JOINT_REFLEX = "joint_reflex"
ERROR_TORQUE_DISCONTINUITY = "controller_torque_discontinuity"

#: POSITION and IMPEDANCE targets on a joint limit are approached to this distance inside it,
#: so that rounding does not fire the reflex (rad).
TARGET_LIMIT_MARGIN_RAD = 1e-5
#: References move at most this fraction of the joint velocity limits, so that tracking
#: errors do not trip the velocity reflex at speed_ratio 1 or a commanded velocity at the limit.
REFERENCE_SPEED_MARGIN = 0.98
#: After a position-limit reflex, error recovery holds the arm this far inside the limit (rad).
RECOVERY_LIMIT_MARGIN_RAD = 2e-3


def _default_hold_stiffness():
    # franka_ros joint_impedance_example_controller's stiffness (Nm/rad)
    return np.array([600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0])


def _default_hold_damping():
    # well damped for the Panda's joint inertias at the usual poses (Nm s/rad)
    return np.array([50.0, 50.0, 50.0, 40.0, 15.0, 10.0, 4.0])


def _default_hold_integral_gain():
    # an integral time K / Ki of 0.2 s on joints 1-4 and 0.05 s on the wrist (5-7): the static
    # error of a model mismatch decays in about a second, and a wrist joint stuck by its static
    # friction (joint 7: a 1.1 Nm breakaway against a 50 Nm/rad spring) is freed within a few
    # hundred ms; stable at every pose up to about twice these (test_joint_controller)
    k = _default_hold_stiffness()
    return k / np.array([0.2, 0.2, 0.2, 0.2, 0.05, 0.05, 0.05])


def _default_hold_integral_limit():
    # about a seventh of the drives' torque limits (87 Nm, 12 Nm): several times the gravity
    # error of a few per cent of mass and a centimetre of centre of mass (Nm)
    return np.array([12.0, 12.0, 12.0, 12.0, 2.0, 2.0, 2.0])


def _default_impedance_stiffness():
    # franka_ros joint_impedance_example_controller k_gains (Nm/rad)
    return np.array([600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0])


def _default_impedance_damping():
    # franka_ros joint_impedance_example_controller d_gains (Nm s/rad)
    return np.array([50.0, 50.0, 50.0, 20.0, 20.0, 20.0, 10.0])


def _gains(name, value):
    a = np.array(value, dtype=float).ravel()
    if a.shape != (N_JOINTS,) or not np.all(np.isfinite(a)) or np.any(a < 0):
        raise ValueError(f"{name} must be {N_JOINTS} finite values >= 0, got {value!r}")
    return a


def _integral_band_rad(params):
    """Errors beyond which the position loop does not integrate: where the hold spring's
    torque exceeds the integral's clamp (rad; no band where the stiffness is 0)."""
    k = params.hold_stiffness_nmprad
    return np.divide(params.hold_integral_limit_nm, k, out=np.full(N_JOINTS, np.inf),
                     where=k > 0.0)


@dataclass
class RobotParams:
    """Behaviour of the simulated controller box. Defaults are the real Panda's.

    Attributes
    ----------
    command_timeout_s : float
        Without a command for this long the arm holds (s, [0, 1]). Default 0.2.
    hold_stiffness_nmprad, hold_damping_nmsprad : ndarray
        The internal joint controller: the hold, the brake, and the feedback of POSITION and
        VELOCITY tracking. Defaults [600, 600, 600, 600, 250, 150, 50] Nm/rad and
        [50, 50, 50, 40, 15, 10, 4] Nm s/rad.
    hold_integral_gain_nmpradps : ndarray
        Integral gain of that joint controller (Nm per rad s, >= 0; 0 switches it off on a
        joint); see *Integral action*. Default: the hold stiffness / 0.2 s on joints 1-4 and
        / 0.05 s on the wrist, [3000, 3000, 3000, 3000, 5000, 3000, 1000].
    hold_integral_limit_nm : ndarray
        Anti-windup clamp of its integral torque (Nm, >= 0). Default [12, 12, 12, 12, 2, 2, 2].
    hold_integral_speed_radps : float
        A joint integrates fully while it and its reference rest, less as the faster of them
        moves faster, not at all from this speed on (rad/s, > 0). Default 0.05.
    hold_integral_decay_s : float
        Time constant with which a joint moving at that speed or faster (or whose reference
        does) forgets its integral (s, > 0). Default 0.2.
    impedance_stiffness_nmprad, impedance_damping_nmsprad : ndarray
        IMPEDANCE_MODE's spring-damper. Defaults: franka_ros
        joint_impedance_example_controller's k_gains [600, 600, 600, 600, 250, 150, 50] Nm/rad
        and d_gains [50, 50, 50, 20, 20, 20, 10] Nm s/rad (stable at 1 kHz at every pose with
        the implicit damper of :func:`~panda_sim.sim.joint_controller.spring_damper_torque_nm`).
    impedance_effort_feedforward : bool
        IMPEDANCE_MODE adds the command's ``effort`` as a feed-forward torque. Default False:
        the effort is ignored (panda_simulator's behaviour).
    speed_ratio : float
        POSITION_MODE speed as a fraction of the joint velocity limits, [0, 1]. Default 0.3
        (panda_simulator's).
    friction : bool
        Apply the identified joint friction to the links. Default False (the thesis assumes
        none).
    static_friction : StaticFrictionParams, optional
        The drives' static friction at rest (read when the :class:`SimulatedRobot` is built).
        Default None: none.
    torque_sensor_noise_std_nm : float
        Standard deviation of the joint torque sensor's Gaussian noise (Nm, >= 0). Default 0.
    torque_sensor_bias_nm : ndarray
        The torque sensors' per-joint offsets (Nm), added to what they read. Default zeros.
    torque_sensor_noise_seed : int
        Seed of that noise; the generator restarts from it at each :meth:`SimulatedRobot.reset`.
        Default 0.
    reference_smoothing_s : float
        Time constant of the low-pass on the POSITION and VELOCITY references
        (:class:`~panda_sim.sim.joint_controller.SmoothedJointReference`), which bounds their
        jerk so that the feed-forward stays within the torque-rate limit (s, >= 0; read when
        the :class:`SimulatedRobot` is built). Default 0.05.
    lift_limits_unphysical : bool
        No torque clip, no torque-rate limit, no reflexes (to reproduce the thesis only).
    fci_timing : bool
        The FCI's documented rules: a TORQUE command is reused until the next one (the
        command watchdog stops a stream that misses too many cycles). Default False: it goes
        stale a few of its client's command periods after its reception (see *Stale torques*).
    command_hold_periods : float
        Without ``fci_timing``: a TORQUE command is applied for this many of its stream's
        command periods (ratio, [1, 100]). Default 3.0.
    fci_rate_limiting : bool
        With ``fci_timing``: False refuses a TORQUE command whose torque rate exceeds 1000 Nm/s
        with a ``controller_torque_discontinuity`` reflex. Default True (libfranka's and
        franka_control's default: the rate is limited, here by the drive).
    """

    command_timeout_s: float = 0.2
    hold_stiffness_nmprad: np.ndarray = field(default_factory=_default_hold_stiffness)
    hold_damping_nmsprad: np.ndarray = field(default_factory=_default_hold_damping)
    hold_integral_gain_nmpradps: np.ndarray = field(default_factory=_default_hold_integral_gain)
    hold_integral_limit_nm: np.ndarray = field(default_factory=_default_hold_integral_limit)
    hold_integral_speed_radps: float = 0.05
    hold_integral_decay_s: float = 0.2
    lift_limits_unphysical: bool = False
    impedance_stiffness_nmprad: np.ndarray = field(default_factory=_default_impedance_stiffness)
    impedance_damping_nmsprad: np.ndarray = field(default_factory=_default_impedance_damping)
    impedance_effort_feedforward: bool = False
    speed_ratio: float = 0.3
    friction: bool = False
    static_friction: Optional[StaticFrictionParams] = None
    torque_sensor_noise_std_nm: float = 0.0
    torque_sensor_bias_nm: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS))
    torque_sensor_noise_seed: int = 0
    reference_smoothing_s: float = 0.05
    fci_timing: bool = False
    command_hold_periods: float = 3.0
    fci_rate_limiting: bool = True

    def __post_init__(self):
        for name in ("hold_stiffness_nmprad", "hold_damping_nmsprad",
                     "hold_integral_gain_nmpradps", "hold_integral_limit_nm",
                     "impedance_stiffness_nmprad", "impedance_damping_nmsprad"):
            setattr(self, name, _gains(name, getattr(self, name)))
        if not 0.0 <= self.command_timeout_s <= 1.0:
            raise ValueError("command_timeout_s must be in [0, 1] s, got "
                             f"{self.command_timeout_s!r}")
        if not 0.0 <= self.speed_ratio <= 1.0:
            raise ValueError(f"speed_ratio must be in [0, 1], got {self.speed_ratio!r}")
        if not (np.isfinite(self.command_hold_periods)
                and 1.0 <= self.command_hold_periods <= 100.0):
            raise ValueError("command_hold_periods must be in [1, 100], got "
                             f"{self.command_hold_periods!r}")
        for name in ("hold_integral_speed_radps", "hold_integral_decay_s"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be finite and > 0, got {value!r}")
        if not (np.isfinite(self.reference_smoothing_s) and self.reference_smoothing_s >= 0.0):
            raise ValueError("reference_smoothing_s must be finite and >= 0, got "
                             f"{self.reference_smoothing_s!r}")
        bias = np.array(self.torque_sensor_bias_nm, dtype=float).ravel()
        if bias.shape != (N_JOINTS,) or not np.all(np.isfinite(bias)):
            raise ValueError(f"torque_sensor_bias_nm must be {N_JOINTS} finite values, got "
                             f"{self.torque_sensor_bias_nm!r}")
        self.torque_sensor_bias_nm = bias
        if not (np.isfinite(self.torque_sensor_noise_std_nm)
                and self.torque_sensor_noise_std_nm >= 0.0):
            raise ValueError("torque_sensor_noise_std_nm must be finite and >= 0, got "
                             f"{self.torque_sensor_noise_std_nm!r}")


@dataclass
class RobotStatus:
    """What the robot reports besides its joint state.

    ``tau_motor_nm`` is the drive's output after the torque clip and rate limit;
    ``tau_applied_nm`` the true torque into the link (motor minus friction; what PyBullet
    gets); ``tau_measured_nm`` what the link-side torque sensor reads (applied plus noise);
    ``dtau_nmps`` the rate of ``tau_applied_nm``. ``tau_commanded_nm`` is libfranka's
    tau_J_d: the user's effort in TORQUE_MODE, the controller's output minus gravity in the
    other modes, zero while holding. ``q_d_rad, dq_d_radps`` are the reference being tracked
    (the measured state in TORQUE_MODE). ``control_mode`` is the JointCommand mode being
    executed, 0 while holding. ``command_stale`` is True while a stale TORQUE_MODE command is
    held instead of replayed; ``stale_holds`` counts those episodes, ``stale_steps`` their steps.

    ``q_ee_d_rad`` are the joint positions whose end-effector pose is the desired one
    (RobotState's ``O_T_EE_d``, the last desired pose of the motion generation): the commanded
    position in POSITION_MODE and IMPEDANCE_MODE (where the command takes the arm, clipped into
    the limits as the target is), the reference being tracked otherwise (``q_d_rad`` of a
    trajectory, of VELOCITY_MODE's integrated velocity, of the hold and of a brake), and None
    in TORQUE_MODE, where no motion is generated and the desired pose is the measured one (as
    ``q_d_rad`` is the measured position there).
    """

    robot_mode: int = robot_modes.IDLE
    errors: set = field(default_factory=set)
    last_motion_errors: set = field(default_factory=set)
    tau_applied_nm: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS))
    tau_measured_nm: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS))
    tau_motor_nm: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS))
    tau_commanded_nm: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS))
    dtau_nmps: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS))
    gravity_nm: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS))
    q_d_rad: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS))
    dq_d_radps: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS))
    q_ee_d_rad: Optional[np.ndarray] = None
    torque_saturated: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS, bool))
    commanding: bool = False
    control_mode: int = 0
    command_stale: bool = False
    stale_holds: int = 0
    stale_steps: int = 0


def _within(values, lows, highs):
    """Every value in its ``[low, high]`` (False for a NaN): the usual outcome of the limit
    check, on lists (a 1 kHz path; the numpy check runs only when this is False)."""
    return all(map(_in_interval, values, lows, highs))


def _in_interval(value, low, high):
    return low <= value <= high


class SimulatedRobot:
    """Command handling, joint controllers, hold, user stop, reflexes and drives around an arm.

    Parameters
    ----------
    arm : PyBulletArm-like
        The physics backend.
    dt_s : float
        Control and physics step (s).
    params : RobotParams, optional
        Behaviour; defaults are the real Panda's. Kept by reference (the setters change it).
    limits : JointLimits
        The arm's limits.
    model : PandaDynamics, optional
        The robot's model of the arm (default: the identified Panda).
    """

    def __init__(self, arm, dt_s, params=None, limits=PANDA_LIMITS, model=None):
        self.arm = arm
        self.model = model or PandaDynamics()
        self.dt_s = float(dt_s)
        self.params = params or RobotParams()
        self.limits = limits
        self.status = RobotStatus()
        self._command = None
        self._command_received_s = -np.inf
        self._command_state_s = -np.inf
        self._period = CommandPeriodEstimator(min_period_s=self.dt_s)
        self._hold_q = None
        self._tracking_ref = SmoothedJointReference(self.params.reference_smoothing_s, self.dt_s)
        self._integral = JointIntegrator(self.params.hold_integral_gain_nmpradps,
                                         self.params.hold_integral_limit_nm,
                                         self.params.hold_integral_speed_radps,
                                         self.params.hold_integral_decay_s,
                                         band_rad=_integral_band_rad(self.params))
        self._integral_used = False        # the position loop's integral ran this step
        self._impedance_offset = SmoothedJointReference(self.params.reference_smoothing_s,
                                                        self.dt_s)
        self._control_mode = None          # the mode whose reference is running; None: hold
        self._trajectory = None            # a TrajectoryExecution being followed
        self._trajectory_since_s = -np.inf
        self._user_stop = False
        self._recovery_allowed = False     # clear_reflex after a user-stop release
        self._position_check_off = np.zeros(N_JOINTS, bool)  # outside after recovery
        self._tau_motor = np.zeros(N_JOINTS)
        self._friction = DriveFriction(self.params.friction, self.params.static_friction,
                                       self.dt_s)
        self._zeros = np.zeros(N_JOINTS)
        self._noise = np.zeros(N_JOINTS)
        self._rng = np.random.default_rng(self.params.torque_sensor_noise_seed)
        self._target_lo = limits.q_min_rad + TARGET_LIMIT_MARGIN_RAD
        self._target_hi = limits.q_max_rad - TARGET_LIMIT_MARGIN_RAD
        self._dq_ref_max = REFERENCE_SPEED_MARGIN * limits.dq_max_radps
        self.reset(arm.joint_state()[0])

    # -- inputs --------------------------------------------------------------------------
    def reset(self, q_rad):
        """Teleport to ``q_rad`` at rest, drop the command, clear reflexes, hold there.

        An active user stop stays active (the button is still pressed). The torque-sensor
        noise restarts from its seed.
        """
        q = np.array(q_rad, dtype=float)
        self.arm.reset(q)
        self._command = None
        self._command_received_s = -np.inf
        self._command_state_s = -np.inf
        self._hold_q = q.copy()
        self._control_mode = None
        self._integral.reset()
        self._friction.reset()
        self._end_trajectory("the arm was reset")
        self._recovery_allowed = False
        self._position_check_off[:] = False
        self._rng = np.random.default_rng(self.params.torque_sensor_noise_seed)
        g = self.model.gravity_nm(q)
        self._tau_motor = g.copy()
        mode = robot_modes.USER_STOPPED if self._user_stop else robot_modes.IDLE
        old = getattr(self, "status", None)
        self.status = RobotStatus(robot_mode=mode, tau_applied_nm=g.copy(),
                                  tau_measured_nm=g.copy(), tau_motor_nm=g.copy(),
                                  gravity_nm=g, q_d_rad=q.copy(), q_ee_d_rad=q.copy())
        if old is not None:  # the stale-hold counters are totals of the run
            self.status.stale_holds, self.status.stale_steps = old.stale_holds, old.stale_steps

    def set_command(self, command: ParsedCommand, now_s, state_time_s=None):
        """Take a validated command, received at simulated time ``now_s``, answering the state
        of simulated time ``state_time_s`` (None: ``now_s``; without ``fci_timing`` a TORQUE_MODE
        command's age counts from it when it is given, see *Stale torques*).

        Returns False (and drops it) while the user stop is active, and for a torque
        discontinuity (``fci_timing`` without ``fci_rate_limiting``: a reflex), else True. Raises
        ValueError for a command missing an array its mode needs (a caller's bug: use
        :func:`~panda_sim.sim.joint_command.parse_joint_command`).
        """
        needed = REQUIRED_FIELDS.get(command.mode)
        if needed is None or any(getattr(command, f) is None for f in needed):
            raise ValueError(f"command of mode {command.mode!r} lacks "
                             f"{needed or 'a known mode'}; parse it with parse_joint_command")
        if self._user_stop:
            return False
        p = self.params
        if p.fci_timing and not p.fci_rate_limiting and command.mode == TORQUE_MODE:
            rate = np.abs(command.effort - self.status.tau_commanded_nm) / self.dt_s
            if np.any(rate > self.limits.dtau_max_nmps) and \
                    self.trigger_reflex({ERROR_TORQUE_DISCONTINUITY}):
                return False
        self._end_trajectory("a JointCommand took over the arm")
        if not self.command_is_fresh(now_s):  # timed out or dropped: a new stream
            self._period.new_stream()
        self._period.command_received(now_s)
        self._command = command
        self._command_received_s = float(now_s)
        self._command_state_s = float(now_s) if state_time_s is None else \
            min(float(state_time_s), float(now_s))
        return True

    def set_position_loop_stiffness(self, stiffness_nmprad):
        """The joint position loop's stiffness (the hold, POSITION, VELOCITY, trajectories;
        franka's set_joint_impedance) from now on; ValueError (nothing changed) unless 7
        finite values >= 0."""
        k = _gains("joint_stiffness", stiffness_nmprad)
        self.params = replace(self.params, hold_stiffness_nmprad=k)
        self._integral.band_rad = np.broadcast_to(_integral_band_rad(self.params),
                                                  (N_JOINTS,)).copy()

    def set_command_timeout(self, timeout_s):
        """Set the command timeout, clamped to [0, 1] s; ValueError if not finite."""
        timeout_s = float(timeout_s)
        if not np.isfinite(timeout_s):
            raise ValueError(f"command timeout must be finite, got {timeout_s}")
        self.params.command_timeout_s = float(np.clip(timeout_s, 0.0, 1.0))

    @property
    def speed_ratio(self):
        """POSITION_MODE speed as a fraction of the joint velocity limits."""
        return self.params.speed_ratio

    def set_speed_ratio(self, ratio):
        """Set the POSITION_MODE speed ratio, clamped to [0, 1]; returns the ratio now in effect.

        Raises ValueError (and keeps the old ratio) for NaN, inf or a non-number. Lowering it
        mid-motion slows the reference down at the acceleration limits; 0 stops it.
        """
        try:
            r = float(ratio)
        except (TypeError, ValueError):
            raise ValueError(f"speed ratio must be a number, got {ratio!r}") from None
        if not np.isfinite(r):
            raise ValueError(f"speed ratio must be finite, got {r}; keeping "
                             f"{self.params.speed_ratio}")
        self.params.speed_ratio = float(np.clip(r, 0.0, 1.0))
        return self.params.speed_ratio

    def set_user_stop(self, active: bool):
        """Press (True) or release (False) the user stop; returns whether the state changed.

        Pressed: the arm is braked and held where it is, robot_mode USER_STOPPED, the command
        is dropped and new ones are ignored. Released: IDLE (REFLEX if errors are pending),
        holding the current pose, no command.
        """
        active = bool(active)
        if active == self._user_stop:
            return False
        self._user_stop = active
        self._drop_command_and_hold()
        st = self.status
        if active:
            st.robot_mode = robot_modes.USER_STOPPED
            self._recovery_allowed = False
        else:
            st.robot_mode = robot_modes.REFLEX if st.errors else robot_modes.IDLE
            self._recovery_allowed = not st.errors
        return True

    @property
    def user_stopped(self):
        return self._user_stop

    def clear_reflex(self):
        """Error recovery: from REFLEX (or IDLE just after a user-stop release) to IDLE.

        Holds the current pose (pulled back inside the position limits if a joint overshot
        them; until it is back inside, that joint's position check is off so it can leave the
        limit), drops the command, moves the errors to ``last_motion_errors``. Returns False
        and does nothing while the user stop is active or when there is nothing to recover.
        """
        st = self.status
        if self._user_stop:
            return False
        if st.robot_mode != robot_modes.REFLEX and not self._recovery_allowed:
            return False
        if st.errors:
            st.last_motion_errors = set(st.errors)
        st.errors = set()
        st.robot_mode = robot_modes.IDLE
        self._recovery_allowed = False
        self._drop_command_and_hold()
        self._integral.reset()
        q = self._hold_q
        lo, hi = self.limits.q_min_rad, self.limits.q_max_rad
        outside = (q < lo) | (q > hi)
        self._position_check_off |= outside
        if outside.any():
            q[outside] = np.clip(q[outside], lo[outside] + RECOVERY_LIMIT_MARGIN_RAD,
                                 hi[outside] - RECOVERY_LIMIT_MARGIN_RAD)
        return True

    def set_trajectory(self, execution, now_s):
        """Follow a :class:`~panda_sim.sim.joint_trajectory.TrajectoryExecution` from simulated
        time ``now_s``: it replaces the command (and a trajectory before it, which is aborted).
        Its reference is tracked like a POSITION_MODE reference (the model's inverse dynamics
        plus the hold spring-damper); after its last point it is held until the next command,
        trajectory, hold or reflex. Returns False (and aborts it) while braked."""
        if self.status.robot_mode in (robot_modes.REFLEX, robot_modes.USER_STOPPED):
            execution.abort("the arm is braked (reflex or user stop)")
            return False
        self._end_trajectory("replaced by a new trajectory")
        self._command = None
        self._trajectory = execution
        self._trajectory_since_s = float(now_s)
        return True

    def _end_trajectory(self, why):
        if self._trajectory is not None:
            self._trajectory.abort(why)
            self._trajectory = None

    def command_info(self, now_s):
        """(mode, received at (simulated s), fresh) of the arm's command; mode None when there
        is none (before the first, or dropped by a hold, reflex, user stop or reset). A
        trajectory being followed counts as a fresh POSITION_MODE command."""
        if self._trajectory is not None:
            return POSITION_MODE, self._trajectory_since_s, True
        if self._command is None:
            return None, -np.inf, False
        return self._command.mode, self._command_received_s, self.command_is_fresh(now_s)

    def hold_here(self):
        """Drop the command and hold the current pose (as a timeout would, but at once)."""
        self._drop_command_and_hold()

    def command_is_fresh(self, now_s):
        return (self._command is not None
                and now_s - self._command_received_s <= self.params.command_timeout_s)

    @property
    def command_period_s(self):
        """The command stream's estimated period (s, simulated time); None while unknown."""
        return self._period.period_s

    @property
    def torque_hold_s(self):
        """Without ``fci_timing``: how long a TORQUE command is applied after its reception
        (s); see *Stale torques*."""
        p, est = self.params, self._period
        return torque_hold_s(est.period_s, p.command_hold_periods, p.command_timeout_s,
                             est.late_interval_s)

    def _torque_is_stale(self, now_s):
        p = self.params
        if p.fci_timing:   # reused until the next one; the watchdog stops a silent stream
            return False
        # from the state it answers when its stamp echoes a published state's (a torque
        # computed from an old velocity is not applied as if fresh), else from its reception
        return now_s - self._command_state_s > self.torque_hold_s + 1e-9

    def _drop_command_and_hold(self):
        self._end_trajectory("the arm was stopped and holds")
        self._command = None
        self._control_mode = None
        self.status.commanding = False
        self._hold_q = self.arm.joint_state()[0]

    # -- one step ------------------------------------------------------------------------
    def compute_torques(self, now_s, terms=None):
        """Decide and apply this step's joint torques; call before the physics step.

        :param terms: the model at the measured state (``DynamicsTerms``), shared with the
            rest of the step; None reads the arm and evaluates the model here.
        Returns the torque applied to the links (Nm).
        """
        if terms is None:
            terms = self.model.evaluate(*self.arm.joint_state())
        q, dq, g = terms.q_rad, terms.dq_radps, terms.gravity_nm
        self._terms = terms
        st = self.status
        st.gravity_nm = g
        braked = st.robot_mode in (robot_modes.REFLEX, robot_modes.USER_STOPPED)
        stale = False
        if not braked and self.command_is_fresh(now_s):
            stale = self._command.mode == TORQUE_MODE and self._torque_is_stale(now_s)
        if stale:
            if not st.command_stale:
                st.stale_holds += 1
            st.stale_steps += 1
            request = self._hold(q, dq, g, braked, stale=True)
        elif not braked and self._trajectory is not None:
            request = self._track_trajectory(now_s, q, dq, g)
        elif not braked and self.command_is_fresh(now_s):
            request = self._track_command(q, dq, g)
        else:
            request = self._hold(q, dq, g, braked)
        st.command_stale = stale
        if not self._integral_used:   # the position loop did not run: its integral restarts
            self._integral.reset()
        self._integral_used = False
        p = self.params
        if p.lift_limits_unphysical:
            tau_motor, saturated = request, np.zeros(N_JOINTS, bool)
        else:
            tau_motor, saturated = shape_torque(request, self._tau_motor, self.limits.tau_max_nm,
                                                self.limits.dtau_max_nmps, self.dt_s)
        self._tau_motor = tau_motor
        if self._friction.active:
            tau_link = tau_motor - self._friction.torque_nm(self.arm.dq_last_radps)
        else:
            tau_link = tau_motor
        st.dtau_nmps = (tau_link - st.tau_applied_nm) / self.dt_s
        st.tau_motor_nm = tau_motor
        st.tau_applied_nm = tau_link
        if p.torque_sensor_noise_std_nm > 0.0:
            self._rng.standard_normal(out=self._noise)
            st.tau_measured_nm = tau_link + p.torque_sensor_bias_nm + \
                p.torque_sensor_noise_std_nm * self._noise
        else:
            st.tau_measured_nm = tau_link + p.torque_sensor_bias_nm
        st.torque_saturated = saturated
        self.arm.apply_joint_torques(tau_link)
        return tau_link

    def _hold(self, q, dq, g, braked, stale=False):
        """The hold spring-damper; ``stale``: in place of a stale TORQUE command, whose
        stream still runs (MOVE until the command timeout), else a hold without a command
        (IDLE)."""
        st = self.status
        if self._hold_q is None:
            self._hold_q = q.copy()
        self._control_mode = None
        if not braked:
            st.robot_mode = robot_modes.MOVE if stale else robot_modes.IDLE
        st.commanding = False
        st.control_mode = 0
        st.tau_commanded_nm = self._zeros.copy()
        st.q_d_rad, st.dq_d_radps = self._hold_q.copy(), self._zeros.copy()
        st.q_ee_d_rad = st.q_d_rad
        p = self.params
        request = g + spring_damper_torque_nm(q, dq, self._hold_q, self._zeros,
                                              p.hold_stiffness_nmprad, p.hold_damping_nmsprad,
                                              self._terms.mass_matrix, self.dt_s)
        if braked:   # the brake is the plain spring-damper
            return request
        return request + self._position_integral(self._hold_q - q, self._zeros, dq)

    def _position_integral(self, error_rad, dq_r_radps, dq_radps):
        """The integral torque of the joint position loop (hold, POSITION, VELOCITY,
        trajectories) for this step's error ``q_r - q``, the reference and the joints moving at
        ``dq_r_radps`` and ``dq_radps``; see *Integral action*."""
        self._integral_used = True
        speed = np.maximum(np.abs(dq_r_radps), np.abs(dq_radps))
        return self._integral.update(error_rad, speed, self.dt_s, self.status.torque_saturated)

    def _track_trajectory(self, now_s, q, dq, g):
        traj = self._trajectory
        q_d, dq_d, ddq_d = traj.reference(now_s, q, dq)
        if traj.outcome is not None and not traj.outcome.succeeded:
            self._trajectory = None     # failed: hold where the arm is
            self._hold_q = q.copy()
            return self._hold(q, dq, g, braked=False)
        st, p, terms = self.status, self.params, self._terms
        self._control_mode = None   # a command after the trajectory starts from the arm
        self._hold_q = None
        self._recovery_allowed = False
        st.robot_mode = robot_modes.MOVE
        st.commanding = True
        st.control_mode = POSITION_MODE
        M = terms.mass_matrix
        request = reference_tracking_torque_nm(
            M, ddq_d, (terms.coriolis_nm, g), q, dq, q_d, dq_d, p.hold_stiffness_nmprad,
            p.hold_damping_nmsprad, self.dt_s)
        request += self._position_integral(q_d - q, dq_d, dq)
        st.q_d_rad, st.dq_d_radps = q_d, dq_d
        st.q_ee_d_rad = q_d
        st.tau_commanded_nm = request - g
        return request

    def _track_command(self, q, dq, g):
        st, p, cmd = self.status, self.params, self._command
        mode = cmd.mode
        entered = mode != self._control_mode
        self._control_mode = mode
        self._hold_q = None
        self._recovery_allowed = False
        st.robot_mode = robot_modes.MOVE
        st.commanding = True
        st.control_mode = mode
        if mode == TORQUE_MODE:
            st.tau_commanded_nm = cmd.effort
            st.q_d_rad, st.dq_d_radps = q, dq
            st.q_ee_d_rad = None   # no motion generated: the desired pose is the measured one
            return g + cmd.effort
        lim = self.limits
        terms = self._terms
        M = terms.mass_matrix
        nonlinear = terms.coriolis_nm + g   # inverse dynamics = M ddq + C dq + g
        if mode == IMPEDANCE_MODE:
            # reference = command + an offset that starts at (arm - command), so that the
            # spring starts relaxed, and goes to zero like a POSITION_MODE move; the offset's
            # acceleration is fed forward, so the arm makes that transition without lag
            offset = self._impedance_offset
            dq_cmd = np.minimum(np.maximum(cmd.velocity, -self._dq_ref_max), self._dq_ref_max)
            q_cmd = np.minimum(np.maximum(cmd.position, self._target_lo), self._target_hi)
            if entered:
                offset.start(q - q_cmd, dq - dq_cmd)
            q_ee_d = q_cmd
            q_d, dq_d = q_cmd + offset.q_rad, dq_cmd + offset.dq_radps
            x = offset.profile
            offset.advance(acceleration_towards_position(
                x.q_rad, x.dq_radps, self._zeros, self._zeros, p.speed_ratio * self._dq_ref_max,
                lim.ddq_max_radps2, self.dt_s))
            request = reference_tracking_torque_nm(
                M, offset.ddq_radps2, (nonlinear,), q, dq, q_d, dq_d,
                p.impedance_stiffness_nmprad, p.impedance_damping_nmsprad, self.dt_s)
            if p.impedance_effort_feedforward and cmd.effort is not None:
                request += cmd.effort
        else:
            ref = self._tracking_ref
            if entered:
                ref.start(q, dq)
            q_d, dq_d = ref.q_rad.copy(), ref.dq_radps.copy()
            x = ref.profile
            if mode == POSITION_MODE:
                target = np.minimum(np.maximum(cmd.position, self._target_lo), self._target_hi)
                ddx = acceleration_towards_position(x.q_rad, x.dq_radps, target, self._zeros,
                                                    p.speed_ratio * self._dq_ref_max,
                                                    lim.ddq_max_radps2, self.dt_s)
                q_ee_d = target
            elif mode == VELOCITY_MODE:
                ddx = acceleration_towards_velocity(x.dq_radps, cmd.velocity, self._dq_ref_max,
                                                    lim.ddq_max_radps2, self.dt_s)
                q_ee_d = q_d
            else:  # set_command lets only known modes in
                raise AssertionError(f"unhandled mode {MODE_NAMES.get(mode, mode)}")
            ref.advance(ddx)  # ref.ddq_radps2: the reference's acceleration over this step
            request = reference_tracking_torque_nm(
                M, ref.ddq_radps2, (nonlinear,), q, dq, q_d, dq_d, p.hold_stiffness_nmprad,
                p.hold_damping_nmsprad, self.dt_s)
            request += self._position_integral(q_d - q, dq_d, dq)
        st.q_d_rad, st.dq_d_radps = q_d, dq_d
        st.q_ee_d_rad = q_ee_d
        st.tau_commanded_nm = request - g
        return request

    def check_limits(self, q_rad=None, dq_radps=None):
        """After the physics step, on the state it left (read from the arm if not given): a
        limit crossing starts a reflex. Returns new errors.

        While the user stop is active a crossing records its errors (once) and brakes there,
        but the mode stays USER_STOPPED.
        """
        st = self.status
        if self.params.lift_limits_unphysical or st.robot_mode == robot_modes.REFLEX:
            return set()
        if q_rad is None:
            q_rad, dq_radps = self.arm.joint_state()
        q, dq = q_rad, dq_radps
        lim = self.limits
        if q.shape == dq.shape == lim.q_min_rad.shape and \
                _within(q.tolist(), lim.q_min_rad.tolist(), lim.q_max_rad.tolist()) and \
                _within(dq.tolist(), (-lim.dq_max_radps).tolist(), lim.dq_max_radps.tolist()):
            self._position_check_off[:] = False   # every joint inside: checked again
            return set()
        outside = (q < lim.q_min_rad) | (q > lim.q_max_rad)
        if self._position_check_off.any():
            self._position_check_off &= outside   # back inside: checked again
            outside &= ~self._position_check_off
        errors = set()
        if outside.any():
            errors.add(ERROR_JOINT_POSITION)
        if np.any(np.abs(dq) > lim.dq_max_radps):
            errors.add(ERROR_JOINT_VELOCITY)
        if not errors:
            return set()
        errors.add(ERROR_JOINT_REFLEX)
        return self._enter_reflex(errors, q)

    def trigger_reflex(self, errors):
        """A reflex from outside the joint-limit check (e.g. a detected collision): brake
        and hold as for a limit crossing, with the given error flags. Returns new errors."""
        st = self.status
        if self.params.lift_limits_unphysical or st.robot_mode == robot_modes.REFLEX:
            return set()
        return self._enter_reflex(set(errors), self.arm.joint_state()[0])

    def _enter_reflex(self, errors, q):
        st = self.status
        new = errors - st.errors
        if st.robot_mode == robot_modes.USER_STOPPED and not new:
            return set()
        st.errors |= errors
        if st.robot_mode != robot_modes.USER_STOPPED:
            st.robot_mode = robot_modes.REFLEX
        self._recovery_allowed = False
        self._end_trajectory("reflex: " + ", ".join(sorted(errors)))
        self._command = None
        self._control_mode = None
        st.commanding = False
        self._hold_q = q.copy()  # brake: hold where the reflex fired
        return new if st.robot_mode == robot_modes.USER_STOPPED else errors
