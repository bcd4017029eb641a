"""Unit tests of panda_sim.path_feasibility: limits, closed-loop tracking, the thesis's 5.2."""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from panda_sim.panda_model import NEUTRAL_Q_RAD
from panda_sim.path_feasibility import (
    ClosedLoopModel,
    ControllerGains,
    cartesian_inertia_kg,
    check_path_feasibility,
    dominant_frequency_radps,
    effective_inertia_kg,
    predict_tracking,
    predicted_tracking_error_m,
    time_scaled,
)
from panda_sim.paths import (
    CubicCircleParams,
    LinearRoundTripParams,
    TrueCircleParams,
)

#: hypothesis 6.88 with a reused example database can trip data_too_large on plain
#: bounded floats (shrink-phase overruns counted); the examples here are tiny.
QUIRK = [HealthCheck.data_too_large]

#: A realistic anisotropic Cartesian inertia (kg): the translational block of
#: (J M^-1 J^T)^-1 at the neutral pose, from Gaz et al.'s identified inertials and the DH
#: Jacobian (computed once outside these tests, rounded). Heavy along x, 4-5 kg in y-z.
PANDA_NEUTRAL_INERTIA_KG = np.array([[10.97, -0.20, 1.12],
                                     [-0.20, 4.27, -0.04],
                                     [1.12, -0.04, 5.05]])


def hand_h(omega, p, d, m):
    """H(jw) = P / (P - m w^2 + j D w), written out for the tests."""
    return p / complex(p - m * omega ** 2, d * omega)


# --------------------------------------------------------------------- closed loop

def test_closed_loop_numbers_by_hand():
    two = ClosedLoopModel(50.0, 10.0, 2.0)
    assert two.natural_frequency_radps == pytest.approx(5.0)
    assert two.damping_ratio == pytest.approx(0.5)
    assert two.low_frequency_lag_s == pytest.approx(0.2)
    # at omega_n: H = P / (j D omega_n) = 50 / 50j
    assert two.amplitude_ratio(5.0) == pytest.approx(1.0)
    assert two.phase_lag_rad(5.0) == pytest.approx(math.pi / 2)
    assert two.error_ratio(0.0) == pytest.approx(0.0)
    three = ClosedLoopModel(50.0, 10.0, 3.0)
    assert three.natural_frequency_radps == pytest.approx(math.sqrt(50.0 / 3.0))
    assert three.damping_ratio == pytest.approx(10.0 / (2.0 * math.sqrt(150.0)))


def test_bandwidth():
    # zeta = 1/sqrt(2): the -3 dB bandwidth equals omega_n
    model = ClosedLoopModel(50.0, math.sqrt(2.0) * 10.0, 2.0)
    assert model.damping_ratio == pytest.approx(1.0 / math.sqrt(2.0))
    assert model.bandwidth_radps == pytest.approx(5.0)
    thesis = ClosedLoopModel(50.0, 10.0, 3.0)
    assert thesis.amplitude_ratio(thesis.bandwidth_radps) == pytest.approx(1.0 / math.sqrt(2.0))


@pytest.mark.parametrize("args", [(0.0, 10.0, 3.0), (50.0, -1.0, 3.0), (50.0, 10.0, float("nan"))])
def test_bad_closed_loop_is_rejected(args):
    with pytest.raises(ValueError, match="positive finite"):
        ClosedLoopModel(*args)


def test_cartesian_inertia_by_hand():
    J = np.zeros((6, 7))
    J[:, :6] = np.eye(6)
    M = np.diag([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0])
    np.testing.assert_allclose(cartesian_inertia_kg(J, M), np.diag([1.0, 2.0, 3.0]), atol=1e-12)
    with pytest.raises(ValueError, match="6xn"):
        cartesian_inertia_kg(J[:3], M)


def test_effective_inertia_along_the_motion():
    inertia = np.diag([11.0, 4.0, 6.0])
    line = LinearRoundTripParams().build()  # along z
    assert effective_inertia_kg(line, inertia) == pytest.approx(6.0)
    # one cubic-circle lap moves y and z with the same kinetic energy (1.2 d^2 / T per
    # rest-to-rest piece: 2 x 0.3 m / 5 s in z; 0.15 m / 2.5 s twice + 0.3 m / 5 s in y)
    circle = CubicCircleParams().build()
    assert effective_inertia_kg(circle, inertia, samples=20001) == pytest.approx(5.0, rel=1e-3)
    assert effective_inertia_kg(circle, 3.0) == pytest.approx(3.0)


