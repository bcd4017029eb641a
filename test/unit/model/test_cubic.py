"""Unit tests of panda_sim.model.cubic: thesis eq. 4.3-4.4 and piecewise compositions."""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from panda_sim.model.cubic import (
    MIN_DURATION_S,
    ContinuityTolerance,
    CubicSegment,
    PiecewiseCubic,
    rest_to_rest,
    solve_cubic_coefficients,
)

#: hypothesis 6.88 with a reused example database can trip data_too_large on plain
#: bounded floats (shrink-phase overruns counted); the examples here are tiny.
QUIRK = [HealthCheck.data_too_large]

Y0_M = 0.00948111  # the thesis's start y (appendix A.3)


# --------------------------------------------------------------------- thesis coefficients

@pytest.mark.parametrize("t0, tf, q0, qf, v0, vf, expected", [
    # appendix A.3 line 101 (sinusoidal thread, and the circle's z on [0, 5] s)
    (0.0, 5.0, 0.55, 0.85, 0.0, 0.0, [0.55, 0.0, 0.036, -0.0048]),
    # line 104: z back down on [5, 10] s
    (5.0, 10.0, 0.85, 0.55, 0.0, 0.0, [-0.65, 0.72, -0.108, 0.0048]),
    # line 134: the circle's first-quarter y law (first_spin False)
    (0.0, 2.5, Y0_M, Y0_M + 0.15, 0.0, 0.0, [Y0_M, 0.0, 0.072, -0.0192]),
    # line 141: y on [2.5, 7.5] s, left extreme to right extreme
    (2.5, 7.5, Y0_M - 0.15, Y0_M + 0.15, 0.0, 0.0, [0.15948111, -0.27, 0.072, -0.0048]),
    # line 151: y on [7.5, 12.5] s, right extreme back to the left one
    (7.5, 12.5, Y0_M + 0.15, Y0_M - 0.15, 0.0, 0.0, [-3.89051889, 1.35, -0.144, 0.0048]),
    # line 136: the first_spin law is that cubic with time restarted at 10 s
    (-2.5, 2.5, Y0_M + 0.15, Y0_M - 0.15, 0.0, 0.0, [Y0_M, -0.09, 0.0, 0.0048]),
])
def test_eq_4_4_reproduces_the_thesis_coefficients(t0, tf, q0, qf, v0, vf, expected):
    a = solve_cubic_coefficients(t0, tf, q0, qf, v0, vf)
    np.testing.assert_allclose(a, expected, atol=1e-9)
    np.testing.assert_allclose(CubicSegment(t0, tf, q0, qf, v0, vf).coefficients_absolute,
                               expected, atol=1e-9)


def test_thesis_polynomial_copied_as_coefficients_has_the_thesis_boundary_values():
    seg = CubicSegment.from_coefficients(0.0, 5.0, [0.55, 0.0, 0.036, -0.0048])
    assert seg.q0 == pytest.approx(0.55)
    assert seg.qf == pytest.approx(0.85)  # 0.55 + 0.9 - 0.6
    assert seg.v0 == pytest.approx(0.0)
    assert seg.vf == pytest.approx(0.0, abs=1e-12)  # 0.36 - 0.36


# --------------------------------------------------------------------- hand-computed values

def test_rest_to_rest_values_by_hand():
    # 0 -> 1 in 2 s: q = 0.75 tau^2 - 0.25 tau^3
    seg = rest_to_rest(0.0, 2.0, 0.0, 1.0)
    np.testing.assert_allclose(seg.coefficients_local, [0.0, 0.0, 0.75, -0.25])
    assert seg.position(1.0) == pytest.approx(0.5)
    assert seg.velocity(1.0) == pytest.approx(0.75)        # 1.5 d / T
    assert seg.acceleration(0.0) == pytest.approx(1.5)     # 6 d / T^2
    assert seg.acceleration(2.0) == pytest.approx(-1.5)
    assert seg.jerk == pytest.approx(-1.5)
    assert seg.peak_speed() == pytest.approx(0.75)
    assert seg.peak_acceleration() == pytest.approx(1.5)


