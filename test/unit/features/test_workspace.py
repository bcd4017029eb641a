"""Unit tests for panda_sim.features.workspace: the wall, the boundary enforcer and the guard
on the regions (hand-computed values + properties). (The regions themselves:
test_workspace_regions.py.)"""
import math

import numpy as np
import pytest
from hypothesis import given, strategies as st

from unit.features.test_workspace_regions import PROPS, TETRA_A, TETRA_B, l_shape

from panda_sim.features.workspace import (
    BoundaryEnforcer,
    WallParams,
    WorkspaceGuard,
    guard_from_params,
    region_from_params,
)
from panda_sim.features.workspace_regions import SphereRegion


# --- enforcement during motion ------------------------------------------------------------------


#: explicit wall parameters, so the hand-computed values below do not hang on the defaults
WALL = WallParams(
    stiffness_npm=3000.0,
    damping_nspm=150.0,
    activation_margin_m=0.05,
    approach_speed_mps=0.5,
    force_ramp_m=0.002,
    max_wall_force_n=100.0,
)


def test_wall_defaults_are_the_documented_ones():
    assert WallParams() == WALL


def test_wall_hand_values_on_sphere():
    guard = WorkspaceGuard(SphereRegion([0.3, 0.0, 0.5], 0.5), wall=WALL)  # boundary at x = 0.8 here
    F = [10, 0, 0, 0, 0, 0]
    # 1 cm inside: allowed outward speed 0.5 * 0.01/0.05 = 0.1 m/s
    np.testing.assert_allclose(guard.correct_wrench([0.79, 0, 0.5], [0.1, 0, 0], F), F)  # at the limit
    np.testing.assert_allclose(guard.correct_wrench([0.79, 0, 0.5], [-0.5, 0, 0], F), F)  # moving in
    # 0.3 m/s out: brake 150 * (0.3 - 0.1) = 30 N and drop the outward 10 N
    np.testing.assert_allclose(guard.correct_wrench([0.79, 0, 0.5], [0.3, 0, 0], F), [-30, 0, 0, 0, 0, 0])
    # 1 cm beyond at 0.1 m/s: drop 10 N, brake 150 * 0.1, spring 3000 * 0.01; tangential kept
    np.testing.assert_allclose(
        guard.correct_wrench([0.81, 0, 0.5], [0.1, 0, 0], [10, 3, 0, 1, 2, 3]), [-45, 3, 0, 1, 2, 3]
    )
    # 1 mm inside, at rest: half the outward command removed (2 mm ramp)
    np.testing.assert_allclose(guard.correct_wrench([0.799, 0, 0.5], [0, 0, 0], F), [5, 0, 0, 0, 0, 0])
    # deep inside: unchanged
    np.testing.assert_array_equal(guard.correct_wrench([0.3, 0, 0.5], [1, 1, 1], [10, -4, 2, 1, 2, 3]), [10, -4, 2, 1, 2, 3])
    # far beyond: the added wall force is capped at 100 N
    np.testing.assert_allclose(guard.correct_wrench([1.3, 0, 0.5], [0, 0, 0], [0] * 6), [-100, 0, 0, 0, 0, 0])


