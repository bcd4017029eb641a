"""Unit tests of panda_sim.features.paths: the thesis's Cartesian paths (section 4.2, appendix A.3)."""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings, strategies as st

from panda_sim.model.cubic import CubicSegment, rest_to_rest, PiecewiseCubic
from panda_sim.features.path_feasibility import check_path_feasibility
from panda_sim.features.paths import (
    ConcatenatedPath,
    CubicAxesPath,
    CubicCircleParams,
    HelicoidalSweepParams,
    LinearRoundTripParams,
    Plane,
    SinusoidalSweepParams,
    TrueCircleParams,
    TrueCirclePath,
    path_from_params,
    repeated,
    time_scaled,
)

#: hypothesis 6.88 with a reused example database can trip data_too_large on plain
#: bounded floats (shrink-phase overruns counted); the examples here are tiny.
QUIRK = [HealthCheck.data_too_large]

X0_M, Y0_M = 0.31091106, 0.00948111  # the thesis's goal x and start y (appendix A.3)
R_M = 0.15


def thesis_z(t):
    """Appendix A.3 lines 100-104, one 10 s period (absolute time as printed)."""
    t = np.asarray(t, dtype=float)
    return np.where(t < 5, 0.55 + 0.036 * t ** 2 - 0.0048 * t ** 3,
                    -0.65 + 0.72 * t - 0.108 * t ** 2 + 0.0048 * t ** 3)


def finite_difference(f, t, eps=1e-5):
    return (f(t + eps) - f(t - eps)) / (2 * eps)


def all_default_paths():
    return [
        LinearRoundTripParams().build(),
        SinusoidalSweepParams().build(),
        SinusoidalSweepParams(horizontal_law="stepwise").build(),
        CubicCircleParams(laps=2).build(),
        HelicoidalSweepParams().build(),
        TrueCircleParams(laps=3).build(),
        time_scaled(CubicCircleParams().build(), 0.5),
    ]


# --------------------------------------------------------------------- linear round trip

def test_linear_round_trip_is_the_thesis_sinusoidal_thread():
    path = LinearRoundTripParams(repeats=2).build()
    assert path.duration_s == pytest.approx(20.0)
    t = np.linspace(0.0, 10.0, 101)
    p = path.position(t)
    np.testing.assert_allclose(p[:, 2], thesis_z(t), atol=1e-12)
    np.testing.assert_allclose(p[:, 0], X0_M)
    np.testing.assert_allclose(p[:, 1], Y0_M)
    # the second round trip repeats the first (the thesis resets t to 0 after 10 s)
    np.testing.assert_allclose(path.position(t + 10.0), p, atol=1e-12)
    # hand values: top at 5 s, peak speed 1.5 * 0.3 / 5 = 0.09 m/s at 2.5 s
    np.testing.assert_allclose(path.position(5.0), [X0_M, Y0_M, 0.85])
    np.testing.assert_allclose(path.velocity(2.5), [0.0, 0.0, 0.09])
    np.testing.assert_allclose(path.acceleration(0.0), [0.0, 0.0, 0.072])


def test_linear_round_trip_in_3d():
    path = LinearRoundTripParams(start_m=(0.0, 0.0, 0.0), end_m=(0.3, 0.4, 0.0),
                                 leg_duration_s=2.0).build()
    np.testing.assert_allclose(path.position(2.0), [0.3, 0.4, 0.0], atol=1e-12)
    np.testing.assert_allclose(path.position(4.0), [0.0, 0.0, 0.0], atol=1e-12)
    # 0.5 m in 2 s: peak 0.375 m/s along (0.6, 0.8)
    np.testing.assert_allclose(path.velocity(1.0), [0.225, 0.3, 0.0])


def test_repeated_equals_repeats():
    once = LinearRoundTripParams().build()
    t = np.linspace(0.0, 30.0, 301)
    np.testing.assert_allclose(repeated(once, 3).position(t),
                               LinearRoundTripParams(repeats=3).build().position(t), atol=1e-12)


# --------------------------------------------------------------------- the cubic circle