def test_non_zero_boundary_velocities_by_hand():
    # q(1) = 2, dq(1) = 1, q(3) = 2, dq(3) = -1: the parabola 2 + tau - tau^2 / 2
    seg = CubicSegment(1.0, 3.0, 2.0, 2.0, 1.0, -1.0)
    np.testing.assert_allclose(seg.coefficients_local, [2.0, 1.0, -0.5, 0.0], atol=1e-12)
    assert seg.position(2.0) == pytest.approx(2.5)
    assert seg.velocity(2.0) == pytest.approx(0.0, abs=1e-12)
    assert seg.acceleration(2.7) == pytest.approx(-1.0)
    assert seg.peak_speed() == pytest.approx(1.0)


def test_peak_speed_inside_the_interval():
    # v0 = 0, vf = 0 but a large move: peak at mid-interval, found at the parabola's vertex
    seg = CubicSegment(0.0, 4.0, 1.0, -1.0)
    assert seg.peak_speed() == pytest.approx(1.5 * 2.0 / 4.0)


def test_evaluation_is_vectorised_over_time():
    seg = rest_to_rest(0.0, 5.0, 0.55, 0.85)
    t = np.array([[0.0, 1.0, 2.0], [3.0, 4.0, 5.0]])
    assert seg.position(t).shape == (2, 3)
    assert seg.velocity(t).shape == (2, 3)
    assert seg.acceleration(t).shape == (2, 3)
    expected = 0.55 + 0.036 * t ** 2 - 0.0048 * t ** 3
    np.testing.assert_allclose(seg.position(t), expected, atol=1e-12)


@pytest.mark.parametrize("kwargs, match", [
    (dict(t0_s=0.0, tf_s=0.0, q0=0.0, qf=1.0), "positive duration"),
    (dict(t0_s=1.0, tf_s=0.5, q0=0.0, qf=1.0), "positive duration"),
    (dict(t0_s=0.0, tf_s=1.0, q0=float("nan"), qf=1.0), "q0 must be a finite"),
    (dict(t0_s=0.0, tf_s=1.0, q0=0.0, qf=1.0, vf=float("inf")), "vf must be a finite"),
    (dict(t0_s=float("nan"), tf_s=1.0, q0=0.0, qf=1.0), "t0_s must be a finite"),
])
def test_bad_segments_are_rejected(kwargs, match):
    with pytest.raises(ValueError, match=match):
        CubicSegment(**kwargs)


@pytest.mark.parametrize("h", [1e-103, 1e-104, 1e-300, 5e-324, 9.9e-7])
def test_a_segment_shorter_than_the_minimum_duration_is_refused(h):
    # its coefficients divide by h^3: h <= 1e-103 used to raise ZeroDivisionError
    with pytest.raises(ValueError, match=r"tf_s - t0_s >= 1e-06 s"):
        CubicSegment(0.0, h, 0.0, 1.0)
    with pytest.raises(ValueError, match=r"tf_s - t0_s >= 1e-06 s"):
        solve_cubic_coefficients(0.0, h, 0.0, 1.0)
    with pytest.raises(ValueError, match=r"tf_s - t0_s >= 1e-06 s"):
        PiecewiseCubic.from_knots([0.0, 1.0, 1.0 + h], [0.0, 1.0, 2.0], [0.0, 0.0, 0.0])


def test_the_minimum_duration_itself_is_accepted():
    seg = CubicSegment(0.0, MIN_DURATION_S, 0.0, 1e-6)
    assert MIN_DURATION_S == 1e-6
    assert seg.position(MIN_DURATION_S) == pytest.approx(1e-6)
    assert np.isfinite(seg.jerk)


def test_bad_solve_is_rejected():
    with pytest.raises(ValueError, match="positive duration"):
        solve_cubic_coefficients(2.0, 2.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="finite"):
        solve_cubic_coefficients(0.0, 1.0, 0.0, float("nan"))


# --------------------------------------------------------------------- piecewise compositions

def test_thesis_circle_y_pieces_as_printed_join_continuously():
    """Appendix A.3's y laws for sections 2-3, 4 and the next lap's 5 chain up."""
    pieces = [
        CubicSegment.from_coefficients(2.5, 7.5, [0.15948111, -0.27, 0.072, -0.0048]),
        CubicSegment.from_coefficients(7.5, 10.0, [-3.89051889, 1.35, -0.144, 0.0048]),
        # first_spin law (line 136) with time restarted at 10 s
        CubicSegment.from_coefficients(0.0, 2.5, [Y0_M, -0.09, 0.0, 0.0048]).shifted(10.0),
    ]
    y = PiecewiseCubic(pieces)
    assert y.position(7.5) == pytest.approx(Y0_M + 0.15, abs=1e-8)
    assert y.velocity(10.0) == pytest.approx(-0.09, abs=1e-8)
    assert y.position(12.5) == pytest.approx(Y0_M - 0.15, abs=1e-8)
    assert y.joint_jumps == ()


