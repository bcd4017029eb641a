"""Unit tests for the regions of panda_sim.features.workspace_regions: sphere, box, cylinder,
polytope and their union (hand-computed values + properties): clamping, segments inside,
waypoints around a union's corners, degenerate regions and bad points refused."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from panda_sim.features.workspace import WorkspaceGuard
from panda_sim.features.workspace_regions import (
    BoxRegion,
    CylinderRegion,
    PolytopeRegion,
    SphereRegion,
    UnionRegion,
)


PROPS = settings(max_examples=60, deadline=None)


points = st.tuples(*[st.floats(-2.0, 2.0)] * 3).map(np.array)


CUBE_A = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]


TETRA_A = [[-1, 0, 0], [0, -1, 0], [0, 0, -1], [1, 1, 1]]


TETRA_B = [0, 0, 0, 1]


def l_shape():
    """Concave L (thesis fig. 4.3): a bar along x and a bar along y meeting at x in [0.8, 1]."""
    return UnionRegion([BoxRegion([0, 0, 0], [1, 0.2, 0.2]), BoxRegion([0.8, 0, 0], [1, 1, 0.2])])


def u_shape():
    return UnionRegion(
        [
            BoxRegion([0, 0, 0], [0.2, 1, 0.2]),
            BoxRegion([0, 0, 0], [1, 0.2, 0.2]),
            BoxRegion([0.8, 0, 0], [1, 1, 0.2]),
        ]
    )


def mixed_union():
    return UnionRegion(
        [
            SphereRegion([0.0, 0.0, 0.5], 0.3),
            CylinderRegion([0.45, 0.0, 0.5], 0.1, 0.6, axis=[0, 0, 1]),
            PolytopeRegion(TETRA_A, TETRA_B),
        ]
    )


REGIONS = {
    "sphere": SphereRegion([0.3, 0.0, 0.5], 0.5),
    "box": BoxRegion([-0.2, -0.5, 0.1], [0.6, 0.4, 0.9]),
    "cylinder_tilted": CylinderRegion([0.1, 0.2, 0.3], 0.25, 0.8, axis=[1, 1, 0.5]),
    "polytope_tetra": PolytopeRegion(TETRA_A, TETRA_B),
    "polytope_rotated_cube": PolytopeRegion(
        np.array(CUBE_A, float) @ np.array([[0.8, -0.6, 0], [0.6, 0.8, 0], [0, 0, 1.0]]).T,
        [0.5, 0.3, 0.4, 0.4, 0.2, 0.6],
    ),
    "union_l": l_shape(),
    "union_u": u_shape(),
    "union_mixed": mixed_union(),
}


UNIONS = ["union_l", "union_u", "union_mixed"]


#: boxes enclosing each region, to make rejection sampling efficient
SAMPLING_BOXES = {
    "sphere": ([-0.2, -0.5, 0.0], [0.8, 0.5, 1.0]),
    "box": ([-0.2, -0.5, 0.1], [0.6, 0.4, 0.9]),
    "cylinder_tilted": ([-0.5, -0.4, -0.3], [0.7, 0.8, 0.9]),
    "polytope_tetra": ([0, 0, 0], [1, 1, 1]),
    "polytope_rotated_cube": ([-1, -1, -1], [1, 1, 1]),
    "union_l": ([0, 0, 0], [1, 1, 0.2]),
    "union_u": ([0, 0, 0], [1, 1, 0.2]),
    "union_mixed": ([-0.3, -0.3, 0.0], [1.0, 1.0, 1.0]),
}


def interior_samples(region, box, n=300, seed=0):
    """Points of the region by rejection sampling (independent of clamp)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        p = rng.uniform(box[0], box[1])
        if region.contains(p):
            out.append(p)
    return np.array(out)


SAMPLES = {name: interior_samples(r, SAMPLING_BOXES[name]) for name, r in REGIONS.items()}


