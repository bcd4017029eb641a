"""Workspace regions for the end effector (thesis section 4.1): the geometry.

Regions (all in the base frame, metres):

* :class:`SphereRegion` -- the thesis's region (appendix A.2, chapter 5.1: radius 0.5 m
  around the EE's default position); a goal outside is moved onto the surface along the
  ray from the centre (which for a sphere is also the nearest point).
* :class:`BoxRegion` -- axis-aligned box.
* :class:`CylinderRegion` -- finite cylinder about any axis (vertical by default).
* :class:`PolytopeRegion` -- bounded convex polytope ``A x <= b``.
* :class:`UnionRegion` -- union of convex pieces; it can be concave (thesis fig. 4.3), so
  it also plans :meth:`UnionRegion.waypoints` that keep a straight move inside
  (the drawback of section 4.1.3).

Common interface (:class:`Region`): ``contains(p, tol=0)``, ``clamp(p)`` (nearest legal
point; ``contains(clamp(p))`` holds with ``tol=0``), ``distance_to_boundary(p)`` (signed,
negative inside), ``segment_inside(a, b, tol)``, ``waypoints(a, b)``.
Degenerate regions raise :class:`ValueError` in the constructor; so does, in every method, a
point that is not finite or has a coordinate beyond :data:`MAX_COORDINATE_M` (1000 km: not a
physical position, and beyond about 1e154 m its norm overflows).

Their enforcement and the parameter parsing: :mod:`panda_sim.features.workspace`.
"""
from __future__ import annotations

import abc
import heapq
import itertools
import math
from typing import List, Optional, Sequence, Tuple

import numpy as np

from panda_sim.model.validation import fail, non_negative, positive

__all__ = [
    "MAX_COORDINATE_M",
    "Region",
    "ConvexRegion",
    "SphereRegion",
    "BoxRegion",
    "CylinderRegion",
    "PolytopeRegion",
    "UnionRegion",
]

#: Feasibility tolerance (m) used internally by projections and portal checks.
_FEAS_TOL_M = 1e-9
#: Feasibility tolerance (m) for projection candidates (rounding only).
_PROJ_TOL_M = 1e-14
#: Tolerance on the segment parameter when checking that intervals cover [0, 1].
_T_TOL = 1e-12
#: Largest coordinate magnitude (m) accepted for a point: 1000 km. Beyond it a point is not a
#: physical end-effector position, and the geometry loses precision and then overflows (the
#: norm of a 1e200 m vector is inf, so a sphere would "project" it onto its centre).
MAX_COORDINATE_M = 1e6


def _point(value, name: str = "point_m") -> np.ndarray:
    """``value`` as a finite (3,) float array with coordinates within ``MAX_COORDINATE_M``."""
    arr = np.asarray(value, dtype=float)
    if arr.shape != (3,):
        if arr.size == 3:
            arr = arr.reshape(3)
        else:
            fail(name, "3 finite numbers", value)
    x, y, z = arr.tolist()
    if not (abs(x) <= MAX_COORDINATE_M and abs(y) <= MAX_COORDINATE_M
            and abs(z) <= MAX_COORDINATE_M):  # also False for NaN
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
            fail(name, "3 finite numbers", [x, y, z])
        raise ValueError(f"{name} {[x, y, z]} has a coordinate beyond {MAX_COORDINATE_M:g} m: "
                         "not a physical position")
    return arr


def _quadratic_interval(a: float, b: float, c: float) -> Optional[Tuple[float, float]]:
    """Interval of t where a t^2 + b t + c <= 0 for a >= 0 (None if empty)."""
    if a <= 1e-300:
        if abs(b) <= 1e-300:
            return (-math.inf, math.inf) if c <= 0.0 else None
        t = -c / b
        return (-math.inf, t) if b > 0.0 else (t, math.inf)
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return None
    sq = math.sqrt(disc)
    # numerically stable roots
    q = -0.5 * (b + math.copysign(sq, b))
    if q == 0.0:
        return (0.0, 0.0)
    r1, r2 = q / a, c / q
    return (min(r1, r2), max(r1, r2))


def _intersect(iv1, iv2):
    if iv1 is None or iv2 is None:
        return None
    lo, hi = max(iv1[0], iv2[0]), min(iv1[1], iv2[1])
    return (lo, hi) if lo <= hi else None


