"""The controller node's logic without ROS: pacing, goals, workspace, path, compliance.

The plant is a point mass whose Jacobian maps the first six joints one to one onto the task
space (``tau = J^T F`` is ``F``), so injected external forces and the expected figures follow
from the gains alone: PD equilibrium ``x = goal``, damped force-mode speed
``(1 + k_force) f / D``, wall stop at ``f / k_wall`` beyond the boundary.
"""
import math
import os
import xml.etree.ElementTree as ET
from collections import namedtuple

import numpy as np
import pytest
import yaml

from panda_sim.features.controller.controller_core import FeatureController, opposing_force_n
from panda_sim.model.operational_space import cartesian_inertia
from panda_sim.features.controller.controller_config import (STATIC_DEFAULTS, TUNING_DEFAULTS,
                                                             config_from_params,
                                                             resolve_tuning_values,
                                                             tuning_from_values)
from panda_sim.features.paths import path_from_params

ROOT = os.path.join(os.path.dirname(__file__), "..", "..", "..", "..")
Snap = namedtuple("Snap", "time_s T_base_ee twist jacobian mass_matrix")
J = np.zeros((6, 7))
J[:6, :6] = np.eye(6)
START = np.array([0.307, 0.0, 0.59])


def make(law="pd", **overrides):
    params = dict(law=law, **overrides)
    cfg = config_from_params(params)
    raw = {k: v for k, v in overrides.items() if k in TUNING_DEFAULTS}
    tuning = tuning_from_values(resolve_tuning_values(raw, cfg.compliance_profile), cfg)
    path = path_from_params(cfg.path_dict) if cfg.goal_source == "path" else None
    return cfg, tuning, path


class PointMass:
    """A 3 kg point mass at START, orientation fixed at identity, stepped at 1 kHz."""

    def __init__(self, mass_kg=3.0, start=START):
        self.m = mass_kg
        self.x = np.array(start, dtype=float)
        self.v = np.zeros(3)
        self.t = 0.0

    def snap(self):
        T = np.eye(4)
        T[:3, 3] = self.x
        return Snap(self.t, T, np.concatenate([self.v, np.zeros(3)]), J, self.m * np.eye(7))

    def step(self, tau, force_n, dt=1e-3):
        a = (np.asarray(tau[:3]) + force_n) / self.m
        self.v = self.v + a * dt
        self.x = self.x + self.v * dt
        self.t += dt


def run(ctrl, plant, seconds, force=lambda t: np.zeros(3), record=None):
    for _ in range(int(round(seconds * 1000))):
        s = plant.snap()
        f = force(plant.t)
        if ctrl.due(s.time_s):
            r = ctrl.step(s, f)
            if record is not None:
                record.append((plant.t, plant.x.copy(), r))
        plant.step(ctrl.held_tau_nm, f)


def controller(law="pd", plant=None, **overrides):
    cfg, tuning, path = make(law, **overrides)
    plant = plant or PointMass()
    return FeatureController(cfg, tuning, plant.snap().T_base_ee, path), plant


# ----------------------------------------------------------------------------- pacing

def test_held_command_is_repeated_between_computed_cycles():
    ctrl, plant = controller(rate_hz=100.0)
    ctrl.request_goal(START + [0.05, 0.0, 0.0], np.quaternion(1, 0, 0, 0))
    computed = []
    for k in range(30):
        s = plant.snap()
        computed.append(ctrl.due(s.time_s))
        if computed[-1]:
            ctrl.step(s, np.zeros(3))
        plant.step(ctrl.held_tau_nm, np.zeros(3))
    assert sum(computed) == 3


# ----------------------------------------------------------------------------- PD and goals

def test_pd_reaches_a_marker_goal_and_refuses_bad_ones():
    ctrl, plant = controller()
    goal = START + np.array([0.10, 0.15, -0.10])
    assert ctrl.request_goal(goal, np.quaternion(1, 0, 0, 0)).accepted
    run(ctrl, plant, 8.0)
    assert np.linalg.norm(plant.x - goal) < 1e-3
    for bad in ([math.nan, 0.0, 0.5], [0.1, math.inf, 0.5], [0.1, 0.2]):
        r = ctrl.request_goal(bad, np.quaternion(1, 0, 0, 0))
        assert not r.accepted and "previous goal kept" in r.message
    r = ctrl.request_goal(START, np.quaternion(0, 0, 0, 0))
    assert not r.accepted and "norm" in r.message
    np.testing.assert_allclose(ctrl.final_goal_position_m, goal)


