"""The cubic polynomial law of thesis eq. 4.3-4.4 and piecewise compositions of it.

Eq. 4.3 is ``q(t) = a0 + a1 t + a2 t^2 + a3 t^3``; eq. 4.4 fixes the four coefficients from the
boundary conditions ``q(t0) = q0, dq(t0) = v0, q(tf) = qf, dq(tf) = vf``. The thesis writes its
coefficients in *absolute* time (e.g. ``y = 0.15948111 - 0.27 t + 0.072 t^2 - 0.0048 t^3`` on
``[2.5, 7.5] s``); :func:`solve_cubic_coefficients` reproduces them by solving eq. 4.4 literally.
For evaluation :class:`CubicSegment` uses the same polynomial written in local time
``tau = t - t0``, which is better conditioned when ``t0`` is large.

:class:`PiecewiseCubic` strings segments together in time and, by default, rejects a
composition that is not continuous in position and velocity at its joints.

Units: whatever unit ``q`` carries (m, rad) per second; times are seconds. Everything is
vectorised over time: ``t`` may be a scalar or any array, results have ``t``'s shape.

A cubic must last at least :data:`MIN_DURATION_S` (1 us): its coefficients divide by the
duration cubed, which overflows below about 1e-103 s, and far above that a micro-second
rest-to-rest move already needs accelerations no arm can give.
"""
import bisect
from dataclasses import dataclass, field

import numpy as np

from panda_sim.model.validation import number

#: Shortest duration (s) of one cubic; shorter ones are refused with ``ValueError``.
MIN_DURATION_S = 1e-6


def _require_duration(t0_s, tf_s, what):
    """Refuse an interval shorter than :data:`MIN_DURATION_S` (or reversed)."""
    if not tf_s - t0_s >= MIN_DURATION_S:
        raise ValueError(
            f"{what} needs tf_s - t0_s >= {MIN_DURATION_S:g} s (a positive duration), got "
            f"t0_s={t0_s}, tf_s={tf_s}")


def solve_cubic_coefficients(t0_s, tf_s, q0, qf, v0=0.0, vf=0.0):
    """Solve thesis eq. 4.4 for the absolute-time coefficients ``a0..a3`` of eq. 4.3.

    Parameters
    ----------
    t0_s, tf_s : float
        Start and end time (s), ``tf_s > t0_s``.
    q0, qf : float
        Position at ``t0_s`` and at ``tf_s``.
    v0, vf : float
        Velocity at ``t0_s`` and at ``tf_s`` (per second).

    Returns
    -------
    numpy.ndarray
        ``[a0, a1, a2, a3]`` such that ``q(t) = a0 + a1 t + a2 t^2 + a3 t^3``.

    Raises
    ------
    ValueError
        If a value is not finite or the interval is shorter than :data:`MIN_DURATION_S`
        (including empty or reversed).
    """
    for name, value in (("t0_s", t0_s), ("tf_s", tf_s), ("q0", q0), ("qf", qf),
                        ("v0", v0), ("vf", vf)):
        number(name, value)
    _require_duration(float(t0_s), float(tf_s), "the cubic")
    t0, tf = float(t0_s), float(tf_s)
    matrix = np.array([
        [1.0, t0, t0 ** 2, t0 ** 3],
        [0.0, 1.0, 2.0 * t0, 3.0 * t0 ** 2],
        [1.0, tf, tf ** 2, tf ** 3],
        [0.0, 1.0, 2.0 * tf, 3.0 * tf ** 2],
    ])
    return np.linalg.solve(matrix, np.array([q0, v0, qf, vf], dtype=float))