def test_cubic_circle_reproduces_appendix_a3_laws():
    path = CubicCircleParams(laps=2).build()
    t = np.linspace(0.0, 20.0, 2001)
    p = path.position(t)
    np.testing.assert_allclose(p[:, 0], X0_M)
    np.testing.assert_allclose(p[:, 2], thesis_z(t % 10.0 + 10.0 * (t == 20.0)), atol=1e-9)
    y = p[:, 1]
    m2 = (t >= 2.5) & (t < 7.5)
    np.testing.assert_allclose(y[m2], 0.15948111 - 0.27 * t[m2] + 0.072 * t[m2] ** 2
                               - 0.0048 * t[m2] ** 3, atol=1e-9)
    m4 = (t >= 7.5) & (t < 10.0)
    np.testing.assert_allclose(y[m4], -3.89051889 + 1.35 * t[m4] - 0.144 * t[m4] ** 2
                               + 0.0048 * t[m4] ** 3, atol=1e-9)
    # second lap, section 5 = the first_spin law with t restarted at 10 s (line 136)
    m5 = (t >= 10.0) & (t < 12.5)
    tau = t[m5] - 10.0
    np.testing.assert_allclose(y[m5], 0.00948111 - 0.09 * tau + 0.0048 * tau ** 3, atol=1e-9)
    # corrected first quarter: the mirror of line 134, y0 - 0.072 t^2 + 0.0192 t^3
    m1 = t < 2.5
    np.testing.assert_allclose(y[m1], Y0_M - 0.072 * t[m1] ** 2 + 0.0192 * t[m1] ** 3,
                               atol=1e-12)


def test_cubic_circle_visits_bottom_left_top_right_clockwise():
    path = CubicCircleParams().build()
    p = path.position(np.array([0.0, 2.5, 5.0, 7.5, 10.0]))
    expected = [[X0_M, Y0_M, 0.55], [X0_M, Y0_M - R_M, 0.70], [X0_M, Y0_M, 0.85],
                [X0_M, Y0_M + R_M, 0.70], [X0_M, Y0_M, 0.55]]
    np.testing.assert_allclose(p, expected, atol=1e-12)
    ccw = CubicCircleParams(clockwise=False).build()
    np.testing.assert_allclose(ccw.position(2.5), [X0_M, Y0_M + R_M, 0.70], atol=1e-12)
    np.testing.assert_allclose(path.velocity([0.0, 10.0]), np.zeros((2, 3)), atol=1e-12)


def test_fact_1_cubic_pieces_stay_within_4_2_mm_inside_the_true_circle():
    """On a full lap the trace is never outside r = 0.15 m and at most 4.16 mm inside.

    By hand: the deepest point is half way between an extreme and the top, where each axis
    is at s(1/4) resp. s(3/4) of its rest-to-rest cubic, s(x) = 3x^2 - 2x^3: both coordinates
    are 0.6875 r from the centre, so the radius is 0.6875 sqrt(2) r = 0.97227 r.
    """
    params = CubicCircleParams(laps=3)
    path = params.build()
    t = np.linspace(10.0, 20.0, 40001)  # the middle lap: a closed curve
    radius = np.linalg.norm(path.position(t) - np.asarray(params.center_m), axis=-1)
    deviation = radius - R_M
    assert np.max(deviation) <= 1e-12
    assert np.min(deviation) == pytest.approx(-R_M * (1.0 - 0.6875 * math.sqrt(2.0)), abs=1e-8)
    assert -0.0042 < np.min(deviation) < -0.0041
    # the closed lap ends where and as it started
    np.testing.assert_allclose(path.position(20.0), path.position(10.0), atol=1e-12)
    np.testing.assert_allclose(path.velocity(20.0), path.velocity(10.0), atol=1e-12)
    # the quarters from and to rest are never outside either (they cut in more)
    t_all = np.linspace(0.0, 30.0, 30001)
    r_all = np.linalg.norm(path.position(t_all) - np.asarray(params.center_m), axis=-1)
    assert np.max(r_all) - R_M <= 1e-12
    assert np.min(r_all[t_all < 2.5]) < np.min(radius)


def test_fact_2_thesis_first_lap_bug_jumps_30_cm_at_2_5_s():
    literal = CubicCircleParams(laps=2, thesis_first_lap_bug=True).build()
    (jump,) = literal.joint_jumps  # one jump only: later laps use the first_spin law
    assert jump.time_s == pytest.approx(2.5)
    np.testing.assert_allclose(jump.position_jump_m, [0.0, -0.30, 0.0], atol=1e-9)
    np.testing.assert_allclose(jump.velocity_jump_mps, [0.0, 0.0, 0.0], atol=1e-9)
    before, after = literal.position(np.array([2.5 - 1e-9, 2.5]))
    assert np.linalg.norm(after - before) == pytest.approx(0.30, abs=1e-6)
    # the first quarter is the printed line 134 law
    t = np.linspace(0.0, 2.49, 50)
    np.testing.assert_allclose(literal.position(t)[:, 1],
                               9.48111000e-03 + 0.072 * t ** 2 - 0.0192 * t ** 3, atol=1e-12)
    # the default is the corrected, continuous path, identical after the first quarter
    corrected = CubicCircleParams(laps=2).build()
    assert corrected.joint_jumps == ()
    before, after = corrected.position(np.array([2.5 - 1e-9, 2.5]))
    assert np.linalg.norm(after - before) < 1e-9
    t = np.linspace(2.5, 20.0, 500)
    np.testing.assert_allclose(literal.position(t), corrected.position(t), atol=1e-12)


