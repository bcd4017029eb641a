"""Can a path be run? Check it against the Panda's limits and against what the controller tracks.

Two different questions, and the answer keeps them apart:

1. **Limits** (Franka's control-parameters documentation): Cartesian translation 1.7 m/s and
   13 m/s^2, rotation 2.5 rad/s, and the joint velocity and acceleration limits, the latter
   through a Jacobian at the path's pose (``dq = pinv(J) [v; 0]``, ``ddq = pinv(J) [a; 0]``) or a
   function ``q -> J`` integrated along the path from ``q0_rad``. A violation is fixed by
   slowing the path down: velocities scale with ``1/f`` and accelerations with ``1/f^2``.
2. **Tracking**: the thesis's task-space law ``F = P (r - x) - D dx`` acting on the arm's
   Cartesian inertia ``Lambda`` is, per axis, the closed loop ``Lambda ddx + D dx + P x = P r``:
   natural frequency ``omega_n = sqrt(P / Lambda)``, damping ratio
   ``zeta = D / (2 sqrt(P Lambda))``, and ``H(s) = P / (Lambda s^2 + D s + P)``. A sinusoid of
   angular frequency ``w`` comes out with amplitude ratio ``|H(jw)|`` and the error
   ``r - x`` has amplitude ratio ``|1 - H(jw)|``; at low frequency the response lags by
   ``D / P`` seconds (0.2 s with the thesis's gains). :func:`predict_tracking` integrates that
   model exactly along the path, giving the tracking error (distance to the goal at the same
   time) and the contour error (distance to the goal's curve: how much the *shape* is lost).

Thesis section 5.2's "rhomboidal" trajectory at short travel times is of the second kind: the
2 s cubic circle peaks at about 0.48 m/s on a full lap (0.57 m/s in its first quarter), far
inside the limits, but with P = 50 N/m, D = 10 N s/m and a few kg the loop's natural
frequency (about 4 rad/s for 3 kg) sits right at the path's (pi rad/s) and the response cuts
the circle by many centimetres.

Approximations: the arm is a constant, configuration-independent Cartesian inertia (no
Coriolis terms, no coupling to the orientation loop, which the paths hold still); the joint
check uses the minimum-norm ``pinv(J)`` solution, whereas the thesis's ``tau = J^T F`` leaves
null-space motion to the dynamics; with a constant Jacobian ``ddq`` neglects ``dJ/dt dq``.

Gains are :class:`panda_sim.features.task_space_control.TaskSpaceGains`, the controller's own; only
``p_pos`` and ``d_pos`` matter here. Without ``inertia_kg`` the tracking check uses
:func:`neutral_cartesian_inertia_kg`, the Panda's Cartesian inertia at the neutral pose from
the identified model (about 4.3 kg along y, 5.1 kg along z, 11 kg along x: 4.7 kg for a circle
in the y-z plane), so the default call does check tracking; pass the arm's actual inertia
(:func:`cartesian_inertia_kg`) when it is known, or ``check_tracking=False`` to check the
limits only.

Cost: the prediction samples the path with at least ``min_samples`` points (more only if
the loop is faster than the path) and the settling tail relative to the loop's own time scale
(``0.2 / omega_n`` per step), with at most ``max_samples`` points in each, so its run time no
longer grows as ``1 / duration``; the slow-down search is skipped when the limits alone need
more than ``max_slow_down``.
"""
import functools
import math
from dataclasses import dataclass, field

import numpy as np

from panda_sim.model.operational_space import cartesian_inertia
from panda_sim.model.kinematics import T_flange_hand, geometric_jacobian, link_transforms
from panda_sim.model.panda_model import (
    CARTESIAN_MAX_ACCEL_MPS2,
    CARTESIAN_MAX_ANGULAR_SPEED_RADPS,
    CARTESIAN_MAX_SPEED_MPS,
    IDENTIFIED_INERTIALS,
    NEUTRAL_Q_RAD,
    PANDA_LIMITS,
)
from panda_sim.features.paths import time_scaled
from panda_sim.features.task_space_control import TaskSpaceGains