def test_a_goal_outside_the_sphere_is_clamped_and_the_wall_keeps_the_arm_inside():
    ctrl, plant = controller(workspace_enabled=True)
    far = START + np.array([0.0, 0.8, 0.0])
    r = ctrl.request_goal(far, np.quaternion(1, 0, 0, 0))
    assert r.accepted and r.clamped and "outside" in r.message
    np.testing.assert_allclose(r.position_m, START + [0.0, 0.5, 0.0], atol=1e-9)
    record = []
    run(ctrl, plant, 10.0, record=record)
    beyond = max(np.linalg.norm(x - START) - 0.5 for _, x, _ in record)
    assert beyond < 1e-3, f"{beyond * 1e3:.2f} mm beyond the surface"
    assert abs(np.linalg.norm(plant.x - START) - 0.5) < 2e-3


def test_goal_only_mode_overshoots_the_surface_the_thesis_drawback():
    ctrl, plant = controller(workspace_enabled=True, workspace_mode="goal_only")
    ctrl.request_goal(START + [0.0, 0.8, 0.0], np.quaternion(1, 0, 0, 0))
    record = []
    run(ctrl, plant, 6.0, record=record)
    assert max(np.linalg.norm(x - START) - 0.5 for _, x, _ in record) > 0.01


def test_reject_policy_keeps_the_previous_goal():
    ctrl, _ = controller(workspace_enabled=True, workspace_goal_policy="reject")
    r = ctrl.request_goal(START + [0.0, 0.8, 0.0], np.quaternion(1, 0, 0, 0))
    assert not r.accepted and "outside the workspace" in r.message
    np.testing.assert_allclose(ctrl.final_goal_position_m, START)


def test_union_region_goals_go_via_legal_waypoints():
    region = {"type": "union", "pieces": [
        {"type": "box", "min": [0.2, -0.05, 0.5], "max": [0.4, 0.3, 0.7]},
        {"type": "box", "min": [0.2, 0.2, 0.5], "max": [0.4, 0.3, 0.9]}]}
    ctrl, plant = controller(workspace_enabled=True, workspace_region=region)
    goal = np.array([0.3, 0.25, 0.85])
    r = ctrl.request_goal(goal, np.quaternion(1, 0, 0, 0), plant.x.copy())
    assert r.accepted and "waypoint" in r.message
    record = []
    run(ctrl, plant, 14.0, record=record)
    assert np.linalg.norm(plant.x - goal) < 2e-3
    assert max(ctrl.region.distance_to_boundary(x) for _, x, _ in record) < 2e-3


def test_fixed_goal_source():
    ctrl, plant = controller(goal_source="fixed", fixed_goal_position_m=[0.4, 0.1, 0.5])
    run(ctrl, plant, 8.0)
    assert np.linalg.norm(plant.x - [0.4, 0.1, 0.5]) < 1e-3


# ----------------------------------------------------------------------------- paths

def test_path_approaches_its_start_then_tracks_as_predicted():
    from panda_sim.features.tracking_prediction import predict_tracking
    ctrl, plant = controller(goal_source="path", path_loop=False)
    while ctrl.runner.phase == "approach":
        run(ctrl, plant, 0.1)
    record = []
    run(ctrl, plant, 10.0, record=record)
    assert ctrl.runner.phase == "done"
    errors = np.array([np.linalg.norm(r.goal_position_m - x) for _, x, r in record])
    prediction = predict_tracking(ctrl.runner.path, 50.0, 10.0, 3.0)
    predicted = prediction.error_m[prediction.time_s <= 10.0]
    # the approach leaves the mass within 5 mm of the start, not at rest on it
    assert errors.max() < prediction.max_error_m + 5e-3
    assert np.sqrt(np.mean(errors ** 2)) == pytest.approx(np.sqrt(np.mean(predicted ** 2)),
                                                          rel=0.1, abs=1e-3)


# ----------------------------------------------------------------------------- compliance

def push(f_n, t0, t1):
    f = np.asarray(f_n, dtype=float)
    return lambda t: f if t0 <= t < t1 else np.zeros(3)


def modes_of(record):
    out = []
    for _, _, r in record:
        if not out or out[-1] != r.mode:
            out.append(r.mode)
    return out


def test_small_push_stays_in_stiffness_mode_and_yields_by_the_gains():
    ctrl, plant = controller("compliance")
    record = []
    run(ctrl, plant, 2.5, force=push([0.0, 5.0, 0.0], 0.5, 2.5), record=record)
    assert modes_of(record) == ["stiffness"]
    # equilibrium P dx = (1 + k_smoothen) f
    expected = (1.0 + 0.1) * 5.0 / 50.0
    assert plant.x[1] - START[1] == pytest.approx(expected, rel=0.15)


