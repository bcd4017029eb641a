"""Compliance control of thesis section 4.3.2: the stiffness/force state machine and its law.

By default the end effector holds a reference position (stiffness control: the node's PD
wrench plus a ``k_smoothen`` share of the external force). A force that stays above the
minimum force (20 N) for the detection delay (0.3 s) switches to force control: the arm follows
the operator with ``wrench = k_force * f`` (``k_force`` = 1.2), damped in our default profile.
When the operator lets go the arm returns to the reference (thesis) or stays where it was
released (the release pose becomes the reference). A force at or above the security threshold
(80 N; thesis 200 N) stops following and holds the pose where the arm stopped
(:mod:`panda_sim.features.stop_hold`) until :meth:`clear` is called.

This module is pure numpy: no rospy, no wall clock, no PD law. The node composes it::

    ctrl = ComplianceController(ComplianceParams.damped(), reference_position_m=x0)
    # each cycle: the PD wrench toward ctrl.reference_position_m, then
    out = ctrl.update(time_s, force_env_on_robot_n, ee_position_m, ee_velocity_mps, pd_wrench_6,
                      hold_wrench=lambda: pose_hold.wrench(...))   # called in SAFETY_STOP only
    tau = J.T @ out.wrench_6

The thesis's Fig. 4.11 (the diagram) and the body of Algorithm 3 (force control) are missing
from the text; the state machine below is rebuilt from the prose of 4.3.2 and 5.3 and from
``full_control`` in appendix A.4.

State machine
-------------
```mermaid
stateDiagram-v2
    [*] --> STIFFNESS
    STIFFNESS --> FORCE: force above minimum (20 N) for the detection delay (0.3 s)
    RETURNING --> FORCE: force above minimum (20 N) for the detection delay (0.3 s)
    FORCE --> RETURNING: force at or below minimum for the release delay
    STIFFNESS --> RETURNING: reference moved
    RETURNING --> STIFFNESS: at the reference (5 mm) and force at or below drift (2 N)
    STIFFNESS --> SAFETY_STOP: force at or above security threshold (80 N)
    RETURNING --> SAFETY_STOP: force at or above security threshold (80 N)
    FORCE --> SAFETY_STOP: force at or above security threshold (80 N)
    SAFETY_STOP --> RETURNING: clear()
    STIFFNESS --> FAULT: non-finite input or time going back
    RETURNING --> FAULT: non-finite input or time going back
    FORCE --> FAULT: non-finite input or time going back
    SAFETY_STOP --> FAULT: non-finite input or time going back
    FAULT --> RETURNING: clear()
    note right of STIFFNESS
        wrench = PD toward the reference + k_smoothen f
    end note
    note right of FORCE
        wrench = k_force f - D v (speed limited), reference follows the arm
    end note
    note left of RETURNING
        as STIFFNESS, the reference ramps back at return_speed_mps
    end note
    note left of SAFETY_STOP
        hold the pose of the stop (thesis: the stiffness law, no share), latched until clear()
    end note
    note left of FAULT
        wrench = -D_brake v, latched until clear()
    end note
```

Modes and laws (``f`` is the force the environment applies to the robot, base frame, N;
``v`` the end-effector linear velocity, m/s; ``pd`` the node's PD wrench toward
``reference_position_m``):

``STIFFNESS``
    Hold the reference: ``wrench = pd + [k_smoothen * f, 0, 0, 0]``; the share is applied
    only when ``|f|`` is above the signal drift (the thesis's stiffness window starts at 2 N)
    and uses the unfiltered force (thesis: forces below 20 N are "not filtered").
``FORCE``
    Follow the operator: ``wrench[:3] = k_force * f_filtered - D * v`` with ``f_filtered``
    Algorithm 1's dominant-axis filter of ``f``. ``wrench[3:]`` is the PD's angular part
    (``hold_orientation_in_force_mode``, default) or zero (thesis). ``reference_position_m``
    follows the arm, so that a release is continuous.
``RETURNING``
    Entered on release, on :meth:`clear` and when the reference moves. Same law as
    ``STIFFNESS``; the reference handed to the PD ramps from where the arm was released to the
    home reference at ``return_speed_mps`` (``None``: it jumps, as in the thesis). With
    ``ReleaseBehaviour.STAY_WHERE_RELEASED`` the release pose becomes the home reference.
``SAFETY_STOP``
    Entered from any following mode as soon as ``|f|`` reaches the security threshold (no
    detection delay, and on the measured force: the optional low-pass of the force filter
    never delays it). Stop following, report (the event string), keep the reference at the
    stop position, stay until :meth:`clear`, and hold there (:class:`StopLaw`):
    ``HOLD_POSE`` (damped profile) commands ``hold_wrench()``, the node's
    :class:`~panda_sim.features.stop_hold.PoseHold` of the position *and* orientation at the
    stop (an arm caught at speed brakes to rest first; stiff, with an integral: a push the
    drives can resist moves the arm by millimetres);
    ``STIFFNESS`` (thesis and appendix-code profiles) commands ``pd`` toward the stop position,
    the stiffness law without the ``k_smoothen`` share: what the thesis does with a force above
    its threshold (not followed, "a control that aims to contrast any external interaction",
    4.3.2; appendix A.4 only prints a warning and stays in the stiffness branch). No force
    share in either.
``FAULT``
    A non-finite force, position, velocity, PD wrench or time, or a time stamp earlier than the
    previous one: brake with ``wrench = [-D_brake * v, 0, 0, 0]`` (zero wrench if the velocity
    is not finite: nothing measured can be trusted to hold a pose) and stay until :meth:`clear`.
    A ``hold_wrench`` that raises ``ValueError`` or gives a non-finite wrench is a ``FAULT``
    too. Wrong array shapes are programming errors and raise ``ValueError`` from
    :meth:`ComplianceController.update` before any state changes.

Errors: FAULT here, ValueError in the PD
----------------------------------------
This state machine never raises on non-finite values: it latches ``FAULT``. The PD side,
:mod:`panda_sim.features.task_space_control` (``TaskSpaceController.torques``, ``pose_error``,
``pd_wrench``), raises ``ValueError`` on them instead and changes nothing. A node composing
both computes the PD wrench first, so a non-finite measured pose or twist normally shows up as
that ``ValueError`` (skip the cycle, report "bad state") before it reaches :meth:`update`;
``FAULT`` catches what gets through (e.g. a non-finite force estimate). Handle both.

Steady speed of the damped force mode
-------------------------------------
The operator's force ``f`` acts on the arm physically *and* through the command. For a point
mass ``m`` (on the arm: the task-space inertia; gravity is compensated)::

    m dv/dt = f + wrench = f + k_force f - D v   =>   v_ss = (1 + k_force) f / D

reached with time constant ``m / D``. For 25 N with ``k_force`` 1.2 and D = 400 N s/m,
v_ss = 0.1375 m/s; 40 N gives 0.22 m/s, and the default limit (0.25 m/s up to 40 N, then
falling with the push: see below) is met near 43 N at 0.236 m/s, so the usual 20-45 N of a
hand push map to 0.11-0.24 m/s. Above the limit ``v_max`` (``speed_limit_mps`` times
:func:`speed_limit_share` of the push) the drive is scaled: with
``s = min(1, v_max * D / ((1 + k_force) |f|))`` the linear wrench is
``((1 + k_force) s - 1) f - D v``, which is ``k_force f - D v`` for s = 1 and gives
``v_ss = v_max`` along ``f`` otherwise (it assumes the filtered force is the force on the
arm). The thesis profile has D = 0: ``m dv/dt = (1 + k_force) f``, the arm accelerates for as
long as it is pushed (tau = J^T k_force f on a free arm). In discrete time the damping needs
``D * dt / m < 2`` (400 N s/m: m above 0.2 kg at 1 kHz, above 2 kg at 100 Hz).

The speed limit near the security threshold
-------------------------------------------
The limit falls with the push over the upper half of the range below the security threshold:
``speed_limit_mps`` up to ``SPEED_TAPER_START_SHARE`` (0.5) of it, linearly down to
``SPEED_AT_THRESHOLD_SHARE`` (0.2) of the limit at it (0.25 m/s to 0.05 m/s between 40 N and
80 N by default; :func:`speed_limit_share`). So a push that grows to the threshold meets an arm
that yields ever more slowly, and the safety stop's hold does not have to stop an arm running
at the limit: stopping 0.25 m/s along x at the neutral pose (10.9 kg of Cartesian inertia)
takes about 6 mm under the drives' 1000 Nm/s torque rate, 0.05 m/s well under 1 mm.

Sign convention
---------------
The law works in one physical convention: the force the environment applies to the robot
(panda_simulator's, and the thesis's: a -100 N push on z reads about -97.7 N).
:func:`panda_sim.model.force_sign.force_env_on_robot_n` converts a force reported in
libfranka's convention, so that flipping that parameter (with the matching input) changes no
behaviour. No Rot45 matrix: the thesis needed it only because panda_simulator reported the
link7 F/T sensor in the wrong frame; our simulator reports the base frame.

Text/code choices (each a parameter of :class:`ComplianceParams`; defaults in brackets)
---------------------------------------------------------------------------------------
``k_smoothen`` [+0.1]
    The text writes ``F_tot = F + k_smoothen * detected_force`` with a constant that
    "decrease[s] the value of the detected external force in order to have a reaction ...
    less impulsive and more gentle": a small positive share, the arm yields a little. The code
    adds ``-0.1 * f`` (with the simulator's environment-on-robot sign it opposes the push,
    a stiffer reaction). The default takes the text's sign and the code's magnitude;
    -0.1 reproduces the code.
``force_filter.security_threshold_n`` [80 N; thesis and appendix code 200 N]
    The thesis sets 200 N "arbitrarily" (4.3.1: "a human arm can exert a force between the 50
    and the 150-200N"). On a Panda a stop at 200 N comes too late: the 12 Nm wrist resists
    about 110 N at the flange along x or y (``J^T`` at the neutral pose: 100 N along x asks
    joint 6 for 11.05 Nm, along y joint 5 for 10.95 Nm), and with the gravity compensation's
    share (joint 6 carries 2.2 Nm, joint 5 0.7 Nm) between 89 N (a push along -x) and 129 N
    (+x); a push reaching 200 N has saturated the wrist long before and the arm gives way
    whatever is commanded. 80 N: the stop fires on the estimate, which lags a push by its time
    constants (1/K_O = 10 ms plus a 5 ms filter), 7.5 N for a push ramping to 100 N in 0.2 s;
    80 N plus that lag is within what the wrist holds in every direction along x and y. It
    stays well above hand guiding's 20-45 N (a push meets the force mode's speed limit
    near 43 N).
``stop_law`` [``HOLD_POSE``; thesis and appendix code ``STIFFNESS``]
    What ``SAFETY_STOP`` commands; see the modes above.
``force_filter.keep_fraction`` [0.3], ``force_filter.threshold_norm`` [Euclidean],
``force_filter.detection_delay_s`` [0.3 s]
    See :mod:`panda_sim.features.force_detection`: 30 % (code) because the thesis's own cross-talk data
    exceed 20 % below 200 N; ``|f|`` (text) because it is direction independent; the text's
    0.3 s wait (the code has none).
``settle_rule`` [``SettleRule.BOTH_SMALL``], ``settle_position_tolerance_m`` [0.005 m]
    When the return ends. The text's loop ``while (position_error > 0.5) && (|f| > drift)``
    read literally ends as soon as either is small, i.e. at once (``EITHER_SMALL`` with
    0.5 m); the code's ``while error > 0.005 or any |f_i| > 2`` runs until the arm is within
    5 mm *and* the force is below the drift, which is what the prose describes ("until the
    goal position is reached with a certain precision and until the presence of forces at
    least stronger than the environmental noises disappear"). The code's error also adds the
    orientation error; this controller sees positions only, the PD holds the orientation.

Plain bugs of appendix A.4 not copied: ``k_force`` is declared but never applied (here the
force mode commands ``k_force * f``); the misplaced parentheses of ``np.abs(f[0] > 2)`` that
hide negative x and y forces (here every comparison uses ``|f|`` or ``|f_i|``); the security
check, which sits in the branch where every component is below 20 N and requires *all three*
components above 200 N, so it can never fire (here one force at the threshold stops).

Profiles: :meth:`ComplianceParams.damped` (the default), :meth:`ComplianceParams.thesis_text` (the
prose's values and its undamped force mode), :meth:`ComplianceParams.appendix_code` (the
appendix code's constants, its bugs fixed).
"""
import enum
import math
from dataclasses import dataclass, field, replace
from typing import Optional

