"""Cartesian end-effector paths built from the cubic law (thesis section 4.2, appendix A.3).

Every path is an object with ``duration_s`` and ``position(t_s)``, ``velocity(t_s)``,
``acceleration(t_s)`` in the base frame (m, m/s, m/s^2), vectorised over time: ``t_s`` of any
shape gives ``t_s.shape + (3,)``. Time runs from 0 to ``duration_s``; before 0 a path holds its
start point, after ``duration_s`` its end point, at rest. Orientation is not part of a path: the
thesis holds the goal orientation fixed while the position moves.

The paths (each from a parameter dataclass whose defaults are the thesis's values):

* :class:`LinearRoundTripParams`: a segment travelled there and back with one rest-to-rest
  cubic per leg (the thesis's "sinusoidal control thread", which moves z between 0.55 and
  0.85 m in 5 s legs);
* :class:`SinusoidalSweepParams`: that round trip while the point advances sideways (fig. 4.5);
* :class:`CubicCircleParams`: the circle built from per-axis cubic pieces exactly as appendix
  A.3 does (fig. 4.4), with laps, optionally with the thesis's first-lap bug;
* :class:`HelicoidalSweepParams`: that circle shifted sideways in the last quarter of every
  lap (fig. 4.6);
* :class:`TrueCircleParams`: a circle of constant radius whose angle follows a cubic law.

A plane is given by an origin and two orthonormal in-plane axes ``axis_u`` ("horizontal") and
``axis_v`` ("vertical"); the thesis's plane is x = 0.31091106 m with u = +y and v = +z.
:func:`path_from_params` builds any of them from a plain dict (ROS parameters).

Paths are continuous in position and velocity. Compositions are checked at their joints and
rejected with ``ValueError`` when they are not, except where a discontinuity is asked for by
name (``thesis_first_lap_bug=True``); such a path lists its jumps in ``joint_jumps`` and the
feasibility check refuses it.
"""
import math
from dataclasses import dataclass, fields

import numpy as np

from panda_sim.model.cubic import MIN_DURATION_S, ContinuityTolerance, CubicSegment, PiecewiseCubic
from panda_sim.model.validation import fail, finite_vector, flag, number, positive, whole

#: The thesis's end-effector start point (appendix A.3).
_THESIS_X_M = 0.31091106
_THESIS_Y_M = 0.00948111


# ----------------------------------------------------------------------------- validation

def _duration(name, value, pieces=1):
    """A positive duration whose ``1/pieces`` share is at least one cubic's minimum."""
    value = positive(name, value)
    if value / pieces < MIN_DURATION_S:
        share = "" if pieces == 1 else f" (its 1/{pieces} pieces are cubics of their own)"
        fail(name, f"at least {pieces * MIN_DURATION_S:g} s{share}", value)
    return value


# ----------------------------------------------------------------------------- geometry

@dataclass(frozen=True)
class Plane:
    """A plane in the base frame: an origin and two orthonormal in-plane axes.

    Parameters
    ----------
    origin_m : sequence of 3 float
        A point of the plane (m); what it means (centre, start point) is up to the path.
    axis_u, axis_v : sequence of 3 float
        Unit vectors, orthogonal to each other: the "horizontal" and "vertical" directions.
    """

    origin_m: tuple = (_THESIS_X_M, _THESIS_Y_M, 0.70)
    axis_u: tuple = (0.0, 1.0, 0.0)
    axis_v: tuple = (0.0, 0.0, 1.0)

    def __post_init__(self):
        origin = finite_vector("origin_m", self.origin_m, 3)
        u = finite_vector("axis_u", self.axis_u, 3)
        v = finite_vector("axis_v", self.axis_v, 3)
        unit_tol = 1e-6
        for name, axis in (("axis_u", u), ("axis_v", v)):
            if abs(np.linalg.norm(axis) - 1.0) > unit_tol:
                raise ValueError(f"{name} must be a unit vector, got {axis.tolist()} "
                                 f"(norm {np.linalg.norm(axis):.6g})")
        if abs(float(u @ v)) > unit_tol:
            raise ValueError(f"axis_u and axis_v must be orthogonal, got u.v = {float(u @ v):.6g}")
        object.__setattr__(self, "origin_m", tuple(origin.tolist()))
        object.__setattr__(self, "axis_u", tuple(u.tolist()))
        object.__setattr__(self, "axis_v", tuple(v.tolist()))

    @property
    def normal(self):
        """``axis_u x axis_v``."""
        return np.cross(self.axis_u, self.axis_v)

    def to_plane_coordinates(self, points_m):
        """``(..., 3)`` base-frame points to ``(..., 2)`` in-plane ``(u, v)`` coordinates (m)."""
        d = np.asarray(points_m, dtype=float) - np.asarray(self.origin_m)
        return np.stack([d @ np.asarray(self.axis_u), d @ np.asarray(self.axis_v)], axis=-1)