def test_dominant_frequency_of_circles():
    assert dominant_frequency_radps(TrueCircleParams(laps=8, lap_duration_s=2.0).build()) == \
        pytest.approx(math.pi, rel=0.03)
    assert dominant_frequency_radps(CubicCircleParams(laps=4).build()) == \
        pytest.approx(2 * math.pi / 10.0, rel=0.05)


# --------------------------------------------------------------------- tracking prediction

def test_steady_sinusoid_is_followed_with_amplitude_ratio_h():
    """A circle at constant angular speed w is two sinusoids in quadrature: in steady state
    the response is a circle of radius r |H(jw)| and the error has magnitude r |1 - H(jw)|."""
    lap_s, r = 4.0, 0.15
    path = TrueCircleParams(laps=6, lap_duration_s=lap_s, radius_m=r).build()
    w = 2 * math.pi / lap_s
    h = hand_h(w, 50.0, 10.0, 2.0)
    prediction = predict_tracking(path, 50.0, 10.0, 2.0)
    steady = (prediction.time_s > 12.0) & (prediction.time_s < 20.0)
    np.testing.assert_allclose(prediction.error_m[steady], r * abs(1 - h), rtol=2e-3)
    centre = np.asarray(TrueCircleParams().center_m)
    radius = np.linalg.norm(prediction.response_m[steady] - centre, axis=-1)
    np.testing.assert_allclose(radius, r * abs(h), rtol=2e-3)
    # and the largest error is at least the steady one
    assert predicted_tracking_error_m(path, 50.0, 10.0, 2.0) >= r * abs(1 - h) * 0.998


def test_slow_circle_lags_by_d_over_p():
    """At low frequency e ~ (D / P) v: a 60 s lap of r = 0.15 m (v = 15.7 mm/s) -> 3.1 mm."""
    path = TrueCircleParams(laps=3, lap_duration_s=60.0).build()
    prediction = predict_tracking(path, 50.0, 10.0, 3.0)
    steady = (prediction.time_s > 70.0) & (prediction.time_s < 110.0)
    v = 2 * math.pi * 0.15 / 60.0
    np.testing.assert_allclose(prediction.error_m[steady], 0.2 * v, rtol=0.01)


def test_inertia_matrix_decouples_along_its_axes():
    path = CubicCircleParams(lap_duration_s=3.0).build()  # moves in y and z only
    scalar = predicted_tracking_error_m(path, 50.0, 10.0, 2.5)
    assert predicted_tracking_error_m(path, 50.0, 10.0, np.diag([40.0, 2.5, 2.5])) == \
        pytest.approx(scalar, rel=1e-9)
    c, s = math.cos(0.3), math.sin(0.3)
    rotation = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])  # about x: keeps y-z
    rotated = rotation @ np.diag([40.0, 2.5, 2.5]) @ rotation.T
    assert predicted_tracking_error_m(path, 50.0, 10.0, rotated) == pytest.approx(scalar,
                                                                                rel=1e-9)
    heavier = predicted_tracking_error_m(path, 50.0, 10.0, np.diag([2.5, 2.5, 6.0]))
    assert heavier > scalar


def test_slower_is_tracked_better():
    path = CubicCircleParams(lap_duration_s=2.0).build()
    errors = [predict_tracking(time_scaled(path, f), 50.0, 10.0, 3.0).max_contour_error_m
              for f in (1.0, 2.0, 4.0)]
    assert errors[0] > errors[1] > errors[2]


# --------------------------------------------------------------------- the thesis's section 5.2