def test_cubic_circle_in_any_plane():
    n = np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0)
    u = np.array([1.0, -1.0, 0.0]) / math.sqrt(2.0)
    v = np.cross(n, u)
    params = CubicCircleParams(center_m=(0.4, 0.1, 0.5), axis_u=u, axis_v=v, radius_m=0.1,
                               lap_duration_s=4.0)
    path = params.build()
    p = path.position(np.linspace(0.0, 4.0, 401))
    d = p - np.array([0.4, 0.1, 0.5])
    np.testing.assert_allclose(d @ n, 0.0, atol=1e-12)
    assert np.max(np.linalg.norm(d, axis=-1)) <= 0.1 + 1e-12
    np.testing.assert_allclose(path.position(1.0), np.array([0.4, 0.1, 0.5]) - 0.1 * u,
                               atol=1e-12)
    np.testing.assert_allclose(path.position(2.0), np.array([0.4, 0.1, 0.5]) + 0.1 * v,
                               atol=1e-12)


def test_cubic_circle_peak_speeds():
    """About 0.48 m/s on a full 2 s lap (5x the 10 s lap's 0.0955), 0.57 m/s in quarter 1."""
    laps = CubicCircleParams(laps=3, lap_duration_s=2.0).build()
    t = np.linspace(2.0, 4.0, 20001)
    steady = np.max(np.linalg.norm(laps.velocity(t), axis=-1))
    assert steady == pytest.approx(0.477, abs=0.002)
    assert CubicCircleParams(lap_duration_s=2.0).build().peak_speed_mps() == pytest.approx(
        0.574, abs=0.002)
    slow = CubicCircleParams(laps=3).build()
    assert np.max(np.linalg.norm(slow.velocity(5 * t), axis=-1)) == pytest.approx(steady / 5)


# --------------------------------------------------------------------- sweeps

def test_sinusoidal_sweep_steady():
    params = SinusoidalSweepParams(legs=4, step_m=0.05)
    path = params.build()
    assert path.duration_s == pytest.approx(20.0)
    plane = Plane(params.origin_m, params.axis_u, params.axis_v)
    uv = plane.to_plane_coordinates(path.position(np.array([0.0, 5.0, 10.0, 15.0, 20.0])))
    np.testing.assert_allclose(uv, [[0.0, 0.0], [0.05, 0.3], [0.1, 0.0], [0.15, 0.3],
                                    [0.2, 0.0]], atol=1e-12)
    # inner legs advance at the constant 0.05 / 5 = 0.01 m/s (along +y)
    t = np.linspace(5.0, 15.0, 11)
    np.testing.assert_allclose(path.velocity(t)[:, 1], 0.01, atol=1e-12)
    # the vertical law is the thesis's z
    np.testing.assert_allclose(path.position(t)[:, 2], thesis_z(t % 10.0), atol=1e-12)
    np.testing.assert_allclose(path.velocity([0.0, 20.0]), np.zeros((2, 3)), atol=1e-12)


def test_sinusoidal_sweep_stepwise_is_a_zigzag_of_straight_strokes():
    params = SinusoidalSweepParams(legs=2, step_m=0.1, horizontal_law="stepwise")
    path = params.build()
    t = np.linspace(0.0, 5.0, 51)
    d = path.position(t) - np.asarray(params.origin_m)
    # on the first leg every point lies on the stroke from (0, 0) to (0.1, 0.3)
    np.testing.assert_allclose(d[:, 1] * 0.3, d[:, 2] * 0.1, atol=1e-12)
    np.testing.assert_allclose(path.velocity(5.0), [0.0, 0.0, 0.0], atol=1e-12)


def test_helicoidal_sweep_shifts_by_the_pitch_each_lap():
    params = HelicoidalSweepParams(laps=3, pitch_m=0.04)
    path = params.build()
    c = np.asarray(params.center_m)
    T = params.lap_duration_s
    for k in range(3):
        centre = c + np.array([0.0, k * 0.04, 0.0])
        # the first three quarters of lap k are on the circle centred k pitches along u
        np.testing.assert_allclose(path.position(k * T + 2.5), centre + [0.0, -R_M, 0.0],
                                   atol=1e-12)
        np.testing.assert_allclose(path.position(k * T + 5.0), centre + [0.0, 0.0, R_M],
                                   atol=1e-12)
        np.testing.assert_allclose(path.position(k * T + 7.5), centre + [0.0, R_M, 0.0],
                                   atol=1e-12)
        # and the lap ends on the next lap's bottom point
        np.testing.assert_allclose(path.position((k + 1) * T),
                                   c + [0.0, (k + 1) * 0.04, -R_M], atol=1e-12)
    assert path.joint_jumps == ()
    t = np.linspace(0.01, 29.99, 997)
    np.testing.assert_allclose(path.velocity(t), finite_difference(path.position, t), atol=1e-8)


