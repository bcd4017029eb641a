"""The tracking-law interface: chosen from the configuration, the two laws interchangeable.

The plant is test_controller_core's point mass. The recorded figures at the end are the
composition's torques on a fixed scenario per profile and law (sums over 800 cycles and the
modes visited); they change only when a law or the composition changes what it commands.
"""
from collections import namedtuple

import numpy as np
import pytest

from unit.features.controller.test_controller_core import START, PointMass, controller, make

from panda_sim.features.controller.control_period_checks import damping_period_limits_s
from panda_sim.features.operational_space_control import OperationalSpaceController
from panda_sim.features.task_space_control import TaskSpaceController
from panda_sim.model.operational_space import (cartesian_inertia,
                                               dynamically_consistent_null_space)
from panda_sim.features.tracking_law import OperationalSpaceLaw, PdLaw, tracking_law_type

Snap = namedtuple("Snap", "time_s T_base_ee twist jacobian mass_matrix coriolis_nm")
Q_ID = np.quaternion(1, 0, 0, 0)


def state(t=0.0, x=START + [0.01, -0.02, 0.005], seed=0):
    rng = np.random.default_rng(seed)
    T = np.eye(4)
    T[:3, 3] = x
    J = np.zeros((6, 7))
    J[:6, :6] = np.eye(6)
    J += rng.normal(scale=0.05, size=(6, 7))
    A = rng.normal(scale=0.2, size=(7, 7))
    return Snap(t, T, rng.normal(scale=0.05, size=6), J, 3.0 * np.eye(7) + A @ A.T,
                rng.normal(scale=0.5, size=7))


@pytest.mark.parametrize("profile, law, expected", [
    ("thesis", "pd", PdLaw), ("thesis", "compliance", PdLaw),
    ("thesis", "admittance", OperationalSpaceLaw), ("tuned", "pd", OperationalSpaceLaw),
    ("tuned", "compliance", OperationalSpaceLaw), ("tuned", "admittance", OperationalSpaceLaw)])
def test_the_configuration_chooses_the_law_once(profile, law, expected):
    ctrl, _ = controller(law, profile=profile)
    assert tracking_law_type(ctrl.config) is expected
    assert type(ctrl.law) is expected


def test_the_pd_law_is_the_libraries_pd():
    cfg, tuning, _ = make("pd")
    law = PdLaw(cfg, tuning)
    law.restart(START, Q_ID)
    lib = TaskSpaceController(tuning.gains)
    lib.set_goal(START, Q_ID)
    s = state()
    assert np.array_equal(law.torques(s, s.time_s), lib.torques(s.T_base_ee, s.twist, s.jacobian))
    # the wrench towards the goal is the one the torques realise (no workspace)
    assert np.array_equal(law.wrench(s, s.time_s), law.last_wrench_6)
    assert law.bias_torques(s) is None and law.settled_on(START + 1.0)


def test_the_operational_space_law_is_the_libraries_and_adds_the_coriolis_torques():
    cfg, tuning, _ = make("pd", profile="tuned")
    laws = [OperationalSpaceLaw(cfg, tuning) for _ in range(2)]
    for law in laws:
        law.restart(START, Q_ID)
    lib = OperationalSpaceController(tuning.osc, limits=cfg.reference_limits)
    lib.set_goal(START, Q_ID)
    s = state()
    ff = (np.array([0.1, 0.0, 0.0]), np.array([0.0, 0.5, 0.0]))
    tau = laws[0].torques(s, s.time_s, ff)
    assert np.array_equal(tau, lib.torques(s.T_base_ee, s.twist, s.jacobian, s.mass_matrix,
                                           s.coriolis_nm, time_s=s.time_s, velocity_ff_3=ff[0],
                                           acceleration_ff_3=ff[1]))
    wrench = laws[1].wrench(s, s.time_s, START, ff)
    assert np.allclose(tau, wrench @ s.jacobian + laws[1].bias_torques(s), rtol=0, atol=1e-12)
    assert np.array_equal(laws[1].bias_torques(s), s.coriolis_nm)


def test_the_pd_reuses_its_kinematic_null_space_projector_for_10_ms():
    cfg, tuning, _ = make("pd")
    law = PdLaw(cfg, tuning)
    s = state()
    first = law.null_space_projector(1.0, s.jacobian)
    assert law.null_space_projector(1.0 + 0.009, state(seed=1).jacobian) is first
    assert law.null_space_projector(1.0 + 0.011, s.jacobian) is not first
    assert np.allclose(s.jacobian @ first, 0.0, atol=1e-3)