import numpy as np

from panda_sim.features.force_detection import (TIME_TOLERANCE_S, ZERO_FORCE_N, ForceFilter,
                                                ForceFilterParams, ThresholdNorm, _dominant_floats,
                                                _frozen, _readonly)
from panda_sim.model.validation import (fail, finite_vector, is_finite_number, non_negative,
                                        number, positive)

#: The damped profile's security threshold (N): one the Panda's 12 Nm wrist can still hold
#: (see the module docstring).
SECURITY_THRESHOLD_N = 80.0
#: The thesis's security threshold (N), 4.3.1 and appendix A.4.
THESIS_SECURITY_THRESHOLD_N = 200.0

#: Shared read-only "unknown" vector for outputs before a value exists.
_NAN3 = _readonly(np.full(3, np.nan))
#: Inputs (N, m, m/s, Nm) beyond this are a FAULT like non-finite ones: no sensor reads them,
#: and gains of up to 1e9 times them stay finite.
_MAX_INPUT = 1e9


#: Where the force mode's speed limit starts to fall, as a share of the security threshold.
SPEED_TAPER_START_SHARE = 0.5
#: The force mode's speed limit at the security threshold, as a share of ``speed_limit_mps``.
SPEED_AT_THRESHOLD_SHARE = 0.2