def test_a_40_n_push_switches_to_force_mode_and_the_arm_returns_after_release():
    ctrl, plant = controller("compliance")
    record = []
    run(ctrl, plant, 1.5, force=push([0.0, 40.0, 0.0], 0.1, 1.5), record=record)
    assert modes_of(record) == ["stiffness", "force"]
    v_ss = (1.0 + 1.2) * 40.0 / 400.0  # damped force mode, below the 0.25 m/s limit
    assert plant.v[1] == pytest.approx(v_ss, rel=0.05)
    run(ctrl, plant, 12.0, record=record)
    assert modes_of(record) == ["stiffness", "force", "returning", "stiffness"]
    assert np.linalg.norm(plant.x - START) < 5e-3


def test_a_force_ramp_past_the_security_threshold_is_a_latched_stop_that_holds():
    ctrl, plant = controller("compliance")
    threshold_n = ctrl.tuning.compliance.force_filter.security_threshold_n
    assert threshold_n == 80.0                                  # the damped profile's
    record = []
    # -1000 N/s on z up to 120 N (0.12 s), held until 0.5 s, then released
    ramp = lambda t: np.array([0.0, 0.0, -min(1000.0 * t, 120.0) if t < 0.5 else 0.0])  # noqa
    run(ctrl, plant, 1.0, force=ramp, record=record)
    assert modes_of(record) == ["stiffness", "safety_stop"]     # before the 0.3 s detection
    t_stop, x_stop = next((t, x) for t, x, r in record if r.mode == "safety_stop")
    assert 1000.0 * t_stop == pytest.approx(threshold_n, abs=1.0)
    # the thesis's 50 N/m PD let the arm sag before the stop: it arrives at the stop at
    # 80 N * 0.08 s / 2 / 3 kg = 1.07 m/s and brakes at 10 m/s^2 to rest v^2 / 20 = 5.7 cm
    # further on; there it is held while 120 N still push (a brake would let 120 N carry 3 kg
    # away at f / D = 0.3 m/s for as long as they push)
    rest = ctrl.stop_hold.position_m
    assert np.linalg.norm(rest - x_stop) == pytest.approx(1.07 ** 2 / 20.0, rel=0.1)
    held = [np.linalg.norm(x - rest) for t, x, r in record if t_stop + 0.3 <= t < 0.5]
    assert max(held) < 1e-3
    assert np.linalg.norm(plant.x - rest) < 1e-4                 # released: back on the pose
    run(ctrl, plant, 1.0, record=record)
    assert modes_of(record)[-1] == "safety_stop"                # latched after the release
    assert np.linalg.norm(plant.x - rest) < 1e-4
    assert ctrl.clear_stop()
    run(ctrl, plant, 8.0, record=record)
    assert modes_of(record)[-2:] == ["returning", "stiffness"]
    assert not ctrl.stop_hold.latched


def _first_stop(record):
    """The cycle before the stop, the stop's first cycle (their results) and the velocity the
    controller saw at the stop (the point mass's: x_k = x_k-1 + v_k dt)."""
    i = next(i for i, (_, _, r) in enumerate(record) if r.mode == "safety_stop")
    (t0, x0, before), (t1, x1, first) = record[i - 1], record[i]
    return before, first, (x1 - x0) / (t1 - t0)


def _braking_force_n(ctrl, plant, velocity_mps):
    """The hold's first linear force without an integral: its braking curve's deceleration
    from ``velocity_mps`` on the point mass's Cartesian inertia (Kp e = 0 and v_r = v at the
    latch)."""
    Lambda, _ = cartesian_inertia(J, plant.m * np.eye(7))
    speed = float(np.linalg.norm(velocity_mps))
    decel = ctrl.stop_hold.gains.stop_deceleration_mps2
    a_r = -decel * np.asarray(velocity_mps) / speed if speed else np.zeros(3)
    return (Lambda @ np.concatenate([a_r, np.zeros(3)]))[:3]


def test_a_stop_from_force_mode_starts_with_the_force_that_mode_opposed_the_push_with():
    # 60 N along y: force mode (after the 0.3 s detection) yielding at its limit; then 100 N:
    # the stop; the hold's first force is that mode's last force (what of it opposed the push)
    # plus the braking curve's, so the push is not handed to the arm
    ctrl, plant = controller("compliance")
    record = []
    run(ctrl, plant, 1.0, force=lambda t: np.array([0.0, 60.0 if t < 0.8 else 100.0, 0.0]),
        record=record)
    before, first, v = _first_stop(record)
    assert before.mode == "force"
    carried = opposing_force_n(before.wrench_6[:3], before.filtered_force_n)
    assert carried[1] < -50.0                       # it opposed the 60 N push
    np.testing.assert_allclose(first.wrench_6[:3], carried + _braking_force_n(ctrl, plant, v),
                               atol=1e-6)