__all__ = [
    "CartesianLimits", "ClosedLoopModel", "TrackingPrediction",
    "FeasibilityResult", "cartesian_inertia_kg",
    "neutral_cartesian_inertia_kg", "predict_tracking",
    "predicted_tracking_error_m", "effective_inertia_kg", "dominant_frequency_radps",
    "check_path_feasibility", "time_scaled", "TaskSpaceGains",
]


# ----------------------------------------------------------------------------- parameter sets

@dataclass(frozen=True)
class CartesianLimits:
    """The Panda's Cartesian limits (Franka's control-parameters documentation)."""

    translation_velocity_mps: float = CARTESIAN_MAX_SPEED_MPS
    translation_acceleration_mps2: float = CARTESIAN_MAX_ACCEL_MPS2
    rotation_velocity_radps: float = CARTESIAN_MAX_ANGULAR_SPEED_RADPS


def _checked_gains(gains):
    """Validated :class:`TaskSpaceGains`, or ``ValueError`` naming what was passed."""
    if not isinstance(gains, TaskSpaceGains):
        raise ValueError(f"gains must be a panda_sim.features.task_space_control.TaskSpaceGains, got "
                         f"{type(gains).__name__} {gains!r}")
    return gains.validated()


# ----------------------------------------------------------------------------- closed loop

def _positive(name, value):
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return value


@dataclass(frozen=True)
class ClosedLoopModel:
    """``m ddx + D dx + P x = P r``: the thesis's PD law ``F = P (r - x) - D dx`` on a mass.

    Parameters
    ----------
    stiffness_npm : float
        ``P`` (N/m).
    damping_nspm : float
        ``D`` (N s/m), acting on the absolute velocity as in the thesis.
    inertia_kg : float
        Effective Cartesian mass ``m`` along the axis (kg).
    """

    stiffness_npm: float
    damping_nspm: float
    inertia_kg: float

    def __post_init__(self):
        object.__setattr__(self, "stiffness_npm", _positive("stiffness_npm", self.stiffness_npm))
        object.__setattr__(self, "damping_nspm", _positive("damping_nspm", self.damping_nspm))
        object.__setattr__(self, "inertia_kg", _positive("inertia_kg", self.inertia_kg))

    @property
    def natural_frequency_radps(self):
        """``omega_n = sqrt(P / m)`` (rad/s)."""
        return math.sqrt(self.stiffness_npm / self.inertia_kg)

    @property
    def damping_ratio(self):
        """``zeta = D / (2 sqrt(P m))``."""
        return self.damping_nspm / (2.0 * math.sqrt(self.stiffness_npm * self.inertia_kg))

    @property
    def bandwidth_radps(self):
        """Angular frequency where ``|H(jw)|`` falls to ``1/sqrt(2)`` (rad/s)."""
        z2 = self.damping_ratio ** 2
        return self.natural_frequency_radps * math.sqrt(
            1.0 - 2.0 * z2 + math.sqrt(4.0 * z2 ** 2 - 4.0 * z2 + 2.0))

    @property
    def low_frequency_lag_s(self):
        """``D / P``: how far behind a slow goal the response runs (s)."""
        return self.damping_nspm / self.stiffness_npm

    def frequency_response(self, omega_radps):
        """``H(jw) = P / (P - m w^2 + j D w)`` (complex, vectorised)."""
        w = np.asarray(omega_radps, dtype=float)
        return self.stiffness_npm / (self.stiffness_npm - self.inertia_kg * w ** 2
                                     + 1j * self.damping_nspm * w)

    def amplitude_ratio(self, omega_radps):
        """``|H(jw)|``: response amplitude over goal amplitude for a sinusoid."""
        return np.abs(self.frequency_response(omega_radps))

    def error_ratio(self, omega_radps):
        """``|1 - H(jw)|``: tracking-error amplitude over goal amplitude for a sinusoid."""
        return np.abs(1.0 - self.frequency_response(omega_radps))

    def phase_lag_rad(self, omega_radps):
        """``-arg H(jw)`` (rad, positive = behind)."""
        return -np.angle(self.frequency_response(omega_radps))


