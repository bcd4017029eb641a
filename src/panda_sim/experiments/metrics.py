"""The figures of the thesis's experiments, from arrays (no rospy, no bag, no plotting).

Every function takes time series as numpy arrays (times in s, positions in m, forces in N,
velocities in m/s) and returns plain floats or arrays, so the same code serves the
``reproduce`` command, ``plot_bag`` on a user's own bag and the unit tests. The bag reading and
the figures live in :mod:`panda_sim.ros.experiment_bags` and :mod:`panda_sim.experiments.analysis`.
"""
from dataclasses import dataclass
from typing import Optional

import numpy as np


def _as_series(t_s, x):
    t = np.asarray(t_s, float)
    v = np.asarray(x, float)
    if t.ndim != 1 or v.shape[:1] != t.shape:
        raise ValueError(f"times {t.shape} and values {v.shape} do not match")
    return t, v


def rms(x):
    """Root mean square of a scalar series (nan for an empty one)."""
    x = np.asarray(x, float)
    return float(np.sqrt(np.mean(x * x))) if x.size else float("nan")


def window_mask(t_s, start_s, end_s):
    """Samples with ``start_s <= t <= end_s``."""
    t = np.asarray(t_s, float)
    return (t >= start_s - 1e-9) & (t <= end_s + 1e-9)


def window_mean(t_s, x, start_s, end_s):
    """The mean of ``x`` (per column) over the window: the settled value of a step response.

    Raises ValueError when no sample falls in the window."""
    t, v = _as_series(t_s, x)
    m = window_mask(t, start_s, end_s)
    if not m.any():
        raise ValueError(f"no sample in the window [{start_s}, {end_s}] s")
    return v[m].mean(axis=0)


def detection_ratio(detected_n, applied_n):
    """The detected force along the applied force's direction, as a share of its magnitude
    (the thesis's "97 % of the real one"), and the largest component across it as a share of
    the magnitude (its "spreading into the other two components")."""
    detected = np.asarray(detected_n, float)
    applied = np.asarray(applied_n, float)
    mag = float(np.linalg.norm(applied))
    if mag == 0.0:
        raise ValueError("the applied force is zero")
    u = applied / mag
    along = float(detected @ u)
    across = detected - along * u
    axis = int(np.argmax(np.abs(applied)))
    others = [i for i in range(3) if i != axis]
    return along / mag, float(np.max(np.abs(across[others]))) / mag


def velocity_from_positions(t_s, position_m):
    """EE velocity by central differences (one-sided at the ends); positions (N, 3), times
    non-decreasing (a repeated time gets the velocity of its first sample)."""
    t, x = _as_series(t_s, position_m)
    # a repeated stamp (a state published again while paused) would divide by zero
    tu, first, inverse = np.unique(t, return_index=True, return_inverse=True)
    if tu.size < 2:
        return np.zeros_like(x)
    return np.gradient(x[first], tu, axis=0)[inverse]


def interpolate(t_query_s, t_s, x):
    """``x`` (N,) or (N, k) linearly interpolated at ``t_query_s``."""
    t, v = _as_series(t_s, x)
    tq = np.asarray(t_query_s, float)
    if v.ndim == 1:
        return np.interp(tq, t, v)
    return np.stack([np.interp(tq, t, v[:, i]) for i in range(v.shape[1])], axis=1)


def tracking_errors_m(t_desired_s, desired_m, t_actual_s, actual_m):
    """Distance between the desired points and the actual position at the same times (the
    actual trajectory interpolated; desired samples outside its time span are dropped)."""
    td, xd = _as_series(t_desired_s, desired_m)
    ta, xa = _as_series(t_actual_s, actual_m)
    keep = (td >= ta[0]) & (td <= ta[-1])
    return np.linalg.norm(interpolate(td[keep], ta, xa) - xd[keep], axis=1)


def distance_to_sphere_surface_m(position_m, center_m, radius_m):
    """Signed distance of each position to the sphere's surface: > 0 outside (beyond the
    boundary), < 0 inside (the thesis's Fig. 5.2 plots this, negative from below)."""
    x = np.atleast_2d(np.asarray(position_m, float))
    return np.linalg.norm(x - np.asarray(center_m, float), axis=1) - float(radius_m)


def displacement_m(position_m, origin_m):
    """Distance of each position from ``origin_m``."""
    x = np.atleast_2d(np.asarray(position_m, float))
    return np.linalg.norm(x - np.asarray(origin_m, float), axis=1)