def test_a_stop_from_stiffness_mode_starts_without_a_handed_over_force():
    # a fast ramp reaches 80 N before the detection delay: the stop comes from stiffness, and
    # the hold's first force is its braking alone (the spring's transient is not carried)
    ctrl, plant = controller("compliance")
    record = []
    run(ctrl, plant, 0.2, force=lambda t: np.array([0.0, 0.0, -min(1000.0 * t, 120.0)]),
        record=record)
    before, first, v = _first_stop(record)
    assert before.mode == "stiffness"
    np.testing.assert_allclose(first.wrench_6[:3], _braking_force_n(ctrl, plant, v), atol=1e-6)


def test_the_force_handed_over_is_what_opposes_the_push():
    push = np.array([0.0, 60.0, 0.0])
    np.testing.assert_allclose(opposing_force_n([1.0, -50.0, 2.0], push), [1.0, -50.0, 2.0])
    np.testing.assert_allclose(opposing_force_n([1.0, 30.0, 2.0], push), [1.0, 0.0, 2.0])
    np.testing.assert_allclose(opposing_force_n([1.0, 30.0, 2.0], np.zeros(3)), [1.0, 30.0, 2.0])


def test_a_stop_holds_where_the_arm_is_after_the_robot_was_away():
    # a reflex moved the stopped arm (here: teleported 5 cm); the node calls hold_here() when
    # the robot takes commands again: the stop stays latched and holds the new pose
    ctrl, plant = controller("compliance")
    run(ctrl, plant, 0.05, force=lambda t: np.array([0.0, 100.0, 0.0]))
    assert ctrl.mode == "safety_stop"
    run(ctrl, plant, 0.5)
    plant.x = plant.x + np.array([0.0, 0.05, 0.0])
    plant.v = np.zeros(3)
    moved = plant.x.copy()
    ctrl.hold_here()
    record = []
    run(ctrl, plant, 0.5, record=record)
    assert ctrl.mode == "safety_stop"
    np.testing.assert_allclose(ctrl.stop_hold.position_m, moved)
    assert max(np.linalg.norm(x - moved) for _, x, _ in record) < 1e-4   # no pull back


def test_path_with_compliance_pauses_under_a_push_and_resumes_after_release():
    ctrl, plant = controller("compliance", goal_source="path", path_loop=False)
    record = []
    run(ctrl, plant, 4.0, record=record)                        # approach, then 2+ s of path
    assert ctrl.runner.phase == "running"
    run(ctrl, plant, 1.0, force=push([40.0, 0.0, 0.0], 0.0, 1e9), record=record)
    t_paused = ctrl.runner.t_s
    x_pushed = plant.x.copy()
    paused_at = ctrl.runner.path.position(t_paused)
    assert np.linalg.norm(x_pushed - paused_at) > 0.1            # pushed well off the path
    run(ctrl, plant, 8.0, record=record)
    assert modes_of(record)[-3:] == ["force", "returning", "stiffness"]
    assert ctrl.runner.t_s > t_paused + 0.5                     # resumed, from where it stopped
    events = " ".join(e for _, _, r in record for e in r.events)
    assert "path paused" in events


def test_conditional_compliance_stops_a_push_at_the_boundary():
    region = {"type": "box", "min": [0.1, -0.3, 0.3], "max": [0.5, 0.1, 0.9]}
    ctrl, plant = controller("compliance", workspace_enabled=True, workspace_region=region,
                             wall_stiffness_npm=10000.0)
    record = []
    run(ctrl, plant, 4.0, force=push([0.0, 40.0, 0.0], 0.1, 1e9), record=record)
    assert "force" in modes_of(record)
    beyond_m = plant.x[1] - 0.1
    assert beyond_m == pytest.approx(40.0 / 10000.0, abs=1e-3)  # f / k_wall: stops there
    assert beyond_m < 5e-3
    assert max(x[1] for _, x, _ in record) - 0.1 < 8e-3         # the braked arrival


def test_non_finite_force_is_a_fault_not_an_exception():
    ctrl, plant = controller("compliance")
    r = ctrl.step(plant.snap(), np.array([math.nan, 0.0, 0.0]))
    assert r.mode == "fault" and np.all(np.isfinite(r.tau_nm))