def cartesian_inertia_kg(jacobian, mass_matrix):
    """Translational Cartesian inertia (3x3, kg): the translational block of the exact 6x6
    ``Lambda = (J M^-1 J^T)^-1`` (:func:`~panda_sim.model.operational_space.cartesian_inertia`
    without regularisation), the inertia felt with the orientation held (the thesis's
    controller also servoes orientation). ``jacobian`` is 6xn (linear rows first),
    ``mass_matrix`` nxn.
    """
    return cartesian_inertia(jacobian, mass_matrix, regularisation=0.0)[0][:3, :3]


def _identified_mass_matrix(q_rad):
    """Joint-space mass matrix (7x7, kg m^2) of the identified model (Gaz et al. 2019).

    ``M = sum_b m_b Jv_b^T Jv_b + Jw_b^T R_b I_b R_b^T Jw_b`` over links 1-7, the hand and the
    fingers (placed at the hand's centre line 0.0584 m out, their opening ignored: 15 g
    each), with the DH kinematics. It agrees with PyBullet's ``calculateMassMatrix`` on the
    simulator's URDF to about 5e-5 kg m^2.
    """
    Ts = link_transforms(q_rad)  # panda_link1 ... panda_link7, then the flange
    hand = Ts[7] @ T_flange_hand()
    fingers = hand.copy()
    fingers[:3, 3] = hand[:3, 3] + 0.0584 * hand[:3, 2]
    bodies = [(f"panda_link{i + 1}", Ts[i], i + 1) for i in range(7)]
    bodies += [("panda_hand", hand, 7), ("panda_leftfinger", fingers, 7),
               ("panda_rightfinger", fingers, 7)]
    axes = [T[:3, 2] for T in Ts[:7]]
    origins = [T[:3, 3] for T in Ts[:7]]
    M = np.zeros((7, 7))
    for name, T, moved_by in bodies:
        inertial = IDENTIFIED_INERTIALS[name]
        R = T[:3, :3]
        com = T[:3, 3] + R @ np.asarray(inertial.com_m)
        Jv, Jw = np.zeros((3, 7)), np.zeros((3, 7))
        for i in range(moved_by):
            Jv[:, i] = np.cross(axes[i], com - origins[i])
            Jw[:, i] = axes[i]
        ixx, iyy, izz, ixy, ixz, iyz = inertial.inertia
        I_link = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        M += inertial.mass_kg * Jv.T @ Jv + Jw.T @ (R @ I_link @ R.T) @ Jw
    return M


@functools.lru_cache(maxsize=1)
def _neutral_inertia():
    q = NEUTRAL_Q_RAD
    inertia = cartesian_inertia_kg(geometric_jacobian(q), _identified_mass_matrix(q))
    inertia = 0.5 * (inertia + inertia.T)
    inertia.setflags(write=False)
    return inertia


def neutral_cartesian_inertia_kg():
    """The Panda's translational Cartesian inertia at the neutral pose (3x3, kg, base frame).

    ``cartesian_inertia_kg(J, M)`` at franka_ros_interface's neutral pose
    (``panda_model.NEUTRAL_Q_RAD``) for the panda_hand point (panda_simulator's EE), with the
    DH Jacobian and the identified model's mass matrix: about ``diag(11.0, 4.3, 5.1)`` kg
    with a 1.1 kg x-z coupling, i.e. 4.7 kg along a circle in the y-z plane. The default of
    :func:`check_path_feasibility` and :func:`predict_tracking` when no inertia is given.
    Computed once (a few ms); returns a copy.
    """
    return _neutral_inertia().copy()


def _modal_masses(inertia_kg):
    """Masses and orthonormal directions of a scalar or 3x3 SPD inertia."""
    inertia = np.asarray(inertia_kg, dtype=float)
    if inertia.ndim == 0:
        return np.full(3, _positive("inertia_kg", inertia)), np.eye(3)
    if inertia.shape != (3, 3) or not np.all(np.isfinite(inertia)):
        raise ValueError(f"inertia_kg must be a positive number or a 3x3 matrix, got shape "
                         f"{inertia.shape}")
    if not np.allclose(inertia, inertia.T, rtol=1e-6, atol=1e-9):
        raise ValueError("a 3x3 inertia_kg must be symmetric")
    masses, directions = np.linalg.eigh(inertia)
    if masses[0] <= 0.0:
        raise ValueError(f"a 3x3 inertia_kg must be positive definite, eigenvalues {masses}")
    return masses, directions