def test_the_operational_space_projector_comes_from_its_last_cycle():
    cfg, tuning, _ = make("pd", profile="tuned")
    law = OperationalSpaceLaw(cfg, tuning)
    law.restart(START, Q_ID)
    s = state()
    assert law.null_space_projector(0.0, s.jacobian) is None
    law.torques(s, s.time_s)
    N_T = law.null_space_projector(0.0, s.jacobian)
    Lambda, Minv_Jt = cartesian_inertia(s.jacobian, s.mass_matrix)
    assert np.array_equal(N_T, dynamically_consistent_null_space(s.jacobian, Lambda, Minv_Jt))


def test_the_rate_and_damping_checks_follow_the_law():
    assert OperationalSpaceLaw.rate_warning(250.0) and "1 kHz" in \
        OperationalSpaceLaw.rate_warning(250.0)
    assert OperationalSpaceLaw.rate_warning(1000.0) is None
    assert OperationalSpaceLaw.rate_warning(0.0) is None       # the state rate
    assert PdLaw.rate_warning(100.0) is None
    cfg, tuning, _ = make("pd")
    assert PdLaw.damping_terms(tuning) == {"d_pos": tuning.gains.d_pos}
    assert OperationalSpaceLaw.damping_terms(tuning) == {}
    snap = PointMass().snap()
    assert "d_pos" in damping_period_limits_s(cfg, tuning, snap)
    cfg_t, tuning_t, _ = make("pd", profile="tuned")
    assert damping_period_limits_s(cfg_t, tuning_t, snap) == {}
    assert PdLaw.checks_path_tracking and not OperationalSpaceLaw.checks_path_tracking


def fingerprint(profile, law):
    """A 40 N push (cycles 50 .. 450), then a goal step (cycle 600), the posture terms on:
    the torques' sums and the modes visited."""
    ctrl, plant = controller(law, profile=profile)
    rng = np.random.default_rng(7)
    weights = np.arange(1.0, 8.0)
    total_abs, total_weighted, modes = 0.0, 0.0, []
    for k in range(800):
        if k == 600:
            assert ctrl.request_goal(START + [0.02, -0.01, 0.01], Q_ID).accepted
        f = np.array([0.0, 40.0, -5.0]) if 50 <= k < 450 else np.zeros(3)
        r = ctrl.step(plant.snap(), f, rng.normal(scale=0.3, size=7),
                      rng.normal(scale=0.1, size=7))
        total_abs += float(np.abs(r.tau_nm).sum())
        total_weighted += float(r.tau_nm @ weights)
        if not modes or modes[-1] != r.mode:
            modes.append(r.mode)
        plant.step(r.tau_nm, f)
    return total_abs, total_weighted, modes


#: recorded from the composition (sum |tau|, sum tau . (1 .. 7), modes) on the scenario above
RECORDED = {
    ("thesis", "pd"): (25444.327796483314, -32817.362139380566, [None]),
    ("thesis", "compliance"): (20101.52741833369, -25479.613992607006,
                               ["stiffness", "force", "returning"]),
    ("thesis", "admittance"): (20041.26818765278, -25230.281326309327, ["guiding"]),
    ("tuned", "pd"): (21696.88277011049, -24981.065197664768, [None]),
    ("tuned", "compliance"): (20535.392429516676, -25562.926678870055,
                              ["stiffness", "force", "returning"]),
    ("tuned", "admittance"): (20041.26818765278, -25230.281326309327, ["guiding"]),
}


@pytest.mark.parametrize("profile, law", sorted(RECORDED))
def test_the_composition_commands_the_recorded_torques(profile, law):
    total_abs, total_weighted, modes = fingerprint(profile, law)
    expected_abs, expected_weighted, expected_modes = RECORDED[profile, law]
    assert modes == expected_modes
    assert (total_abs, total_weighted) == pytest.approx((expected_abs, expected_weighted),
                                                        rel=1e-9)


def test_the_thesis_law_says_what_it_does_on_the_realistic_plant_only():
    note = PdLaw.plant_note("realistic")
    assert "static friction" in note and "profile:=tuned" in note
    assert PdLaw.plant_note("identified") is None and PdLaw.plant_note(None) is None
    assert OperationalSpaceLaw.plant_note("realistic") is None