# ----------------------------------------------------------------------------- path objects

@dataclass(frozen=True)
class PathJump:
    """A discontinuity of a path at ``time_s``: after minus before (m, m/s)."""

    time_s: float
    position_jump_m: tuple
    velocity_jump_mps: tuple

    def describe(self):
        """A human-readable sentence."""
        dp = float(np.linalg.norm(self.position_jump_m))
        dv = float(np.linalg.norm(self.velocity_jump_mps))
        return (f"at t = {self.time_s:.6g} s the position jumps by {dp:.6g} m and the velocity "
                f"by {dv:.6g} m/s")


class CartesianPath:
    """What every path offers. Subclasses implement the three ``_eval_*`` methods.

    Attributes
    ----------
    duration_s : float
        The path runs over ``[0, duration_s]``.
    breakpoints_s : tuple of float
        Times where the law changes piece (acceleration may jump there); used for sampling.
    joint_jumps : tuple of PathJump
        Position/velocity discontinuities; empty for every path unless one was asked for.
    """

    duration_s = 0.0
    breakpoints_s = ()
    joint_jumps = ()

    def position(self, t_s):
        """Position (m), shape ``t_s.shape + (3,)``."""
        raise NotImplementedError

    def velocity(self, t_s):
        """Velocity (m/s), shape ``t_s.shape + (3,)``."""
        raise NotImplementedError

    def acceleration(self, t_s):
        """Acceleration (m/s^2), shape ``t_s.shape + (3,)``."""
        raise NotImplementedError

    def state(self, t_s):
        """``(position, velocity, acceleration)`` at the one time ``t_s`` (s), each (3,)."""
        return self.position(t_s), self.velocity(t_s), self.acceleration(t_s)

    def sample_times_s(self, count=2001):
        """``count`` evenly spaced times over the path plus its breakpoints, sorted (s)."""
        times = np.linspace(0.0, self.duration_s, int(count))
        return np.unique(np.concatenate([times, np.asarray(self.breakpoints_s, dtype=float)]))

    def peak_speed_mps(self, count=2001):
        """Largest sampled speed (m/s)."""
        return float(np.max(np.linalg.norm(self.velocity(self.sample_times_s(count)), axis=-1)))

    def peak_acceleration_mps2(self, count=2001):
        """Largest sampled acceleration magnitude (m/s^2)."""
        return float(np.max(np.linalg.norm(self.acceleration(self.sample_times_s(count)),
                                           axis=-1)))