def test_sphere_is_the_thesis_radial_projection():
    s = SphereRegion([0.3, 0.0, 0.5], 0.5)
    np.testing.assert_allclose(s.clamp([1.3, 0.0, 0.5]), [0.8, 0.0, 0.5])
    np.testing.assert_allclose(s.clamp([0.9, 0.8, 0.5]), [0.6, 0.4, 0.5])  # rho = 1 -> halve
    assert s.distance_to_boundary([0.3, 0.0, 0.5]) == pytest.approx(-0.5)
    assert s.distance_to_boundary([1.3, 0.0, 0.5]) == pytest.approx(0.5)
    assert SphereRegion([0, 0, 0]).radius_m == 0.5  # thesis default


def test_box_hand_values():
    b = BoxRegion([0, 0, 0], [1, 1, 1])
    np.testing.assert_allclose(b.clamp([2.0, 0.5, -1.0]), [1.0, 0.5, 0.0])
    assert b.distance_to_boundary([2.0, 2.0, 0.5]) == pytest.approx(math.sqrt(2))
    assert b.distance_to_boundary([0.5, 0.5, 0.9]) == pytest.approx(-0.1)


def test_vertical_cylinder_hand_values():
    c = CylinderRegion([0, 0, 0.5], radius_m=0.2, height_m=0.4)  # z in [0.3, 0.7]
    np.testing.assert_allclose(c.clamp([0.5, 0.0, 0.5]), [0.2, 0.0, 0.5])
    np.testing.assert_allclose(c.clamp([0.0, 0.0, 1.0]), [0.0, 0.0, 0.7])
    np.testing.assert_allclose(c.clamp([0.5, 0.0, 1.0]), [0.2, 0.0, 0.7])
    assert c.distance_to_boundary([0.5, 0.0, 1.0]) == pytest.approx(math.sqrt(0.18))
    assert c.distance_to_boundary([0.1, 0.0, 0.65]) == pytest.approx(-0.05)


def test_cylinder_along_x_axis():
    c = CylinderRegion([0, 0, 0], radius_m=0.1, height_m=1.0, axis=[2, 0, 0])
    np.testing.assert_allclose(c.clamp([0.7, 0.3, 0.0]), [0.5, 0.1, 0.0])
    assert c.contains([0.45, 0.0, 0.09]) and not c.contains([0.0, 0.0, 0.11])


@pytest.mark.parametrize(
    "p, expected",
    [
        ([1, 1, 1], [1 / 3, 1 / 3, 1 / 3]),  # onto the slanted face
        ([-1, -1, -1], [0, 0, 0]),  # onto the corner at the origin
        ([2, -1, -1], [1, 0, 0]),  # onto a vertex
        ([1, 1, -1], [0.5, 0.5, 0]),  # onto an edge
        ([0.1, 0.2, 0.3], [0.1, 0.2, 0.3]),  # inside: unchanged
    ],
)
def test_tetrahedron_projection_hand_values(p, expected):
    t = PolytopeRegion(TETRA_A, TETRA_B)
    np.testing.assert_allclose(t.clamp(p), expected, atol=1e-12)


def test_polytope_distance_inside_and_outside():
    t = PolytopeRegion(TETRA_A, TETRA_B)
    assert t.distance_to_boundary([0.1, 0.1, 0.1]) == pytest.approx(-0.1)
    assert t.distance_to_boundary([1, 1, 1]) == pytest.approx(math.sqrt(3) * 2 / 3)


@PROPS
@given(points)
def test_cube_polytope_matches_box_clip(p):
    cube = PolytopeRegion(CUBE_A, [1, 1, 1, 1, 1, 1])
    np.testing.assert_allclose(cube.clamp(p), np.clip(p, -1, 1), atol=1e-12)


def test_union_clamp_takes_the_nearest_piece():
    u = l_shape()
    np.testing.assert_allclose(u.clamp([0.4, 0.5, 0.1]), [0.4, 0.2, 0.1])  # bar A is 0.3 away, B 0.4
    np.testing.assert_allclose(u.clamp([0.9, 1.5, 0.1]), [0.9, 1.0, 0.1])
    assert not u.contains([0.5, 0.5, 0.1])  # the notch
    assert u.distance_to_boundary([0.4, 0.5, 0.1]) == pytest.approx(0.3)


