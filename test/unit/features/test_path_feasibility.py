"""Unit tests of panda_sim.features.path_feasibility, which composes arm_inertia, path_limits
and tracking_prediction: limits and closed-loop tracking together, the thesis's 5.2. (The
closed loop and its prediction alone: test_tracking_prediction.py.)"""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st
from scipy.integrate import solve_ivp
from scipy.spatial import cKDTree

from panda_sim.model.panda_model import NEUTRAL_Q_RAD
from panda_sim.features.arm_inertia import neutral_cartesian_inertia_kg
from panda_sim.features.path_feasibility import check_path_feasibility
from panda_sim.features.paths import (
    CubicCircleParams,
    LinearRoundTripParams,
    time_scaled,
)
from panda_sim.features.tracking_prediction import predict_tracking
from panda_sim.features.task_space_control import TaskSpaceGains

#: hypothesis 6.88 with a reused example database can trip data_too_large on plain
#: bounded floats (shrink-phase overruns counted); the examples here are tiny.
QUIRK = [HealthCheck.data_too_large]

#: A realistic anisotropic Cartesian inertia (kg): the translational block of
#: (J M^-1 J^T)^-1 at the neutral pose, from Gaz et al.'s identified inertials and the DH
#: Jacobian (computed once outside these tests, rounded). Heavy along x, 4-5 kg in y-z.
PANDA_NEUTRAL_INERTIA_KG = np.array([[10.97, -0.21, 1.04],
                                     [-0.21, 4.30, -0.05],
                                     [1.04, -0.05, 5.05]])


def simulate_pd(path, inertia_kg, p=50.0, d=10.0, tail_s=4.0):
    """Independent reference: ``M ddx = P (r - x) - D dx`` by scipy's DOP853 (adaptive,
    rtol 1e-6) from rest on the start point, then brute-force errors: the largest distance to
    the goal at the same time, and (k-d tree over 40001 curve points) to the goal's curve."""
    M = np.eye(3) * inertia_kg if np.ndim(inertia_kg) == 0 else np.asarray(inertia_kg)
    M_inv = np.linalg.inv(M)

    def rhs(t, z):
        return np.concatenate([z[3:], M_inv @ (p * (path.position(t) - z[:3]) - d * z[3:])])

    z0 = np.concatenate([path.position(0.0), path.velocity(0.0)])
    end = path.duration_s + tail_s
    sol = solve_ivp(rhs, (0.0, end), z0, method="DOP853", rtol=1e-6, atol=1e-9,
                    dense_output=True)
    t = np.linspace(0.0, end, 4001)
    x = sol.sol(t)[:3].T
    tracking = float(np.max(np.linalg.norm(path.position(t) - x, axis=1)))
    curve = cKDTree(path.position(np.linspace(0.0, path.duration_s, 40001)))
    return tracking, float(np.max(curve.query(x)[0]))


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
    tracking, contour = simulate_pd(path, 3.0)  # about 188 mm and 63 mm
    assert result.metrics["predicted_contour_error_m"] == pytest.approx(contour, rel=0.1)
    assert result.metrics["predicted_tracking_error_m"] == pytest.approx(tracking, rel=0.1)
    (reason,) = result.reasons
    assert "tracking problem, not a Panda limit violation" in reason
    assert "P = 50 N/m" in reason and "D = 10 N s/m" in reason
    # the factor is enough (independently: within the 10 mm tolerance, to 5 %) and not more
    # than 10 % too much (10 % faster is over the tolerance)
    f = result.slow_down_factor
    assert simulate_pd(time_scaled(path, f), 3.0)[1] < 0.0105
    assert simulate_pd(time_scaled(path, 0.9 * f), 3.0)[1] > 0.01
    slowed = check_path_feasibility(time_scaled(path, f), inertia_kg=3.0)
    assert slowed.ok, slowed.summary()


def test_2_s_circle_with_default_arguments_is_refused_as_a_tracking_problem():
    """No inertia given: the Panda's model at the neutral pose (4.7 kg along the motion)."""
    path = CubicCircleParams(lap_duration_s=2.0).build()
    result = check_path_feasibility(path)
    assert not result.ok and result.tracking_problem and not result.limit_violation
    assert result.metrics["inertia_source"] == "neutral pose model"
    assert result.metrics["effective_inertia_kg"] == pytest.approx(4.7, abs=0.1)
    assert any("neutral pose" in note for note in result.notes)
    (reason,) = result.reasons
    assert reason.startswith("tracking problem, not a Panda limit violation")
    assert f"{result.metrics['effective_inertia_kg']:.3g} kg along the motion" in reason
    assert result.slow_down_factor > 1.0
    assert check_path_feasibility(time_scaled(path, result.slow_down_factor)).ok
    # explicitly limits-only: passes (0.57 m/s is far inside the limits)
    assert check_path_feasibility(path, check_tracking=False).ok