class CubicAxesPath(CartesianPath):
    """``origin + sum_i c_i(t) axis_i``: each coordinate a :class:`PiecewiseCubic` over [0, T].

    Parameters
    ----------
    origin_m : sequence of 3 float
        Base-frame point the coordinates are measured from (m).
    axes : sequence of k 3-vectors
        Directions of the coordinates (any, usually unit and orthogonal).
    components : sequence of k PiecewiseCubic
        The coordinates (m), all starting at 0 s and ending at the same time.
    """

    def __init__(self, origin_m, axes, components):
        self._origin = finite_vector("origin_m", origin_m, 3)
        self._origin_floats = tuple(self._origin.tolist())
        self._axes = np.asarray(axes, dtype=float).reshape(-1, 3)
        self._axes_floats = [tuple(a) for a in self._axes.tolist()]
        self._components = tuple(components)
        if len(self._components) != len(self._axes) or not self._components:
            raise ValueError(f"need one component per axis, got {len(self._components)} "
                             f"components for {len(self._axes)} axes")
        end = self._components[0].end_s
        for i, c in enumerate(self._components):
            if abs(c.start_s) > 1e-9 or abs(c.end_s - end) > 1e-9:
                raise ValueError(f"component {i} spans [{c.start_s}, {c.end_s}] s; every "
                                 f"component must span [0, {end}] s")
        self.duration_s = float(end)
        self.breakpoints_s = tuple(np.unique(np.concatenate(
            [c.breakpoints_s for c in self._components])))
        jumps = {}
        for i, c in enumerate(self._components):
            for jump in c.joint_jumps:
                dp, dv = jumps.get(jump.time_s, (np.zeros(3), np.zeros(3)))
                jumps[jump.time_s] = (dp + jump.position_jump * self._axes[i],
                                      dv + jump.velocity_jump_per_s * self._axes[i])
        self.joint_jumps = tuple(PathJump(t, tuple(dp), tuple(dv))
                                 for t, (dp, dv) in sorted(jumps.items()))

    @property
    def components(self):
        """The per-axis piecewise cubics."""
        return self._components

    def _combine(self, values, with_origin):
        if all(isinstance(v, float) for v in values):
            # one instant (the 1 kHz loop): the same operations in the same order, on floats
            x = y = z = 0.0
            for v, (ax, ay, az) in zip(values, self._axes_floats):
                x, y, z = x + v * ax, y + v * ay, z + v * az
            if with_origin:
                ox, oy, oz = self._origin_floats
                x, y, z = x + ox, y + oy, z + oz
            return np.array([x, y, z])
        out = sum(np.asarray(v)[..., None] * axis for v, axis in zip(values, self._axes))
        return out + self._origin if with_origin else out

    def position(self, t_s):
        return self._combine([c.position(t_s) for c in self._components], True)

    def velocity(self, t_s):
        return self._combine([c.velocity(t_s) for c in self._components], False)

    def acceleration(self, t_s):
        return self._combine([c.acceleration(t_s) for c in self._components], False)

    def state(self, t_s):
        """As :meth:`CartesianPath.state`, each component located once (the 1 kHz loop)."""
        if not isinstance(t_s, float):
            return super().state(t_s)
        states = [c.state_scalar(t_s) for c in self._components]
        return (self._combine([s[0] for s in states], True),
                self._combine([s[1] for s in states], False),
                self._combine([s[2] for s in states], False))


class TrueCirclePath(CartesianPath):
    """A circle of constant radius whose angle is a :class:`PiecewiseCubic` of time.

    ``p = centre + r (cos(theta) u + sin(theta) v)`` with ``theta = angle(t)`` (rad).
    """

    def __init__(self, plane, radius_m, angle_rad):
        self.plane = plane
        self.radius_m = positive("radius_m", radius_m)
        if abs(angle_rad.start_s) > 1e-9:
            raise ValueError(f"the angle law must start at 0 s, got {angle_rad.start_s} s")
        self.angle_rad = angle_rad
        self.duration_s = float(angle_rad.end_s)
        self.breakpoints_s = angle_rad.breakpoints_s
        self._c = np.asarray(plane.origin_m)
        self._u = np.asarray(plane.axis_u)
        self._v = np.asarray(plane.axis_v)
        # A jump of the angle law is a jump of the point on the circle (after minus before).
        jumps = []
        for jump in getattr(angle_rad, "joint_jumps", ()):
            t = jump.time_s
            after = angle_rad.segments[jump.index + 1]
            before = angle_rad.segments[jump.index]
            p_after = self._point(after.q0)
            p_before = self._point(before.qf)
            v_after = self.radius_m * after.v0 * self._tangent(after.q0)
            v_before = self.radius_m * before.vf * self._tangent(before.qf)
            jumps.append(PathJump(t, tuple((p_after - p_before).tolist()),
                                  tuple((v_after - v_before).tolist())))
        self.joint_jumps = tuple(jumps)

    def _point(self, theta):
        return self._c + self.radius_m * (math.cos(theta) * self._u + math.sin(theta) * self._v)

    def _tangent(self, theta):
        return -math.sin(theta) * self._u + math.cos(theta) * self._v

    def _radial_tangent(self, t_s):
        theta = np.asarray(self.angle_rad.position(t_s))[..., None]
        radial = np.cos(theta) * self._u + np.sin(theta) * self._v
        tangent = -np.sin(theta) * self._u + np.cos(theta) * self._v
        return radial, tangent

    def position(self, t_s):
        radial, _ = self._radial_tangent(t_s)
        return self._c + self.radius_m * radial

    def velocity(self, t_s):
        _, tangent = self._radial_tangent(t_s)
        return self.radius_m * np.asarray(self.angle_rad.velocity(t_s))[..., None] * tangent

    def acceleration(self, t_s):
        radial, tangent = self._radial_tangent(t_s)
        omega = np.asarray(self.angle_rad.velocity(t_s))[..., None]
        alpha = np.asarray(self.angle_rad.acceleration(t_s))[..., None]
        return self.radius_m * (alpha * tangent - omega ** 2 * radial)