def _expm(matrix):
    """Matrix exponential by scaling and squaring a Taylor series (small matrices)."""
    norm = np.linalg.norm(matrix, 1)
    squarings = max(0, int(math.ceil(math.log2(norm))) + 1) if norm > 0.5 else 0
    a = matrix / 2.0 ** squarings
    result = np.eye(matrix.shape[0])
    term = np.eye(matrix.shape[0])
    for k in range(1, 18):
        term = term @ a / k
        result = result + term
    for _ in range(squarings):
        result = result @ result
    return result


def _first_order_hold(model, dt_s):
    """Exact discretisation of the error dynamics for an input linear between samples.

    State ``z = [e, de]`` with ``dde = -(P/m) e - (D/m) de + u``; returns ``Phi, G0, G1`` such
    that ``z[k+1] = Phi z[k] + G0 u[k] + G1 (u[k+1] - u[k])``.
    """
    m, p, d = model.inertia_kg, model.stiffness_npm, model.damping_nspm
    augmented = np.zeros((4, 4))
    augmented[:2, :2] = np.array([[0.0, 1.0], [-p / m, -d / m]]) * dt_s
    augmented[:2, 2] = np.array([0.0, 1.0]) * dt_s
    augmented[2, 3] = 1.0
    e = _expm(augmented)
    return e[:2, :2], e[:2, 2], e[:2, 3]


@dataclass(frozen=True)
class TrackingPrediction:
    """What the linear closed-loop model predicts for a path.

    Attributes
    ----------
    time_s : (n,) array
        Sample times, from 0 to past the path's end (the settling tail).
    reference_m, response_m : (n, 3) arrays
        The goal (held after the end) and the predicted end-effector position.
    """

    time_s: np.ndarray
    reference_m: np.ndarray
    response_m: np.ndarray
    path_duration_s: float

    @property
    def error_m(self):
        """``|r(t) - x(t)|`` (m) at each sample."""
        return np.linalg.norm(self.reference_m - self.response_m, axis=-1)

    @property
    def max_error_m(self):
        """Largest distance to the goal at the same time (m)."""
        return float(np.max(self.error_m))

    def contour_error_m(self, max_points=1000, max_vertices=2000):
        """Distance of response samples to the goal's curve (m).

        At most ``max_points`` response samples (evenly decimated) are measured against the
        polyline through at most ``max_vertices`` samples of the goal: nearest vertex first,
        then the exact distance to the two segments meeting there.
        """
        step = max(1, int(math.ceil(len(self.time_s) / max_points)))
        points = self.response_m[::step]
        curve = self.reference_m[self.time_s <= self.path_duration_s]
        curve_step = max(1, int(math.ceil(len(curve) / max_vertices)))
        curve = np.vstack([curve[::curve_step], curve[-1:]])
        squared = (np.sum(points ** 2, axis=1)[:, None] + np.sum(curve ** 2, axis=1)[None, :]
                   - 2.0 * points @ curve.T)
        nearest = np.argmin(squared, axis=1)
        best = np.sum((points - curve[nearest]) ** 2, axis=1)
        for offset in (-1, 0):  # the segments [nearest - 1, nearest] and [nearest, nearest + 1]
            a_index = np.clip(nearest + offset, 0, len(curve) - 2)
            a, b = curve[a_index], curve[a_index + 1]
            ab = b - a
            length2 = np.sum(ab ** 2, axis=1)
            along = np.clip(np.sum((points - a) * ab, axis=1) / np.where(length2 > 0, length2, 1),
                            0.0, 1.0)
            best = np.minimum(best, np.sum((points - a - along[:, None] * ab) ** 2, axis=1))
        return np.sqrt(best)

    @property
    def max_contour_error_m(self):
        """Largest distance of the response from the goal's curve (m): the loss of shape."""
        return float(np.max(self.contour_error_m()))