class Region(abc.ABC):
    """A closed region of EE positions in the base frame (metres)."""

    @abc.abstractmethod
    def contains(self, point_m, tol: float = 0.0) -> bool:
        """True if ``point_m`` is inside or within ``tol`` m of the region."""

    @abc.abstractmethod
    def clamp(self, point_m) -> np.ndarray:
        """Nearest legal point (the point itself, copied, if it is inside)."""

    @abc.abstractmethod
    def distance_to_boundary(self, point_m) -> float:
        """Signed distance to the boundary in m: negative inside, positive outside."""

    @abc.abstractmethod
    def segment_inside(self, start_m, end_m, tol: float = 1e-9) -> bool:
        """True if the whole straight segment lies in the region (within ``tol`` m)."""

    @property
    @abc.abstractmethod
    def interior_point_m(self) -> np.ndarray:
        """A point strictly inside the region."""

    @abc.abstractmethod
    def waypoints(self, start_m, end_m, tol: float = 1e-6) -> List[np.ndarray]:
        """Legal waypoints from ``start_m`` to ``end_m`` (both inside within ``tol``).

        The list excludes ``start_m`` and ends with ``end_m``; every straight segment
        between consecutive points (starting at ``start_m``) lies in the region.

        :raises ValueError: an end point outside the region, or no legal path.
        """

    @abc.abstractmethod
    def _distance_and_normal(self, x: float, y: float, z: float) -> Tuple[float, float, float, float]:
        """Hot path for the wall: ``(d, nx, ny, nz)``, ``d`` signed (a cheap estimate where
        noted) and ``n`` the outward unit normal of the nearest relevant boundary."""

    def _check_endpoints(self, start_m, end_m, tol: float) -> Tuple[np.ndarray, np.ndarray]:
        a, b = _point(start_m, "start_m"), _point(end_m, "end_m")
        t = non_negative("tol", tol)
        if not self.contains(a, tol=t):
            raise ValueError(f"start_m {a.tolist()} is outside the region; clamp it first")
        if not self.contains(b, tol=t):
            raise ValueError(f"end_m {b.tolist()} is outside the region; clamp it first")
        return a, b


class ConvexRegion(Region):
    """A closed convex region; straight moves between legal points are always legal."""

    @abc.abstractmethod
    def segment_interval(self, start_m, end_m, tol: float = 0.0) -> Optional[Tuple[float, float]]:
        """Parameter interval ``[t0, t1]`` of ``start + t (end - start)`` inside the region
        grown by ``tol`` (unclipped; ``None`` if the line misses it)."""

    @abc.abstractmethod
    def _project(self, p: np.ndarray) -> np.ndarray:
        """Nearest point of the region (may be outside by rounding error)."""

    @abc.abstractmethod
    def _shrunk(self, delta_m: float) -> Optional["ConvexRegion"]:
        """The region eroded by ``delta_m`` (points at least that deep), None if empty."""

    def clamp(self, point_m) -> np.ndarray:
        p = _point(point_m)
        if self.contains(p):
            return p.copy()
        q = self._project(p)
        # Guarantee contains(q, tol=0) despite rounding: move a hair toward the interior
        # (strictly inside by convexity), at most ~1e-8 of the distance to it.
        c = self.interior_point_m
        for frac in (1e-13, 1e-12, 1e-11, 1e-10, 1e-9, 1e-8):
            if self.contains(q):
                break
            q = q + (c - q) * frac
        return q

    def segment_inside(self, start_m, end_m, tol: float = 1e-9) -> bool:
        iv = self.segment_interval(_point(start_m, "start_m"), _point(end_m, "end_m"),
                                   non_negative("tol", tol))
        return iv is not None and iv[0] <= _T_TOL and iv[1] >= 1.0 - _T_TOL

    def waypoints(self, start_m, end_m, tol: float = 1e-6) -> List[np.ndarray]:
        _, b = self._check_endpoints(start_m, end_m, tol)
        return [b.copy()]