@pytest.mark.parametrize("inertia_kg", [2.0, 5.0, PANDA_NEUTRAL_INERTIA_KG])
def test_2_s_circle_is_lost_for_a_few_kg(inertia_kg):
    path = CubicCircleParams(lap_duration_s=2.0).build()
    assert predict_tracking(path, 50.0, 10.0, inertia_kg).max_contour_error_m > 0.03


@pytest.mark.parametrize("inertia_kg", [3.0, None])  # None: the neutral-pose model
def test_10_s_circle_is_fine(inertia_kg):
    path = CubicCircleParams().build()
    result = check_path_feasibility(path, inertia_kg=inertia_kg)
    assert result.ok, result.summary()
    assert result.slow_down_factor == 1.0
    # independently: 26.1 mm / 5.0 mm for 3 kg, 31.2 mm / 8.6 mm for the model
    tracking, contour = simulate_pd(
        path, neutral_cartesian_inertia_kg() if inertia_kg is None else inertia_kg)
    assert result.metrics["predicted_contour_error_m"] == pytest.approx(contour, rel=0.1)
    assert result.metrics["predicted_tracking_error_m"] == pytest.approx(tracking, rel=0.1)
    # it does run about D/P = 0.2 s behind the goal: 2-3 cm at about 0.1 m/s
    assert any("0.2 s (D/P) behind" in note for note in result.notes)
    strict = check_path_feasibility(path, inertia_kg=inertia_kg, max_tracking_error_m=0.01)
    assert not strict.ok and strict.tracking_problem


def test_a_10_ms_lap_is_refused_quickly_and_says_why():
    path = CubicCircleParams(lap_duration_s=0.01).build()
    result = check_path_feasibility(path)
    # 13 m/s^2 needs sqrt(peak a / 13) = 111x slower, more than the default max_slow_down
    assert not result.ok and result.limit_violation and not result.tracking_problem
    assert result.slow_down_factor == pytest.approx(result.metrics["limit_slow_down_factor"])
    assert result.slow_down_factor > 100.0
    assert any("beyond max_slow_down = 100x" in r and "lower bound" in r
               for r in result.reasons)
    assert "prediction_samples" not in result.metrics  # no tracking prediction was run
    # with room to search, the tracking is predicted, each prediction bounded in samples
    searched = check_path_feasibility(path, max_slow_down=1000.0)
    assert searched.tracking_problem
    assert searched.metrics["prediction_samples"] < 2200
    assert searched.metrics["predictions"] < 40
    assert 100.0 < searched.slow_down_factor < 1000.0


def test_default_gains_are_the_thesis():
    # 2 kg: omega_n = sqrt(50 / 2) = 5 rad/s, zeta = 10 / (2 sqrt(50 * 2)) = 0.5
    for kwargs in ({}, {"gains": TaskSpaceGains()}):
        result = check_path_feasibility(CubicCircleParams().build(), inertia_kg=2.0, **kwargs)
        assert result.metrics["natural_frequency_radps"] == pytest.approx(5.0)
        assert result.metrics["damping_ratio"] == pytest.approx(0.5)


# --------------------------------------------------------------------- limits

def test_cartesian_limit_violation_and_slow_down_by_hand():
    # 0.3 m legs in 0.2 s: peak speed 1.5 * 0.3 / 0.2 = 2.25 m/s (limit 1.7), peak
    # acceleration 6 * 0.3 / 0.04 = 45 m/s^2 (limit 13): slow down by sqrt(45 / 13) = 1.8605
    path = LinearRoundTripParams(leg_duration_s=0.2).build()
    result = check_path_feasibility(path, check_tracking=False)
    assert not result.ok
    assert result.limit_violation and not result.tracking_problem
    assert result.metrics["peak_speed_mps"] == pytest.approx(2.25)
    assert result.metrics["peak_acceleration_mps2"] == pytest.approx(45.0)
    assert result.slow_down_factor == pytest.approx(math.sqrt(45.0 / 13.0))
    text = " ".join(result.reasons)
    assert "translation speed exceeds" in text and "translation acceleration exceeds" in text
    assert any("tracking not checked: check_tracking=False" in n for n in result.notes)
    assert check_path_feasibility(time_scaled(path, result.slow_down_factor * 1.0001),
                                  check_tracking=False).ok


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
    result = check_path_feasibility(path, jacobian=scaled_jacobian(), check_tracking=False)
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
    result = check_path_feasibility(path, jacobian=lambda q: scaled_jacobian(), q0_rad=q0,
                                    check_tracking=False)
    assert result.metrics["joint_velocity_ratio"] == pytest.approx(2.25 / 2.175, rel=1e-6)
    # joint 3 travels 0.3 m / 0.1 m/rad = 3 rad from 0, past its 2.8973 rad limit
    assert any("joint 3 position range" in r for r in result.reasons)
    assert result.slow_down_factor == math.inf
    q0[2] = -1.4  # now it stays within [-1.4, 1.6] rad
    shifted = check_path_feasibility(path, jacobian=lambda q: scaled_jacobian(), q0_rad=q0,
                                     check_tracking=False)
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


