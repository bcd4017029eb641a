"""Workspace limitation (thesis section 4.1): enforcing a region, and building one from params.

The regions themselves (sphere, box, cylinder, polytope, union) are
:mod:`panda_sim.features.workspace_regions`. Enforcement (two ways, thesis chapter 4.1):

* goal-only clamping (the thesis's adopted approach): :meth:`WorkspaceGuard.filter_goal`;
* enforcement during motion (the thesis's rejected first approach, cheap here): a stiff,
  damped virtual wall, :class:`BoundaryEnforcer`, which corrects the commanded task-space
  wrench near and beyond the boundary.

:class:`WorkspaceGuard` bundles both (``mode="enforce"``, the default, clamps goals *and*
runs the wall; ``mode="goal_only"`` is the thesis's behaviour) and plugs into
:class:`panda_sim.features.task_space_control.TaskSpaceController`.
Build regions from ROS-style dicts with :func:`region_from_params` and guards with
:func:`guard_from_params`.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, fields
from typing import List, Mapping, Sequence

import numpy as np

from panda_sim.features.workspace_regions import (BoxRegion, CylinderRegion, PolytopeRegion,
                                                  Region, SphereRegion, UnionRegion, _point)
from panda_sim.model.validation import finite_vector, non_negative, positive

__all__ = [
    "WallParams",
    "BoundaryEnforcer",
    "WorkspaceGuard",
    "region_from_params",
    "guard_from_params",
]


# ----------------------------------------------------------------------------------------
# Enforcement during motion


@dataclass(frozen=True)
class WallParams:
    """Virtual wall parameters (not from the thesis, which clamps goals only).

    Let ``d`` be the signed distance to the boundary (negative inside), ``n`` the outward
    normal, ``v_n`` the outward EE speed and ``F_n`` the outward commanded force.

    * Braking zone, ``-activation_margin_m < d``: the allowed outward speed falls
      linearly from ``approach_speed_mps`` at the inner edge of the zone to 0 at the
      boundary; faster outward motion is braked with ``damping_nspm * (v_n - allowed)``
      and, while braking, the outward commanded force is faded out too (over the first
      0.05 m/s of excess speed).  The PD's own final
      approach to a goal on the boundary is slower than the allowed speed, so it is not
      slowed down.
    * Force ramp, ``-force_ramp_m < d``: the outward commanded force is removed, in full
      at and beyond the boundary.
    * Beyond the boundary, ``d > 0``: a spring ``stiffness_npm * d`` pushes back.

    Spring plus braking is capped at ``max_wall_force_n`` (about what the Panda's joints
    can resist at the flange).  The wall is 60x stiffer than the thesis's 50 N/m PD spring,
    so a 20 N push gets about 7 mm past the boundary.
    """

    stiffness_npm: float = 3000.0
    damping_nspm: float = 150.0
    activation_margin_m: float = 0.05
    approach_speed_mps: float = 0.5
    force_ramp_m: float = 0.002
    max_wall_force_n: float = 100.0

    def validated(self) -> "WallParams":
        """Return a float copy, or raise ValueError naming the bad field.

        Stiffness, damping and approach speed must be finite and >= 0; margin, ramp and
        force cap finite and > 0.
        """
        strict = ("activation_margin_m", "force_ramp_m", "max_wall_force_n")
        return WallParams(**{f.name: (positive if f.name in strict else non_negative)(
            f"WallParams.{f.name}", getattr(self, f.name)) for f in fields(self)})


class BoundaryEnforcer:
    """Stiff, damped virtual wall on a region's boundary, acting on the commanded wrench.

    Only the force part of the wrench is changed, and only along the outward normal
    ``n`` of the nearest (exposed) boundary; deeper than the activation margin (and the
    force ramp) the wrench is returned unchanged.  At and beyond the boundary the result
    never pushes outward: ``F_out . n <= 0``.  Cost is a few microseconds (pure-Python
    scalar math; see ``tools/bench_workspace.py``).
    """

    #: excess outward speed (m/s) over which the outward command is faded out when braking
    _BRAKE_BAND_MPS = 0.05

    def __init__(self, region: Region, params: WallParams = WallParams()):
        if not isinstance(region, Region):
            raise ValueError(f"region must be a workspace Region, got {type(region).__name__}")
        self.region = region
        self.params = params.validated()
        p = self.params
        self._k, self._c = p.stiffness_npm, p.damping_nspm
        self._margin, self._ramp, self._fmax = p.activation_margin_m, p.force_ramp_m, p.max_wall_force_n
        self._v_app = p.approach_speed_mps
        self._inactive_below = -max(self._margin, self._ramp)

    def correct_wrench(self, position_m, velocity_mps, wrench_6) -> np.ndarray:
        """Corrected (6,) base-frame wrench ``[force_n; torque_nm]``.

        :param position_m: EE position (m), base frame.
        :param velocity_mps: EE linear velocity (m/s), base frame.
        :param wrench_6: commanded wrench, e.g. from :func:`task_space_control.pd_wrench`.
        :raises ValueError: mis-shaped or non-finite inputs.
        """
        x, y, z = finite_vector("position_m", position_m, 3).tolist()
        w = finite_vector("wrench_6", wrench_6, 6).copy()
        vals = w.tolist()
        fx, fy, fz = vals[0], vals[1], vals[2]
        vx, vy, vz = finite_vector("velocity_mps", velocity_mps, 3).tolist()
        d, nx, ny, nz = self.region._distance_and_normal(x, y, z)
        if d <= self._inactive_below:
            return w
        v_n = vx * nx + vy * ny + vz * nz
        # allowed outward speed: approach_speed at the margin's inner edge, 0 at the wall
        v_allow = 0.0 if d >= 0.0 else self._v_app * min(1.0, -d / self._margin)
        braking = v_n > v_allow and d > -self._margin
        # drop the outward commanded force: ramped in over force_ramp_m, and while braking
        # ramped in over the first _BRAKE_BAND_MPS of excess speed
        if d >= 0.0:
            w_f = 1.0
        else:
            w_f = max(0.0, (d + self._ramp) / self._ramp)
            if braking:
                w_f = max(w_f, min(1.0, (v_n - v_allow) / self._BRAKE_BAND_MPS))
        f_n = fx * nx + fy * ny + fz * nz
        corr = -w_f * f_n if f_n > 0.0 else 0.0
        wall = 0.0
        if braking:
            wall -= self._c * (v_n - v_allow)
        if d > 0.0:
            wall -= self._k * d
        if wall < -self._fmax:
            wall = -self._fmax
        corr += wall
        w[0] = fx + corr * nx
        w[1] = fy + corr * ny
        w[2] = fz + corr * nz
        return w


class WorkspaceGuard:
    """Workspace limiting for :class:`~panda_sim.features.task_space_control.TaskSpaceController`.

    :param region: the legal region.
    :param mode: ``"enforce"`` (default): goals are clamped *and* the virtual wall acts
        during motion; ``"goal_only"``: the thesis's behaviour, goals clamped only.
    :param wall: wall parameters for ``"enforce"``.
    :raises ValueError: unknown mode, bad region or wall parameters.
    """

    MODES = ("enforce", "goal_only")

    def __init__(self, region: Region, mode: str = "enforce", wall: WallParams = WallParams()):
        if mode not in self.MODES:
            raise ValueError(f"workspace mode must be one of {self.MODES}, got {mode!r}")
        if not isinstance(region, Region):
            raise ValueError(f"region must be a workspace Region, got {type(region).__name__}")
        self.region = region
        self.mode = mode
        self.wall = wall.validated()
        self._enforcer = BoundaryEnforcer(region, self.wall) if mode == "enforce" else None

    def filter_goal(self, position_m) -> np.ndarray:
        """The legal goal nearest to ``position_m`` (thesis A.2 for a sphere).

        :raises ValueError: non-finite or mis-shaped position.
        """
        return self.region.clamp(_point(position_m, "goal position_m"))

    def correct_wrench(self, position_m, velocity_mps, wrench_6) -> np.ndarray:
        """Wall-corrected wrench in ``"enforce"`` mode; a copy of ``wrench_6`` otherwise."""
        if self._enforcer is None:
            w = np.array(wrench_6, dtype=float).reshape(-1)
            if w.shape != (6,) or not np.all(np.isfinite(w)):
                raise ValueError(f"wrench_6 must be 6 finite values, got {np.shape(wrench_6)}")
            return w
        return self._enforcer.correct_wrench(position_m, velocity_mps, wrench_6)

    def waypoints(self, start_m, end_m, tol: float = 1e-6) -> List[np.ndarray]:
        """Legal waypoints for a move between two legal goals (see :meth:`Region.waypoints`)."""
        return self.region.waypoints(start_m, end_m, tol)


# ----------------------------------------------------------------------------------------
# Parameters

_REGION_KEYS = {
    "sphere": ({"center", "radius"}, set()),
    "box": ({"min", "max"}, set()),
    "cylinder": ({"center", "radius", "height"}, {"axis"}),
    "polytope": ({"A", "b"}, set()),
    "union": ({"pieces"}, set()),
}


def region_from_params(params: Mapping) -> Region:
    """Build a region from a plain dict (as ROS parameters arrive).

    Schema (base frame, metres; ``type`` is required, every other key listed is required
    unless marked optional; unknown keys are refused so typos do not pass silently)::

        {"type": "sphere",   "center": [x, y, z], "radius": r}
        {"type": "box",      "min": [x, y, z], "max": [x, y, z]}
        {"type": "cylinder", "center": [x, y, z], "radius": r, "height": h,
                             "axis": [ax, ay, az]}            # axis optional, default z
        {"type": "polytope", "A": [[a1x, a1y, a1z], ...], "b": [b1, ...]}   # A x <= b
        {"type": "union",    "pieces": [<any of the above>, ...]}

    The thesis's region (chapter 5.1) is
    ``{"type": "sphere", "center": <EE default position>, "radius": 0.5}``.

    :raises ValueError: not a dict, unknown/missing/extra keys, or a degenerate region.
    """
    if not isinstance(params, Mapping):
        raise ValueError(f"region params must be a dict, got {type(params).__name__}")
    kind = params.get("type")
    if kind not in _REGION_KEYS:
        raise ValueError(f"region type must be one of {sorted(_REGION_KEYS)}, got {kind!r}")
    required, optional = _REGION_KEYS[kind]
    keys = set(params) - {"type"}
    missing = required - keys
    if missing:
        raise ValueError(f"{kind} region params missing {sorted(missing)}")
    extra = keys - required - optional
    if extra:
        raise ValueError(
            f"{kind} region params have unknown keys {sorted(extra)}; allowed: "
            f"{sorted(required | optional)}"
        )
    if kind == "sphere":
        return SphereRegion(params["center"], params["radius"])
    if kind == "box":
        return BoxRegion(params["min"], params["max"])
    if kind == "cylinder":
        return CylinderRegion(
            params["center"], params["radius"], params["height"], params.get("axis", (0.0, 0.0, 1.0))
        )
    if kind == "polytope":
        return PolytopeRegion(params["A"], params["b"])
    pieces = params["pieces"]
    if isinstance(pieces, (str, bytes, Mapping)) or not isinstance(pieces, Sequence):
        raise ValueError(f"union pieces must be a list of region dicts, got {type(pieces).__name__}")
    built = []
    for i, piece in enumerate(pieces):
        try:
            built.append(region_from_params(piece))
        except ValueError as exc:
            raise ValueError(f"union piece {i}: {exc}") from None
    return UnionRegion(built)


def guard_from_params(params: Mapping) -> WorkspaceGuard:
    """Build a :class:`WorkspaceGuard` from a dict::

        {"region": <region dict, see region_from_params>,
         "mode": "enforce" | "goal_only",          # optional, default "enforce"
         "wall": {"stiffness_npm": ..., ...}}  # optional, WallParams fields

    :raises ValueError: unknown keys, bad region, mode or wall fields.
    """
    if not isinstance(params, Mapping):
        raise ValueError(f"workspace params must be a dict, got {type(params).__name__}")
    extra = set(params) - {"region", "mode", "wall"}
    if extra:
        raise ValueError(f"workspace params have unknown keys {sorted(extra)}; allowed: region, mode, wall")
    if "region" not in params:
        raise ValueError("workspace params missing 'region'")
    wall_params = params.get("wall", {})
    if not isinstance(wall_params, Mapping):
        raise ValueError(f"workspace 'wall' must be a dict, got {type(wall_params).__name__}")
    allowed = {f.name for f in fields(WallParams)}
    bad = set(wall_params) - allowed
    if bad:
        raise ValueError(f"wall params have unknown keys {sorted(bad)}; allowed: {sorted(allowed)}")
    return WorkspaceGuard(
        region_from_params(params["region"]),
        mode=params.get("mode", "enforce"),
        wall=WallParams(**wall_params),
    )


def resolve_region_params(region, start_m):
    """A copy of a region dict with every ``center: start`` replaced by the start position."""
    region = copy.deepcopy(region)

    def fix(d):
        if isinstance(d, dict):
            if d.get("center") == "start":
                d["center"] = [float(v) for v in start_m]
            for piece in d.get("pieces", []) or []:
                fix(piece)
    fix(region)
    return region