class SphereRegion(ConvexRegion):
    """Ball of radius ``radius_m`` around ``center_m`` (the thesis's region; its default
    radius is the thesis's 0.5 m).

    :raises ValueError: non-finite centre, radius not finite and > 0.
    """

    def __init__(self, center_m: Sequence[float], radius_m: float = 0.5):
        self.center_m = _point(center_m, "sphere center_m")
        self.radius_m = positive("sphere radius_m", radius_m)
        self._c = tuple(self.center_m.tolist())

    def __repr__(self) -> str:
        return f"SphereRegion(center_m={self.center_m.tolist()}, radius_m={self.radius_m})"

    @property
    def interior_point_m(self) -> np.ndarray:
        return self.center_m.copy()

    def contains(self, point_m, tol: float = 0.0) -> bool:
        p = _point(point_m)
        return float(np.linalg.norm(p - self.center_m)) <= self.radius_m + non_negative("tol", tol)

    def _project(self, p: np.ndarray) -> np.ndarray:
        # Thesis A.2: shift to the centre, normalise, scale by the radius, shift back.
        v = p - self.center_m
        rho = float(np.linalg.norm(v))
        if rho <= self.radius_m:
            return p.copy()
        return self.center_m + v * (self.radius_m / rho)

    def distance_to_boundary(self, point_m) -> float:
        return float(np.linalg.norm(_point(point_m) - self.center_m)) - self.radius_m

    def _shrunk(self, delta_m):
        return SphereRegion(self.center_m, self.radius_m - delta_m) if self.radius_m > delta_m else None

    def segment_interval(self, start_m, end_m, tol: float = 0.0):
        a, b = _point(start_m, "start_m"), _point(end_m, "end_m")
        d = b - a
        f = a - self.center_m
        r = self.radius_m + non_negative("tol", tol)
        return _quadratic_interval(float(d @ d), 2.0 * float(f @ d), float(f @ f) - r * r)

    def _distance_and_normal(self, x, y, z):
        cx, cy, cz = self._c
        dx, dy, dz = x - cx, y - cy, z - cz
        rho = math.sqrt(dx * dx + dy * dy + dz * dz)
        if rho < 1e-12:
            return -self.radius_m, 0.0, 0.0, 1.0
        return rho - self.radius_m, dx / rho, dy / rho, dz / rho


class BoxRegion(ConvexRegion):
    """Axis-aligned box ``min_m <= p <= max_m``.

    :raises ValueError: non-finite corners, or ``min_m >= max_m`` on any axis (a box of
        zero or negative extent).
    """

    def __init__(self, min_m: Sequence[float], max_m: Sequence[float]):
        self.min_m = _point(min_m, "box min_m")
        self.max_m = _point(max_m, "box max_m")
        if np.any(self.min_m >= self.max_m):
            raise ValueError(
                f"box min_m must be < max_m on every axis, got min_m={self.min_m.tolist()} "
                f"max_m={self.max_m.tolist()}"
            )
        self._lo = tuple(self.min_m.tolist())
        self._hi = tuple(self.max_m.tolist())

    def __repr__(self) -> str:
        return f"BoxRegion(min_m={self.min_m.tolist()}, max_m={self.max_m.tolist()})"

    @property
    def interior_point_m(self) -> np.ndarray:
        return 0.5 * (self.min_m + self.max_m)

    def contains(self, point_m, tol: float = 0.0) -> bool:
        p = _point(point_m)
        t = non_negative("tol", tol)
        return bool(np.all(p >= self.min_m - t) and np.all(p <= self.max_m + t))

    def _project(self, p: np.ndarray) -> np.ndarray:
        return np.clip(p, self.min_m, self.max_m)

    def _shrunk(self, delta_m):
        lo, hi = self.min_m + delta_m, self.max_m - delta_m
        return BoxRegion(lo, hi) if np.all(lo < hi) else None

    def distance_to_boundary(self, point_m) -> float:
        p = _point(point_m)
        q = np.clip(p, self.min_m, self.max_m)
        outside = float(np.linalg.norm(p - q))
        if outside > 0.0:
            return outside
        return -float(min(np.min(p - self.min_m), np.min(self.max_m - p)))

    def segment_interval(self, start_m, end_m, tol: float = 0.0):
        a, b = _point(start_m, "start_m"), _point(end_m, "end_m")
        t = non_negative("tol", tol)
        iv = (-math.inf, math.inf)
        for k in range(3):
            lo, hi = self._lo[k] - t, self._hi[k] + t
            ak, dk = float(a[k]), float(b[k] - a[k])
            if abs(dk) <= 1e-300:
                if ak < lo or ak > hi:
                    return None
                continue
            t1, t2 = (lo - ak) / dk, (hi - ak) / dk
            iv = _intersect(iv, (min(t1, t2), max(t1, t2)))
            if iv is None:
                return None
        return iv

    def _distance_and_normal(self, x, y, z):
        lo, hi = self._lo, self._hi
        p = (x, y, z)
        # outside: vector to the clipped point
        ox = x - min(max(x, lo[0]), hi[0])
        oy = y - min(max(y, lo[1]), hi[1])
        oz = z - min(max(z, lo[2]), hi[2])
        out = math.sqrt(ox * ox + oy * oy + oz * oz)
        if out > 0.0:
            return out, ox / out, oy / out, oz / out
        best, axis, sign = math.inf, 0, 1.0
        for k in range(3):
            s_lo, s_hi = p[k] - lo[k], hi[k] - p[k]
            if s_lo < best:
                best, axis, sign = s_lo, k, -1.0
            if s_hi < best:
                best, axis, sign = s_hi, k, 1.0
        n = [0.0, 0.0, 0.0]
        n[axis] = sign
        return -best, n[0], n[1], n[2]


