"""The controller core with ``profile: tuned`` (OSC) and ``law: admittance``, without ROS.

The plant is test_controller_core's 3 kg point mass (``tau[:3]`` is the force, ``M = m I``),
so the expected figures follow from the gains: a push ``f`` deflects the tuned profile by
``f / (m Kp)`` (``(1 + k_smoothen) f / (m Kp)`` in compliance's stiffness mode); the
admittance moves at ``(|f| - dead band) / D_v``.
"""
import numpy as np
import pytest

from unit.features.controller.test_controller_core import START, controller, make, run

from panda_sim.features.controller.controller_config import (resolve_tuning_values,
                                                             tuning_from_values)

M_KG = 3.0
KP = 1600.0


def test_tuned_step_goal_is_shaped_and_a_push_deflects_by_f_over_m_kp():
    ctrl, plant = controller(profile="tuned")
    goal = START + [0.05, 0.0, 0.0]
    assert ctrl.request_goal(goal, np.quaternion(1, 0, 0, 0)).accepted
    log = []
    run(ctrl, plant, 1.0, record=log)
    x = np.array([p[0] for _, p, _ in log])
    # 5 cm at 1 m/s^2 and 0.15 m/s take d / v + v / a = 0.48 s
    arrived = next(t for t, p, _ in log if abs(p[0] - goal[0]) < 0.5e-3)
    assert 0.4 < arrived < 0.6
    assert x.max() < goal[0] + 0.3e-3                       # no overshoot
    run(ctrl, plant, 1.0, force=lambda t: np.array([0.0, 0.0, -5.0]))
    assert plant.x[2] - goal[2] == pytest.approx(-5.0 / (M_KG * KP), rel=0.03)
    # the thesis profile on the same push: 5 N / 50 N/m = 10 cm (not waited for here)
    ctrl_t, plant_t = controller()
    run(ctrl_t, plant_t, 2.0, force=lambda t: np.array([0.0, 0.0, -5.0]))
    assert START[2] - plant_t.x[2] > 20 * 5.0 / (M_KG * KP)


def test_tuned_path_uses_the_feed_forward_and_starts_from_rest():
    ctrl, plant = controller(profile="tuned", goal_source="path", path_type="true_circle",
                             path_params={"center_m": [0.307, 0.0, 0.64], "radius_m": 0.05,
                                          "lap_duration_s": 2.0, "laps": 1},
                             path_loop=False)
    log = []
    run(ctrl, plant, 3.5, record=log)
    # the approach is shaped too: never more than a millimetre off the reference
    errs = np.array([np.linalg.norm(r.goal_position_m - p) for _, p, r in log])
    assert ctrl.runner.phase == "done"
    # the feed-forward: the point mass follows a 2 s circle to a fraction of a millimetre,
    # where the thesis's PD (no feed-forward) trails it by centimetres
    lap = [np.linalg.norm(r.goal_position_m - p) for t, p, r in log if t > 1.5]
    assert np.sqrt(np.mean(np.square(lap))) < 0.3e-3, max(lap)
    assert errs.max() < 1e-3
    ctrl_t, plant_t = controller(goal_source="path", path_type="true_circle",
                                 path_params={"center_m": [0.307, 0.0, 0.64], "radius_m": 0.05,
                                              "lap_duration_s": 2.0, "laps": 1},
                                 path_loop=False)
    log_t = []
    run(ctrl_t, plant_t, 3.5, record=log_t)
    assert max(np.linalg.norm(r.goal_position_m - p) for t, p, r in log_t if t > 1.5) > 10e-3


def test_compliance_on_the_tuned_profile_holds_stiffly_and_still_switches():
    ctrl, plant = controller("compliance", profile="tuned")
    run(ctrl, plant, 1.5, force=lambda t: np.array([5.0, 0.0, 0.0]))
    assert ctrl.mode == "stiffness"
    k_smoothen = ctrl.tuning.compliance.k_smoothen
    assert plant.x[0] - START[0] == pytest.approx((1 + k_smoothen) * 5.0 / (M_KG * KP), rel=0.05)
    rec = []
    run(ctrl, plant, 1.0, force=lambda t: np.array([40.0, 0.0, 0.0]), record=rec)
    modes = [r.mode for _, _, r in rec]
    assert "force" in modes and plant.x[0] - START[0] > 0.05    # the operator moves it
    run(ctrl, plant, 3.0)
    assert ctrl.mode == "stiffness"
    assert np.linalg.norm(plant.x - START) < 5e-3                # returned