class TimeScaledPath(CartesianPath):
    """``path`` run ``factor`` times slower (``factor > 1``) or faster (``factor < 1``).

    Same geometry; ``p'(t) = p(t / f)``, so velocities scale by ``1 / f`` and accelerations by
    ``1 / f^2``.
    """

    def __init__(self, path, factor):
        self.factor = positive("factor", factor)
        self.path = path
        f = self.factor
        pieces = np.diff(np.asarray(path.breakpoints_s, dtype=float))
        pieces = pieces[pieces > 0.0]
        if pieces.size and float(np.min(pieces)) * f < MIN_DURATION_S:
            raise ValueError(f"time scale {f!r} makes the path's shortest piece "
                             f"{float(np.min(pieces)) * f:.3g} s long, under the "
                             f"{MIN_DURATION_S:g} s minimum of a cubic")
        self.duration_s = path.duration_s * f
        self.breakpoints_s = tuple(b * f for b in path.breakpoints_s)
        self.joint_jumps = tuple(
            PathJump(j.time_s * f, j.position_jump_m, tuple(np.asarray(j.velocity_jump_mps) / f))
            for j in path.joint_jumps)

    def position(self, t_s):
        return self.path.position(np.asarray(t_s, dtype=float) / self.factor)

    def velocity(self, t_s):
        return self.path.velocity(np.asarray(t_s, dtype=float) / self.factor) / self.factor

    def acceleration(self, t_s):
        return (self.path.acceleration(np.asarray(t_s, dtype=float) / self.factor)
                / self.factor ** 2)


def time_scaled(path, factor):
    """The same path ``factor`` times slower (``factor`` > 0; > 1 slows down)."""
    return TimeScaledPath(path, factor)


class ConcatenatedPath(CartesianPath):
    """Paths run one after the other; rejected unless position and velocity join up.

    Parameters
    ----------
    paths : sequence of CartesianPath
        Each must start where (and moving as) the previous one ends.
    tolerance : ContinuityTolerance
        Allowed mismatch at each joint (m and m/s).
    """

    def __init__(self, paths, tolerance=ContinuityTolerance()):
        self.paths = tuple(paths)
        if not self.paths:
            raise ValueError("cannot concatenate an empty list of paths")
        for i, (a, b) in enumerate(zip(self.paths[:-1], self.paths[1:])):
            dp = np.linalg.norm(b.position(0.0) - a.position(a.duration_s))
            dv = np.linalg.norm(b.velocity(0.0) - a.velocity(a.duration_s))
            if dp > tolerance.position or dv > tolerance.velocity_per_s:
                raise ValueError(
                    f"path {i + 1} does not continue path {i}: at the joint the position jumps "
                    f"by {dp:.6g} m and the velocity by {dv:.6g} m/s (tolerances "
                    f"{tolerance.position:g} m, {tolerance.velocity_per_s:g} m/s)")
        self._offsets_s = np.concatenate([[0.0], np.cumsum([p.duration_s for p in self.paths])])
        self.duration_s = float(self._offsets_s[-1])
        self.breakpoints_s = tuple(np.unique(np.concatenate(
            [np.asarray(p.breakpoints_s, dtype=float) + off
             for p, off in zip(self.paths, self._offsets_s)])))
        self.joint_jumps = tuple(PathJump(j.time_s + off, j.position_jump_m, j.velocity_jump_mps)
                                 for p, off in zip(self.paths, self._offsets_s)
                                 for j in p.joint_jumps)

    def _evaluate(self, t_s, method):
        t = np.asarray(t_s, dtype=float)
        index = np.clip(np.searchsorted(self._offsets_s, t, side="right") - 1, 0,
                        len(self.paths) - 1)
        out = np.empty(t.shape + (3,))
        for i, path in enumerate(self.paths):
            mask = index == i
            if np.any(mask):
                out[mask] = getattr(path, method)(t[mask] - self._offsets_s[i])
        return out

    def position(self, t_s):
        return self._evaluate(t_s, "position")

    def velocity(self, t_s):
        return self._evaluate(t_s, "velocity")

    def acceleration(self, t_s):
        return self._evaluate(t_s, "acceleration")


def repeated(path, times, tolerance=ContinuityTolerance()):
    """``path`` run ``times`` times in a row; it must end where and as it starts."""
    return ConcatenatedPath([path] * whole("times", times), tolerance)


# ----------------------------------------------------------------------------- the thesis's paths

