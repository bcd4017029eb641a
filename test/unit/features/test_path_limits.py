"""A path against the Panda's limits: each peak-over-limit ratio with its power, the slow-down
that fixes them, and what was checked."""
import math

import numpy as np
import pytest

from panda_sim.features.path_limits import (CartesianLimits, limit_ratios,
                                            limit_slow_down_factor)
from panda_sim.model.panda_model import PANDA_LIMITS


class Line:
    """x(t) = v t along x: constant speed, no acceleration, no rotation."""

    def __init__(self, speed_mps):
        self.speed_mps = speed_mps

    def velocity(self, t):
        return np.outer(np.ones_like(t), [self.speed_mps, 0.0, 0.0])

    def acceleration(self, t):
        return np.zeros((len(t), 3))


TIMES = np.linspace(0.0, 1.0, 11)


def test_the_cartesian_ratios_without_a_jacobian():
    ratios, metrics, notes = limit_ratios(Line(0.85), TIMES, CartesianLimits(), PANDA_LIMITS,
                                          None, None)
    assert ratios["translation speed"] == (pytest.approx(0.85 / 1.7), 1)
    assert ratios["translation acceleration"] == (0.0, 2)
    assert metrics["peak_speed_mps"] == pytest.approx(0.85)
    assert notes == ["joint limits not checked: no Jacobian given"]


def test_the_joint_ratios_through_a_constant_jacobian():
    J = np.hstack([np.eye(6), np.zeros((6, 1))])   # joint 1 moves the hand along x
    ratios, metrics, _ = limit_ratios(Line(1.0), TIMES, CartesianLimits(), PANDA_LIMITS, J, None)
    assert ratios["joint 1 velocity"] == (pytest.approx(1.0 / PANDA_LIMITS.dq_max_radps[0]), 1)
    assert metrics["joint_velocity_ratio"] == pytest.approx(1.0 / PANDA_LIMITS.dq_max_radps[0])


def test_a_jacobian_function_integrates_the_joints_and_checks_their_range():
    J = np.hstack([np.eye(6), np.zeros((6, 1))])
    q0 = np.asarray(PANDA_LIMITS.q_max_rad, dtype=float) - 0.05   # joint 1 runs out of range
    ratios, metrics, _ = limit_ratios(Line(1.0), TIMES, CartesianLimits(), PANDA_LIMITS,
                                      lambda q: J, q0)
    assert metrics["joint_position_outside"]
    assert ratios["joint 1 position range"] == (math.inf, 0)
    with pytest.raises(ValueError, match="q0_rad"):
        limit_ratios(Line(1.0), TIMES, CartesianLimits(), PANDA_LIMITS, lambda q: J, None)
    with pytest.raises(ValueError, match="3xn or 6xn"):
        limit_ratios(Line(1.0), TIMES, CartesianLimits(), PANDA_LIMITS, np.eye(4), None)


def test_the_slow_down_is_the_worst_ratio_to_its_power():
    assert limit_slow_down_factor({"a": (0.5, 1)}) == 1.0
    assert limit_slow_down_factor({"v": (1.5, 1), "a": (4.0, 2)}) == pytest.approx(2.0)
    assert limit_slow_down_factor({"range": (math.inf, 0), "v": (0.1, 1)}) == math.inf
    assert limit_slow_down_factor({}) == 1.0