def test_helicoidal_sweep_without_pitch_is_the_cubic_circle():
    t = np.linspace(0.0, 30.0, 301)
    np.testing.assert_allclose(HelicoidalSweepParams(pitch_m=0.0, laps=3).build().position(t),
                               CubicCircleParams(laps=3).build().position(t), atol=1e-12)


# --------------------------------------------------------------------- true circle

def test_true_circle_has_constant_radius_and_cubic_angle():
    params = TrueCircleParams(laps=3, lap_duration_s=4.0)
    path = params.build()
    t = np.linspace(0.0, 12.0, 1201)
    r = np.linalg.norm(path.position(t) - np.asarray(params.center_m), axis=-1)
    np.testing.assert_allclose(r, R_M, atol=1e-12)
    np.testing.assert_allclose(path.position(0.0), [X0_M, Y0_M, 0.55], atol=1e-12)
    # the middle lap runs at the mean speed 2 pi r / T with only centripetal acceleration
    mid = np.linspace(4.0, 8.0, 41)[:-1]  # at 8 s the last lap's deceleration begins
    speed = 2 * math.pi * R_M / 4.0
    np.testing.assert_allclose(np.linalg.norm(path.velocity(mid), axis=-1), speed, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(path.acceleration(mid), axis=-1),
                               speed ** 2 / R_M, atol=1e-12)
    # clockwise: from the bottom towards -y first
    assert path.velocity(0.5)[1] < 0.0
    one = TrueCircleParams(lap_duration_s=4.0).build()
    assert one.peak_speed_mps() == pytest.approx(1.5 * speed, rel=1e-6)