@pytest.mark.parametrize("radius", [0.0, -0.1, float("nan"), float("inf"), "big"])
def test_sphere_bad_radius(radius):
    with pytest.raises(ValueError, match="radius"):
        SphereRegion([0, 0, 0], radius)


@pytest.mark.parametrize("center", [[0, np.nan, 0], [0, 0], [[0, 0, 0, 0]]])
def test_sphere_bad_center(center):
    with pytest.raises(ValueError, match="center"):
        SphereRegion(center, 0.5)


@pytest.mark.parametrize(
    "lo, hi", [([0, 0, 0], [1, -1, 1]), ([0, 0, 0], [1, 0, 1]), ([0, 0, np.nan], [1, 1, 1])]
)
def test_box_degenerate(lo, hi):
    with pytest.raises(ValueError, match="box"):
        BoxRegion(lo, hi)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(radius_m=0.0, height_m=1.0), "radius"),
        (dict(radius_m=0.1, height_m=-1.0), "height"),
        (dict(radius_m=0.1, height_m=1.0, axis=[0, 0, 0]), "axis"),
        (dict(radius_m=float("nan"), height_m=1.0), "radius"),
    ],
)
def test_cylinder_degenerate(kwargs, match):
    with pytest.raises(ValueError, match=match):
        CylinderRegion([0, 0, 0], **kwargs)


@pytest.mark.parametrize(
    "A, b, match",
    [
        (CUBE_A + [[1, 0, 0]], [1, 1, 1, 1, 1, 1, -2], "empty"),  # x <= 1 and x <= -2 and x >= -1
        ([[0, 0, 1], [0, 0, -1]], [1, 0], "unbounded"),  # slab
        (TETRA_A[:3], [0, 0, 0], "unbounded"),  # octant cone
        (CUBE_A[:4], [1, 1, 1, 1], "unbounded"),  # infinite prism
        (CUBE_A, [1, 1, 1, 1, 0, 0], "zero volume"),  # flat square at z = 0
        (CUBE_A[:5] + [[0, 0, 0]], [1, 1, 1, 1, 1, 1], "zero rows"),
        (CUBE_A, [1, 1, 1, 1, 1], "shape"),
        (CUBE_A, [1, 1, 1, 1, 1, np.nan], "finite"),
        ([[1, 0], [0, 1]], [1, 1], "shape"),
    ],
)
def test_polytope_degenerate(A, b, match):
    with pytest.raises(ValueError, match=match):
        PolytopeRegion(A, b)


def test_union_degenerate():
    with pytest.raises(ValueError, match="at least one"):
        UnionRegion([])
    with pytest.raises(ValueError, match="convex region"):
        UnionRegion([SphereRegion([0, 0, 0], 1.0), "box"])
    nested = UnionRegion([l_shape(), SphereRegion([0, 0, 0], 0.1)])
    assert len(nested.pieces) == 3


def test_bad_points_raise():
    s = SphereRegion([0, 0, 0], 1.0)
    for bad in ([np.nan, 0, 0], [0, 0], [0, np.inf, 0]):
        with pytest.raises(ValueError):
            s.clamp(bad)
        with pytest.raises(ValueError):
            s.contains(bad)
    with pytest.raises(ValueError, match="tol"):
        s.contains([0, 0, 0], tol=-1.0)


@pytest.mark.parametrize("region", [SphereRegion([0.3, 0.0, 0.5], 0.5),
                                    CylinderRegion([0.3, 0.0, 0.5], 0.3, 0.6),
                                    BoxRegion([0, 0, 0], [1, 1, 1])])