def speed_limit_share(force_n, security_threshold_n):
    """The share of ``speed_limit_mps`` the force mode allows under a push of magnitude
    ``force_n`` (the filtered force's Euclidean norm, N; see *The speed limit near the security
    threshold* in the module docstring).

    :raises ValueError: a force that is not finite and >= 0, a threshold that is not finite
        and > 0.
    """
    if not (math.isfinite(force_n) and force_n >= 0.0):
        raise ValueError(f"force_n must be finite and >= 0, got {force_n!r}")
    if not (math.isfinite(security_threshold_n) and security_threshold_n > 0.0):
        raise ValueError(f"security_threshold_n must be finite and > 0, got "
                         f"{security_threshold_n!r}")
    start_n = SPEED_TAPER_START_SHARE * security_threshold_n
    if force_n <= start_n:
        return 1.0
    fall = min((force_n - start_n) / (security_threshold_n - start_n), 1.0)
    return 1.0 - (1.0 - SPEED_AT_THRESHOLD_SHARE) * fall


class ComplianceMode(str, enum.Enum):
    """Modes of the compliance state machine (see the module docstring)."""

    STIFFNESS = "stiffness"
    FORCE = "force"
    RETURNING = "returning"
    SAFETY_STOP = "safety_stop"
    FAULT = "fault"