def test_a_discontinuous_true_circle_lists_its_jump_and_is_refused():
    """An angle law built with require_continuity=False (as the thesis's first-lap bug is):
    the jump of the angle becomes a jump of the point, and the feasibility check refuses it
    like any other discontinuous path (it used to be dropped)."""
    angle = PiecewiseCubic([CubicSegment(0.0, 2.0, 0.0, math.pi / 2),
                            CubicSegment(2.0, 4.0, math.pi, 2 * math.pi)],
                           require_continuity=False)  # jumps by pi/2 rad at 2 s
    plane = Plane((0.3, 0.0, 0.6), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    path = TrueCirclePath(plane, 0.1, angle)
    (jump,) = path.joint_jumps
    assert jump.time_s == 2.0
    # from (u, v) = (0, r) at pi/2 to (-r, 0) at pi: the position jumps by (0, -r, -r)
    np.testing.assert_allclose(jump.position_jump_m, [0.0, -0.1, -0.1], atol=1e-12)
    np.testing.assert_allclose(jump.velocity_jump_mps, [0.0, 0.0, 0.0], atol=1e-12)
    assert "jumps by 0.141421 m" in jump.describe()
    result = check_path_feasibility(path)
    assert not result.ok and result.slow_down_factor == math.inf
    assert "discontinuous" in result.reasons[0]
    assert len(time_scaled(path, 2.0).joint_jumps) == 1
    # a rate jump alone (position continuous) is a velocity jump along the tangent
    rate = PiecewiseCubic([CubicSegment(0.0, 1.0, 0.0, 1.0, 0.0, 1.0),
                           CubicSegment(1.0, 2.0, 1.0, 2.0, 3.0, 0.0)], require_continuity=False)
    (jump,) = TrueCirclePath(plane, 0.1, rate).joint_jumps
    np.testing.assert_allclose(jump.position_jump_m, 0.0, atol=1e-12)
    assert np.linalg.norm(jump.velocity_jump_mps) == pytest.approx(0.1 * 2.0)


# --------------------------------------------------------------------- generic properties

@pytest.mark.parametrize("path", all_default_paths(), ids=lambda p: type(p).__name__)
def test_derivatives_match_finite_differences(path):
    t = np.linspace(0.013, path.duration_s - 0.013, 613)
    # away from the breakpoints, where the acceleration may jump
    t = t[np.min(np.abs(t[:, None] - np.asarray(path.breakpoints_s)[None, :]), axis=1) > 1e-3]
    np.testing.assert_allclose(path.velocity(t), finite_difference(path.position, t), atol=1e-8)
    np.testing.assert_allclose(path.acceleration(t), finite_difference(path.velocity, t),
                               atol=1e-6)


@pytest.mark.parametrize("path", all_default_paths(), ids=lambda p: type(p).__name__)
def test_continuous_at_every_breakpoint_and_at_rest_at_the_ends(path):
    assert path.joint_jumps == ()
    eps = 1e-9
    for b in path.breakpoints_s:
        left, right = path.position(np.array([b - eps, b + eps]))
        assert np.linalg.norm(right - left) < 1e-8
        vl, vr = path.velocity(np.array([b - eps, b + eps]))
        if 0.0 < b < path.duration_s:
            assert np.linalg.norm(vr - vl) < 1e-7
    np.testing.assert_allclose(path.velocity(np.array([0.0, path.duration_s])), 0.0, atol=1e-12)


def test_evaluation_shapes():
    path = CubicCircleParams().build()
    assert path.position(1.0).shape == (3,)
    assert path.velocity(np.zeros((4, 5))).shape == (4, 5, 3)
    assert TrueCircleParams().build().acceleration(np.zeros(7)).shape == (7, 3)


def test_time_scaled():
    path = CubicCircleParams().build()
    slow = time_scaled(path, 2.0)
    assert slow.duration_s == pytest.approx(20.0)
    t = np.linspace(0.0, 10.0, 57)
    np.testing.assert_allclose(slow.position(2 * t), path.position(t), atol=1e-12)
    np.testing.assert_allclose(slow.velocity(2 * t), path.velocity(t) / 2, atol=1e-12)
    np.testing.assert_allclose(slow.acceleration(2 * t), path.acceleration(t) / 4, atol=1e-12)
    with pytest.raises(ValueError, match="factor must be a finite number > 0"):
        time_scaled(path, 0.0)
    with pytest.raises(ValueError, match="finite"):
        time_scaled(path, float("nan"))


def test_concatenation_must_join_up():
    a = LinearRoundTripParams().build()
    up_only = CubicAxesPath((X0_M, Y0_M, 0.55), [(0.0, 0.0, 1.0)],
                            [PiecewiseCubic([rest_to_rest(0.0, 5.0, 0.0, 0.3)])])
    with pytest.raises(ValueError, match=r"path 2 does not continue path 1.*jumps by 0\.3 m"):
        ConcatenatedPath([a, up_only, up_only])
    joined = ConcatenatedPath([a, up_only])
    np.testing.assert_allclose(joined.position(15.0), [X0_M, Y0_M, 0.85], atol=1e-12)
    with pytest.raises(ValueError, match="end where and as it starts|does not continue"):
        repeated(up_only, 2)


@settings(max_examples=20, deadline=None, suppress_health_check=QUIRK)
@given(radius=st.floats(min_value=0.01, max_value=0.5),
       lap=st.floats(min_value=0.5, max_value=20.0),
       laps=st.integers(min_value=1, max_value=3),
       clockwise=st.booleans())
def test_random_cubic_circles_are_continuous_and_never_outside(radius, lap, laps, clockwise):
    params = CubicCircleParams(radius_m=radius, lap_duration_s=lap, laps=laps,
                               clockwise=clockwise)
    path = params.build()
    for b in path.breakpoints_s[1:-1]:
        eps = 1e-9 * lap
        left, right = path.position(np.array([b - eps, b + eps]))
        vl, vr = path.velocity(np.array([b - eps, b + eps]))
        assert np.linalg.norm(right - left) < 1e-8 * (1 + radius)
        assert np.linalg.norm(vr - vl) < 1e-6 * radius / lap + 1e-12
    t = np.linspace(0.0, path.duration_s, 2001)
    r = np.linalg.norm(path.position(t) - np.asarray(params.center_m), axis=-1)
    assert np.max(r) <= radius * (1 + 1e-9)
    assert np.min(r[(t >= lap / 4) & (t <= path.duration_s - lap / 4)]) >= radius * 0.972


# --------------------------------------------------------------------- properties per path type

#: In-plane axis pairs (orthonormal): the thesis's y-z plane, the x-y plane, a tilted one.
PLANES = [((0.0, 1.0, 0.0), (0.0, 0.0, 1.0)), ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
          ((0.0, math.sqrt(0.5), math.sqrt(0.5)), (1.0, 0.0, 0.0))]
coordinate = st.floats(min_value=-0.6, max_value=0.6)
point = st.tuples(coordinate, coordinate, st.floats(min_value=0.1, max_value=0.9))
planes = st.sampled_from(PLANES)
PATH_PROPS = settings(max_examples=15, deadline=None, suppress_health_check=QUIRK)


def assert_continuous(path):
    """Position and velocity join up at every interior breakpoint (no listed jumps): the
    two sides ``eps`` away differ by no more than the motion over ``2 eps`` at the peak
    speed (acceleration), plus rounding."""
    assert path.joint_jumps == ()
    eps = 1e-9 * path.duration_s
    speed, accel = path.peak_speed_mps(), path.peak_acceleration_mps2()
    for b in path.breakpoints_s[1:-1]:
        left, right = path.position(np.array([b - eps, b + eps]))
        vl, vr = path.velocity(np.array([b - eps, b + eps]))
        assert np.linalg.norm(right - left) <= 2.0 * eps * speed * 1.01 + 1e-12
        assert np.linalg.norm(vr - vl) <= 2.0 * eps * accel * 1.01 + 1e-9 * (1.0 + speed)


def assert_at_rest_at_the_ends(path):
    np.testing.assert_allclose(path.velocity(np.array([0.0, path.duration_s])), 0.0,
                               atol=1e-12)
    # and held, at rest, outside [0, T]
    np.testing.assert_allclose(path.position(-1.0), path.position(0.0), atol=1e-15)
    np.testing.assert_allclose(path.position(path.duration_s + 1.0),
                               path.position(path.duration_s), atol=1e-15)
    np.testing.assert_allclose(path.velocity(np.array([-1.0, path.duration_s + 1.0])), 0.0)


@PATH_PROPS
@given(start=point, end=point, leg=st.floats(min_value=0.05, max_value=10.0),
       repeats=st.integers(min_value=1, max_value=3))
def test_linear_round_trip_properties(start, end, leg, repeats):
    start, end = np.array(start), np.array(end)
    length = np.linalg.norm(end - start)
    assume(length > 1e-3)
    path = LinearRoundTripParams(start_m=start, end_m=end, leg_duration_s=leg,
                                 repeats=repeats).build()
    assert path.duration_s == pytest.approx(2 * repeats * leg)
    knots = leg * np.arange(2 * repeats + 1)
    expected = np.where((np.arange(2 * repeats + 1) % 2 == 1)[:, None], end, start)
    np.testing.assert_allclose(path.position(knots), expected, atol=1e-12)
    # rest to rest on every leg, peak speed 1.5 L / T at mid-leg
    np.testing.assert_allclose(path.velocity(knots), 0.0, atol=1e-12)
    assert np.linalg.norm(path.velocity(leg / 2)) == pytest.approx(1.5 * length / leg)
    # never leaves the segment between the two ends
    t = np.linspace(0.0, path.duration_s, 401)
    along = (path.position(t) - start) @ ((end - start) / length)
    off = np.linalg.norm(path.position(t) - start - np.outer(along, (end - start) / length),
                         axis=1)
    assert np.all(off < 1e-12) and along.min() >= -1e-12 and along.max() <= length + 1e-12
    assert_continuous(path)
    assert_at_rest_at_the_ends(path)


@PATH_PROPS
@given(origin=point, axes=planes, amplitude=st.floats(min_value=-0.4, max_value=0.4),
       leg=st.floats(min_value=0.05, max_value=10.0), step=st.floats(-0.1, 0.1),
       legs=st.integers(min_value=1, max_value=5), law=st.sampled_from(["steady", "stepwise"]))
def test_sinusoidal_sweep_properties(origin, axes, amplitude, leg, step, legs, law):
    assume(abs(amplitude) > 1e-3)
    params = SinusoidalSweepParams(origin_m=origin, axis_u=axes[0], axis_v=axes[1],
                                   amplitude_m=amplitude, leg_duration_s=leg, step_m=step,
                                   legs=legs, horizontal_law=law)
    path = params.build()
    plane = Plane(origin, *axes)
    knots = leg * np.arange(legs + 1)
    uv = plane.to_plane_coordinates(path.position(knots))
    k = np.arange(legs + 1)
    np.testing.assert_allclose(uv[:, 0], step * k, atol=1e-12)
    np.testing.assert_allclose(uv[:, 1], np.where(k % 2 == 1, amplitude, 0.0), atol=1e-12)
    # the oscillation turns at rest at every knot; sideways it moves at step / leg between
    # the first and the last knot (steady) or stops there too (stepwise)
    duv = path.velocity(knots) @ np.array(axes).T
    np.testing.assert_allclose(duv[:, 1], 0.0, atol=1e-12)
    inner = step / leg if law == "steady" else 0.0
    np.testing.assert_allclose(duv[1:-1, 0], inner, atol=1e-12)
    # it stays in its plane
    t = np.linspace(0.0, path.duration_s, 301)
    normal = np.cross(*axes)
    np.testing.assert_allclose((path.position(t) - np.array(origin)) @ normal, 0.0, atol=1e-12)
    assert_continuous(path)
    assert_at_rest_at_the_ends(path)


@PATH_PROPS
@given(centre=point, axes=planes, radius=st.floats(min_value=0.01, max_value=0.3),
       lap=st.floats(min_value=0.1, max_value=20.0), laps=st.integers(min_value=1, max_value=3),
       clockwise=st.booleans(), pitch=st.floats(-0.1, 0.1))
def test_helicoidal_sweep_properties(centre, axes, radius, lap, laps, clockwise, pitch):
    params = HelicoidalSweepParams(center_m=centre, axis_u=axes[0], axis_v=axes[1],
                                   radius_m=radius, lap_duration_s=lap, laps=laps,
                                   clockwise=clockwise, pitch_m=pitch)
    path = params.build()
    assert path.duration_s == pytest.approx(laps * lap)
    plane = Plane(centre, *axes)
    side = -1.0 if clockwise else 1.0
    for k in range(laps):
        # lap k: the bottom, the first side, the top and the other side of the circle
        # centred k pitches along u, then the next lap's bottom
        uv = plane.to_plane_coordinates(path.position(k * lap + lap * np.arange(5) / 4.0))
        expected = [[k * pitch, -radius], [k * pitch + side * radius, 0.0],
                    [k * pitch, radius], [k * pitch - side * radius, 0.0],
                    [(k + 1) * pitch, -radius]]
        np.testing.assert_allclose(uv, expected, atol=1e-12)
    assert_continuous(path)
    assert_at_rest_at_the_ends(path)


@PATH_PROPS
@given(centre=point, axes=planes, radius=st.floats(min_value=0.01, max_value=0.3),
       lap=st.floats(min_value=0.1, max_value=20.0), laps=st.integers(min_value=1, max_value=4),
       clockwise=st.booleans(), start=st.floats(-math.pi, math.pi))
def test_true_circle_properties(centre, axes, radius, lap, laps, clockwise, start):
    params = TrueCircleParams(center_m=centre, axis_u=axes[0], axis_v=axes[1], radius_m=radius,
                              lap_duration_s=lap, laps=laps, clockwise=clockwise,
                              start_angle_rad=start)
    path = params.build()
    u, v = np.array(axes)
    start_point = np.array(centre) + radius * (math.cos(start) * u + math.sin(start) * v)
    knots = lap * np.arange(laps + 1)
    # every lap starts and ends on the start point; the angle rate at the inner joints is
    # the mean rate, so the speed there is 2 pi r / T
    np.testing.assert_allclose(path.position(knots), np.tile(start_point, (laps + 1, 1)),
                               atol=1e-12)
    speed = np.linalg.norm(path.velocity(knots), axis=-1)
    np.testing.assert_allclose(speed[1:-1], 2 * math.pi * radius / lap, rtol=1e-12)
    t = np.linspace(0.0, path.duration_s, 401)
    np.testing.assert_allclose(np.linalg.norm(path.position(t) - np.array(centre), axis=-1),
                               radius, rtol=1e-12)
    # the sense of rotation: clockwise turns against u x v
    sense = np.cross(path.position(t) - np.array(centre), path.velocity(t)) @ np.cross(u, v)
    tol = 1e-12 * radius * path.peak_speed_mps()
    assert np.all(sense <= tol) if clockwise else np.all(sense >= -tol)
    assert_continuous(path)
    assert_at_rest_at_the_ends(path)


# --------------------------------------------------------------------- parameters

def test_path_from_params_defaults_are_the_thesis():
    t = np.linspace(0.0, 10.0, 101)
    np.testing.assert_allclose(path_from_params({"type": "cubic_circle"}).position(t),
                               CubicCircleParams().build().position(t))
    np.testing.assert_allclose(path_from_params({"type": "linear_round_trip"}).position(t)[:, 2],
                               thesis_z(t), atol=1e-12)


def test_path_from_params_fields_and_time_scale():
    path = path_from_params({"type": "true_circle", "center_m": [0.3, 0.0, 0.5],
                             "radius_m": 0.1, "lap_duration_s": 4, "laps": 2,
                             "clockwise": False, "time_scale": 2.0})
    assert path.duration_s == pytest.approx(16.0)
    np.testing.assert_allclose(path.position(0.0), [0.3, 0.0, 0.4], atol=1e-12)
    assert path_from_params({"type": "helicoidal_sweep", "pitch_m": 0.02}).duration_s == 30.0
    sweep = path_from_params({"type": "sinusoidal_sweep", "legs": 3,
                              "horizontal_law": "stepwise"})
    assert sweep.duration_s == pytest.approx(15.0)
    bug = path_from_params({"type": "cubic_circle", "thesis_first_lap_bug": True})
    assert len(bug.joint_jumps) == 1


@pytest.mark.parametrize("params, match", [
    ({"type": "cubic_circle", "radius_m": 0.0}, "radius_m must be a finite number > 0, got 0.0"),
    ({"type": "cubic_circle", "radius_m": float("nan")}, "radius_m must be a finite"),
    ({"type": "cubic_circle", "radius_m": "big"}, "radius_m must be a finite number > 0, got 'big'"),
    ({"type": "cubic_circle", "lap_duration_s": 0}, "lap_duration_s must be a finite number > 0"),
    ({"type": "cubic_circle", "lap_duration_s": -10.0}, "lap_duration_s must be a finite number > 0"),
    ({"type": "cubic_circle", "laps": 0}, "laps must be a whole number"),
    ({"type": "cubic_circle", "laps": 1.5}, "laps must be a whole number"),
    ({"type": "cubic_circle", "clockwise": "yes"}, "clockwise must be true or false"),
    ({"type": "cubic_circle", "center_m": [0.3, 0.0]}, r"center_m must be 3 finite numbers, got \[0.3, 0.0\]"),
    ({"type": "cubic_circle", "axis_u": [0.0, 2.0, 0.0]}, "axis_u must be a unit vector"),
    ({"type": "cubic_circle", "axis_u": [0.0, 0.0, 1.0]}, "orthogonal"),
    ({"type": "cubic_circle", "radius": 0.1}, r"unknown parameter\(s\) \['radius'\]"),
    ({"type": "cubic_circle", "time_scale": 0.0}, "time_scale must be a finite number > 0"),
    ({"type": "square"}, "unknown path type 'square'"),
    ({"radius_m": 0.1}, "need a 'type'"),
    ({"type": "linear_round_trip", "end_m": [X0_M, Y0_M, 0.55]}, "non-zero length"),
    ({"type": "linear_round_trip", "leg_duration_s": float("inf")}, "leg_duration_s must be"),
    ({"type": "sinusoidal_sweep", "amplitude_m": 0.0}, "amplitude_m must be non-zero"),
    ({"type": "sinusoidal_sweep", "horizontal_law": "sine"}, "horizontal_law"),
    ({"type": "helicoidal_sweep", "pitch_m": float("nan")}, "pitch_m must be a finite"),
    ({"type": "true_circle", "radius_m": -0.1}, "radius_m must be a finite number > 0, got -0.1"),
    # shorter than a cubic's 1 us (the coefficients divide by the duration cubed)
    ({"type": "cubic_circle", "lap_duration_s": 1e-300}, r"lap_duration_s must be at least 4e-06 s"),
    ({"type": "helicoidal_sweep", "lap_duration_s": 3e-6}, "lap_duration_s must be at least"),
    ({"type": "true_circle", "lap_duration_s": 1e-104}, "lap_duration_s must be at least"),
    ({"type": "linear_round_trip", "leg_duration_s": 1e-7}, r"leg_duration_s must be at least 1e-06 s"),
    ({"type": "sinusoidal_sweep", "leg_duration_s": 1e-300}, "leg_duration_s must be at least"),
    ({"type": "cubic_circle", "time_scale": 1e-300}, "under the 1e-06 s minimum of a cubic"),
])
def test_bad_parameters_are_rejected_clearly(params, match):
    with pytest.raises(ValueError, match=match):
        path_from_params(params)


def test_non_dict_parameters_are_rejected():
    with pytest.raises(ValueError, match="must be a dict"):
        path_from_params([("type", "cubic_circle")])


def test_state_at_one_instant_is_position_velocity_and_acceleration_bit_for_bit():
    """``state`` (the 1 kHz loop's one evaluation) gives exactly what the three separate
    calls give, at knots, inside, at the ends and outside the interval."""
    for path in all_default_paths():
        knots = [float(t) for t in path.breakpoints_s]
        times = knots + [-0.5, 0.0, 1e-4, path.duration_s / 3.0, path.duration_s,
                         math.nextafter(path.duration_s, math.inf), path.duration_s + 1.0]
        for t in times:
            p, v, a = path.state(t)
            for got, want in ((p, path.position(t)), (v, path.velocity(t)),
                              (a, path.acceleration(t))):
                assert np.array_equal(np.asarray(got), np.asarray(want)), (path, t)