@dataclass(frozen=True)
class LinearRoundTripParams:
    """A segment travelled there and back, one rest-to-rest cubic per leg (eq. 4.3-4.4).

    Defaults: the thesis's "sinusoidal control thread" (appendix A.3), z from 0.55 to 0.85 m
    and back in 5 s legs, i.e. ``z = 0.55 + 0.036 t^2 - 0.0048 t^3`` then
    ``z = -0.65 + 0.72 t - 0.108 t^2 + 0.0048 t^3``.

    Parameters
    ----------
    start_m, end_m : 3 floats
        The two ends (m, base frame); the path starts and ends at ``start_m``.
    leg_duration_s : float
        Time of one leg (s).
    repeats : int
        Number of round trips (the thesis loops forever).
    """

    start_m: tuple = (_THESIS_X_M, _THESIS_Y_M, 0.55)
    end_m: tuple = (_THESIS_X_M, _THESIS_Y_M, 0.85)
    leg_duration_s: float = 5.0
    repeats: int = 1

    def __post_init__(self):
        start = finite_vector("start_m", self.start_m, 3)
        end = finite_vector("end_m", self.end_m, 3)
        if np.linalg.norm(end - start) <= 0.0:
            raise ValueError("start_m and end_m are the same point: a round trip needs a "
                             "non-zero length")
        object.__setattr__(self, "start_m", tuple(start.tolist()))
        object.__setattr__(self, "end_m", tuple(end.tolist()))
        object.__setattr__(self, "leg_duration_s",
                           _duration("leg_duration_s", self.leg_duration_s))
        object.__setattr__(self, "repeats", whole("repeats", self.repeats))

    def build(self):
        """The path (:class:`CubicAxesPath` along the unit direction start -> end)."""
        start, end = np.asarray(self.start_m), np.asarray(self.end_m)
        length_m = float(np.linalg.norm(end - start))
        legs = 2 * self.repeats
        times = self.leg_duration_s * np.arange(legs + 1)
        positions = np.where(np.arange(legs + 1) % 2 == 1, length_m, 0.0)
        s = PiecewiseCubic.from_knots(times, positions, np.zeros(legs + 1))
        return CubicAxesPath(start, [(end - start) / length_m], [s])


@dataclass(frozen=True)
class SinusoidalSweepParams:
    """The round trip along ``axis_v`` while advancing along ``axis_u`` (thesis fig. 4.5).

    Parameters
    ----------
    origin_m, axis_u, axis_v : see :class:`Plane`
        ``origin_m`` is the start point; the point oscillates between 0 and ``amplitude_m``
        along ``axis_v`` and advances ``step_m`` along ``axis_u`` per leg.
    amplitude_m : float
        Travel of one leg along ``axis_v`` (m, non-zero; negative starts downwards).
    leg_duration_s : float
        Time of one leg (s).
    step_m : float
        Sideways advance per leg (m); the thesis gives no value.
    legs : int
        Number of legs (one leg = one way along ``axis_v``).
    horizontal_law : str
        ``"steady"`` (default): the sideways coordinate moves at constant speed
        ``step_m / leg_duration_s`` between a cubic start from rest and a cubic stop, so the
        trace is a smooth wave ("directly implementing an horizontal polynomial law");
        ``"stepwise"``: each leg also moves sideways by a rest-to-rest cubic ("adding to the
        ending horizontal coordinate a fixed value"), a zigzag of straight strokes that stops
        at each turn.
    """

    origin_m: tuple = (_THESIS_X_M, _THESIS_Y_M, 0.55)
    axis_u: tuple = (0.0, 1.0, 0.0)
    axis_v: tuple = (0.0, 0.0, 1.0)
    amplitude_m: float = 0.3
    leg_duration_s: float = 5.0
    step_m: float = 0.05
    legs: int = 4
    horizontal_law: str = "steady"

    def __post_init__(self):
        plane = Plane(self.origin_m, self.axis_u, self.axis_v)
        for name in ("origin_m", "axis_u", "axis_v"):
            object.__setattr__(self, name, getattr(plane, name))
        amplitude = number("amplitude_m", self.amplitude_m)
        if amplitude == 0.0:
            raise ValueError("amplitude_m must be non-zero")
        object.__setattr__(self, "amplitude_m", amplitude)
        object.__setattr__(self, "leg_duration_s",
                           _duration("leg_duration_s", self.leg_duration_s))
        object.__setattr__(self, "step_m", number("step_m", self.step_m))
        object.__setattr__(self, "legs", whole("legs", self.legs))
        if self.horizontal_law not in ("steady", "stepwise"):
            raise ValueError(f"horizontal_law must be 'steady' or 'stepwise', got "
                             f"{self.horizontal_law!r}")

    def build(self):
        """The path (:class:`CubicAxesPath` in the plane)."""
        n = self.legs
        times = self.leg_duration_s * np.arange(n + 1)
        v = PiecewiseCubic.from_knots(times, np.where(np.arange(n + 1) % 2 == 1,
                                                      self.amplitude_m, 0.0), np.zeros(n + 1))
        u_vel = np.zeros(n + 1)
        if self.horizontal_law == "steady":
            u_vel[1:-1] = self.step_m / self.leg_duration_s
        u = PiecewiseCubic.from_knots(times, self.step_m * np.arange(n + 1), u_vel)
        return CubicAxesPath(self.origin_m, [self.axis_u, self.axis_v], [u, v])