def operator_work_j(t_s, force_n, velocity_mps):
    """The work the operator does on the tool, the integral of F . v dt (trapezoids)."""
    t, f = _as_series(t_s, force_n)
    _, v = _as_series(t_s, velocity_mps)
    power = np.einsum("ij,ij->i", f, v)
    if t.size < 2:
        return 0.0
    return float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t)))


def peak_norm(x):
    """Largest row norm of (N, 3) vectors (0 for an empty series)."""
    x = np.atleast_2d(np.asarray(x, float))
    return float(np.linalg.norm(x, axis=1).max()) if x.size else 0.0


def force_to_move_n(t_s, force_n, position_m, origin_m, distance_m):
    """The largest |F| applied until the tool first is ``distance_m`` from ``origin_m``
    (None if it never gets that far): the peak force an operator needs to move it so far."""
    t, f = _as_series(t_s, force_n)
    _, x = _as_series(t_s, position_m)
    d = displacement_m(x, origin_m)
    reached = np.nonzero(d >= distance_m)[0]
    if reached.size == 0:
        return None
    k = int(reached[0])
    return float(np.linalg.norm(f[:k + 1], axis=1).max())


def overshoot_after_release_m(t_s, position_m, release_s, direction):
    """How much further the tool travels along ``direction`` after the force is released
    (the largest progress beyond the release position, >= 0)."""
    t, x = _as_series(t_s, position_m)
    u = np.asarray(direction, float)
    u = u / np.linalg.norm(u)
    after = t >= release_s
    if not after.any():
        return 0.0
    x_release = interpolate([release_s], t, x)[0]
    progress = (x[after] - x_release) @ u
    return float(max(0.0, progress.max()))


def step_interval_s(t_s, values, threshold):
    """First and last time |values| (per row) exceeds ``threshold``: the applied push's span
    (None, None if never)."""
    t, v = _as_series(t_s, values)
    mag = np.linalg.norm(np.atleast_2d(v), axis=1) if v.ndim > 1 else np.abs(v)
    on = np.nonzero(mag > threshold)[0]
    if on.size == 0:
        return None, None
    return float(t[on[0]]), float(t[on[-1]])


@dataclass(frozen=True)
class PushFigures:
    """What one push does to the tool, from the operator's side."""
    work_j: float                  # integral of F . v over the push (and until rest)
    peak_speed_mps: float
    displacement_m: float          # at the end of the push
    max_displacement_m: float
    overshoot_m: float             # further travel along the push after release
    force_to_move_10cm_n: Optional[float]


def push_figures(t_s, force_n, position_m, release_s, origin_m=None, move_distance_m=0.1):
    """The figures of experiment 6 for one push (force and position sampled together)."""
    t, f = _as_series(t_s, force_n)
    _, x = _as_series(t_s, position_m)
    x0 = x[0] if origin_m is None else np.asarray(origin_m, float)
    v = velocity_from_positions(t, x)
    f_sum = f.sum(axis=0)
    direction = f_sum if np.linalg.norm(f_sum) > 0 else np.array([1.0, 0.0, 0.0])
    release_x = interpolate([release_s], t, x)[0]
    return PushFigures(
        work_j=operator_work_j(t, f, v),
        peak_speed_mps=peak_norm(v),
        displacement_m=float(np.linalg.norm(release_x - x0)),
        max_displacement_m=float(displacement_m(x, x0).max()),
        overshoot_m=overshoot_after_release_m(t, x, release_s, direction),
        force_to_move_10cm_n=force_to_move_n(t, f, x, x0, move_distance_m),
    )


def first_time(t_s, condition):
    """Time of the first sample where ``condition`` holds (None if never)."""
    t = np.asarray(t_s, float)
    idx = np.nonzero(np.asarray(condition, bool))[0]
    return float(t[idx[0]]) if idx.size else None


def contour_errors_m(actual_m, curve_m, chunk=2048):
    """Distance of each actual position to the nearest segment of the polyline ``curve_m``
    (the shape error, whatever the timing: a lagging but round circle scores 0)."""
    x = np.atleast_2d(np.asarray(actual_m, float))
    c = np.atleast_2d(np.asarray(curve_m, float))
    if c.shape[0] == 1:
        return np.linalg.norm(x - c[0], axis=1)
    a, b = c[:-1], c[1:]
    ab = b - a
    ab2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-18)
    out = np.empty(x.shape[0])
    for s in range(0, x.shape[0], chunk):
        p = x[s:s + chunk, None, :]                                  # (n, 1, 3)
        u = np.clip(np.einsum("nij,ij->ni", p - a[None], ab) / ab2, 0.0, 1.0)
        nearest = a[None] + u[..., None] * ab[None]
        out[s:s + chunk] = np.linalg.norm(p - nearest, axis=2).min(axis=1)
    return out