def test_goal_only_mode_leaves_wrench_alone():
    guard = WorkspaceGuard(SphereRegion([0.3, 0.0, 0.5], 0.5), mode="goal_only")
    np.testing.assert_array_equal(guard.correct_wrench([1.0, 0, 0.5], [1, 0, 0], [10, 0, 0, 0, 0, 0]), [10, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(guard.filter_goal([1.3, 0.0, 0.5]), [0.8, 0.0, 0.5])


@PROPS
@given(
    direction=st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: np.linalg.norm(v) > 0.1),
    depth=st.floats(-0.1, 0.1),
    velocity=st.tuples(*[st.floats(-2, 2)] * 3),
    wrench=st.tuples(*[st.floats(-100, 100)] * 6),
)
def test_wall_never_pushes_out_at_or_beyond_the_sphere(direction, depth, velocity, wrench):
    s = SphereRegion([0.3, 0.0, 0.5], 0.5)
    n = np.asarray(direction) / np.linalg.norm(direction)
    p = s.center_m + (0.5 + depth) * n
    enforcer = BoundaryEnforcer(s, WALL)
    out = enforcer.correct_wrench(p, velocity, wrench)
    F = np.asarray(wrench)
    np.testing.assert_array_equal(out[3:], F[3:])  # torques untouched
    tangential_in, tangential_out = F[:3] - (F[:3] @ n) * n, out[:3] - (out[:3] @ n) * n
    np.testing.assert_allclose(tangential_out, tangential_in, atol=1e-9)
    if depth >= 0.0:
        assert out[:3] @ n <= 1e-9
    if depth < -0.05 - 1e-9:
        np.testing.assert_array_equal(out, F)
    assert out[:3] @ n <= F[:3] @ n + 1e-9  # never adds outward force


def simulate(region, goal, enforce, external_force_n=(0.0, 0.0, 0.0), seconds=4.0, dt=1e-3, mass_kg=2.0):
    """Point mass under the thesis's PD (50 N/m, 10 N s/m) toward ``goal``."""
    enforcer = BoundaryEnforcer(region, WALL) if enforce else None
    x, v = region.interior_point_m.astype(float), np.zeros(3)
    worst = -math.inf
    for _ in range(int(seconds / dt)):
        F = np.concatenate([50.0 * (goal - x) - 10.0 * v, np.zeros(3)])
        if enforcer is not None:
            F = enforcer.correct_wrench(x, v, F)
        v = v + dt * (F[:3] + external_force_n) / mass_kg
        x = x + dt * v
        worst = max(worst, region.distance_to_boundary(x))
    return x, worst


def test_wall_stops_a_pd_move_toward_an_outside_goal():
    s = SphereRegion([0.0, 0.0, 0.0], 0.5)
    goal = np.array([1.0, 0.0, 0.0])  # not clamped: only the wall can stop it
    x, worst = simulate(s, goal, enforce=True)
    # it arrives at ~2 m/s; 100 N on 2 kg stops that in ~4 cm, the braking zone is 5 cm
    assert worst < 0.03
    assert abs(s.distance_to_boundary(x)) < 1e-3  # settles on the surface
    x_free, worst_free = simulate(s, goal, enforce=False)
    assert worst_free > 0.4  # without the wall the arm goes (almost) to the goal


def test_wall_does_not_slow_the_final_approach_to_a_surface_goal():
    s = SphereRegion([0.0, 0.0, 0.0], 0.5)
    goal = np.array([0.5, 0.0, 0.0])  # a clamped goal lies on the surface
    x_wall, _ = simulate(s, goal, enforce=True, seconds=3.0)
    x_free, _ = simulate(s, goal, enforce=False, seconds=3.0)
    assert np.linalg.norm(x_wall - goal) < 1e-4
    assert np.linalg.norm(x_wall - goal) < np.linalg.norm(x_free - goal) + 1e-4


def test_wall_resists_an_external_push():
    s = SphereRegion([0.0, 0.0, 0.0], 0.5)
    goal = np.array([0.5, 0.0, 0.0])  # the thesis's clamped goal on the surface
    push = np.array([20.0, 0.0, 0.0])
    x, worst = simulate(s, goal, enforce=True, external_force_n=push)
    # static: 20 N = (50 + 3000) N/m * depth -> 6.6 mm
    assert s.distance_to_boundary(x) == pytest.approx(20.0 / 3050.0, abs=2e-4)
    assert worst < 0.02
    _, worst_free = simulate(s, goal, enforce=False, external_force_n=push)
    assert worst_free > 0.3  # goal-only clamping is not robust to pushes (thesis 4.1.3)


def test_union_internal_face_is_not_a_wall():
    guard = WorkspaceGuard(l_shape(), wall=WALL)
    # in bar A only, 1 mm from its exposed +y face: half the +y command removed
    np.testing.assert_allclose(guard.correct_wrench([0.5, 0.199, 0.1], [0, 0, 0], [0, 10, 0, 0, 0, 0]), [0, 5, 0, 0, 0, 0])
    # in the corner square, 1 mm from A's +y face, which bar B covers: free to move on
    np.testing.assert_array_equal(guard.correct_wrench([0.9, 0.199, 0.1], [0, 0.5, 0], [0, 10, 0, 0, 0, 0]), [0, 10, 0, 0, 0, 0])
    # outside the union (in the notch): pushed back toward the nearest piece
    out = guard.correct_wrench([0.4, 0.21, 0.1], [0, 0, 0], [0, 0, 0, 0, 0, 0])
    assert out[1] == pytest.approx(-3000 * 0.01)


@pytest.mark.parametrize(
    "args",
    [
        ([np.nan, 0, 0], [0, 0, 0], [0] * 6),
        ([0.8, 0, 0.5], [0, np.inf, 0], [0] * 6),
        ([0.8, 0, 0.5], [0, 0, 0], [0, 0, 0, np.nan, 0, 0]),
        ([0.8, 0, 0.5], [0, 0, 0], [0] * 5),
        ([0.8, 0], [0, 0, 0], [0] * 6),
    ],
)
def test_enforcer_rejects_bad_input(args):
    guard = WorkspaceGuard(SphereRegion([0.3, 0.0, 0.5], 0.5))
    with pytest.raises(ValueError):
        guard.correct_wrench(*args)
    deep = list(args)
    deep[0] = [0.3, 0.0, 0.5] if len(args[0]) == 3 and np.all(np.isfinite(args[0])) else args[0]
    with pytest.raises(ValueError):  # also when the wall is not active
        guard.correct_wrench(*deep)


@pytest.mark.parametrize(
    "field, bad",
    [
        ("stiffness_npm", -1.0),
        ("damping_nspm", float("nan")),
        ("activation_margin_m", 0.0),
        ("force_ramp_m", -0.001),
        ("approach_speed_mps", -0.5),
        ("max_wall_force_n", float("inf")),
    ],
)
def test_wall_params_validation(field, bad):
    with pytest.raises(ValueError, match=field):
        WorkspaceGuard(SphereRegion([0, 0, 0], 0.5), wall=WallParams(**{field: bad}))


def test_guard_bad_mode_and_region():
    with pytest.raises(ValueError, match="mode"):
        WorkspaceGuard(SphereRegion([0, 0, 0], 0.5), mode="wall")
    with pytest.raises(ValueError, match="Region"):
        WorkspaceGuard({"type": "sphere"})
    with pytest.raises(ValueError, match="goal position_m"):
        WorkspaceGuard(SphereRegion([0, 0, 0], 0.5)).filter_goal([np.nan, 0, 0])


# --- params ------------------------------------------------------------------------------------


def test_region_from_params_builds_each_type():
    s = region_from_params({"type": "sphere", "center": [0.3, 0, 0.5], "radius": 0.5})
    np.testing.assert_allclose(s.clamp([1.3, 0, 0.5]), [0.8, 0, 0.5])
    b = region_from_params({"type": "box", "min": [0, 0, 0], "max": [1, 1, 1]})
    assert b.contains([0.5, 0.5, 0.5]) and not b.contains([1.5, 0.5, 0.5])
    c = region_from_params({"type": "cylinder", "center": [0, 0, 0], "radius": 0.1, "height": 1, "axis": [1, 0, 0]})
    assert c.contains([0.45, 0, 0]) and not c.contains([0, 0, 0.45])
    cv = region_from_params({"type": "cylinder", "center": [0, 0, 0], "radius": 0.1, "height": 1})
    assert cv.contains([0, 0, 0.45])
    t = region_from_params({"type": "polytope", "A": TETRA_A, "b": TETRA_B})
    np.testing.assert_allclose(t.clamp([1, 1, 1]), [1 / 3] * 3)
    u = region_from_params(
        {
            "type": "union",
            "pieces": [
                {"type": "box", "min": [0, 0, 0], "max": [1, 0.2, 0.2]},
                {"type": "box", "min": [0.8, 0, 0], "max": [1, 1, 0.2]},
            ],
        }
    )
    assert len(u.waypoints([0.1, 0.1, 0.1], [0.9, 0.9, 0.1])) == 2


@pytest.mark.parametrize(
    "params, match",
    [
        ({"type": "sphere", "center": [0, 0, 0]}, "missing"),
        ({"type": "sphere", "center": [0, 0, 0], "raduis": 0.5}, "missing"),
        ({"type": "sphere", "center": [0, 0, 0], "radius": 0.5, "colour": "red"}, "unknown keys"),
        ({"type": "torus"}, "type must be one of"),
        ({"center": [0, 0, 0], "radius": 0.5}, "type must be one of"),
        ({"type": "sphere", "center": [0, 0, 0], "radius": 0}, "radius"),
        ({"type": "box", "min": [0, 0, 0], "max": [0, 1, 1]}, "box"),
        ({"type": "union", "pieces": []}, "at least one"),
        ({"type": "union", "pieces": {"type": "box"}}, "list"),
        ({"type": "union", "pieces": [{"type": "sphere", "center": [0, 0, 0], "radius": 1}, {"type": "box"}]}, "piece 1"),
        ([("type", "sphere")], "dict"),
    ],
)
def test_region_from_params_errors(params, match):
    with pytest.raises(ValueError, match=match):
        region_from_params(params)


def test_guard_from_params():
    g = guard_from_params(
        {"region": {"type": "sphere", "center": [0, 0, 0], "radius": 0.5}, "wall": {"stiffness_npm": 1000.0}}
    )
    assert g.mode == "enforce" and g.wall.stiffness_npm == 1000.0
    np.testing.assert_allclose(g.correct_wrench([0.51, 0, 0], [0, 0, 0], [0] * 6)[0], -10.0)
    g2 = guard_from_params({"region": {"type": "sphere", "center": [0, 0, 0], "radius": 0.5}, "mode": "goal_only"})
    assert g2.mode == "goal_only"
    for bad, match in [
        ({"region": {"type": "sphere", "center": [0, 0, 0], "radius": 0.5}, "wall": {"k": 1}}, "unknown keys"),
        ({"mode": "enforce"}, "missing 'region'"),
        ({"region": {"type": "sphere", "center": [0, 0, 0], "radius": 0.5}, "extra": 1}, "unknown keys"),
    ]:
        with pytest.raises(ValueError, match=match):
            guard_from_params(bad)