@dataclass(frozen=True)
class CubicSegment:
    """One cubic of eq. 4.3 on ``[t0_s, tf_s]`` with the boundary conditions of eq. 4.4.

    Parameters
    ----------
    t0_s, tf_s : float
        Start and end time (s), ``tf_s - t0_s >= MIN_DURATION_S``.
    q0, qf : float
        Position at the start and at the end.
    v0, vf : float
        Velocity at the start and at the end (default 0: rest to rest, as in the thesis).

    Raises
    ------
    ValueError
        A value that is not finite, or a duration shorter than :data:`MIN_DURATION_S`.

    Notes
    -----
    The polynomial is evaluated for any ``t``, also outside ``[t0_s, tf_s]`` (it is the
    mathematical cubic); holding a value outside the interval is :class:`PiecewiseCubic`'s job.
    """

    t0_s: float
    tf_s: float
    q0: float
    qf: float
    v0: float = 0.0
    vf: float = 0.0
    _local: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        for name in ("t0_s", "tf_s", "q0", "qf", "v0", "vf"):
            value = getattr(self, name)
            number(name, value)
            object.__setattr__(self, name, float(value))
        _require_duration(self.t0_s, self.tf_s, "a cubic segment")
        h = self.tf_s - self.t0_s
        d = self.qf - self.q0
        c2 = (3.0 * d - (2.0 * self.v0 + self.vf) * h) / h ** 2
        c3 = (-2.0 * d + (self.v0 + self.vf) * h) / h ** 3
        object.__setattr__(self, "_local", (self.q0, self.v0, c2, c3))

    @classmethod
    def from_coefficients(cls, t0_s, tf_s, coefficients):
        """Build the segment whose absolute-time coefficients are ``[a0, a1, a2, a3]``.

        This is how a polynomial copied from the thesis (e.g. ``z = 0.55 + 0.036 t^2 -
        0.0048 t^3`` on ``[0, 5] s``) becomes a segment.
        """
        a = np.asarray(coefficients, dtype=float)
        if a.shape != (4,):
            raise ValueError(f"expected 4 coefficients a0..a3, got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"coefficients must be finite, got {a.tolist()}")
        q = np.polynomial.polynomial.polyval
        dq = np.polynomial.polynomial.polyder(a)
        return cls(t0_s, tf_s, q(t0_s, a), q(tf_s, a), q(t0_s, dq), q(tf_s, dq))

    @property
    def duration_s(self):
        """Length of the interval (s)."""
        return self.tf_s - self.t0_s

    @property
    def coefficients_local(self):
        """``[c0, c1, c2, c3]`` of ``q = c0 + c1 tau + c2 tau^2 + c3 tau^3``, ``tau = t - t0_s``."""
        return np.array(self._local)

    @property
    def coefficients_absolute(self):
        """``[a0, a1, a2, a3]`` of eq. 4.3 in absolute time (the thesis's form)."""
        return solve_cubic_coefficients(self.t0_s, self.tf_s, self.q0, self.qf, self.v0, self.vf)

    def position(self, t_s):
        """Position at time(s) ``t_s``."""
        c0, c1, c2, c3 = self._local
        tau = np.asarray(t_s, dtype=float) - self.t0_s
        return c0 + tau * (c1 + tau * (c2 + tau * c3))

    def velocity(self, t_s):
        """Velocity (per second) at time(s) ``t_s``."""
        _, c1, c2, c3 = self._local
        tau = np.asarray(t_s, dtype=float) - self.t0_s
        return c1 + tau * (2.0 * c2 + tau * 3.0 * c3)

    def acceleration(self, t_s):
        """Acceleration (per second squared) at time(s) ``t_s``."""
        _, _, c2, c3 = self._local
        tau = np.asarray(t_s, dtype=float) - self.t0_s
        return 2.0 * c2 + 6.0 * c3 * tau

    @property
    def jerk(self):
        """The constant third derivative (per second cubed)."""
        return 6.0 * self._local[3]

    def peak_speed(self):
        """Largest ``|velocity|`` on ``[t0_s, tf_s]`` (at an end or at the parabola's vertex)."""
        _, c1, c2, c3 = self._local
        candidates = [self.t0_s, self.tf_s]
        if c3 != 0.0:
            tau_vertex = -c2 / (3.0 * c3)
            if 0.0 < tau_vertex < self.duration_s:
                candidates.append(self.t0_s + tau_vertex)
        return float(np.max(np.abs(self.velocity(np.array(candidates)))))

    def peak_acceleration(self):
        """Largest ``|acceleration|`` on ``[t0_s, tf_s]`` (it is linear: at an end)."""
        return float(max(abs(self.acceleration(self.t0_s)), abs(self.acceleration(self.tf_s))))

    def shifted(self, dt_s):
        """The same motion ``dt_s`` seconds later."""
        return CubicSegment(self.t0_s + dt_s, self.tf_s + dt_s, self.q0, self.qf, self.v0,
                            self.vf)


@dataclass(frozen=True)
class ContinuityTolerance:
    """How far apart the two sides of a joint between pieces may be and still count as joined.

    The defaults accept the thesis's coefficients, which are printed to about 8 digits.
    """

    position: float = 1e-6
    velocity_per_s: float = 1e-6


@dataclass(frozen=True)
class JointJump:
    """A discontinuity at a joint between two pieces: ``after - before`` at ``time_s``."""

    time_s: float
    position_jump: float
    velocity_jump_per_s: float
    index: int  # the joint between piece ``index`` and ``index + 1``

    def describe(self, unit="m"):
        """A human-readable sentence."""
        return (f"at t = {self.time_s:.6g} s (between piece {self.index} and {self.index + 1}) "
                f"the position jumps by {self.position_jump:+.6g} {unit} and the velocity by "
                f"{self.velocity_jump_per_s:+.6g} {unit}/s")


class PiecewiseCubic:
    """Cubic segments laid end to end in time: one scalar coordinate of a path.

    Parameters
    ----------
    segments : sequence of CubicSegment
        Ordered in time; each must start where the previous one ends (``tf_s == t0_s``).
    tolerance : ContinuityTolerance
        How closely position and velocity must agree at each joint.
    require_continuity : bool
        If True (default) a joint where position or velocity jumps raises ``ValueError``. If
        False the jumps are recorded in :attr:`joint_jumps` instead: this exists only to model a
        literally discontinuous reference (the thesis's first-lap bug), never to run one.

    Notes
    -----
    Outside ``[start_s, end_s]`` the position is held at the boundary value and velocity and
    acceleration are zero; at a joint time the later segment is used.
    """

    def __init__(self, segments, tolerance=ContinuityTolerance(), require_continuity=True):
        segments = tuple(segments)
        if not segments:
            raise ValueError("a piecewise cubic needs at least one segment")
        for i, seg in enumerate(segments):
            if not isinstance(seg, CubicSegment):
                raise ValueError(f"piece {i} is a {type(seg).__name__}, not a CubicSegment")
        jumps = []
        time_tol_s = 1e-9
        for i, (a, b) in enumerate(zip(segments[:-1], segments[1:])):
            if abs(a.tf_s - b.t0_s) > time_tol_s:
                raise ValueError(
                    f"pieces {i} and {i + 1} are not contiguous in time: piece {i} ends at "
                    f"{a.tf_s:.9g} s but piece {i + 1} starts at {b.t0_s:.9g} s")
            jump = JointJump(b.t0_s, b.q0 - a.qf, b.v0 - a.vf, i)
            if (abs(jump.position_jump) > tolerance.position
                    or abs(jump.velocity_jump_per_s) > tolerance.velocity_per_s):
                if require_continuity:
                    raise ValueError(
                        "the composition is not continuous in position and velocity: "
                        + jump.describe(unit="units")
                        + f" (tolerances {tolerance.position:g} and {tolerance.velocity_per_s:g})")
                jumps.append(jump)
        self._segments = segments
        self._joint_jumps = tuple(jumps)
        self._starts_s = np.array([s.t0_s for s in segments])
        self._coefficients = np.array([s.coefficients_local for s in segments])
        # one time at a time (a controller's 1 kHz loop): bisect and floats, no array calls
        self._starts_list = self._starts_s.tolist()
        self._coefficient_rows = [tuple(float(v) for v in c) for c in self._coefficients]

    @classmethod
    def from_knots(cls, times_s, positions, velocities):
        """Hermite composition: one cubic between consecutive knots, continuous by construction.

        Parameters
        ----------
        times_s : sequence of float
            Strictly increasing knot times (s).
        positions, velocities : sequence of float
            Position and velocity at each knot.
        """
        times = np.asarray(times_s, dtype=float)
        q = np.asarray(positions, dtype=float)
        v = np.asarray(velocities, dtype=float)
        if times.ndim != 1 or times.size < 2 or q.shape != times.shape or v.shape != times.shape:
            raise ValueError("from_knots needs at least two knots and equally long times, "
                             f"positions and velocities, got {times.shape}, {q.shape}, {v.shape}")
        return cls(CubicSegment(times[i], times[i + 1], q[i], q[i + 1], v[i], v[i + 1])
                   for i in range(times.size - 1))

    @property
    def segments(self):
        """The segments, in time order."""
        return self._segments

    @property
    def joint_jumps(self):
        """The discontinuities (empty unless built with ``require_continuity=False``)."""
        return self._joint_jumps

    @property
    def start_s(self):
        """Start time (s)."""
        return self._segments[0].t0_s

    @property
    def end_s(self):
        """End time (s)."""
        return self._segments[-1].tf_s

    @property
    def breakpoints_s(self):
        """Start time, joint times and end time (s)."""
        return tuple(self._starts_s) + (self.end_s,)

    def _locate(self, t_s):
        t = np.asarray(t_s, dtype=float)
        index = np.clip(np.searchsorted(self._starts_s, t, side="right") - 1, 0,
                        len(self._segments) - 1)
        inside = (t >= self.start_s) & (t <= self.end_s)
        tau = np.clip(t, self.start_s, self.end_s) - self._starts_s[index]
        return self._coefficients[index], tau, inside

    def _locate_scalar(self, t):
        start, end = self._starts_list[0], self._segments[-1].tf_s
        i = min(max(bisect.bisect_right(self._starts_list, t) - 1, 0), len(self._segments) - 1)
        tau = min(max(t, start), end) - self._starts_list[i]
        return self._coefficient_rows[i], tau, start <= t <= end

    def position(self, t_s):
        """Position at time(s) ``t_s``; held at the boundary values outside the interval."""
        if isinstance(t_s, float):
            (c0, c1, c2, c3), tau, _ = self._locate_scalar(t_s)
            return c0 + tau * (c1 + tau * (c2 + tau * c3))
        c, tau, _ = self._locate(t_s)
        c0, c1, c2, c3 = np.moveaxis(c, -1, 0)
        return c0 + tau * (c1 + tau * (c2 + tau * c3))

    def velocity(self, t_s):
        """Velocity (per second); zero outside the interval."""
        if isinstance(t_s, float):
            (_, c1, c2, c3), tau, inside = self._locate_scalar(t_s)
            return c1 + tau * (2.0 * c2 + 3.0 * c3 * tau) if inside else 0.0
        c, tau, inside = self._locate(t_s)
        _, c1, c2, c3 = np.moveaxis(c, -1, 0)
        return np.where(inside, c1 + tau * (2.0 * c2 + 3.0 * c3 * tau), 0.0)

    def state_scalar(self, t):
        """``(position, velocity, acceleration)`` at the float time ``t``: the values of
        :meth:`position`, :meth:`velocity` and :meth:`acceleration`, located once."""
        (c0, c1, c2, c3), tau, inside = self._locate_scalar(t)
        position = c0 + tau * (c1 + tau * (c2 + tau * c3))
        if not inside:
            return position, 0.0, 0.0
        return position, c1 + tau * (2.0 * c2 + 3.0 * c3 * tau), 2.0 * c2 + 6.0 * c3 * tau

    def acceleration(self, t_s):
        """Acceleration (per second squared); zero outside the interval."""
        if isinstance(t_s, float):
            (_, _, c2, c3), tau, inside = self._locate_scalar(t_s)
            return 2.0 * c2 + 6.0 * c3 * tau if inside else 0.0
        c, tau, inside = self._locate(t_s)
        _, _, c2, c3 = np.moveaxis(c, -1, 0)
        return np.where(inside, 2.0 * c2 + 6.0 * c3 * tau, 0.0)

    def __add__(self, other):
        """Pointwise sum of two piecewise cubics over the same interval (exact).

        On every interval between the union of both breakpoints each summand is one cubic,
        so the sum is the cubic through its end positions and velocities.
        """
        if not isinstance(other, PiecewiseCubic):
            return NotImplemented
        if (abs(self.start_s - other.start_s) > 1e-9 or abs(self.end_s - other.end_s) > 1e-9):
            raise ValueError(
                f"can only add piecewise cubics over the same interval, got "
                f"[{self.start_s}, {self.end_s}] s and [{other.start_s}, {other.end_s}] s")
        if self.joint_jumps or other.joint_jumps:
            raise ValueError("cannot add a discontinuous piecewise cubic")
        knots = np.unique(np.concatenate([self.breakpoints_s, other.breakpoints_s]))
        knots = knots[np.concatenate([[True], np.diff(knots) > 1e-9])]
        knots[-1] = self.end_s
        q = self.position(knots) + other.position(knots)
        # Interior knots: velocity is continuous for both, so either side is fine; the ends use
        # the inside values (velocity() is zero only strictly outside).
        v = self.velocity(knots) + other.velocity(knots)
        return PiecewiseCubic.from_knots(knots, q, v)


def rest_to_rest(t0_s, tf_s, q0, qf):
    """The thesis's basic law: a cubic from ``q0`` to ``qf`` that starts and ends at rest.

    Its peak speed is ``1.5 |qf - q0| / T`` at mid-interval and its peak acceleration
    ``6 |qf - q0| / T^2`` at both ends (``T = tf_s - t0_s``).
    """
    return CubicSegment(t0_s, tf_s, q0, qf, 0.0, 0.0)