@dataclass(frozen=True)
class _CircleFields:
    """The fields every circle-like parameter set shares (documented at
    :class:`CubicCircleParams`), validated and normalised in ``__post_init__``: ``center_m``,
    ``axis_u``, ``axis_v`` (a :class:`Plane`), ``radius_m`` (> 0), ``lap_duration_s`` (> 0 and
    long enough for its quarter-lap cubics), ``laps`` (whole, >= 1) and ``clockwise`` (bool).
    A subclass adds its own fields after these and validates them after ``super()``'s.
    """

    center_m: tuple = (_THESIS_X_M, _THESIS_Y_M, 0.70)
    axis_u: tuple = (0.0, 1.0, 0.0)
    axis_v: tuple = (0.0, 0.0, 1.0)
    radius_m: float = 0.15
    lap_duration_s: float = 10.0
    laps: int = 1
    clockwise: bool = True

    def __post_init__(self):
        plane = Plane(finite_vector("center_m", self.center_m, 3), self.axis_u, self.axis_v)
        values = {
            "center_m": plane.origin_m, "axis_u": plane.axis_u, "axis_v": plane.axis_v,
            "radius_m": positive("radius_m", self.radius_m),
            "lap_duration_s": _duration("lap_duration_s", self.lap_duration_s, pieces=4),
            "laps": whole("laps", self.laps),
            "clockwise": flag("clockwise", self.clockwise),
        }
        for name, value in values.items():
            object.__setattr__(self, name, value)


def _circle_u_pieces(radius_m, lap_duration_s, laps, clockwise, thesis_first_lap_bug=False):
    """The horizontal coordinate of appendix A.3's circle, relative to the centre (m).

    Knots at rest at the horizontal extremes (every half lap, offset by a quarter), starting
    and ending at the bottom point's u = 0. Between two extremes this is one rest-to-rest cubic
    spanning the last quarter of a lap and the first quarter of the next, exactly the thesis's
    section-4 law and its continuation, the ``first_spin`` section-1 law.
    """
    quarter = lap_duration_s / 4.0
    first = -radius_m if clockwise else radius_m
    extremes = 2 * laps
    times = np.concatenate([[0.0], quarter * (1 + 2 * np.arange(extremes)),
                            [lap_duration_s * laps]])
    values = np.concatenate([[0.0], np.where(np.arange(extremes) % 2 == 0, first, -first), [0.0]])
    u = PiecewiseCubic.from_knots(times, values, np.zeros(times.size))
    if not thesis_first_lap_bug:
        return u
    # Appendix A.3, lines 133-136: with first_spin False the first quarter's y law goes from
    # the centre to the *opposite* extreme; section 2 then starts from the right one.
    segments = list(u.segments)
    segments[0] = CubicSegment(0.0, quarter, 0.0, -first, 0.0, 0.0)
    return PiecewiseCubic(segments, require_continuity=False)


def _circle_v_pieces(radius_m, lap_duration_s, laps):
    """The vertical coordinate relative to the centre: bottom -> top -> bottom each lap (m)."""
    half = lap_duration_s / 2.0
    knots = 2 * laps + 1
    times = half * np.arange(knots)
    values = np.where(np.arange(knots) % 2 == 0, -radius_m, radius_m)
    return PiecewiseCubic.from_knots(times, values, np.zeros(knots))