#: Modes left only through :meth:`ComplianceController.clear`.
LATCHED_MODES = frozenset({ComplianceMode.SAFETY_STOP, ComplianceMode.FAULT})


class ReleaseBehaviour(str, enum.Enum):
    """What the arm does when the operator lets go in force mode."""

    #: Go back to the reference pose (thesis).
    RETURN_TO_REFERENCE = "return_to_reference"
    #: The release pose becomes the reference.
    STAY_WHERE_RELEASED = "stay_where_released"


class SettleRule(str, enum.Enum):
    """When ``RETURNING`` becomes ``STIFFNESS`` (the stiffness loop's exit condition)."""

    #: Position error within tolerance and force at or below drift (appendix code; default).
    BOTH_SMALL = "both_small"
    #: Position error within tolerance or force at or below drift (the text read literally).
    EITHER_SMALL = "either_small"


class StopLaw(str, enum.Enum):
    """What ``SAFETY_STOP`` commands (see the module docstring)."""

    #: The node's stiff hold of the pose at the stop (``hold_wrench``; damped profile).
    HOLD_POSE = "hold_pose"
    #: The stiffness law toward the stop position without the force share (thesis).
    STIFFNESS = "stiffness"


@dataclass(frozen=True)
class ComplianceParams:
    """All constants of the compliance controller; defaults are the damped profile.

    Parameters
    ----------
    force_filter : ForceFilterParams
        Detection delay, dominant-axis fraction, thresholds (drift 2 N, minimum 20 N,
        security 80 N; thesis 200 N), norm, low-pass.
    k_force : float
        Force-mode gain (thesis 1.2), > 0.
    k_smoothen : float
        Signed share of the force added in stiffness mode (text sign +, code -0.1).
    force_damping_nspm : float
        D of the force mode, N s/m (0: the thesis's undamped force mode).
    speed_limit_mps : float or None
        Steady speed limit of the force mode (needs D > 0); ``None``: no limit.
    hold_orientation_in_force_mode : bool
        Keep the PD's angular wrench in force mode (thesis: no, the wrench is force only).
    release_behaviour : ReleaseBehaviour
        Return to the reference (thesis) or stay where released.
    release_delay_s : float
        How long the force must stay at or below the minimum before force mode ends
        (thesis code: 0, the loop ends at once); meanwhile the force mode brakes (-D v).
    return_speed_mps : float or None
        Speed of the reference ramp in ``RETURNING``; ``None``: the reference jumps (thesis).
    settle_rule : SettleRule
        ``BOTH_SMALL`` (code, default) or ``EITHER_SMALL`` (text read literally).
    settle_position_tolerance_m : float
        Position error that counts as "at the reference" (code 0.005 m; text 0.5).
    stop_law : StopLaw
        What ``SAFETY_STOP`` commands: hold the stop pose (default) or the thesis's stiffness
        law toward the stop position.
    brake_damping_nspm : float
        Damping of the ``FAULT`` brake, N s/m.
    """

    force_filter: ForceFilterParams = field(default_factory=lambda: ForceFilterParams(
        security_threshold_n=SECURITY_THRESHOLD_N))
    k_force: float = 1.2
    k_smoothen: float = 0.1
    force_damping_nspm: float = 400.0
    speed_limit_mps: Optional[float] = 0.25
    hold_orientation_in_force_mode: bool = True
    release_behaviour: ReleaseBehaviour = ReleaseBehaviour.RETURN_TO_REFERENCE
    release_delay_s: float = 0.1
    return_speed_mps: Optional[float] = 0.1
    settle_rule: SettleRule = SettleRule.BOTH_SMALL
    settle_position_tolerance_m: float = 0.005
    brake_damping_nspm: float = 400.0
    stop_law: StopLaw = StopLaw.HOLD_POSE

    def __post_init__(self):
        if not isinstance(self.force_filter, ForceFilterParams):
            raise ValueError("force_filter must be a ForceFilterParams")
        object.__setattr__(self, "stop_law", StopLaw(self.stop_law))
        object.__setattr__(self, "release_behaviour", ReleaseBehaviour(self.release_behaviour))
        object.__setattr__(self, "settle_rule", SettleRule(self.settle_rule))
        positive("k_force", self.k_force)
        number("k_smoothen", self.k_smoothen)
        for name in ("force_damping_nspm", "release_delay_s", "brake_damping_nspm"):
            non_negative(name, getattr(self, name))
        positive("settle_position_tolerance_m", self.settle_position_tolerance_m)
        for name in ("speed_limit_mps", "return_speed_mps"):
            value = getattr(self, name)
            if value is not None and not (is_finite_number(value) and value > 0.0):
                fail(name, "None or a finite number > 0", value)
        if self.speed_limit_mps is not None and self.force_damping_nspm <= 0.0:
            raise ValueError("speed_limit_mps needs force_damping_nspm > 0: an undamped force "
                             "mode has no steady speed to limit")

    @classmethod
    def damped(cls):
        """Our default: damped force mode (D = 400 N s/m, 0.25 m/s), 30 %, |f|, 0.3 s.

        Also: orientation held in force mode, 0.1 s release delay, return ramp 0.1 m/s,
        security threshold 80 N, the stop holds its pose, fault brake 400 N s/m,
        k_smoothen +0.1.
        """
        return cls()

    @classmethod
    def thesis_text(cls):
        """The thesis's prose: 20 %, |f|, 0.3 s, +k_smoothen, undamped force mode, no limit.

        Returns to the reference with a jump of the reference (no ramp), ends force mode as
        soon as the force drops, keeps no orientation in force mode, applies ``k_force``;
        security threshold 200 N, above which the stiffness law (without its share) resists.
        """
        return cls(
            force_filter=ForceFilterParams(keep_fraction=0.2,
                                           threshold_norm=ThresholdNorm.EUCLIDEAN,
                                           detection_delay_s=0.3,
                                           security_threshold_n=THESIS_SECURITY_THRESHOLD_N),
            k_smoothen=0.1,
            force_damping_nspm=0.0,
            speed_limit_mps=None,
            hold_orientation_in_force_mode=False,
            release_behaviour=ReleaseBehaviour.RETURN_TO_REFERENCE,
            release_delay_s=0.0,
            return_speed_mps=None,
            stop_law=StopLaw.STIFFNESS,
        )

    @classmethod
    def appendix_code(cls):
        """The appendix A.4 constants (30 %, per component, no delay, k_smoothen -0.1).

        Its plain bugs stay fixed (``k_force`` applied, negative forces seen, security
        check live); otherwise like :meth:`thesis`.
        """
        base = cls.thesis_text()
        return replace(
            base,
            force_filter=replace(base.force_filter, keep_fraction=0.3,
                                 threshold_norm=ThresholdNorm.MAX_COMPONENT,
                                 detection_delay_s=0.0),
            k_smoothen=-0.1,
        )