@pytest.mark.parametrize("huge", [1.000001e6, 1e200, -1e308, 1.7e308])
def test_non_physical_points_are_refused_not_clamped_to_the_centre(region, huge):
    # |(1e200, 0, 0)| overflows to inf: the sphere's v * (r / |v|) used to be the centre
    for p in ([huge, 0.0, 0.5], [0.3, huge, huge]):
        with pytest.raises(ValueError, match=r"beyond 1e\+06 m: not a physical position"):
            region.clamp(p)
        with pytest.raises(ValueError, match="not a physical position"):
            region.contains(p)
    guard = WorkspaceGuard(region)
    with pytest.raises(ValueError, match="not a physical position"):
        guard.filter_goal([huge, 0.0, 0.5])


def test_far_but_physical_points_are_clamped_along_the_ray():
    # 1000 km is still a (silly) position: the sphere projects it radially, as the thesis
    s = SphereRegion([0.3, 0.0, 0.5], 0.5)
    np.testing.assert_allclose(s.clamp([1e6, 0.0, 0.5]), [0.8, 0.0, 0.5], atol=1e-9)
    np.testing.assert_allclose(s.clamp([0.3, -1e6, 0.5]), [0.3, -0.5, 0.5], atol=1e-9)
    c = CylinderRegion([0.3, 0.0, 0.5], 0.3, 0.6)
    np.testing.assert_allclose(c.clamp([0.3, 1e6, 1e6]), [0.3, 0.3, 0.8], atol=1e-9)


@pytest.mark.parametrize("name", sorted(REGIONS))
@PROPS
@given(p=points)
def test_clamp_properties(name, p):
    region = REGIONS[name]
    q = region.clamp(p)
    assert region.contains(q)  # inside, no tolerance needed
    np.testing.assert_array_equal(region.clamp(q), q)  # idempotent
    if region.contains(p):
        np.testing.assert_array_equal(q, p)  # inside points are unchanged
        assert region.distance_to_boundary(p) <= 0.0
    else:
        assert region.distance_to_boundary(p) == pytest.approx(np.linalg.norm(p - q), abs=1e-9)
        assert region.distance_to_boundary(p) > 0.0
    # nearest legal point: no sampled legal point is closer
    d_samples = np.linalg.norm(SAMPLES[name] - p, axis=1)
    assert np.linalg.norm(p - q) <= d_samples.min() + 1e-9


@PROPS
@given(points)
def test_sphere_clamp_is_radial(p):
    s = REGIONS["sphere"]
    v, w = p - s.center_m, s.clamp(p) - s.center_m
    assert np.linalg.norm(np.cross(v, w)) <= 1e-12
    assert float(v @ w) >= 0.0


CONVEX = sorted(set(REGIONS) - set(UNIONS))


@pytest.mark.parametrize("name", CONVEX)
@PROPS
@given(a=points, b=points)
def test_convex_segment_inside_iff_both_ends_inside(name, a, b):
    region = REGIONS[name]
    expected = region.contains(a, tol=1e-9) and region.contains(b, tol=1e-9)
    assert region.segment_inside(a, b, tol=1e-9) == expected


@pytest.mark.parametrize("name", UNIONS)
@settings(max_examples=60, deadline=None)
@given(a=points, b=points, i=st.integers(0, 299), j=st.integers(0, 299), legal_ends=st.booleans())
def test_union_segment_inside_agrees_with_dense_sampling(name, a, b, i, j, legal_ends):
    region = REGIONS[name]
    if legal_ends:
        a, b = SAMPLES[name][i], SAMPLES[name][j]
    samples_out = [not region.contains(a + t * (b - a), tol=1e-6) for t in np.linspace(0.0, 1.0, 201)]
    if region.segment_inside(a, b, tol=1e-9):
        assert not any(samples_out)
    else:  # False must not be claimed for a segment whose ends and midpoint share one piece
        mid = 0.5 * (a + b)
        assert not any(p.contains(a, 1e-9) and p.contains(b, 1e-9) and p.contains(mid, 1e-9) for p in region.pieces)