def predict_tracking(path, stiffness_npm=None, damping_nspm=None, inertia_kg=None,
                     min_samples=2000, settle=True, *, gains=None, max_samples=20000):
    """Integrate ``m ddx + D dx + P x = P r(t)`` exactly along ``path`` (per principal axis).

    The arm starts at rest on the path's start point. ``inertia_kg`` is a number or a 3x3
    symmetric positive definite matrix; with isotropic gains the loop decouples along its
    eigenvectors. The input ``dd r + (D/m) dr`` is treated as linear between samples.

    Parameters
    ----------
    path : CartesianPath
    stiffness_npm, damping_nspm : float
        ``P`` (N/m) and ``D`` (N s/m); or give ``gains`` instead.
    inertia_kg : float or (3, 3) array, optional
        Cartesian translational inertia at the path's pose (kg); default
        :func:`neutral_cartesian_inertia_kg`.
    min_samples : int
        At least this many steps over the path (more if the loop is fast: a step is at most
        ``0.2 / omega_n``).
    settle : bool
        Also simulate after the end until the error has decayed (``4 / (zeta omega_n)``),
        in steps of ``0.2 / omega_n`` (the goal is still there, so only the loop's time scale
        matters).
    gains : TaskSpaceGains, keyword only
        The controller's gains: ``P = gains.p_pos``, ``D = gains.d_pos``.
    max_samples : int, keyword only
        At most this many steps over the path and again over the tail; the steps get longer
        instead (the discretisation is exact for any step, only the input's linear
        interpolation coarsens). Bounds the run time for any duration.

    Returns
    -------
    TrackingPrediction
        Its ``time_s`` is uniform over the path and coarser over the tail.

    Raises
    ------
    ValueError
        On non-positive gains or inertia, wrong gains, or a path with a non-positive duration
        or non-finite values.
    """
    if gains is not None:
        if stiffness_npm is not None or damping_nspm is not None:
            raise ValueError("give either gains or stiffness_npm and damping_nspm, not both")
        g = _checked_gains(gains)
        stiffness_npm, damping_nspm = g.p_pos, g.d_pos
    elif stiffness_npm is None or damping_nspm is None:
        raise ValueError("predict_tracking needs gains=TaskSpaceGains(...) or both "
                         "stiffness_npm and damping_nspm")
    if inertia_kg is None:
        inertia_kg = _neutral_inertia()
    masses, directions = _modal_masses(inertia_kg)
    models = [ClosedLoopModel(stiffness_npm, damping_nspm, m) for m in masses]
    omega_max = max(mo.natural_frequency_radps for mo in models)
    decay_min = min(mo.damping_ratio * mo.natural_frequency_radps for mo in models)
    duration = float(path.duration_s)
    if not (math.isfinite(duration) and duration > 0.0):
        raise ValueError(f"the path's duration must be finite and > 0, got {duration!r} s")
    min_samples = max(int(min_samples), 10)
    max_samples = max(int(max_samples), min_samples)
    dt_loop = 0.2 / omega_max
    n_path = min(max(min_samples, int(math.ceil(duration / dt_loop))), max_samples)
    t = np.linspace(0.0, duration, n_path + 1)
    dt = duration / n_path
    n_tail, dt_tail = 0, dt_loop
    if settle:
        tail_s = 4.0 / decay_min
        n_tail = min(int(math.ceil(tail_s / dt_loop)), max_samples)
        dt_tail = tail_s / n_tail
        t = np.concatenate([t, duration + dt_tail * np.arange(1, n_tail + 1)])
    r = path.position(t)
    dr = path.velocity(t[:n_path + 1])
    ddr = path.acceleration(t[:n_path + 1])
    if not (np.all(np.isfinite(r)) and np.all(np.isfinite(dr)) and np.all(np.isfinite(ddr))):
        raise ValueError("the path gives non-finite positions, velocities or accelerations")
    # Modal coordinates: columns of `directions` are the principal axes.
    dr_modal = dr @ directions
    ddr_modal = ddr @ directions
    e_modal = np.empty((t.size, 3))
    for i, model in enumerate(models):
        phi, g0, g1 = _first_order_hold(model, dt)
        u = ddr_modal[:, i] + (model.damping_nspm / model.inertia_kg) * dr_modal[:, i]
        drive = np.outer(u[:-1], g0) + np.outer(np.diff(u), g1)
        p00, p01, p10, p11 = phi.ravel().tolist()
        e, de = 0.0, float(dr_modal[0, i])  # at rest on the start point: e = 0, de = dr(0)
        column = [e]
        for d0, d1 in zip(drive[:, 0].tolist(), drive[:, 1].tolist()):
            e, de = p00 * e + p01 * de + d0, p10 * e + p11 * de + d1
            column.append(e)
        if n_tail:  # the goal rests at the end point: the error decays freely (u = 0)
            p00, p01, p10, p11 = _first_order_hold(model, dt_tail)[0].ravel().tolist()
            for _ in range(n_tail):
                e, de = p00 * e + p01 * de, p10 * e + p11 * de
                column.append(e)
        e_modal[:, i] = column
    response = r - e_modal @ directions.T
    return TrackingPrediction(t, r, response, duration)