class OldStyleGains:
    """An object of the wrong type with gain-like fields (as an old caller might hold)."""

    p_pos_npm, p_ori_nmprad, d_pos_nspm, d_ori_nmsprad = 50.0, 25.0, 10.0, 1.0


class BrokenPath(LinearRoundTripParams().build().__class__):
    def __init__(self):
        super().__init__((0.3, 0.0, 0.5), [(0.0, 0.0, 1.0)], LinearRoundTripParams().build()
                         .components)

    def velocity(self, t_s):
        raise AttributeError("a bug inside a path")


@pytest.mark.parametrize("kwargs, match", [
    (dict(gains=TaskSpaceGains(p_pos=-50.0)), "p_pos must be a finite number >= 0"),
    (dict(gains=OldStyleGains()), "gains must be a panda_sim.features.task_space_control.TaskSpaceGains"),
    (dict(gains={"p_pos": 50.0}), "got dict"),
    (dict(gains=None), "got NoneType"),
    (dict(jacobian=np.zeros((4, 7))), "3xn or 6xn"),
    (dict(inertia_kg=np.ones((2, 2))), "inertia_kg"),
    (dict(max_slow_down="lots"), "max_slow_down"),
])
def test_the_check_never_raises_on_bad_arguments(kwargs, match):
    result = check_path_feasibility(CubicCircleParams().build(), **kwargs)
    assert not result.ok and result.slow_down_factor == math.inf
    assert match in result.reasons[0]


@pytest.mark.parametrize("path, match", [
    (None, "path must be a CartesianPath"),
    ("cubic_circle", "got str"),
    ({"type": "cubic_circle"}, "without ['duration_s'"),
    (CubicCircleParams(), "got CubicCircleParams"),  # the parameters, not the built path
    (BrokenPath(), "AttributeError: a bug inside a path"),
])
def test_the_check_never_raises_on_a_non_path(path, match):
    result = check_path_feasibility(path)
    assert not result.ok and match in result.reasons[0]


def test_zero_stiffness_or_damping_is_a_tracking_problem():
    path = CubicCircleParams().build()
    for gains, what in ((TaskSpaceGains(p_pos=0.0), "has no stiffness"),
                        (TaskSpaceGains(d_pos=0.0), "is undamped")):
        result = check_path_feasibility(path, gains=gains)
        assert not result.ok and result.tracking_problem and what in result.reasons[0]


@settings(max_examples=15, deadline=None, suppress_health_check=QUIRK)
@given(length=st.floats(min_value=0.05, max_value=1.0),
       leg=st.floats(min_value=0.05, max_value=2.0))
def test_the_slow_down_factor_is_enough_and_not_more(length, leg):
    path = LinearRoundTripParams(start_m=(0.3, 0.0, 0.2), end_m=(0.3, 0.0, 0.2 + length),
                                 leg_duration_s=leg).build()
    result = check_path_feasibility(path, samples=501, check_tracking=False)
    # hand: factor = max(1, 1.5 L / T / 1.7, sqrt(6 L / T^2 / 13))
    expected = max(1.0, 1.5 * length / leg / 1.7, math.sqrt(6.0 * length / leg ** 2 / 13.0))
    assert result.slow_down_factor == pytest.approx(expected, rel=1e-9)
    assert result.ok == (expected == 1.0)
    if not result.ok:
        assert check_path_feasibility(time_scaled(path, expected * (1 + 1e-9)), samples=501,
                                      check_tracking=False).ok
        assert not check_path_feasibility(time_scaled(path, expected * 0.99), samples=501,
                                          check_tracking=False).ok