@dataclass(frozen=True)
class ComplianceOutput:
    """What one :meth:`ComplianceController.update` returns (base frame, SI units).

    Attributes
    ----------
    time_s : float
        The update's time stamp.
    mode : ComplianceMode
        The mode after this update.
    reference_position_m : numpy.ndarray, shape (3,)
        What the node's PD should hold next cycle (in ``FORCE`` the arm's position, in
        ``RETURNING`` the ramp, in the stop modes the stop position).
    home_position_m : numpy.ndarray, shape (3,)
        The reference the arm returns to.
    wrench_6 : numpy.ndarray, shape (6,)
        Wrench to command (force the robot applies, then torque), ``tau = J^T wrench_6``.
    detected_force_n : numpy.ndarray, shape (3,)
        The force the drift and minimum thresholds saw (environment on robot, after the
        optional low-pass; the security threshold sees the measured force).
    filtered_force_n : numpy.ndarray, shape (3,)
        The dominant-axis filtered force the force mode followed (zeros outside ``FORCE``).
    force_magnitude_n : float
        ``detected_force_n``'s size in the configured norm (nan in ``FAULT`` without a force).

    The arrays are read-only (shared with the controller's state, never written in place).
    position_error_m : float
        Distance from the arm to ``home_position_m``.
    event : str or None
        Human-readable description of the mode change(s) in this update, ``None`` if none.
    """

    time_s: float
    mode: ComplianceMode
    reference_position_m: np.ndarray
    home_position_m: np.ndarray
    wrench_6: np.ndarray
    detected_force_n: np.ndarray
    filtered_force_n: np.ndarray
    force_magnitude_n: float
    position_error_m: float
    event: Optional[str]


def _as_vector(name, value, size):
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be {size} numbers, got {value!r}") from exc
    if array.shape != (size,):
        raise ValueError(f"{name} must have shape ({size},), got {array.shape}")
    return array