class CylinderRegion(ConvexRegion):
    """Finite solid cylinder: radius ``radius_m``, total height ``height_m``, centred on
    ``center_m``, axis ``axis`` (unit vector after normalisation; vertical by default).

    :raises ValueError: non-finite centre/axis, zero axis, radius or height not > 0.
    """

    def __init__(
        self,
        center_m: Sequence[float],
        radius_m: float,
        height_m: float,
        axis: Sequence[float] = (0.0, 0.0, 1.0),
    ):
        self.center_m = _point(center_m, "cylinder center_m")
        self.radius_m = positive("cylinder radius_m", radius_m)
        self.height_m = positive("cylinder height_m", height_m)
        ax = _point(axis, "cylinder axis")
        n = float(np.linalg.norm(ax))
        if n < 1e-9:
            raise ValueError(f"cylinder axis must be non-zero, got {ax.tolist()}")
        self.axis = ax / n
        self._half = 0.5 * self.height_m
        self._c = tuple(self.center_m.tolist())
        self._u = tuple(self.axis.tolist())

    def __repr__(self) -> str:
        return (
            f"CylinderRegion(center_m={self.center_m.tolist()}, radius_m={self.radius_m}, "
            f"height_m={self.height_m}, axis={self.axis.tolist()})"
        )

    @property
    def interior_point_m(self) -> np.ndarray:
        return self.center_m.copy()

    def _split(self, p: np.ndarray):
        v = p - self.center_m
        s = float(v @ self.axis)
        w = v - s * self.axis
        return s, w, float(np.linalg.norm(w))

    def contains(self, point_m, tol: float = 0.0) -> bool:
        t = non_negative("tol", tol)
        s, _, rho = self._split(_point(point_m))
        return abs(s) <= self._half + t and rho <= self.radius_m + t

    def _project(self, p: np.ndarray) -> np.ndarray:
        s, w, rho = self._split(p)
        s_c = min(max(s, -self._half), self._half)
        w_c = w * (self.radius_m / rho) if rho > self.radius_m else w
        return self.center_m + s_c * self.axis + w_c

    def _shrunk(self, delta_m):
        if self.radius_m <= delta_m or self.height_m <= 2.0 * delta_m:
            return None
        return CylinderRegion(self.center_m, self.radius_m - delta_m, self.height_m - 2.0 * delta_m, self.axis)

    def distance_to_boundary(self, point_m) -> float:
        p = _point(point_m)
        s, _, rho = self._split(p)
        if abs(s) <= self._half and rho <= self.radius_m:
            return -min(self._half - abs(s), self.radius_m - rho)
        return float(np.linalg.norm(p - self._project(p)))

    def segment_interval(self, start_m, end_m, tol: float = 0.0):
        a, b = _point(start_m, "start_m"), _point(end_m, "end_m")
        t = non_negative("tol", tol)
        sa, wa, _ = self._split(a)
        sb, wb, _ = self._split(b)
        ds = sb - sa
        h = self._half + t
        if abs(ds) <= 1e-300:
            iv_ax = (-math.inf, math.inf) if abs(sa) <= h else None
        else:
            t1, t2 = (-h - sa) / ds, (h - sa) / ds
            iv_ax = (min(t1, t2), max(t1, t2))
        dw = wb - wa
        r = self.radius_m + t
        iv_rad = _quadratic_interval(float(dw @ dw), 2.0 * float(wa @ dw), float(wa @ wa) - r * r)
        return _intersect(iv_ax, iv_rad)

    def _distance_and_normal(self, x, y, z):
        cx, cy, cz = self._c
        ux, uy, uz = self._u
        vx, vy, vz = x - cx, y - cy, z - cz
        s = vx * ux + vy * uy + vz * uz
        wx, wy, wz = vx - s * ux, vy - s * uy, vz - s * uz
        rho = math.sqrt(wx * wx + wy * wy + wz * wz)
        if rho > 1e-12:
            rx, ry, rz = wx / rho, wy / rho, wz / rho
        else:  # on the axis: any radial direction
            rx, ry, rz = (1.0, 0.0, 0.0) if abs(ux) < 0.9 else (0.0, 1.0, 0.0)
            dot = rx * ux + ry * uy + rz * uz
            rx, ry, rz = rx - dot * ux, ry - dot * uy, rz - dot * uz
            nr = math.sqrt(rx * rx + ry * ry + rz * rz)
            rx, ry, rz = rx / nr, ry / nr, rz / nr
        sgn = 1.0 if s >= 0.0 else -1.0
        e_ax = abs(s) - self._half  # > 0: beyond a cap
        e_rad = rho - self.radius_m  # > 0: beyond the side
        if e_ax <= 0.0 and e_rad <= 0.0:
            if e_ax >= e_rad:
                return e_ax, sgn * ux, sgn * uy, sgn * uz
            return e_rad, rx, ry, rz
        ax_part = max(e_ax, 0.0)
        rad_part = max(e_rad, 0.0)
        d = math.sqrt(ax_part * ax_part + rad_part * rad_part)
        nx = (ax_part * sgn * ux + rad_part * rx) / d
        ny = (ax_part * sgn * uy + rad_part * ry) / d
        nz = (ax_part * sgn * uz + rad_part * rz) / d
        return d, nx, ny, nz