@dataclass(frozen=True)
class CubicCircleParams(_CircleFields):
    """The circle of appendix A.3 / fig. 4.4: per-axis rest-to-rest cubics, a quarter apart.

    The vertical coordinate goes bottom -> top -> bottom in two half-lap cubics; the horizontal
    one goes between the extremes in half-lap cubics shifted by a quarter lap, plus a
    quarter-lap cubic from the centre line at the start ("section 1") and back to it at the end.
    With the defaults this is the thesis's circle (centre y = 0.00948111, z = 0.70 m, radius
    0.15 m, 10 s laps, clockwise in the (u = y, v = z) plane, starting at the bottom):
    ``y = 0.15948111 - 0.27 t + 0.072 t^2 - 0.0048 t^3`` on [2.5, 7.5] s and so on.

    The traced curve is not a circle: on a full lap it runs up to about 4.2 mm inside the
    circle of radius ``radius_m`` (0.028 of the radius) and never outside; the first and the
    last quarter, which start and end at rest, cut in by up to 0.15 of the radius (22.5 mm).

    Parameters
    ----------
    center_m, axis_u, axis_v : see :class:`Plane`
        Centre of the circle and its plane.
    radius_m : float
        Radius (m, > 0).
    lap_duration_s : float
        Time of one lap (s, > 0); the thesis uses 10 s.
    laps : int
        Number of laps; between laps the motion does not stop (as in the thesis's loop).
    clockwise : bool
        True: from the bottom towards -u first (the thesis's direction).
    thesis_first_lap_bug : bool
        Reproduce appendix A.3 literally: on the first lap ``first_spin`` is False and the
        first quarter's horizontal law heads for the wrong extreme, so the goal jumps by two
        radii (30 cm) at a quarter lap (2.5 s). The path then has ``joint_jumps``; do not run it.
    """

    thesis_first_lap_bug: bool = False

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "thesis_first_lap_bug",
                           flag("thesis_first_lap_bug", self.thesis_first_lap_bug))

    @property
    def plane(self):
        """The circle's plane, origin at the centre."""
        return Plane(self.center_m, self.axis_u, self.axis_v)

    def build(self):
        """The path (:class:`CubicAxesPath` in the plane)."""
        u = _circle_u_pieces(self.radius_m, self.lap_duration_s, self.laps, self.clockwise,
                             self.thesis_first_lap_bug)
        v = _circle_v_pieces(self.radius_m, self.lap_duration_s, self.laps)
        return CubicAxesPath(self.center_m, [self.axis_u, self.axis_v], [u, v])


@dataclass(frozen=True)
class HelicoidalSweepParams(_CircleFields):
    """The cubic circle shifted by ``pitch_m`` along ``axis_u`` in the last quarter of each lap.

    Thesis fig. 4.6 ("setting in the last quarter to execute a slightly shifted coordinate"):
    lap ``k`` (from 0) runs its first three quarters on the cubic circle centred at
    ``center_m + k pitch_m axis_u``; during its last quarter a rest-to-rest cubic adds the shift,
    so it ends at the next lap's bottom point. The trace is a 2D projection of a helix.

    Parameters
    ----------
    center_m, axis_u, axis_v, radius_m, lap_duration_s, laps, clockwise : as CubicCircleParams
    pitch_m : float
        Shift per lap along ``axis_u`` (m, any sign; the thesis gives no value).
    """

    laps: int = 3
    pitch_m: float = 0.05

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "pitch_m", number("pitch_m", self.pitch_m))

    def build(self):
        """The path (:class:`CubicAxesPath` in the plane)."""
        T, n = self.lap_duration_s, self.laps
        u = _circle_u_pieces(self.radius_m, T, n, self.clockwise)
        lap_starts = T * np.arange(n)
        shift_times = np.concatenate([[0.0], np.ravel(np.column_stack(
            [lap_starts + 0.75 * T, lap_starts + T]))])
        shift_values = np.concatenate([[0.0], np.ravel(np.column_stack(
            [self.pitch_m * np.arange(n), self.pitch_m * np.arange(1, n + 1)]))])
        shift = PiecewiseCubic.from_knots(shift_times, shift_values, np.zeros(shift_times.size))
        v = _circle_v_pieces(self.radius_m, T, n)
        return CubicAxesPath(self.center_m, [self.axis_u, self.axis_v], [u + shift, v])


