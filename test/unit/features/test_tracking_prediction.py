"""The closed loop of a PD on a Cartesian inertia and the tracking it predicts: its numbers by
hand, a steady sinusoid followed with amplitude ratio |H|, a slow circle lagging by D/P, the
inertia along the motion, the controller's gains. (Its use in the feasibility check:
test_path_feasibility.py.)"""
import math

import numpy as np
import pytest

from panda_sim.features.arm_inertia import neutral_cartesian_inertia_kg
from panda_sim.features.paths import (
    CubicCircleParams,
    LinearRoundTripParams,
    TrueCircleParams,
    time_scaled,
)
from panda_sim.features.tracking_prediction import (
    ClosedLoopModel,
    dominant_frequency_radps,
    effective_inertia_kg,
    predict_tracking,
    predicted_tracking_error_m,
)
from panda_sim.features.task_space_control import TaskSpaceGains


def hand_h(omega, p, d, m):
    """H(jw) = P / (P - m w^2 + j D w), written out for the tests."""
    return p / complex(p - m * omega ** 2, d * omega)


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


def test_predict_tracking_takes_the_controller_gains():
    path = CubicCircleParams(lap_duration_s=3.0).build()
    by_numbers = predict_tracking(path, 60.0, 12.0, 3.0)
    by_gains = predict_tracking(path, gains=TaskSpaceGains(p_pos=60.0, d_pos=12.0),
                                inertia_kg=3.0)
    np.testing.assert_array_equal(by_gains.response_m, by_numbers.response_m)
    default = predict_tracking(path, gains=TaskSpaceGains())  # the neutral-pose model
    np.testing.assert_array_equal(
        default.response_m,
        predict_tracking(path, 50.0, 10.0, neutral_cartesian_inertia_kg()).response_m)
    with pytest.raises(ValueError, match="not both"):
        predict_tracking(path, 50.0, 10.0, 3.0, gains=TaskSpaceGains())
    with pytest.raises(ValueError, match="TaskSpaceGains"):
        predict_tracking(path, gains={"p_pos": 50.0})
    with pytest.raises(ValueError, match="needs gains"):
        predict_tracking(path)


def test_a_10_ms_lap_is_predicted_with_a_bounded_number_of_samples():
    """The settling tail is sampled on the loop's time scale, not the path's: a 10 ms lap
    used to take (0.01 s + 3.8 s tail) / 5 us = 754001 samples."""
    path = CubicCircleParams(lap_duration_s=0.01).build()
    prediction = predict_tracking(path, 50.0, 10.0, 4.7)
    omega_n, decay = math.sqrt(50.0 / 4.7), 10.0 / (2 * 4.7)
    tail_steps = math.ceil((4.0 / decay) / (0.2 / omega_n))  # 4 / (zeta w_n) in 0.2 / w_n
    assert prediction.time_s.size == 2000 + 1 + tail_steps  # min_samples over the lap
    assert prediction.time_s[-1] == pytest.approx(0.01 + 4.0 / decay)
    capped = predict_tracking(time_scaled(path, 1e5), 50.0, 10.0, 4.7, max_samples=3000)
    assert capped.time_s.size <= 2 * 3000 + 1  # a 1000 s path: at most max_samples each
    # over the tail the goal rests and the error decays: by e^-4 over 4 / (zeta w_n)
    tail = prediction.time_s > 0.01
    assert prediction.error_m[tail][-1] < math.exp(-4.0) * prediction.max_error_m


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