def _enumerate_vertices(A: np.ndarray, b: np.ndarray, tol: float) -> np.ndarray:
    """All feasible intersection points of three independent planes of ``A x <= b``."""
    m = A.shape[0]
    if m < 3:
        return np.zeros((0, 3))
    triples = np.array(list(itertools.combinations(range(m), 3)), dtype=int)
    As = A[triples]  # (k, 3, 3)
    bs = b[triples]  # (k, 3)
    dets = np.linalg.det(As)
    ok = np.abs(dets) > 1e-9
    if not np.any(ok):
        return np.zeros((0, 3))
    X = np.linalg.solve(As[ok], bs[ok][..., None])[..., 0]
    feasible = np.all(X @ A.T <= b + tol, axis=1)
    return X[feasible]


class PolytopeRegion(ConvexRegion):
    """Bounded convex polytope ``{x : A x <= b}`` (half-spaces, base frame, metres).

    Rows are normalised internally, so ``b_i - a_i x`` is a distance in m.  Clamping is an
    exact Euclidean projection (the nearest feasible point among the projections onto
    every face, edge and vertex), fine for a few dozen half-spaces.

    :param A: (m, 3) outward normals.
    :param b: (m,) offsets.
    :raises ValueError: bad shapes, non-finite entries, zero rows, or a polytope that is
        empty, unbounded or of zero volume.
    """

    def __init__(self, A, b):
        A = np.asarray(A, dtype=float)
        b = np.asarray(b, dtype=float).reshape(-1)
        if A.ndim != 2 or A.shape[1] != 3 or A.shape[0] == 0:
            raise ValueError(f"polytope A must have shape (m, 3) with m >= 1, got {A.shape}")
        if b.shape != (A.shape[0],):
            raise ValueError(f"polytope b must have shape ({A.shape[0]},), got {b.shape}")
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(b))):
            raise ValueError("polytope A and b must be finite")
        norms = np.linalg.norm(A, axis=1)
        if np.any(norms < 1e-12):
            raise ValueError(f"polytope A has zero rows: {np.nonzero(norms < 1e-12)[0].tolist()}")
        self.A = A / norms[:, None]
        self.b = b / norms
        m = self.A.shape[0]

        vertices = _enumerate_vertices(self.A, self.b, _FEAS_TOL_M)
        scale = 1.0 + float(np.max(np.abs(self.b)))
        if vertices.shape[0] > 0:
            scale = max(scale, 1.0 + float(np.max(np.abs(vertices))))
        R = 10.0 * scale
        A_big = np.vstack([self.A, np.eye(3), -np.eye(3)])
        b_big = np.concatenate([self.b, np.full(6, R)])
        big_vertices = _enumerate_vertices(A_big, b_big, _FEAS_TOL_M)
        if big_vertices.shape[0] == 0:
            raise ValueError("polytope A x <= b is empty (no point satisfies all half-spaces)")
        if np.any(np.max(np.abs(big_vertices), axis=1) >= R * (1.0 - 1e-9)) or vertices.shape[0] == 0:
            raise ValueError("polytope A x <= b is unbounded; add half-spaces to close it")
        centroid = vertices.mean(axis=0)
        slack = self.b - self.A @ centroid
        if float(np.min(slack)) <= 1e-9 * scale:
            raise ValueError("polytope A x <= b has zero volume (it is flat or a point)")
        self.vertices_m = vertices
        self._centroid = centroid

        # Precomputed projection operators onto faces (k=1) and edges (k=2).
        pairs = []
        mats = []
        for i, j in itertools.combinations(range(m), 2):
            c = float(self.A[i] @ self.A[j])
            if abs(c) < 1.0 - 1e-9:
                As = self.A[[i, j]]  # (2, 3)
                mats.append(As.T @ np.linalg.inv(As @ As.T))  # (3, 2)
                pairs.append((i, j))
        self._pairs = np.array(pairs, dtype=int).reshape(-1, 2)
        self._pair_ops = np.array(mats).reshape(-1, 3, 2)
        self._rows = [tuple(r) for r in self.A.tolist()]
        self._offs = self.b.tolist()

    def __repr__(self) -> str:
        return f"PolytopeRegion(A={self.A.tolist()}, b={self.b.tolist()})"

    @property
    def interior_point_m(self) -> np.ndarray:
        return self._centroid.copy()

    def contains(self, point_m, tol: float = 0.0) -> bool:
        p = _point(point_m)
        return bool(np.all(self.A @ p <= self.b + non_negative("tol", tol)))

    def _project(self, p: np.ndarray) -> np.ndarray:
        r = self.A @ p - self.b  # (m,) violations (> 0 outside that half-space)
        if float(np.max(r)) <= 0.0:
            return p.copy()
        faces = p[None, :] - self.A * r[:, None]
        if self._pairs.shape[0]:
            edges = p[None, :] - np.einsum("kij,kj->ki", self._pair_ops, r[self._pairs])
            cand = np.vstack([faces, edges, self.vertices_m])
        else:
            cand = np.vstack([faces, self.vertices_m])
        violation = np.max(cand @ self.A.T - self.b, axis=1)
        feasible = violation <= _PROJ_TOL_M
        if not np.any(feasible):  # rounding trouble only: take the least violating one
            return cand[int(np.argmin(violation))].copy()
        cand = cand[feasible]
        k = int(np.argmin(np.sum((cand - p) ** 2, axis=1)))
        return cand[k].copy()

    def _shrunk(self, delta_m):
        try:
            return PolytopeRegion(self.A, self.b - delta_m)
        except ValueError:
            return None

    def distance_to_boundary(self, point_m) -> float:
        p = _point(point_m)
        slack = self.b - self.A @ p
        if np.all(slack >= 0.0):
            return -float(np.min(slack))
        # the largest violation is a lower bound (keeps the sign right at rounding level)
        return max(float(np.linalg.norm(p - self._project(p))), -float(np.min(slack)))

    def segment_interval(self, start_m, end_m, tol: float = 0.0):
        a, b = _point(start_m, "start_m"), _point(end_m, "end_m")
        t = non_negative("tol", tol)
        d = b - a
        num = self.b + t - self.A @ a  # need (A d) s <= num
        den = self.A @ d
        lo, hi = -math.inf, math.inf
        for n_i, d_i in zip(num.tolist(), den.tolist()):
            if abs(d_i) <= 1e-300:
                if n_i < 0.0:
                    return None
            elif d_i > 0.0:
                hi = min(hi, n_i / d_i)
            else:
                lo = max(lo, n_i / d_i)
        return (lo, hi) if lo <= hi else None

    def _distance_and_normal(self, x, y, z):
        # Inside: exact (nearest facet).  Outside: the most violated half-space, a lower
        # bound on the true distance (exact off edges and vertices).
        best = -math.inf
        best_row = self._rows[0]
        for (ax, ay, az), bi in zip(self._rows, self._offs):
            v = ax * x + ay * y + az * z - bi
            if v > best:
                best, best_row = v, (ax, ay, az)
        return best, best_row[0], best_row[1], best_row[2]