@dataclass(frozen=True)
class TrueCircleParams(_CircleFields):
    """A circle of constant radius; its angle follows cubic laws knotted at each lap.

    The angle starts and ends at rest; at the joints between laps its rate is the mean rate
    ``2 pi / lap_duration_s``, so inner laps run at constant speed, the first accelerates from
    rest (peak 4/3 of the mean rate) and the last decelerates; a single lap is one rest-to-rest
    cubic (peak 3/2 of the mean rate, at half lap).

    Parameters
    ----------
    center_m, axis_u, axis_v, radius_m, lap_duration_s, laps, clockwise : as CubicCircleParams
    start_angle_rad : float
        Start angle from ``axis_u`` towards ``axis_v`` (rad); ``-pi/2`` is the bottom point,
        where the thesis's circle starts.
    """

    start_angle_rad: float = -math.pi / 2.0

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "start_angle_rad",
                           number("start_angle_rad", self.start_angle_rad))

    def build(self):
        """The path (:class:`TrueCirclePath`)."""
        n, T = self.laps, self.lap_duration_s
        direction = -1.0 if self.clockwise else 1.0
        times = T * np.arange(n + 1)
        angles = self.start_angle_rad + direction * 2.0 * math.pi * np.arange(n + 1)
        rates = np.full(n + 1, direction * 2.0 * math.pi / T)
        rates[0] = rates[-1] = 0.0
        angle = PiecewiseCubic.from_knots(times, angles, rates)
        return TrueCirclePath(Plane(self.center_m, self.axis_u, self.axis_v), self.radius_m,
                              angle)


# ----------------------------------------------------------------------------- from ROS params

def path_param_types():
    """``{"type" value: parameter dataclass}`` accepted by :func:`path_from_params`."""
    return {
        "linear_round_trip": LinearRoundTripParams,
        "sinusoidal_sweep": SinusoidalSweepParams,
        "cubic_circle": CubicCircleParams,
        "helicoidal_sweep": HelicoidalSweepParams,
        "true_circle": TrueCircleParams,
    }


def path_from_params(params):
    """Build a path from a plain dict, as ROS parameters arrive.

    Schema: ``{"type": <name>, <field>: <value>, ..., "time_scale": <factor>}`` where
    ``<name>`` is one of

    * ``"linear_round_trip"``: ``start_m``, ``end_m`` ([x, y, z]), ``leg_duration_s``,
      ``repeats``;
    * ``"sinusoidal_sweep"``: ``origin_m``, ``axis_u``, ``axis_v``, ``amplitude_m``,
      ``leg_duration_s``, ``step_m``, ``legs``, ``horizontal_law`` ("steady" | "stepwise");
    * ``"cubic_circle"``: ``center_m``, ``axis_u``, ``axis_v``, ``radius_m``,
      ``lap_duration_s``, ``laps``, ``clockwise``, ``thesis_first_lap_bug``;
    * ``"helicoidal_sweep"``: as ``cubic_circle`` without the bug flag, plus ``pitch_m``;
    * ``"true_circle"``: as ``cubic_circle`` without the bug flag, plus ``start_angle_rad``.

    Every field is optional and defaults to the thesis's value (see the dataclasses). The
    optional ``time_scale`` (> 0, default 1) slows the path down (> 1) or speeds it up (< 1).
    Vectors are lists of 3 numbers in the base frame; lengths in m, times in s, angles in rad.

    Raises
    ------
    ValueError
        On an unknown type or key, or any invalid value; the message names it. Durations
        must leave every cubic piece at least ``cubic.MIN_DURATION_S`` (1 us): a leg at least
        1 us, a lap at least 4 us (its quarter-lap pieces), and ``time_scale`` may not shrink
        a piece below it.
    """
    if not isinstance(params, dict):
        raise ValueError(f"path parameters must be a dict, got {type(params).__name__}")
    types = path_param_types()
    if "type" not in params:
        raise ValueError(f"path parameters need a 'type', one of {sorted(types)}")
    kind = params["type"]
    if kind not in types:
        raise ValueError(f"unknown path type {kind!r}; known types: {sorted(types)}")
    cls = types[kind]
    allowed = [f.name for f in fields(cls)]
    values = {k: v for k, v in params.items() if k not in ("type", "time_scale")}
    unknown = sorted(set(values) - set(allowed))
    if unknown:
        raise ValueError(f"unknown parameter(s) {unknown} for path type {kind!r}; allowed: "
                         f"{allowed + ['time_scale']}")
    path = cls(**values).build()
    if "time_scale" in params:
        factor = positive("time_scale", params["time_scale"])
        if factor != 1.0:
            path = time_scaled(path, factor)
    return path


def path_samples_m(path, spacing_s=0.02, max_points=2000):
    """Positions (n, 3) along ``path`` every ``spacing_s`` (at most ``max_points``)."""
    n = int(min(max_points, max(2, math.ceil(path.duration_s / spacing_s) + 1)))
    return np.asarray(path.position(np.linspace(0.0, path.duration_s, n)), dtype=float)