def predicted_tracking_error_m(path, stiffness_npm=None, damping_nspm=None, inertia_kg=None, *,
                               gains=None):
    """Largest predicted ``|r(t) - x(t)|`` (m) for the PD law on a Cartesian mass.

    For a sinusoid of angular frequency ``w`` and amplitude ``A`` in steady state this is
    ``A |1 - H(jw)|``; see :func:`predict_tracking` for the model and its arguments.
    """
    return predict_tracking(path, stiffness_npm, damping_nspm, inertia_kg,
                            gains=gains).max_error_m


def effective_inertia_kg(path, inertia_kg, samples=2001):
    """The inertia the path's motion sees: ``sum v^T Lambda v / sum |v|^2`` (kg).

    Equal to ``inertia_kg`` for a scalar; for a 3x3 inertia it weights each direction by how
    much the path moves along it (so a path in the y-z plane ignores the x mass).
    """
    masses, directions = _modal_masses(inertia_kg)
    v = path.velocity(np.linspace(0.0, path.duration_s, int(samples))) @ directions
    weights = np.sum(v ** 2, axis=0)
    if not np.sum(weights) > 0.0:
        return float(np.max(masses))
    return float(weights @ masses / np.sum(weights))


def dominant_frequency_radps(path, samples=4096):
    """Angular frequency of the peak of the path's velocity spectrum (rad/s), DC excluded."""
    t = np.linspace(0.0, path.duration_s, int(samples))
    v = path.velocity(t)
    padded = 8 * len(t)
    power = np.sum(np.abs(np.fft.rfft(v - v.mean(axis=0), n=padded, axis=0)) ** 2, axis=1)
    freqs = 2.0 * math.pi * np.fft.rfftfreq(padded, d=t[1] - t[0])
    return float(freqs[1:][np.argmax(power[1:])])


# ----------------------------------------------------------------------------- the check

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