def test_bad_state_raises_value_error_and_changes_nothing():
    ctrl, plant = controller()
    s = plant.snap()
    bad = s._replace(twist=np.full(6, math.nan))
    with pytest.raises(ValueError):
        ctrl.step(bad, np.zeros(3))
    assert ctrl.held_tau_nm is None


# ----------------------------------------------------------------------------- tuning

def test_force_thresholds_change_in_stiffness_mode_only():
    ctrl, plant = controller("compliance")
    cfg = ctrl.config
    run(ctrl, plant, 1.0, force=push([0.0, 40.0, 0.0], 0.0, 1e9))
    assert ctrl.mode == "force"
    new = tuning_from_values({**ctrl.tuning.values, "minimum_force_n": 25.0}, cfg)
    assert "stiffness mode only" in ctrl.apply_tuning(new)
    assert ctrl.tuning.values["minimum_force_n"] == 20.0
    gains = tuning_from_values({**ctrl.tuning.values, "k_force": 1.0}, cfg)
    assert ctrl.apply_tuning(gains) is None and ctrl.compliance.params.k_force == 1.0


# ----------------------------------------------------------------------------- consistency

@pytest.mark.parametrize("launch", ["task_space", "workspace_limit", "path", "compliance",
                                    "all_features"])
def test_feature_launch_files_include_the_simulator_and_the_controller(launch):
    root = ET.parse(os.path.join(ROOT, f"launch/{launch}.launch")).getroot()
    includes = {i.get("file").rsplit("/", 1)[-1]: i.get("pass_all_args")
                for i in root.iter("include")}
    assert includes == {"sim.launch": "true", "controller.launch": "true"}
    args = {a.get("name"): a.get("default") for a in root.findall("arg")}
    assert args["rviz"] == "true" and args["rviz_config"].endswith("features.rviz")
    sim_args = {a.get("name"): a.get("default") for a in
                ET.parse(os.path.join(ROOT, "launch/sim.launch")).getroot().findall("arg")}
    known = set(STATIC_DEFAULTS) | set(TUNING_DEFAULTS) | set(sim_args)
    assert set(args) <= known, set(args) - known
    for name, default in args.items():  # what the simulator gets is its own default
        if name in sim_args and name not in ("rviz", "rviz_config"):
            assert yaml.safe_load(default) == yaml.safe_load(sim_args[name]), name
    assert "thresholds relied on" in open(os.path.join(ROOT, f"launch/{launch}.launch")).read()


# ----------------------------------------------------------------------------- torque limits

SnapG = namedtuple("SnapG", "time_s T_base_ee twist jacobian mass_matrix gravity_nm")


def test_command_scaled_into_the_torque_limits_keeping_its_direction():
    """A 200 N pull (p_pos 1e4 N/m, 2 cm away) asks joints 1-3 for more than 87 Nm once the
    gravity share is added: the whole command is scaled, not clipped joint by joint."""
    gravity = np.array([0.0, -30.0, 0.0, 10.0, 0.0, 0.5, 0.0])
    results = {}
    for scaling in (True, False):
        ctrl, plant = controller(p_pos=1e4, d_pos=100.0, torque_limit_scaling=scaling)
        ctrl.request_goal(START + [0.02, 0.0, 0.0], np.quaternion(1, 0, 0, 0))
        s = plant.snap()
        results[scaling] = ctrl.step(SnapG(*s, gravity), np.zeros(3))
    raw, scaled = results[False].tau_nm, results[True].tau_nm
    assert np.max(np.abs(raw + gravity) - [87, 87, 87, 87, 12, 12, 12]) > 50.0  # would clip
    assert 0.0 < results[True].torque_scale < 0.5
    np.testing.assert_allclose(scaled, results[True].torque_scale * raw, atol=1e-9)
    assert np.all(np.abs(scaled + gravity) <= np.array([87, 87, 87, 87, 12, 12, 12]) + 1e-9)
    assert results[False].torque_scale == 1.0


def test_torque_limit_scaling_leaves_small_commands_alone():
    ctrl, plant = controller()
    ctrl.request_goal(START + [0.02, 0.0, 0.0], np.quaternion(1, 0, 0, 0))
    s = plant.snap()
    r = ctrl.step(SnapG(*s, np.zeros(7)), np.zeros(3))
    assert r.torque_scale == 1.0 and abs(r.tau_nm[0]) == pytest.approx(50.0 * 0.02, rel=1e-6)