def _common_point(r1: ConvexRegion, r2: ConvexRegion, start: np.ndarray, iterations: int = 500):
    """A point of ``r1 & r2`` by alternating projections from ``start``, or None if the
    iteration settles with a gap (disjoint sets) or does not settle."""
    x = start.copy()
    for _ in range(iterations):
        y = r1._project(x)
        x_new = r2._project(y)
        step = float(np.linalg.norm(x_new - x))
        x = x_new
        if step < 1e-12:
            break
    if r1.contains(x, tol=_FEAS_TOL_M) and r2.contains(x, tol=_FEAS_TOL_M):
        return x
    return None


class UnionRegion(Region):
    """Union of convex pieces; may be concave or even disconnected.

    * ``clamp``: unchanged if inside any piece, else the nearest of the pieces' projections.
    * ``distance_to_boundary``: exact outside; inside, minus the depth in the deepest
      containing piece (a lower bound on the true depth where pieces overlap).
    * ``waypoints``: shortest path through "portal" points (one point in each pairwise
      overlap of pieces), shortcut wherever a straight segment stays inside.
    * Wall (``_distance_and_normal``): per containing piece, its nearest face counts only
      if the region continues to be left just beyond it (faces covered by another piece
      are ignored); near concave corners it can therefore act a little late.

    :param pieces: convex regions (nested unions are flattened).
    :raises ValueError: no pieces, or a piece that is not a convex region.
    """

    #: how far beyond a piece's face the "is this face exposed?" probe looks (m)
    _PROBE_M = 1e-4
    #: depths tried, deepest first, for the portal point of each overlap (m)
    _PORTAL_DEPTHS_M = (0.05, 0.02, 0.01, 0.005, 0.0)

    def __init__(self, pieces: Sequence[Region]):
        flat: List[ConvexRegion] = []
        for i, piece in enumerate(pieces):
            if isinstance(piece, UnionRegion):
                flat.extend(piece.pieces)
            elif isinstance(piece, ConvexRegion):
                flat.append(piece)
            else:
                raise ValueError(f"union piece {i} must be a convex region, got {type(piece).__name__}")
        if not flat:
            raise ValueError("union needs at least one piece")
        self.pieces: Tuple[ConvexRegion, ...] = tuple(flat)
        n = len(flat)
        # Portals: a point in each non-empty pairwise intersection, as deep in both
        # pieces as one of _PORTAL_DEPTHS_M allows (away from the wall's margin).
        self._portals: List[Tuple[np.ndarray, frozenset]] = []
        for i, j in itertools.combinations(range(n), 2):
            start = 0.5 * (flat[i].interior_point_m + flat[j].interior_point_m)
            x = None
            if _common_point(flat[i], flat[j], start) is None:
                continue  # disjoint pieces: no portal
            for depth in self._PORTAL_DEPTHS_M:
                r_i = flat[i]._shrunk(depth) if depth > 0.0 else flat[i]
                r_j = flat[j]._shrunk(depth) if depth > 0.0 else flat[j]
                if r_i is None or r_j is None:
                    continue
                x = _common_point(r_i, r_j, start)
                if x is not None and flat[i].contains(x, _FEAS_TOL_M) and flat[j].contains(x, _FEAS_TOL_M):
                    break
                x = None
            if x is not None:
                members = frozenset(k for k in range(n) if flat[k].contains(x, tol=_FEAS_TOL_M))
                self._portals.append((x, members | {i, j}))

    def __repr__(self) -> str:
        return f"UnionRegion({list(self.pieces)!r})"

    @property
    def interior_point_m(self) -> np.ndarray:
        return self.pieces[0].interior_point_m

    def contains(self, point_m, tol: float = 0.0) -> bool:
        p = _point(point_m)
        t = non_negative("tol", tol)
        return any(piece.contains(p, t) for piece in self.pieces)

    def clamp(self, point_m) -> np.ndarray:
        p = _point(point_m)
        if self.contains(p):
            return p.copy()
        best, best_d = None, math.inf
        for piece in self.pieces:
            q = piece.clamp(p)
            d = float(np.linalg.norm(q - p))
            if d < best_d:
                best, best_d = q, d
        return best

    def distance_to_boundary(self, point_m) -> float:
        p = _point(point_m)
        return min(piece.distance_to_boundary(p) for piece in self.pieces)

    def segment_inside(self, start_m, end_m, tol: float = 1e-9) -> bool:
        a, b = _point(start_m, "start_m"), _point(end_m, "end_m")
        t = non_negative("tol", tol)
        intervals = []
        for piece in self.pieces:
            iv = _intersect(piece.segment_interval(a, b, t), (0.0, 1.0))
            if iv is not None:
                intervals.append(iv)
        intervals.sort()
        reach = 0.0
        for lo, hi in intervals:
            if lo > reach + _T_TOL:
                return False
            reach = max(reach, hi)
            if reach >= 1.0 - _T_TOL:
                return True
        return reach >= 1.0 - _T_TOL

    def _members(self, p: np.ndarray, tol: float) -> frozenset:
        return frozenset(k for k, piece in enumerate(self.pieces) if piece.contains(p, tol))

    def waypoints(self, start_m, end_m, tol: float = 1e-6) -> List[np.ndarray]:
        a, b = self._check_endpoints(start_m, end_m, tol)
        if self.segment_inside(a, b, tol):
            return [b.copy()]
        nodes = [(a, self._members(a, tol)), (b, self._members(b, tol))] + list(self._portals)
        n = len(nodes)
        # Dijkstra from node 0 to node 1; edges join nodes that share a convex piece.
        dist = [math.inf] * n
        prev = [-1] * n
        dist[0] = 0.0
        heap = [(0.0, 0)]
        while heap:
            d_u, u = heapq.heappop(heap)
            if d_u > dist[u]:
                continue
            if u == 1:
                break
            for v in range(n):
                if v != u and nodes[u][1] & nodes[v][1]:
                    d_v = d_u + float(np.linalg.norm(nodes[v][0] - nodes[u][0]))
                    if d_v < dist[v]:
                        dist[v], prev[v] = d_v, u
                        heapq.heappush(heap, (d_v, v))
        if math.isinf(dist[1]):
            raise ValueError(
                f"no legal path from {a.tolist()} to {b.tolist()}: they lie in parts of the "
                "union that do not touch"
            )
        path = [1]
        while path[-1] != 0:
            path.append(prev[path[-1]])
        points = [nodes[k][0] for k in reversed(path)]
        # Greedy shortcut: from each point jump to the farthest later point in view.
        out: List[np.ndarray] = []
        i = 0
        while i < len(points) - 1:
            j = len(points) - 1
            while j > i + 1 and not self.segment_inside(points[i], points[j], tol):
                j -= 1
            out.append(points[j].copy())
            i = j
        return out

    def _distance_and_normal(self, x, y, z):
        inside = []
        best_out = (math.inf, 0.0, 0.0, 1.0)
        for piece in self.pieces:
            res = piece._distance_and_normal(x, y, z)
            if res[0] <= 0.0:
                inside.append((piece, res))
            elif res[0] < best_out[0]:
                best_out = res
        if not inside:
            return best_out
        best = (-math.inf, 0.0, 0.0, 1.0)
        for piece, (d, nx, ny, nz) in inside:
            if d <= best[0]:
                continue
            step = -d + self._PROBE_M
            px, py, pz = x + step * nx, y + step * ny, z + step * nz
            covered = any(
                other is not piece and other._distance_and_normal(px, py, pz)[0] <= 0.0
                for other in self.pieces
            )
            if not covered:
                best = (d, nx, ny, nz)
        return best