def test_admittance_follows_the_force_and_stops_at_the_security_threshold():
    ctrl, plant = controller("admittance", admittance_force_time_constant_s=0.0)
    rec = []
    run(ctrl, plant, 2.0, force=lambda t: np.array([0.0, 13.0, 0.0]), record=rec)
    v_arm = (rec[-1][1][1] - rec[-101][1][1]) / 0.1
    assert v_arm == pytest.approx((13.0 - 3.0) / 50.0, rel=0.03)   # under the 0.25 m/s cap
    assert rec[-1][2].mode == "guiding"
    # the marker cannot move it: the operator's force does
    res = ctrl.request_goal(START + [0.1, 0.0, 0.0], np.quaternion(1, 0, 0, 0))
    assert res.accepted and "orientation" in res.message
    stop = []
    run(ctrl, plant, 0.01, force=lambda t: np.array([0.0, 250.0, 0.0]), record=stop)
    assert stop[-1][2].mode == "safety_stop" and ctrl.mode == "safety_stop"
    assert any("SAFETY_STOP" in e for _, _, r in stop for e in r.events)
    t_stop, x_stop = next((t, x) for t, x, r in stop if r.mode == "safety_stop")
    # the pose of the stop is held: its goal; 250 N for 10 ms (a step, f t^2 / 2 m = 4.2 mm
    # on the free 3 kg) moves it by millimetres
    np.testing.assert_allclose(stop[-1][2].goal_position_m, ctrl.stop_hold.position_m)
    assert np.linalg.norm(plant.x - x_stop) < 5e-3
    run(ctrl, plant, 1.0)
    assert ctrl.mode == "safety_stop" and np.linalg.norm(plant.v) < 1e-3
    assert np.linalg.norm(plant.x - ctrl.stop_hold.position_m) < 1e-4   # back on it
    assert ctrl.clear_stop() and ctrl.mode == "guiding"


@pytest.mark.parametrize("bad, needle", [
    (dict(osc_kp_pos_per_s2=-1.0), "kp_pos_per_s2"),
    (dict(osc_kd_ori_per_s=float("nan")), "osc_kd_ori_per_s"),
    (dict(admittance_mass_kg=0.0), "admittance_mass_kg"),
    (dict(admittance_damping_nspm=-50.0), "admittance_damping_nspm"),
    (dict(admittance_dead_band_n=60.0, security_threshold_n=50.0), "security_threshold_n"),
    (dict(osc_kp_pos_per_s2=1e9), r"osc_kp_pos_per_s2 must be in \[0, 100000\]"),
])
def test_bad_osc_and_admittance_values_are_refused(bad, needle):
    cfg, tuning, _ = make("admittance")
    values = dict(tuning.values)
    values.update(bad)
    with pytest.raises(ValueError, match=needle):
        tuning_from_values(values, cfg)


def test_reconfigured_osc_gains_change_the_stiffness():
    ctrl, plant = controller(profile="tuned")
    cfg = ctrl.config
    values = resolve_tuning_values({"osc_kp_pos_per_s2": 400.0, "osc_kd_pos_per_s": 40.0},
                                   cfg.compliance_profile)
    assert ctrl.apply_tuning(tuning_from_values(values, cfg)) is None
    run(ctrl, plant, 1.5, force=lambda t: np.array([0.0, 5.0, 0.0]))
    assert plant.x[1] - START[1] == pytest.approx(5.0 / (M_KG * 400.0), rel=0.03)


def test_tuned_goal_outside_the_sphere_ends_on_its_surface_never_beyond():
    ctrl, plant = controller(profile="tuned", workspace_enabled=True)
    r = ctrl.request_goal(START + [0.0, 0.8, 0.0], np.quaternion(1, 0, 0, 0))
    assert r.accepted and r.clamped
    record = []
    run(ctrl, plant, 5.0, record=record)      # 0.5 m at 0.15 m/s: about 3.5 s
    beyond = max(np.linalg.norm(x - START) - 0.5 for _, x, _ in record)
    assert beyond < 0.2e-3, f"{beyond * 1e3:.2f} mm beyond the surface"
    assert abs(np.linalg.norm(plant.x - START) - 0.5) < 0.2e-3
    # the shaped reference asks about m a_max (3 N), not m Kp 0.5 m (2400 N)
    forces = [np.linalg.norm(r.wrench_6[:3]) for _, _, r in record]
    assert max(forces) < 2.0 * M_KG * 1.0 + 5.0