class ComplianceController:
    """The compliance state machine; see the module docstring for modes and laws.

    Parameters
    ----------
    params : ComplianceParams, optional
        Constants (default: the damped profile).
    reference_position_m : array_like, shape (3,), optional
        The home reference in the base frame; ``None``: the first update's position (the
        thesis starts from the current pose).
    """

    def __init__(self, params=None, reference_position_m=None):
        self.params = ComplianceParams() if params is None else params
        if not isinstance(self.params, ComplianceParams):
            raise ValueError("params must be a ComplianceParams")
        self._filter = ForceFilter(self.params.force_filter)
        self._home_m = None
        self._reference_m = None  # set from the arm's position on the first update
        if reference_position_m is not None:
            self.set_reference_position(reference_position_m)
        self._mode = ComplianceMode.STIFFNESS
        self._last_time_s = None
        self._pending_clear_event = None

    @property
    def mode(self):
        """The current :class:`ComplianceMode`."""
        return self._mode

    @property
    def reference_position_m(self):
        """The position the node's PD should hold now (copy).

        Before the first update it is the home reference (``None`` if none was given). The
        first update starts the PD's reference at the arm's position; if the home reference is
        elsewhere, the controller goes ``RETURNING`` and ramps it there.
        """
        reference = self._reference_m if self._reference_m is not None else self._home_m
        return None if reference is None else reference.copy()

    @property
    def home_position_m(self):
        """The reference the arm returns to (copy), ``None`` if not known yet."""
        return None if self._home_m is None else self._home_m.copy()

    def set_reference_position(self, reference_position_m):
        """Set the home reference (e.g. from an interactive marker).

        In ``STIFFNESS`` the next update switches to ``RETURNING`` and the PD's reference ramps
        to it; in ``FORCE`` it is where a release returns to.

        Raises
        ------
        ValueError
            If it is not 3 finite numbers.
        """
        self._home_m = _frozen(
            finite_vector("reference_position_m", reference_position_m, 3).copy())

    def clear(self):
        """Leave ``SAFETY_STOP`` or ``FAULT``; the next update starts ``RETURNING``.

        The detection timers restart, so a force must persist again before it is followed;
        a force still at the security threshold stops the arm again on the next update.

        Returns
        -------
        bool
            ``True`` if a latched mode was cleared, ``False`` if there was nothing to clear.
        """
        if self._mode not in LATCHED_MODES:
            return False
        self._pending_clear_event = f"{self._mode.name} -> RETURNING: cleared"
        self._mode = ComplianceMode.RETURNING
        self._filter.reset()
        self._last_time_s = None
        return True

    # -- the update -------------------------------------------------------------------

    def update(self, time_s, force_env_on_robot_n, ee_position_m, ee_velocity_mps,
               pd_wrench_6, hold_wrench=None):
        """Advance the state machine by one sample and compute the wrench to command.

        Parameters
        ----------
        time_s : float
            Time stamp, s; must not decrease (a decrease is a ``FAULT``).
        force_env_on_robot_n : array_like, shape (3,)
            External force on the end effector, base frame, environment on robot
            (:func:`panda_sim.model.force_sign.force_env_on_robot_n` converts other conventions).
        ee_position_m : array_like, shape (3,)
            End-effector position, base frame.
        ee_velocity_mps : array_like, shape (3,)
            End-effector linear velocity, base frame.
        pd_wrench_6 : array_like, shape (6,)
            The node's PD wrench toward :attr:`reference_position_m` (as it was before this
            call), e.g. from ``panda_sim.features.task_space_control.pd_wrench``.
        hold_wrench : callable, optional
            ``() -> (6,)``: the wrench holding the pose of the stop
            (:meth:`panda_sim.features.stop_hold.PoseHold.wrench`, which latches the pose on
            its first call after a stop). Called only in ``SAFETY_STOP`` with
            ``StopLaw.HOLD_POSE``, from the cycle that enters it on; ``None``: ``pd_wrench_6``
            (the tracking law toward the stop position) instead. A ``ValueError`` from it or a
            non-finite wrench is a ``FAULT``.

        Returns
        -------
        ComplianceOutput

        Raises
        ------
        ValueError
            Only for wrong shapes or non-numeric input, before any state changes. Non-finite
            values (and a time stamp going back) are reported as ``FAULT``, never raised:
            this is a state machine and latches the fault until :meth:`clear`.

        Notes
        -----
        Contrast with :meth:`panda_sim.features.task_space_control.TaskSpaceController.torques` and
        the helpers a node calls before this one (``pose_from_transform``, ``pose_error``,
        ``pd_wrench``): they raise ``ValueError`` on non-finite measurements. A node therefore
        sees a ``ValueError`` (skip the cycle, report) for a bad robot state it validates
        itself, and ``FAULT`` in :attr:`ComplianceOutput.mode` for whatever reaches this
        method; it must handle both.
        """
        try:
            t = float(time_s)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"time_s must be a number, got {time_s!r}") from exc
        force = _as_vector("force_env_on_robot_n", force_env_on_robot_n, 3)
        position = _as_vector("ee_position_m", ee_position_m, 3)
        velocity = _as_vector("ee_velocity_mps", ee_velocity_mps, 3)
        pd = _as_vector("pd_wrench_6", pd_wrench_6, 6)
        # The four arrays are this call's own copies: they become read-only and are shared
        # with the state and the output instead of being copied again.
        fl, xl, vl, pdl = force.tolist(), position.tolist(), velocity.tolist(), pd.tolist()
        position = _frozen(position)

        events = []
        just_cleared = self._pending_clear_event is not None
        if just_cleared:
            events.append(self._pending_clear_event)
            self._pending_clear_event = None

        fault = self._find_fault(t, fl, xl, vl, pdl)
        if fault is not None or self._mode is ComplianceMode.FAULT:
            if self._mode is not ComplianceMode.FAULT:
                events.append(f"{self._mode.name} -> FAULT: {fault}; braking, call clear()")
                self._enter_stop(ComplianceMode.FAULT, position, xl)
            return self._brake_output(t, vl, xl, None, events)

        reading = self._filter._step(t, _frozen(force), fl)
        dt_s = 0.0 if self._last_time_s is None else t - self._last_time_s
        self._last_time_s = t
        if self._home_m is None:
            self._home_m = position
        if self._reference_m is None:
            self._reference_m = position
        if just_cleared:  # the ramp starts where the arm is
            self._start_return(position)

        p = self.params
        ff = p.force_filter
        if reading.above_security and self._mode is not ComplianceMode.SAFETY_STOP:
            events.append(
                f"{self._mode.name} -> SAFETY_STOP: force {reading.measured_magnitude_n:.1f} N "
                f"at or above the security threshold {ff.security_threshold_n:.1f} N; "
                + ("holding the pose" if p.stop_law is StopLaw.HOLD_POSE
                   else "the stiffness law holds the stop position") + ", call clear()")
            self._enter_stop(ComplianceMode.SAFETY_STOP, position, xl)
        if self._mode is ComplianceMode.SAFETY_STOP:
            return self._stop_output(t, vl, xl, pdl, hold_wrench, reading, events)

        if self._mode in (ComplianceMode.STIFFNESS, ComplianceMode.RETURNING):
            if reading.persisted:
                events.append(
                    f"{self._mode.name} -> FORCE: force {reading.magnitude_n:.1f} N above "
                    f"{ff.minimum_force_n:.1f} N for {reading.held_s:.2f} s")
                self._mode = ComplianceMode.FORCE
        elif self._mode is ComplianceMode.FORCE:
            if (not reading.above_minimum
                    and reading.below_minimum_s >= p.release_delay_s - TIME_TOLERANCE_S):
                self._start_return(position)
                where = ("returning to the reference"
                         if p.release_behaviour is ReleaseBehaviour.RETURN_TO_REFERENCE
                         else "the release pose is the new reference")
                events.append(f"FORCE -> RETURNING: released (force "
                              f"{reading.magnitude_n:.1f} N); {where}")
                self._mode = ComplianceMode.RETURNING

        if self._mode is ComplianceMode.FORCE:
            self._reference_m = position
            if reading.above_minimum:
                filtered = _dominant_floats(*reading.detected_force_n.tolist(),
                                            ff.keep_fraction)
                filtered_n = _frozen(np.array(filtered))
            else:
                filtered, filtered_n = [0.0, 0.0, 0.0], ZERO_FORCE_N
            wrench = self._force_wrench(filtered, vl, pdl)
            return self._output(t, xl, wrench, reading, filtered_n, events)

        if self._mode is ComplianceMode.STIFFNESS and not _same(self._reference_m,
                                                                self._home_m):
            events.append("STIFFNESS -> RETURNING: the reference moved")
            self._mode = ComplianceMode.RETURNING
        if self._mode is ComplianceMode.RETURNING:
            self._ramp_reference(dt_s)
            error_m = math.dist(self._home_m.tolist(), xl)
            if self._settled(error_m, reading):
                events.append(f"RETURNING -> STIFFNESS: settled (error {1e3 * error_m:.1f} mm,"
                              f" force {reading.magnitude_n:.1f} N)")
                self._mode = ComplianceMode.STIFFNESS
        wrench = pdl
        if reading.above_drift:
            k = p.k_smoothen
            dx, dy, dz = reading.detected_force_n.tolist()
            wrench[0] += k * dx
            wrench[1] += k * dy
            wrench[2] += k * dz
        return self._output(t, xl, wrench, reading, ZERO_FORCE_N, events)

    # -- helpers ----------------------------------------------------------------------

    def _find_fault(self, t, fl, xl, vl, pdl):
        if not (math.isfinite(t) and all(map(math.isfinite, fl + xl + vl + pdl))):
            for name, value in (("time_s", [t]), ("force_env_on_robot_n", fl),
                                ("ee_position_m", xl), ("ee_velocity_mps", vl),
                                ("pd_wrench_6", pdl)):
                if not all(map(math.isfinite, value)):
                    return f"non-finite {name} {value}"
        # finite but absurd (1e308 m/s): a gain times it would overflow to inf
        for name, value in (("force_env_on_robot_n", fl), ("ee_position_m", xl),
                            ("ee_velocity_mps", vl), ("pd_wrench_6", pdl)):
            if not all(abs(v) <= _MAX_INPUT for v in value):
                return f"non-physical {name} {value} (beyond {_MAX_INPUT:g})"
        if self._last_time_s is not None and t < self._last_time_s:
            return f"time went backwards ({t} s after {self._last_time_s} s)"
        return None

    def _enter_stop(self, mode, position, xl):
        self._mode = mode
        if all(map(math.isfinite, xl)):
            self._reference_m = position
        if self._home_m is None and self._reference_m is not None:
            self._home_m = self._reference_m

    def _start_return(self, position):
        self._reference_m = position
        if self.params.release_behaviour is ReleaseBehaviour.STAY_WHERE_RELEASED:
            self._home_m = position

    def _ramp_reference(self, dt_s):
        if self._reference_m is self._home_m:
            return
        gap_m = self._home_m - self._reference_m
        distance_m = math.hypot(*gap_m.tolist())
        speed = self.params.return_speed_mps
        if speed is None or distance_m <= speed * dt_s:
            self._reference_m = self._home_m
        else:
            self._reference_m = _frozen(self._reference_m + gap_m * (speed * dt_s / distance_m))

    def _settled(self, error_m, reading):
        if not _same(self._reference_m, self._home_m):
            return False
        near = error_m <= self.params.settle_position_tolerance_m
        quiet = not reading.above_drift
        if self.params.settle_rule is SettleRule.BOTH_SMALL:
            return near and quiet
        return near or quiet

    def _force_wrench(self, filtered, vl, pdl):
        p = self.params
        damping = p.force_damping_nspm
        fx, fy, fz = filtered
        gain = p.k_force
        magnitude_n = math.hypot(fx, fy, fz)
        if p.speed_limit_mps is not None and magnitude_n > 0.0:
            limit_mps = p.speed_limit_mps * speed_limit_share(
                magnitude_n, p.force_filter.security_threshold_n)
            scale = min(1.0, limit_mps * damping / ((1.0 + p.k_force) * magnitude_n))
            gain = (1.0 + p.k_force) * scale - 1.0
        vx, vy, vz = vl
        wrench = [gain * fx - damping * vx, gain * fy - damping * vy, gain * fz - damping * vz,
                  0.0, 0.0, 0.0]
        if p.hold_orientation_in_force_mode:
            wrench[3:] = pdl[3:]
        return wrench

    def _stop_output(self, t, vl, xl, pdl, hold_wrench, reading, events):
        if self.params.stop_law is not StopLaw.HOLD_POSE or hold_wrench is None:
            return self._output(t, xl, pdl, reading, ZERO_FORCE_N, events)
        try:
            wrench = np.array(hold_wrench(), dtype=float).reshape(-1)
            if wrench.shape != (6,):
                raise ValueError(f"the hold wrench must have 6 entries, got {wrench.shape}")
            wl = wrench.tolist()
            if not all(abs(w) <= _MAX_INPUT for w in wl):   # False for NaN
                raise ValueError(f"non-finite hold wrench {wl}")
        except (ValueError, TypeError) as exc:
            events.append(f"SAFETY_STOP -> FAULT: the pose hold failed ({exc}); braking, "
                          "call clear()")
            self._mode = ComplianceMode.FAULT
            return self._brake_output(t, vl, xl, reading, events)
        return self._output(t, xl, wl, reading, ZERO_FORCE_N, events)

    def _brake_output(self, t, vl, xl, reading, events):
        wrench = [0.0] * 6
        if all(abs(v) <= _MAX_INPUT for v in vl):   # False for NaN
            d = self.params.brake_damping_nspm
            wrench[0], wrench[1], wrench[2] = -d * vl[0], -d * vl[1], -d * vl[2]
        return self._output(t, xl, wrench, reading, ZERO_FORCE_N, events)

    def _output(self, t, xl, wrench, reading, filtered_n, events):
        # State arrays are read-only and never written in place: shared, not copied.
        reference = self._reference_m if self._reference_m is not None else _NAN3
        home = self._home_m if self._home_m is not None else _NAN3
        if reading is None:
            detected, magnitude = _NAN3, float("nan")
        else:
            detected = reading.detected_force_n
            magnitude = reading.magnitude_n
        return ComplianceOutput(
            time_s=t,
            mode=self._mode,
            reference_position_m=reference,
            home_position_m=home,
            wrench_6=_frozen(np.array(wrench)),
            detected_force_n=detected,
            filtered_force_n=filtered_n,
            force_magnitude_n=magnitude,
            position_error_m=math.dist(home.tolist(), xl),
            event="; ".join(events) if events else None,
        )


def _same(a, b):
    """``a`` and ``b`` (3-vectors) hold the same values."""
    return a is b or a.tolist() == b.tolist()