def _limit_ratios(path, times, cartesian_limits, joint_limits, jacobian, q0_rad):
    """Peak-over-limit ratios; returns (ratios dict, metrics dict, notes list)."""
    v = path.velocity(times)
    a = path.acceleration(times)
    angular = getattr(path, "angular_velocity", None)
    w = angular(times) if callable(angular) else np.zeros_like(v)
    metrics = {
        "peak_speed_mps": float(np.max(np.linalg.norm(v, axis=-1))),
        "peak_acceleration_mps2": float(np.max(np.linalg.norm(a, axis=-1))),
        "peak_angular_speed_radps": float(np.max(np.linalg.norm(w, axis=-1))),
    }
    ratios = {
        "translation speed": (metrics["peak_speed_mps"]
                              / cartesian_limits.translation_velocity_mps, 1),
        "translation acceleration": (metrics["peak_acceleration_mps2"]
                                     / cartesian_limits.translation_acceleration_mps2, 2),
        "rotation speed": (metrics["peak_angular_speed_radps"]
                           / cartesian_limits.rotation_velocity_radps, 1),
    }
    notes = []
    if jacobian is None:
        notes.append("joint limits not checked: no Jacobian given")
        return ratios, metrics, notes
    twist = np.concatenate([v, w], axis=-1)
    accel = np.concatenate([a, np.zeros_like(a)], axis=-1)
    dq_max = np.asarray(joint_limits.dq_max_radps, dtype=float)
    ddq_max = np.asarray(joint_limits.ddq_max_radps2, dtype=float)
    if callable(jacobian):
        if q0_rad is None:
            raise ValueError("a Jacobian function q -> J needs q0_rad, the joint position at "
                             "the path's start")
        q = np.asarray(q0_rad, dtype=float).copy()
        qs, dqs = [q.copy()], []
        for k in range(len(times)):
            dq = _joint_rates(jacobian(q), twist[k])
            dqs.append(dq)
            if k + 1 < len(times):
                dt = times[k + 1] - times[k]
                predictor = q + dt * dq
                q = q + 0.5 * dt * (dq + _joint_rates(jacobian(predictor), twist[k + 1]))
                qs.append(q.copy())
        qs, dqs = np.array(qs), np.array(dqs)
        ddqs = np.gradient(dqs, times, axis=0)
        q_min = np.asarray(joint_limits.q_min_rad, dtype=float)
        q_max = np.asarray(joint_limits.q_max_rad, dtype=float)
        outside = (qs < q_min) | (qs > q_max)
        metrics["joint_position_outside"] = bool(np.any(outside))
        if np.any(outside):
            joint = int(np.argmax(np.any(outside, axis=0))) + 1
            ratios[f"joint {joint} position range"] = (math.inf, 0)
        notes.append("joint rates from pinv(J(q)) integrated along the path from q0_rad "
                     "(minimum-norm, no null-space motion)")
    else:
        dqs = _joint_rates(np.asarray(jacobian, dtype=float), twist)
        ddqs = _joint_rates(np.asarray(jacobian, dtype=float), accel)
        notes.append("joint rates from pinv(J) at one pose: ddq = pinv(J) a neglects "
                     "dJ/dt dq")
    dq_ratio = np.max(np.abs(dqs), axis=0) / dq_max
    ddq_ratio = np.max(np.abs(ddqs), axis=0) / ddq_max
    metrics["joint_velocity_ratio"] = float(np.max(dq_ratio))
    metrics["joint_acceleration_ratio"] = float(np.max(ddq_ratio))
    j_v, j_a = int(np.argmax(dq_ratio)), int(np.argmax(ddq_ratio))
    ratios[f"joint {j_v + 1} velocity"] = (float(dq_ratio[j_v]), 1)
    ratios[f"joint {j_a + 1} acceleration"] = (float(ddq_ratio[j_a]), 2)
    return ratios, metrics, notes


def _joint_rates(jacobian, twist):
    """``pinv(J) twist`` for one J and one or many twists (6 or 3 rows)."""
    J = np.asarray(jacobian, dtype=float)
    if J.ndim != 2 or J.shape[0] not in (3, 6):
        raise ValueError(f"the Jacobian must be 3xn or 6xn, got shape {J.shape}")
    x = np.asarray(twist, dtype=float)[..., :J.shape[0]]
    return x @ np.linalg.pinv(J).T


def _limit_factor(ratios):
    """Smallest time scale making every ratio <= 1 (``ratio ** (1/power)``)."""
    factor = 1.0
    for ratio, power in ratios.values():
        if power == 0 and ratio > 1.0:
            return math.inf
        if power and ratio > 1.0:
            factor = max(factor, ratio ** (1.0 / power))
    return factor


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
        :func:`cartesian_inertia_kg`. Default: :func:`neutral_cartesian_inertia_kg`, the
        Panda at its neutral pose (noted in the result). The prediction uses the full
        matrix; the reported omega_n and zeta use the :func:`effective_inertia_kg` along the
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
    ratios, limit_metrics, limit_notes = _limit_ratios(path, times, cartesian_limits,
                                                       joint_limits, jacobian, q0_rad)
    metrics.update(limit_metrics)
    notes.extend(limit_notes)
    limit_factor = _limit_factor(ratios)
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
            inertia_kg = _neutral_inertia()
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