def test_thesis_first_lap_pieces_as_printed_are_rejected():
    """first_spin False: y goes to y0 + 0.15 by 2.5 s, section 2 starts from y0 - 0.15."""
    first = CubicSegment.from_coefficients(0.0, 2.5, [Y0_M, 0.0, 0.072, -0.0192])
    second = CubicSegment.from_coefficients(2.5, 7.5, [0.15948111, -0.27, 0.072, -0.0048])
    with pytest.raises(ValueError, match=r"t = 2\.5 s.*position jumps by -0\.3"):
        PiecewiseCubic([first, second])
    literal = PiecewiseCubic([first, second], require_continuity=False)
    (jump,) = literal.joint_jumps
    assert jump.time_s == pytest.approx(2.5)
    assert jump.position_jump == pytest.approx(-0.30, abs=1e-8)
    assert jump.velocity_jump_per_s == pytest.approx(0.0, abs=1e-8)


def test_velocity_jump_is_rejected():
    a = CubicSegment(0.0, 1.0, 0.0, 1.0, 0.0, 1.0)
    b = CubicSegment(1.0, 2.0, 1.0, 2.0, 0.5, 0.0)
    with pytest.raises(ValueError, match="velocity by -0.5"):
        PiecewiseCubic([a, b])


def test_gap_in_time_is_rejected():
    with pytest.raises(ValueError, match="not contiguous"):
        PiecewiseCubic([rest_to_rest(0.0, 1.0, 0.0, 1.0), rest_to_rest(1.5, 2.0, 1.0, 0.0)])


def test_tolerance_is_respected():
    a = rest_to_rest(0.0, 1.0, 0.0, 1.0)
    b = rest_to_rest(1.0, 2.0, 1.0 + 1e-4, 0.0)
    with pytest.raises(ValueError):
        PiecewiseCubic([a, b])
    loose = PiecewiseCubic([a, b], tolerance=ContinuityTolerance(position=1e-3))
    assert loose.position(1.0) == pytest.approx(1.0001)


def test_empty_or_foreign_pieces_are_rejected():
    with pytest.raises(ValueError, match="at least one"):
        PiecewiseCubic([])
    with pytest.raises(ValueError, match="not a CubicSegment"):
        PiecewiseCubic([(0.0, 1.0)])


def test_outside_the_interval_the_position_is_held_at_rest():
    y = PiecewiseCubic.from_knots([0.0, 1.0, 3.0], [0.0, 2.0, 1.0], [0.0, 0.5, 0.0])
    np.testing.assert_allclose(y.position([-1.0, 4.0]), [0.0, 1.0])
    np.testing.assert_allclose(y.velocity([-1.0, 4.0]), [0.0, 0.0])
    np.testing.assert_allclose(y.acceleration([-1.0, 4.0]), [0.0, 0.0])
    assert y.velocity(1.0) == pytest.approx(0.5)
    assert y.breakpoints_s == (0.0, 1.0, 3.0)


def test_sum_of_piecewise_cubics_is_exact():
    a = PiecewiseCubic.from_knots([0.0, 1.0, 3.0], [0.0, 2.0, 1.0], [0.0, 0.5, 0.0])
    b = PiecewiseCubic.from_knots([0.0, 2.0, 2.5, 3.0], [1.0, -1.0, 0.0, 0.0], [0.3, 0.0, 1.0, 0.0])
    s = a + b
    t = np.linspace(0.0, 3.0, 301)
    np.testing.assert_allclose(s.position(t), a.position(t) + b.position(t), atol=1e-12)
    np.testing.assert_allclose(s.velocity(t), a.velocity(t) + b.velocity(t), atol=1e-12)
    np.testing.assert_allclose(s.acceleration(t), a.acceleration(t) + b.acceleration(t),
                               atol=1e-9)
    with pytest.raises(ValueError, match="same interval"):
        a + PiecewiseCubic.from_knots([0.0, 2.0], [0.0, 1.0], [0.0, 0.0])


# --------------------------------------------------------------------- properties

