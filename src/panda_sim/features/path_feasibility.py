"""Can a path be run? Check it against the Panda's limits and against what the controller tracks.

Two different questions, and the answer keeps them apart: the **limits**
(:mod:`panda_sim.features.path_limits`: Cartesian and joint velocity and acceleration; fixed by
slowing down) and the **tracking** (:mod:`panda_sim.features.tracking_prediction`: the PD's
closed loop on the arm's Cartesian inertia, integrated along the path; fixed by slowing down
or raising the gains). :func:`check_path_feasibility` runs both, searches the smallest
slow-down that passes, and says why in sentences (:class:`FeasibilityResult`).

Thesis section 5.2's "rhomboidal" trajectory at short travel times is of the second kind: the
2 s cubic circle peaks at about 0.48 m/s on a full lap (0.57 m/s in its first quarter), far
inside the limits, but with P = 50 N/m, D = 10 N s/m and a few kg the loop's natural
frequency (about 4 rad/s for 3 kg) sits right at the path's (pi rad/s) and the response cuts
the circle by many centimetres.

Gains are :class:`panda_sim.features.task_space_control.TaskSpaceGains`, the controller's own; only
``p_pos`` and ``d_pos`` matter here. Without ``inertia_kg`` the tracking check uses
:func:`~panda_sim.features.arm_inertia.neutral_cartesian_inertia_kg`, the Panda's Cartesian
inertia at the neutral pose from the identified model (about 4.3 kg along y, 5.1 kg along z,
11 kg along x: 4.7 kg for a circle in the y-z plane), so the default call does check tracking;
pass the arm's actual inertia (:func:`~panda_sim.features.arm_inertia.cartesian_inertia_kg`)
when it is known, or ``check_tracking=False`` to check the limits only. The slow-down search
is skipped when the limits alone need more than ``max_slow_down``.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from panda_sim.features.arm_inertia import neutral_cartesian_inertia_kg
from panda_sim.features.path_limits import CartesianLimits, limit_ratios, limit_slow_down_factor
from panda_sim.features.paths import time_scaled
from panda_sim.features.task_space_control import TaskSpaceGains
from panda_sim.features.tracking_prediction import (
    ClosedLoopModel,
    _checked_gains,
    _positive,
    dominant_frequency_radps,
    effective_inertia_kg,
    predict_tracking,
)
from panda_sim.model.panda_model import PANDA_LIMITS

__all__ = ["FeasibilityResult", "check_path_feasibility"]


@dataclass(frozen=True)
class FeasibilityResult:
    """The verdict on a path.

    Attributes
    ----------
    ok : bool
        True if every check that was run passed.
    slow_down_factor : float
        ``>= 1``; ``time_scaled(path, slow_down_factor)`` passes the same checks (1 if ``ok``;
        ``inf`` if slowing down cannot help, e.g. a jump in the goal). When the limits alone
        need more than ``max_slow_down`` the tracking is not checked and this is the limits'
        factor, a lower bound (the reasons say so).
    reasons : tuple of str
        Why the path is not ok, one sentence each (empty if ok).
    notes : tuple of str
        What was found and what was not checked.
    limit_violation : bool
        A Panda limit (Cartesian or joint) is exceeded.
    tracking_problem : bool
        The controller is predicted not to follow the path within tolerance.
    metrics : dict
        Numbers behind the verdict (peak speed, ratios, omega_n, predicted errors, ...).
    """

    ok: bool
    slow_down_factor: float
    reasons: tuple = ()
    notes: tuple = ()
    limit_violation: bool = False
    tracking_problem: bool = False
    metrics: dict = field(default_factory=dict)

    def __bool__(self):
        return self.ok

    def summary(self):
        """All reasons and notes as one text."""
        head = "feasible" if self.ok else f"not feasible (slow down x{self.slow_down_factor:.3g})"
        return "\n".join([head] + [f"- {r}" for r in self.reasons]
                         + [f"  ({n})" for n in self.notes])


def _tracking_errors(path, gains, inertia_kg):
    prediction = predict_tracking(path, gains.p_pos, gains.d_pos, inertia_kg)
    return prediction.max_error_m, prediction.max_contour_error_m, prediction.time_s.size


_PATH_ATTRIBUTES = ("duration_s", "breakpoints_s", "position", "velocity", "acceleration")


def _require_path(path):
    missing = [a for a in _PATH_ATTRIBUTES if not hasattr(path, a)]
    if missing or not all(callable(getattr(path, a)) for a in _PATH_ATTRIBUTES[2:]):
        raise ValueError(f"path must be a CartesianPath (duration_s, breakpoints_s and "
                         f"position/velocity/acceleration(t_s)), got {type(path).__name__}"
                         + (f" without {missing}" if missing else ""))
    try:
        duration = float(path.duration_s)
    except (TypeError, ValueError):
        raise ValueError(f"the path's duration_s is not a number: {path.duration_s!r}") from None
    return duration


def check_path_feasibility(path, *, inertia_kg=None, gains=TaskSpaceGains(),
                           jacobian=None, q0_rad=None, cartesian_limits=CartesianLimits(),
                           joint_limits=PANDA_LIMITS, max_contour_error_m=0.01,
                           max_tracking_error_m=None, samples=2001, max_slow_down=100.0,
                           check_tracking=True):
    """Check ``path`` before running it; never raises, returns a :class:`FeasibilityResult`.

    Anything wrong with the arguments (a gains object that is not a ``TaskSpaceGains``,
    something that is not a path, a bad Jacobian or inertia) gives a not-ok result whose
    reason says what, never an exception.

    Parameters
    ----------
    path : CartesianPath
    inertia_kg : float or (3, 3) array, optional
        Cartesian translational inertia at the path's pose (kg), e.g. from
        :func:`~panda_sim.features.arm_inertia.cartesian_inertia_kg`. Default:
        :func:`~panda_sim.features.arm_inertia.neutral_cartesian_inertia_kg`, the
        Panda at its neutral pose (noted in the result). The prediction uses the full
        matrix; the reported omega_n and zeta use the
        :func:`~panda_sim.features.tracking_prediction.effective_inertia_kg` along the
        path's motion.
    gains : TaskSpaceGains
        The active controller's gains (default: the thesis's); ``p_pos`` and ``d_pos`` are
        used.
    jacobian : (6, 7) or (3, 7) array, or callable q -> J, optional
        Jacobian at the path's pose, or a function of the joint position (then ``q0_rad`` is
        the joint position at the path's start). Without it joint limits are skipped (noted).
    cartesian_limits, joint_limits
        Default: the Panda's (``joint_limits`` needs ``dq_max_radps``, ``ddq_max_radps2`` and,
        with a Jacobian function, ``q_min_rad``/``q_max_rad``).
    max_contour_error_m : float
        Largest predicted distance of the response from the path's curve (m).
    max_tracking_error_m : float, optional
        If given, also bound the distance to the goal at the same time (m); with the thesis's
        law this includes the ``D / P`` lag behind the goal.
    samples : int
        Samples for the limit checks (plus the path's breakpoints).
    max_slow_down : float
        Largest slow-down factor searched for the tracking check; if the limits alone need
        more, the tracking is not checked (the result says so).
    check_tracking : bool
        False: check the limits only (noted), e.g. for a path the PD does not run.
    """
    try:
        return _check(path, inertia_kg, gains, jacobian, q0_rad, cartesian_limits, joint_limits,
                      max_contour_error_m, max_tracking_error_m, samples, max_slow_down,
                      check_tracking)
    except ValueError as error:
        return FeasibilityResult(False, math.inf, (f"the feasibility check failed: {error}",))
    except Exception as error:  # the promise to the node: a verdict, never an exception
        return FeasibilityResult(False, math.inf, (
            f"the feasibility check failed: {type(error).__name__}: {error}",))


def _check(path, inertia_kg, gains, jacobian, q0_rad, cartesian_limits, joint_limits,
           max_contour_error_m, max_tracking_error_m, samples, max_slow_down, check_tracking):
    reasons, notes = [], []
    gains = _checked_gains(gains)
    duration = _require_path(path)
    max_slow_down = _positive("max_slow_down", max_slow_down)
    metrics = {"duration_s": duration}
    if not (math.isfinite(duration) and duration > 0.0):
        return FeasibilityResult(False, math.inf, (f"the path's duration is "
                                                   f"{path.duration_s!r} s",))
    jumps = tuple(getattr(path, "joint_jumps", ()))
    if jumps:
        return FeasibilityResult(
            False, math.inf,
            tuple(f"the goal is discontinuous: {j.describe()}; no slow-down makes a step in "
                  f"the goal trackable (is this the thesis's first-lap bug?)" for j in jumps),
            metrics=metrics)
    times = np.unique(np.concatenate([np.linspace(0.0, duration, int(samples)),
                                      np.asarray(path.breakpoints_s, dtype=float)]))
    positions = path.position(times)
    if not np.all(np.isfinite(positions)):
        return FeasibilityResult(False, math.inf, ("the path gives non-finite positions",),
                                 metrics=metrics)

    # 1. Limits.
    ratios, limit_metrics, limit_notes = limit_ratios(path, times, cartesian_limits,
                                                       joint_limits, jacobian, q0_rad)
    metrics.update(limit_metrics)
    notes.extend(limit_notes)
    limit_factor = limit_slow_down_factor(ratios)
    limit_violation = limit_factor > 1.0
    for name, (ratio, power) in ratios.items():
        if ratio > 1.0 and power == 0:
            reasons.append(f"the path leaves the Panda's {name} (slowing down cannot fix it)")
        elif ratio > 1.0:
            reasons.append(f"{name} exceeds the Panda's limit: {ratio:.3g} times the limit "
                           f"(slow down by {ratio ** (1.0 / power):.3g}x)")
    metrics["limit_slow_down_factor"] = limit_factor
    notes.append(f"peak speed {metrics['peak_speed_mps']:.3g} m/s (limit "
                 f"{cartesian_limits.translation_velocity_mps:g}), peak acceleration "
                 f"{metrics['peak_acceleration_mps2']:.3g} m/s^2 (limit "
                 f"{cartesian_limits.translation_acceleration_mps2:g})")

    # 2. Tracking.
    factor = limit_factor
    tracking_problem = False
    if not check_tracking:
        notes.append("tracking not checked: check_tracking=False")
    elif not math.isfinite(limit_factor):
        notes.append("tracking not checked: no slow-down fixes the limit violation")
    elif limit_factor > max_slow_down:
        reasons.append(f"the Panda's limits alone need the path {limit_factor:.3g}x slower, "
                       f"beyond max_slow_down = {max_slow_down:g}x: tracking not checked, so "
                       f"{limit_factor:.3g}x is only a lower bound")
        notes.append("tracking not checked: the limit slow-down exceeds max_slow_down")
    elif gains.p_pos <= 0.0 or gains.d_pos <= 0.0:
        tracking_problem = True
        factor = math.inf
        reasons.append(f"tracking problem: with P = {gains.p_pos:g} N/m and "
                       f"D = {gains.d_pos:g} N s/m the position loop "
                       + ("has no stiffness" if gains.p_pos <= 0.0 else "is undamped")
                       + " and does not follow a moving goal")
    else:
        if inertia_kg is None:
            inertia_kg = neutral_cartesian_inertia_kg()
            metrics["inertia_source"] = "neutral pose model"
            notes.append("tracking checked with the Panda's Cartesian inertia at the neutral "
                         "pose (identified model; neutral_cartesian_inertia_kg()): pass "
                         "inertia_kg for the arm's actual pose")
        else:
            metrics["inertia_source"] = "given"
        mass_kg = effective_inertia_kg(path, inertia_kg)
        heaviest = ClosedLoopModel(gains.p_pos, gains.d_pos, mass_kg)
        omega_path = dominant_frequency_radps(path)
        metrics.update({
            "effective_inertia_kg": mass_kg,
            "natural_frequency_radps": heaviest.natural_frequency_radps,
            "damping_ratio": heaviest.damping_ratio,
            "bandwidth_radps": heaviest.bandwidth_radps,
            "dominant_frequency_radps": omega_path,
            "amplitude_ratio": float(heaviest.amplitude_ratio(omega_path)),
            # following exactly needs F = m a + D v (the PD's damping acts on the velocity);
            # the PD only produces it from an error of F / P
            "peak_force_demand_n": float(np.max(np.linalg.norm(
                mass_kg * path.acceleration(times) + gains.d_pos * path.velocity(times),
                axis=-1))),
        })
        metrics["quasi_static_error_m"] = metrics["peak_force_demand_n"] / gains.p_pos
        sample_counts = []

        def tracking_fails(f):
            scaled = path if f == 1.0 else time_scaled(path, f)
            error, contour, count = _tracking_errors(scaled, gains, inertia_kg)
            sample_counts.append(count)
            fails = contour > max_contour_error_m or (
                max_tracking_error_m is not None and error > max_tracking_error_m)
            return fails, error, contour

        fails, error, contour = tracking_fails(1.0)
        metrics["predicted_tracking_error_m"] = error
        metrics["predicted_contour_error_m"] = contour
        lag_note = (f"the response runs about {heaviest.low_frequency_lag_s:.3g} s (D/P) behind "
                    f"the goal: predicted distance to the goal up to {error * 1000:.3g} mm, to "
                    f"its curve up to {contour * 1000:.3g} mm")
        notes.append(lag_note)
        if fails:
            tracking_problem = True
            what = "not a Panda limit violation" if not limit_violation else \
                "on top of the limit violation"
            tolerance = f"{max_contour_error_m * 1000:.3g} mm"
            if max_tracking_error_m is not None:
                tolerance += f" (goal distance {max_tracking_error_m * 1000:.3g} mm)"
            reasons.append(
                f"tracking problem, {what}: with P = {gains.p_pos:g} N/m, "
                f"D = {gains.d_pos:g} N s/m and {mass_kg:.3g} kg along the motion the "
                f"closed loop's "
                f"natural frequency is {heaviest.natural_frequency_radps:.3g} rad/s "
                f"(zeta {heaviest.damping_ratio:.2f}, bandwidth "
                f"{heaviest.bandwidth_radps:.3g} rad/s) while the path's dominant frequency is "
                f"{omega_path:.3g} rad/s (|H| = {metrics['amplitude_ratio']:.2f}) and following "
                f"it exactly needs up to {metrics['peak_force_demand_n']:.3g} N (m a + D v), "
                f"which a quasi-static PD makes from {metrics['quasi_static_error_m'] * 1000:.3g} mm "
                f"of error; the response "
                f"is predicted to leave the path's curve by up to {contour * 1000:.3g} mm and "
                f"the goal by up to {error * 1000:.3g} mm, over the {tolerance} tolerance: "
                f"slow the path down or raise the gains")
            factor = _tracking_factor(tracking_fails, max(limit_factor, 1.0) * 1.0001,
                                      max_slow_down)
            if math.isfinite(factor):
                metrics["tracking_slow_down_factor"] = factor
            else:
                reasons.append(f"even {max_slow_down:g}x slower the path is not tracked "
                               f"within tolerance")
        elif limit_violation:
            fails, _, _ = tracking_fails(limit_factor)
            if fails:
                factor = _tracking_factor(tracking_fails, limit_factor, max_slow_down)
        metrics["prediction_samples"] = max(sample_counts)
        metrics["predictions"] = len(sample_counts)
    ok = not reasons
    return FeasibilityResult(ok, 1.0 if ok else factor, tuple(reasons), tuple(notes),
                             limit_violation, tracking_problem, metrics)


def _tracking_factor(tracking_fails, start, max_slow_down, growth=1.25, refinements=6):
    """Smallest factor >= ``start`` (to a few %) at which the tracking check passes, or inf."""
    if not tracking_fails(start)[0]:
        return start
    low, high = start, None
    f = start
    while f < max_slow_down:
        f = min(f * growth, max_slow_down)
        if not tracking_fails(f)[0]:
            high = f
            break
        low = f
    if high is None:
        return math.inf
    for _ in range(refinements):
        mid = math.sqrt(low * high)
        if tracking_fails(mid)[0]:
            low = mid
        else:
            high = mid
    return high
