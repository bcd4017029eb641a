"""The start-up checks: a path against the Panda's limits and the PD's tracking, the control
period against the damping in use (``2 m_min / D``).

The arm is test_controller_core's point mass (``J`` maps six joints onto the task space,
``M = m I``), so its Cartesian inertia is ``m`` in every direction.
"""
import math
from collections import namedtuple

import numpy as np
import pytest

from unit.features.controller.test_controller_core import PointMass, make

from panda_sim.features.controller.control_period_checks import (check_path,
                                                                 damping_period_limits_s,
                                                                 period_warning)
from panda_sim.features.paths import time_scaled


def test_damping_period_limits_warn_when_states_come_too_slowly():
    cfg, tuning, _ = make("compliance")
    plant = PointMass(mass_kg=4.0)
    limits = damping_period_limits_s(cfg, tuning, plant.snap())
    limit_s, d, m = limits["force_damping_nspm"]
    assert limit_s == pytest.approx(2.0 * 4.0 / 400.0) and d == 400.0 and m == pytest.approx(4.0)
    assert period_warning(limits, 1e-3) is None
    assert "force_damping_nspm" in period_warning(limits, 0.05)


# ----------------------------------------------------------------------------- the period

def test_the_pd_limit_is_two_m_over_d_pos_and_a_fine_period_gives_no_warning():
    cfg, tuning, _ = make("pd", d_pos=20.0)
    limits = damping_period_limits_s(cfg, tuning, PointMass(mass_kg=3.0).snap())
    assert set(limits) == {"d_pos"}
    limit_s, d, m = limits["d_pos"]
    assert (d, limit_s, m) == (20.0, pytest.approx(0.3), pytest.approx(3.0))
    assert period_warning(limits, 1e-3) is None
    assert period_warning(limits, 0.299) is None
    message = period_warning(limits, 0.3)                 # at the limit: unstable
    assert message and "d_pos = 20 N s/m" in message and "300.0 ms" in message


def test_the_lightest_cartesian_direction_sets_the_limit():
    cfg, tuning, _ = make("pd", d_pos=10.0)
    snap = PointMass().snap()
    snap = snap._replace(mass_matrix=np.diag([5.0, 1.5, 8.0, 1.0, 1.0, 1.0, 1.0]))
    limit_s, _, m_min = damping_period_limits_s(cfg, tuning, snap)["d_pos"]
    assert m_min == pytest.approx(1.5) and limit_s == pytest.approx(2.0 * 1.5 / 10.0)


def test_the_smallest_limit_is_the_one_warned_about():
    limits = {"a_nspm": (0.5, 4.0, 1.0), "b_nspm": (0.02, 100.0, 1.0),
              "c_nspm": (math.inf, 0.0, 1.0)}
    assert period_warning(limits, 0.019) is None
    message = period_warning(limits, 0.03)
    assert "b_nspm" in message and "a_nspm" not in message
    assert period_warning({}, 10.0) is None


def test_zero_damping_never_limits_the_period():
    cfg, tuning, _ = make("pd", d_pos=0.0)
    limits = damping_period_limits_s(cfg, tuning, PointMass().snap())
    assert limits["d_pos"][0] == math.inf
    assert period_warning(limits, 1.0) is None


@pytest.mark.parametrize("law, overrides, expected", [
    ("pd", {}, {"d_pos"}),
    ("pd", {"workspace_enabled": True}, {"d_pos", "wall_damping_nspm"}),
    ("pd", {"workspace_enabled": True, "workspace_mode": "goal_only"}, {"d_pos"}),
    ("compliance", {}, {"d_pos", "force_damping_nspm", "brake_damping_nspm"}),
    ("admittance", {}, {"brake_damping_nspm"}),
    ("pd", {"profile": "tuned"}, set()),
])
def test_each_damping_in_use_is_checked(law, overrides, expected):
    cfg, tuning, _ = make(law, **overrides)
    limits = damping_period_limits_s(cfg, tuning, PointMass().snap())
    assert set(limits) == expected
    for name, (limit_s, d, m) in limits.items():
        assert limit_s == pytest.approx(2.0 * m / d), name


def test_an_inertia_that_cannot_be_computed_gives_no_limits():
    cfg, tuning, _ = make("pd")
    snap = PointMass().snap()
    assert damping_period_limits_s(cfg, tuning, snap._replace(mass_matrix=np.zeros((7, 7)))) == {}
    assert damping_period_limits_s(cfg, tuning, snap._replace(jacobian=np.zeros((6, 7)))) == {}


# ----------------------------------------------------------------------------- the path

PathCase = namedtuple("PathCase", "scale ok limit_violation tracking_problem")


@pytest.mark.parametrize("case", [PathCase(1.0, True, False, False),
                                  PathCase(0.2, False, False, True),
                                  PathCase(0.05, False, True, True)])
def test_the_thesis_circle_is_feasible_and_sped_up_it_is_not(case):
    cfg, tuning, path = make("pd", goal_source="path")
    path = path if case.scale == 1.0 else time_scaled(path, case.scale)
    result = check_path(path, PointMass().snap(), tuning, cfg.path_max_contour_error_m)
    assert (result.ok, result.limit_violation, result.tracking_problem) == case[1:]
    assert bool(result.reasons) == (not result.ok)


def test_without_tracking_only_the_limits_are_checked():
    cfg, tuning, path = make("pd", goal_source="path")
    snap = PointMass().snap()
    trails = time_scaled(path, 0.2)                     # within the limits, the PD trails it
    assert not check_path(trails, snap, tuning, cfg.path_max_contour_error_m).ok
    assert check_path(trails, snap, tuning, cfg.path_max_contour_error_m, tracking=False).ok
    too_fast = time_scaled(path, 0.05)
    result = check_path(too_fast, snap, tuning, cfg.path_max_contour_error_m, tracking=False)
    assert not result.ok and result.limit_violation and not result.tracking_problem
    assert "exceeds the Panda's limit" in result.reasons[0]


def test_a_looser_contour_tolerance_accepts_a_trailing_pd():
    cfg, tuning, path = make("pd", goal_source="path")
    trails = time_scaled(path, 0.2)                     # predicted 63 mm off the curve
    assert check_path(trails, PointMass().snap(), tuning, 0.1).ok