finite = st.floats(min_value=-10.0, max_value=10.0, allow_nan=False, allow_infinity=False)
durations = st.floats(min_value=0.05, max_value=20.0)


@settings(max_examples=60, deadline=None, suppress_health_check=QUIRK)
@given(t0=st.floats(min_value=-50.0, max_value=50.0), h=durations, q0=finite, qf=finite,
       v0=finite, vf=finite)
def test_boundary_conditions_hold(t0, h, q0, qf, v0, vf):
    seg = CubicSegment(t0, t0 + h, q0, qf, v0, vf)
    scale = 1.0 + abs(q0) + abs(qf) + (abs(v0) + abs(vf)) * h
    assert seg.position(t0) == pytest.approx(q0, abs=1e-9 * scale)
    assert seg.position(t0 + h) == pytest.approx(qf, abs=1e-9 * scale)
    assert seg.velocity(t0) == pytest.approx(v0, abs=1e-9 * scale / h)
    assert seg.velocity(t0 + h) == pytest.approx(vf, abs=1e-9 * scale / h)
    # The velocity is the derivative of the position (central difference, exact for a cubic
    # up to the jerk term eps^2 j / 6).
    t_mid, eps = t0 + 0.37 * h, 1e-4 * h
    fd = (seg.position(t_mid + eps) - seg.position(t_mid - eps)) / (2 * eps)
    assert seg.velocity(t_mid) == pytest.approx(fd, abs=1e-5 * scale / h + abs(seg.jerk) * eps ** 2)


@settings(max_examples=40, deadline=None, suppress_health_check=QUIRK)
@given(h=st.floats(min_value=0.1, max_value=10.0), q0=finite, qf=finite, v0=finite, vf=finite)
def test_literal_eq_4_4_agrees_with_local_form(h, q0, qf, v0, vf):
    """Solving the 4x4 system of eq. 4.4 and the closed-form local cubic are the same law."""
    t0 = 1.0
    seg = CubicSegment(t0, t0 + h, q0, qf, v0, vf)
    a = solve_cubic_coefficients(t0, t0 + h, q0, qf, v0, vf)
    t = np.linspace(t0, t0 + h, 7)
    scale = 1.0 + abs(q0) + abs(qf) + (abs(v0) + abs(vf)) * h
    np.testing.assert_allclose(seg.position(t), np.polynomial.polynomial.polyval(t, a),
                               atol=1e-8 * scale)


@settings(max_examples=40, deadline=None, suppress_health_check=QUIRK)
@given(data=st.data(), n=st.integers(min_value=2, max_value=6))
def test_knot_compositions_are_continuous_at_every_joint(data, n):
    steps = data.draw(st.lists(durations, min_size=n - 1, max_size=n - 1))
    times = np.concatenate([[0.0], np.cumsum(steps)])
    q = data.draw(st.lists(finite, min_size=n, max_size=n))
    v = data.draw(st.lists(finite, min_size=n, max_size=n))
    y = PiecewiseCubic.from_knots(times, q, v)
    assert y.joint_jumps == ()
    for i, t in enumerate(times):
        assert y.position(t) == pytest.approx(q[i], abs=1e-8 * (1 + abs(q[i])))
        assert y.velocity(t) == pytest.approx(v[i], abs=1e-7 * (1 + abs(v[i])))
    for a, b in zip(y.segments[:-1], y.segments[1:]):
        assert a.position(a.tf_s) == pytest.approx(b.position(b.t0_s), abs=1e-7)
        assert a.velocity(a.tf_s) == pytest.approx(b.velocity(b.t0_s), abs=1e-6)


@settings(max_examples=30, deadline=None, suppress_health_check=QUIRK)
@given(q=finite, jump=st.floats(min_value=1e-4, max_value=5.0), sign=st.sampled_from([-1, 1]),
       h=durations)
def test_any_position_jump_over_tolerance_is_rejected(q, jump, sign, h):
    a = rest_to_rest(0.0, h, 0.0, q)
    b = rest_to_rest(h, 2 * h, q + sign * jump, 0.0)
    with pytest.raises(ValueError, match="not continuous"):
        PiecewiseCubic([a, b])
    assert math.isclose(
        PiecewiseCubic([a, b], require_continuity=False).joint_jumps[0].position_jump,
        sign * jump, rel_tol=1e-9, abs_tol=1e-12)
