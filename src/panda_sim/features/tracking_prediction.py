"""What the thesis's task-space PD tracks: its closed loop on the arm's Cartesian inertia, as a
linear time-invariant model, and that model integrated exactly along a path.

The thesis's task-space law ``F = P (r - x) - D dx`` acting on the arm's Cartesian inertia
``Lambda`` is, per axis, the closed loop ``Lambda ddx + D dx + P x = P r``: natural frequency
``omega_n = sqrt(P / Lambda)``, damping ratio ``zeta = D / (2 sqrt(P Lambda))``, and
``H(s) = P / (Lambda s^2 + D s + P)`` (:class:`ClosedLoopModel`). A sinusoid of angular
frequency ``w`` comes out with amplitude ratio ``|H(jw)|`` and the error ``r - x`` has
amplitude ratio ``|1 - H(jw)|``; at low frequency the response lags by ``D / P`` seconds (0.2 s
with the thesis's gains). :func:`predict_tracking` integrates that model exactly along the
path (per principal axis of a 3x3 inertia), giving the tracking error (distance to the goal at
the same time) and the contour error (distance to the goal's curve: how much the *shape* is
lost).

Approximations: the arm is a constant, configuration-independent Cartesian inertia (no
Coriolis terms, no coupling to the orientation loop, which the paths hold still). Without
``inertia_kg`` the Panda's at the neutral pose
(:func:`~panda_sim.features.arm_inertia.neutral_cartesian_inertia_kg`) is used.

Cost: the prediction samples the path with at least ``min_samples`` points (more only if
the loop is faster than the path) and the settling tail relative to the loop's own time scale
(``0.2 / omega_n`` per step), with at most ``max_samples`` points in each, so its run time is
bounded for any duration. No ROS.
"""
import math
from dataclasses import dataclass

import numpy as np

from panda_sim.features.arm_inertia import neutral_cartesian_inertia_kg
from panda_sim.features.task_space_control import TaskSpaceGains

__all__ = [
    "ClosedLoopModel", "TrackingPrediction", "predict_tracking", "predicted_tracking_error_m",
    "effective_inertia_kg", "dominant_frequency_radps",
]


def _checked_gains(gains):
    """Validated :class:`TaskSpaceGains`, or ``ValueError`` naming what was passed."""
    if not isinstance(gains, TaskSpaceGains):
        raise ValueError(f"gains must be a panda_sim.features.task_space_control.TaskSpaceGains, got "
                         f"{type(gains).__name__} {gains!r}")
    return gains.validated()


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
        :func:`~panda_sim.features.arm_inertia.neutral_cartesian_inertia_kg`.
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
        inertia_kg = neutral_cartesian_inertia_kg()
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