def test_union_segment_inside_hand_cases():
    u = l_shape()
    assert not u.segment_inside([0.1, 0.1, 0.1], [0.9, 0.9, 0.1])  # cuts the notch
    assert u.segment_inside([0.1, 0.1, 0.1], [0.9, 0.1, 0.1])  # along bar A
    assert u.segment_inside([0.5, 0.1, 0.1], [0.9, 0.5, 0.1]) is False  # cuts the inner corner
    assert u.segment_inside([0.75, 0.05, 0.1], [0.95, 0.45, 0.1])  # through the corner square
    assert not u.segment_inside([0.7, 0.15, 0.1], [0.9, 0.35, 0.1])  # clips the notch near the corner
    assert u.segment_inside([0.1, 0.1, 0.1], [0.9, 0.1, 0.1], tol=1e-9)


def assert_path_legal(region, start, path, tol=1e-6):
    assert len(path) >= 1
    prev = start
    for wp in path:
        assert region.contains(wp, tol=tol)
        for t in np.linspace(0.0, 1.0, 101):
            assert region.contains(prev + t * (wp - prev), tol=tol), (prev, wp, t)
        prev = wp


def test_l_shape_corner_move_is_split():
    u = l_shape()
    a, b = np.array([0.1, 0.1, 0.1]), np.array([0.9, 0.9, 0.1])
    assert not u.segment_inside(a, b)
    path = u.waypoints(a, b)
    assert len(path) == 2
    np.testing.assert_array_equal(path[-1], b)
    assert_path_legal(u, a, path)
    # the waypoint is in the corner square, not on its border
    assert 0.8 < path[0][0] < 1.0 and 0.0 < path[0][1] < 0.2


def test_u_shape_needs_two_waypoints():
    u = u_shape()
    a, b = np.array([0.1, 0.9, 0.1]), np.array([0.9, 0.9, 0.1])
    path = u.waypoints(a, b)
    assert len(path) == 3
    assert_path_legal(u, a, path)


def test_straight_move_inside_is_not_split():
    u = l_shape()
    path = u.waypoints([0.1, 0.1, 0.1], [0.7, 0.1, 0.1])
    assert len(path) == 1
    np.testing.assert_allclose(path[0], [0.7, 0.1, 0.1])
    assert REGIONS["sphere"].waypoints([0.3, 0, 0.5], [0.7, 0, 0.5])[0].tolist() == [0.7, 0, 0.5]


def test_waypoints_bad_input():
    u = l_shape()
    with pytest.raises(ValueError, match="start_m"):
        u.waypoints([0.5, 0.5, 0.1], [0.1, 0.1, 0.1])
    with pytest.raises(ValueError, match="end_m"):
        u.waypoints([0.1, 0.1, 0.1], [0.5, 0.5, 0.1])
    with pytest.raises(ValueError, match=r"start_m must be 3 finite numbers, got \[0.1, nan, 0.1\]"):
        u.waypoints([0.1, np.nan, 0.1], [0.1, 0.1, 0.1])
    apart = UnionRegion([BoxRegion([0, 0, 0], [0.1, 0.1, 0.1]), BoxRegion([1, 1, 1], [1.1, 1.1, 1.1])])
    with pytest.raises(ValueError, match="no legal path"):
        apart.waypoints([0.05, 0.05, 0.05], [1.05, 1.05, 1.05])


@pytest.mark.parametrize("name", UNIONS)
@PROPS
@given(i=st.integers(0, 299), j=st.integers(0, 299), raw_a=points, raw_b=points, on_border=st.booleans())
def test_union_waypoints_stay_inside(name, i, j, raw_a, raw_b, on_border):
    region = REGIONS[name]
    if on_border:  # legal goals on the border: the thesis's clamped goals
        a, b = region.clamp(raw_a), region.clamp(raw_b)
    else:
        a, b = SAMPLES[name][i], SAMPLES[name][j]
    path = region.waypoints(a, b)
    np.testing.assert_array_equal(path[-1], b)
    assert_path_legal(region, a, path)