def test_2_s_circle_is_a_tracking_problem_not_a_limit_violation():
    path = CubicCircleParams(lap_duration_s=2.0).build()
    result = check_path_feasibility(path, inertia_kg=3.0)
    assert not result.ok and not result
    assert result.tracking_problem
    assert not result.limit_violation
    assert result.metrics["peak_speed_mps"] == pytest.approx(0.574, abs=0.002)  # << 1.7 m/s
    assert result.metrics["natural_frequency_radps"] == pytest.approx(math.sqrt(50.0 / 3.0))
    assert result.metrics["dominant_frequency_radps"] == pytest.approx(math.pi, rel=0.05)
    assert result.metrics["predicted_contour_error_m"] > 0.03  # centimetres off the circle
    (reason,) = result.reasons
    assert "tracking problem, not a Panda limit violation" in reason
    assert "P = 50 N/m" in reason and "D = 10 N s/m" in reason
    assert 2.0 < result.slow_down_factor < 10.0
    slowed = check_path_feasibility(time_scaled(path, result.slow_down_factor), inertia_kg=3.0)
    assert slowed.ok, slowed.summary()


@pytest.mark.parametrize("inertia_kg", [2.0, 5.0, PANDA_NEUTRAL_INERTIA_KG])
def test_2_s_circle_is_lost_for_a_few_kg(inertia_kg):
    path = CubicCircleParams(lap_duration_s=2.0).build()
    assert predict_tracking(path, 50.0, 10.0, inertia_kg).max_contour_error_m > 0.03


@pytest.mark.parametrize("inertia_kg", [3.0, PANDA_NEUTRAL_INERTIA_KG])
def test_10_s_circle_is_fine(inertia_kg):
    path = CubicCircleParams().build()
    result = check_path_feasibility(path, inertia_kg=inertia_kg)
    assert result.ok, result.summary()
    assert result.slow_down_factor == 1.0
    assert result.metrics["predicted_contour_error_m"] < 0.01
    # it does run about D/P = 0.2 s behind the goal: 2-3 cm at about 0.1 m/s
    assert 0.015 < result.metrics["predicted_tracking_error_m"] < 0.04
    assert any("0.2 s (D/P) behind" in note for note in result.notes)
    strict = check_path_feasibility(path, inertia_kg=inertia_kg, max_tracking_error_m=0.01)
    assert not strict.ok and strict.tracking_problem


def test_default_gains_are_the_thesis():
    assert ControllerGains() == ControllerGains(50.0, 25.0, 10.0, 1.0)


# --------------------------------------------------------------------- limits

def test_cartesian_limit_violation_and_slow_down_by_hand():
    # 0.3 m legs in 0.2 s: peak speed 1.5 * 0.3 / 0.2 = 2.25 m/s (limit 1.7), peak
    # acceleration 6 * 0.3 / 0.04 = 45 m/s^2 (limit 13): slow down by sqrt(45 / 13) = 1.8605
    path = LinearRoundTripParams(leg_duration_s=0.2).build()
    result = check_path_feasibility(path)
    assert not result.ok
    assert result.limit_violation and not result.tracking_problem
    assert result.metrics["peak_speed_mps"] == pytest.approx(2.25)
    assert result.metrics["peak_acceleration_mps2"] == pytest.approx(45.0)
    assert result.slow_down_factor == pytest.approx(math.sqrt(45.0 / 13.0))
    text = " ".join(result.reasons)
    assert "translation speed exceeds" in text and "translation acceleration exceeds" in text
    assert any("tracking not checked" in n for n in result.notes)
    assert check_path_feasibility(time_scaled(path, result.slow_down_factor * 1.0001)).ok


def test_limits_and_tracking_combine():
    path = LinearRoundTripParams(leg_duration_s=0.2).build()
    result = check_path_feasibility(path, inertia_kg=3.0)
    assert result.limit_violation and result.tracking_problem
    assert result.slow_down_factor > math.sqrt(45.0 / 13.0)
    assert check_path_feasibility(time_scaled(path, result.slow_down_factor), inertia_kg=3.0).ok


def scaled_jacobian():
    """J with joints 1-3 moving the point 0.1 m per rad along x, y, z; 4-6 rotating it."""
    J = np.zeros((6, 7))
    J[:3, :3] = 0.1 * np.eye(3)
    J[3:, 3:6] = np.eye(3)
    return J


def test_joint_velocity_limit_via_constant_jacobian():
    # 0.3 m in 2 s: peak 0.225 m/s -> joint 3 at 2.25 rad/s > 2.175; 0.45 m/s^2 -> 4.5 rad/s^2
    path = LinearRoundTripParams(start_m=(0.3, 0.0, 0.5), end_m=(0.3, 0.0, 0.8),
                                 leg_duration_s=2.0).build()
    result = check_path_feasibility(path, jacobian=scaled_jacobian())
    assert not result.ok and result.limit_violation
    assert result.metrics["joint_velocity_ratio"] == pytest.approx(2.25 / 2.175)
    assert result.metrics["joint_acceleration_ratio"] == pytest.approx(4.5 / 10.0)
    assert result.slow_down_factor == pytest.approx(2.25 / 2.175)
    assert any("joint 3 velocity exceeds" in r for r in result.reasons)
    assert any("pinv(J)" in n for n in result.notes)


def test_jacobian_function_integrates_the_joint_path():
    path = LinearRoundTripParams(start_m=(0.3, 0.0, 0.5), end_m=(0.3, 0.0, 0.8),
                                 leg_duration_s=2.0).build()
    q0 = NEUTRAL_Q_RAD.copy()
    result = check_path_feasibility(path, jacobian=lambda q: scaled_jacobian(), q0_rad=q0)
    assert result.metrics["joint_velocity_ratio"] == pytest.approx(2.25 / 2.175, rel=1e-6)
    # joint 3 travels 0.3 m / 0.1 m/rad = 3 rad from 0, past its 2.8973 rad limit
    assert any("joint 3 position range" in r for r in result.reasons)
    assert result.slow_down_factor == math.inf
    q0[2] = -1.4  # now it stays within [-1.4, 1.6] rad
    shifted = check_path_feasibility(path, jacobian=lambda q: scaled_jacobian(), q0_rad=q0)
    assert not any("position range" in r for r in shifted.reasons)
    missing = check_path_feasibility(path, jacobian=lambda q: scaled_jacobian())
    assert not missing.ok and "q0_rad" in missing.reasons[0]


def test_thesis_first_lap_bug_is_refused():
    result = check_path_feasibility(CubicCircleParams(thesis_first_lap_bug=True).build(),
                                    inertia_kg=3.0)
    assert not result.ok
    assert result.slow_down_factor == math.inf
    assert "discontinuous" in result.reasons[0] and "0.3 m" in result.reasons[0]
    assert "first-lap bug" in result.reasons[0]


def test_the_check_never_raises():
    path = CubicCircleParams().build()
    bad_gains = check_path_feasibility(path, inertia_kg=3.0,
                                       gains=ControllerGains(p_pos_npm=-50.0))
    assert not bad_gains.ok and "stiffness_npm" in bad_gains.reasons[0]
    bad_jacobian = check_path_feasibility(path, jacobian=np.zeros((4, 7)))
    assert not bad_jacobian.ok and "3xn or 6xn" in bad_jacobian.reasons[0]
    bad_inertia = check_path_feasibility(path, inertia_kg=np.ones((2, 2)))
    assert not bad_inertia.ok and "inertia_kg" in bad_inertia.reasons[0]


@settings(max_examples=15, deadline=None, suppress_health_check=QUIRK)
@given(length=st.floats(min_value=0.05, max_value=1.0),
       leg=st.floats(min_value=0.05, max_value=2.0))
def test_the_slow_down_factor_is_enough_and_not_more(length, leg):
    path = LinearRoundTripParams(start_m=(0.3, 0.0, 0.2), end_m=(0.3, 0.0, 0.2 + length),
                                 leg_duration_s=leg).build()
    result = check_path_feasibility(path, samples=501)
    # hand: factor = max(1, 1.5 L / T / 1.7, sqrt(6 L / T^2 / 13))
    expected = max(1.0, 1.5 * length / leg / 1.7, math.sqrt(6.0 * length / leg ** 2 / 13.0))
    assert result.slow_down_factor == pytest.approx(expected, rel=1e-9)
    assert result.ok == (expected == 1.0)
    if not result.ok:
        assert check_path_feasibility(time_scaled(path, expected * (1 + 1e-9)), samples=501).ok
        assert not check_path_feasibility(time_scaled(path, expected * 0.99), samples=501).ok
