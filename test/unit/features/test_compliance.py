"""Unit tests of panda_sim.features.compliance (thesis 4.3.2, 5.3, appendix A.4).

Expected numbers are computed by hand in the comments. The PD wrench here is a test-local
stand-in for ``panda_sim.features.task_space_control.pd_wrench`` (the controller takes it as input).
"""
import dataclasses
import math
import pathlib
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import panda_sim.features.compliance as compliance
from panda_sim.features.compliance import (LATCHED_MODES, ComplianceController, ComplianceMode,
                                           ComplianceParams, ReleaseBehaviour,
                                           SettleRule, StopLaw)
from panda_sim.model.force_sign import ForceSignConvention, force_env_on_robot_n
from panda_sim.features.force_detection import ThresholdNorm, force_magnitude_n

HOME = np.array([0.3, 0.0, 0.5])
ZERO3 = np.zeros(3)
PD_ANGULAR = np.array([0.1, 0.2, 0.3])


def pd_wrench(reference_m, position_m, velocity_mps, k_npm=1000.0, d_nspm=150.0):
    """Linear PD toward the reference, a fixed angular part (test stand-in)."""
    w = np.zeros(6)
    w[:3] = k_npm * (np.asarray(reference_m) - position_m) - d_nspm * velocity_mps
    w[3:] = PD_ANGULAR
    return w


def simulate(controller, force_at, duration_s, mass_kg=5.0, dt_s=1e-3, x0=HOME, v0=ZERO3,
             t0_s=0.0):
    """Point mass: m dv/dt = wrench + f_ext, semi-implicit Euler. Returns time, x, v, outputs."""
    x, v = np.array(x0, dtype=float), np.array(v0, dtype=float)
    times, xs, vs, outs = [], [], [], []
    n = int(round(duration_s / dt_s))
    for k in range(n):
        t = t0_s + k * dt_s
        f = np.asarray(force_at(t), dtype=float)
        out = controller.update(t, f, x, v, pd_wrench(controller.reference_position_m, x, v))
        v = v + (out.wrench_6[:3] + f) / mass_kg * dt_s
        x = x + v * dt_s
        times.append(t)
        xs.append(x.copy())
        vs.append(v.copy())
        outs.append(out)
    return np.array(times), np.array(xs), np.array(vs), outs


def modes_in_order(outs):
    seq = []
    for o in outs:
        if not seq or seq[-1] is not o.mode:
            seq.append(o.mode)
    return seq


def step(controller, t, force, position=HOME, velocity=ZERO3, pd=None, hold=None):
    if pd is None:
        pd = np.concatenate([ZERO3, PD_ANGULAR])
    return controller.update(t, force, position, velocity, pd, hold_wrench=hold)


class CountedHold:
    """A stand-in for the node's pose hold: a fixed wrench, and how often it was asked."""

    def __init__(self, wrench=(1.0, 2.0, 3.0, 0.4, 0.5, 0.6)):
        self.wrench = np.array(wrench, dtype=float)
        self.calls = 0

    def __call__(self):
        self.calls += 1
        return self.wrench


# -- profiles and parameters --------------------------------------------------------------

def test_profiles_hold_the_thesis_constants():
    d, t, c = ComplianceParams.damped(), ComplianceParams.thesis_text(), ComplianceParams.appendix_code()
    assert d == ComplianceParams()
    for p in (d, t, c):
        assert p.k_force == 1.2
        ff = p.force_filter
        assert (ff.drift_threshold_n, ff.minimum_force_n) == (2, 20)
    assert (d.force_filter.security_threshold_n, t.force_filter.security_threshold_n,
            c.force_filter.security_threshold_n) == (80, 200, 200)
    assert (d.stop_law, t.stop_law, c.stop_law) == (StopLaw.HOLD_POSE, StopLaw.STIFFNESS,
                                                     StopLaw.STIFFNESS)
    assert (d.force_filter.keep_fraction, t.force_filter.keep_fraction,
            c.force_filter.keep_fraction) == (0.3, 0.2, 0.3)
    assert (d.k_smoothen, t.k_smoothen, c.k_smoothen) == (0.1, 0.1, -0.1)
    assert (d.force_filter.detection_delay_s, t.force_filter.detection_delay_s,
            c.force_filter.detection_delay_s) == (0.3, 0.3, 0.0)
    assert c.force_filter.threshold_norm is ThresholdNorm.MAX_COMPONENT
    assert d.force_damping_nspm > 0 and d.speed_limit_mps == 0.25
    assert t.force_damping_nspm == 0 and t.speed_limit_mps is None
    assert d.settle_rule is SettleRule.BOTH_SMALL and d.settle_position_tolerance_m == 0.005


@pytest.mark.parametrize("kwargs", [
    {"k_force": 0.0}, {"k_force": float("nan")}, {"force_damping_nspm": -1.0},
    {"force_damping_nspm": 0.0},  # with the default speed limit: nothing to limit
    {"speed_limit_mps": 0.0}, {"return_speed_mps": -0.1}, {"settle_position_tolerance_m": 0.0},
    {"release_behaviour": "wander"}, {"k_smoothen": float("inf")},
])
def test_invalid_params_are_rejected(kwargs):
    with pytest.raises(ValueError):
        ComplianceParams(**kwargs)


# -- stiffness: a 5 N push (thesis 5.3) -----------------------------------------------------

def test_5n_push_stays_in_stiffness_and_adds_the_smoothen_share():
    ctrl = ComplianceController(ComplianceParams.damped(), HOME)
    pd = np.array([1.0, 2.0, 3.0, 0.1, 0.2, 0.3])
    for k in range(201):  # 2 s at 100 Hz
        out = step(ctrl, k * 0.01, [0.0, 0.0, -5.0], pd=pd)
        assert out.mode is ComplianceMode.STIFFNESS
        # pd + 0.1 * (0, 0, -5) = (1, 2, 2.5, 0.1, 0.2, 0.3)
        np.testing.assert_allclose(out.wrench_6, [1.0, 2.0, 2.5, 0.1, 0.2, 0.3])
        np.testing.assert_array_equal(out.filtered_force_n, ZERO3)
        np.testing.assert_array_equal(out.reference_position_m, HOME)


def test_force_below_drift_adds_no_share():
    ctrl = ComplianceController(ComplianceParams.damped(), HOME)
    out = step(ctrl, 0.0, [0.0, 0.0, -1.8], pd=np.ones(6))
    np.testing.assert_array_equal(out.wrench_6, np.ones(6))


@pytest.mark.parametrize("k_smoothen, expected_sag_m", [(0.1, 0.11), (-0.1, 0.09)])
def test_5n_push_on_a_point_mass_sags_by_the_hand_computed_amount(k_smoothen, expected_sag_m):
    # Static balance with the test PD (50 N/m): 50 dz = 5 + k_smoothen * 5.
    ctrl = ComplianceController(dataclasses.replace(ComplianceParams.damped(),
                                                    k_smoothen=k_smoothen), HOME)
    x = HOME.copy()
    v = ZERO3.copy()
    for k in range(12000):  # 12 s, 1 kHz, K = 50, D = 40, m = 5
        t = k * 1e-3
        f = np.array([0.0, 0.0, -5.0])
        out = ctrl.update(t, f, x, v, pd_wrench(ctrl.reference_position_m, x, v, 50.0, 40.0))
        assert out.mode is ComplianceMode.STIFFNESS
        v = v + (out.wrench_6[:3] + f) / 5.0 * 1e-3
        x = x + v * 1e-3
    assert HOME[2] - x[2] == pytest.approx(expected_sag_m, abs=5e-4)


# -- force mode: entry after the delay, the commanded wrench --------------------------------

def test_40n_push_enters_force_after_the_delay_and_commands_k_force_f():
    ctrl = ComplianceController(ComplianceParams.thesis_text(), HOME)
    for k in range(0, 141):  # 100 Hz, 40 N on x from t = 1.00 s
        t = k * 0.01
        out = step(ctrl, t, [40.0, 0.0, 0.0] if k >= 100 else ZERO3)
        if k < 130:
            assert out.mode is ComplianceMode.STIFFNESS, t
        else:
            assert out.mode is ComplianceMode.FORCE, t
            # thesis: undamped, no orientation hold: (1.2 * 40, 0, 0, 0, 0, 0)
            np.testing.assert_allclose(out.wrench_6, [48.0, 0.0, 0.0, 0.0, 0.0, 0.0])
            np.testing.assert_array_equal(out.filtered_force_n, [40.0, 0.0, 0.0])
        if k == 130:
            assert out.event is not None and "FORCE" in out.event
        if k == 131:
            assert out.event is None


def test_damped_force_mode_adds_damping_and_holds_orientation():
    ctrl = ComplianceController(ComplianceParams.damped(), HOME)
    step(ctrl, 0.0, [40.0, 0.0, 0.0])
    out = step(ctrl, 0.3, [40.0, 0.0, 0.0], velocity=[0.1, 0.0, -0.02])
    assert out.mode is ComplianceMode.FORCE
    # 40 N is below the speed limit (met near 43 N): 1.2 * 40 - 400 * 0.1 = 8; z: -400 * -0.02 = 8;
    # angular part from the PD.
    np.testing.assert_allclose(out.wrench_6, [8.0, 0.0, 8.0, 0.1, 0.2, 0.3])


def test_filter_fraction_differs_between_profiles():
    # (40, 10, 0): the thesis's 20 % (8 N) keeps y, the default 30 % (12 N) drops it.
    thesis = ComplianceController(ComplianceParams.thesis_text(), HOME)
    damped = ComplianceController(ComplianceParams.damped(), HOME)
    for ctrl in (thesis, damped):
        step(ctrl, 0.0, [40.0, 10.0, 0.0])
    out_t = step(thesis, 0.3, [40.0, 10.0, 0.0])
    out_d = step(damped, 0.3, [40.0, 10.0, 0.0])
    np.testing.assert_allclose(out_t.wrench_6[:3], [48.0, 12.0, 0.0])
    np.testing.assert_allclose(out_d.wrench_6[:3], [48.0, 0.0, 0.0])


@pytest.mark.parametrize("force, expected", [
    ([-40.0, 0.0, 0.0], [-48.0, 0.0, 0.0]),
    ([0.0, -40.0, 0.0], [0.0, -48.0, 0.0]),
    ([-30.0, -30.0, 0.0], [-36.0, -36.0, 0.0]),
])
def test_negative_x_and_y_forces_are_followed(force, expected):
    # The thesis's np.abs(f[0] > 2) hid these; here they are followed like positive ones.
    ctrl = ComplianceController(ComplianceParams.thesis_text(), HOME)
    step(ctrl, 0.0, force)
    out = step(ctrl, 0.3, force)
    assert out.mode is ComplianceMode.FORCE
    np.testing.assert_allclose(out.wrench_6[:3], expected)


def test_appendix_code_profile_follows_at_once_and_per_component():
    ctrl = ComplianceController(ComplianceParams.appendix_code(), HOME)
    # Diagonal 25 N: components 17.7 N, below 20 N per component: not followed.
    out = step(ctrl, 0.0, [17.68, 17.68, 0.0])
    assert out.mode is ComplianceMode.STIFFNESS
    # -0.1 share (the code's sign): pd 0 + (-1.768, -1.768, 0)
    np.testing.assert_allclose(out.wrench_6[:3], [-1.768, -1.768, 0.0])
    out = step(ctrl, 0.01, [0.0, 21.0, 0.0])  # no delay
    assert out.mode is ComplianceMode.FORCE


# -- release: return to the reference or stay ------------------------------------------------

def push_x(newton, start_s, end_s):
    return lambda t: np.array([newton, 0.0, 0.0]) if start_s <= t < end_s else ZERO3


def test_release_returns_to_the_reference():
    ctrl = ComplianceController(ComplianceParams.damped(), HOME)
    times, xs, _, outs = simulate(ctrl, push_x(30.0, 0.2, 1.2), 5.0)
    assert modes_in_order(outs) == [ComplianceMode.STIFFNESS, ComplianceMode.FORCE,
                                    ComplianceMode.RETURNING, ComplianceMode.STIFFNESS]
    assert np.max(xs[:, 0]) - HOME[0] > 0.08  # it was guided away (about 0.1 m)
    np.testing.assert_allclose(xs[-1], HOME, atol=5e-3)
    np.testing.assert_array_equal(outs[-1].home_position_m, HOME)
    # The reference ramps back at no more than 0.1 m/s.
    refs = np.array([o.reference_position_m for o in outs if o.mode is ComplianceMode.RETURNING])
    steps_m = np.linalg.norm(np.diff(refs, axis=0), axis=1)
    assert np.max(steps_m) <= 0.1 * 1e-3 + 1e-12


def test_release_stays_where_released():
    params = dataclasses.replace(ComplianceParams.damped(),
                                 release_behaviour=ReleaseBehaviour.STAY_WHERE_RELEASED)
    ctrl = ComplianceController(params, HOME)
    _, xs, _, outs = simulate(ctrl, push_x(30.0, 0.2, 1.2), 3.0)
    release = next(i for i, o in enumerate(outs)
                   if o.event and "FORCE -> RETURNING" in o.event)
    released_at = outs[release].home_position_m
    assert released_at[0] - HOME[0] > 0.08
    assert outs[-1].mode is ComplianceMode.STIFFNESS
    np.testing.assert_array_equal(outs[-1].home_position_m, released_at)
    np.testing.assert_allclose(xs[-1], released_at, atol=5e-3)


def test_release_delay_bridges_a_one_sample_dip():
    ctrl = ComplianceController(ComplianceParams.damped(), HOME)  # 0.1 s release delay
    step(ctrl, 0.0, [40.0, 0.0, 0.0])
    assert step(ctrl, 0.3, [40.0, 0.0, 0.0]).mode is ComplianceMode.FORCE
    dip = step(ctrl, 0.31, [5.0, 0.0, 0.0], velocity=[0.2, 0.0, 0.0])
    assert dip.mode is ComplianceMode.FORCE
    np.testing.assert_allclose(dip.wrench_6[:3], [-80.0, 0.0, 0.0])  # brake: -400 * 0.2
    assert step(ctrl, 0.32, [40.0, 0.0, 0.0]).mode is ComplianceMode.FORCE
    step(ctrl, 0.33, ZERO3)
    assert step(ctrl, 0.42, ZERO3).mode is ComplianceMode.FORCE  # 0.09 s below
    released = step(ctrl, 0.43, ZERO3)  # 0.10 s below; the arm is at home: settles at once
    assert "FORCE -> RETURNING" in released.event
    assert released.mode is ComplianceMode.STIFFNESS
    thesis = ComplianceController(ComplianceParams.thesis_text(), HOME)  # no release delay
    step(thesis, 0.0, [40.0, 0.0, 0.0])
    step(thesis, 0.3, [40.0, 0.0, 0.0])
    assert step(thesis, 0.31, [5.0, 0.0, 0.0]).mode is ComplianceMode.RETURNING


# -- settling: the stiffness loop's exit condition ------------------------------------------

def test_returning_does_not_settle_while_a_negative_force_is_above_drift():
    ctrl = ComplianceController(ComplianceParams.thesis_text(), HOME)
    step(ctrl, 0.0, ZERO3)
    target = HOME + [0.1, 0.0, 0.0]
    ctrl.set_reference_position(target)
    # The arm already sits at the new reference; -5 N on x is above the 2 N drift (the
    # code's np.abs(f[0] > 2) would have missed it and settled).
    out = step(ctrl, 0.01, [-5.0, 0.0, 0.0], position=target)
    assert out.mode is ComplianceMode.RETURNING
    assert step(ctrl, 0.02, [0.0, -5.0, 0.0], position=target).mode is ComplianceMode.RETURNING
    out = step(ctrl, 0.03, [-1.5, 0.0, 0.0], position=target)
    assert out.mode is ComplianceMode.STIFFNESS and "settled" in out.event


def test_returning_does_not_settle_away_from_the_reference():
    ctrl = ComplianceController(ComplianceParams.thesis_text(), HOME)
    step(ctrl, 0.0, ZERO3)
    ctrl.set_reference_position(HOME + [0.1, 0.0, 0.0])
    # 6 mm away, no force: not settled (tolerance 5 mm); 4 mm away: settled.
    assert step(ctrl, 0.01, ZERO3, position=HOME + [0.094, 0, 0]).mode is ComplianceMode.RETURNING
    assert step(ctrl, 0.02, ZERO3, position=HOME + [0.096, 0, 0]).mode is ComplianceMode.STIFFNESS


def test_text_literal_settle_rule_ends_at_once():
    params = dataclasses.replace(ComplianceParams.thesis_text(), settle_rule=SettleRule.EITHER_SMALL,
                                 settle_position_tolerance_m=0.5)
    ctrl = ComplianceController(params, HOME)
    step(ctrl, 0.0, ZERO3)
    ctrl.set_reference_position(HOME + [0.3, 0.0, 0.0])
    # 0.3 m away with a 10 N force: the text's && loop has already ended.
    out = step(ctrl, 0.01, [10.0, 0.0, 0.0])
    assert out.mode is ComplianceMode.STIFFNESS


def test_start_away_from_the_reference_ramps_there():
    ctrl = ComplianceController(ComplianceParams.damped(), HOME)
    start = HOME + [0.0, 0.05, 0.0]
    out = step(ctrl, 0.0, ZERO3, position=start)
    assert out.mode is ComplianceMode.RETURNING
    np.testing.assert_array_equal(out.reference_position_m, start)  # dt = 0: no step yet
    out = step(ctrl, 0.1, ZERO3, position=start)
    np.testing.assert_allclose(out.reference_position_m, HOME + [0.0, 0.04, 0.0])  # 0.1 m/s


def test_without_a_reference_the_first_position_is_held():
    ctrl = ComplianceController(ComplianceParams.damped())
    assert ctrl.reference_position_m is None
    here = np.array([0.1, 0.2, 0.3])
    out = step(ctrl, 0.0, ZERO3, position=here)
    assert out.mode is ComplianceMode.STIFFNESS
    np.testing.assert_array_equal(out.home_position_m, here)
    np.testing.assert_array_equal(ctrl.reference_position_m, here)


# -- safety stop ---------------------------------------------------------------------------

def wrist_torques_nm(force_n, gravity=True):
    """What joints 5-7 must give (Nm, with the gravity compensation's share) to hold a force
    ``force_n`` (3,) acting on the flange at franka_ros_interface's neutral pose."""
    from panda_sim.model.dynamics import PandaDynamics
    from panda_sim.model.panda_model import NEUTRAL_Q_RAD
    terms = PandaDynamics().evaluate(NEUTRAL_Q_RAD, np.zeros(7))
    tau = terms.jacobian_ee.T @ np.concatenate([-np.asarray(force_n, dtype=float), ZERO3])
    if gravity:
        tau = tau + terms.gravity_nm
    return tau[4:]


def test_the_default_threshold_is_one_the_wrist_can_still_hold():
    # the stop fires on the estimate, which lags a push ramping to 100 N in 0.2 s (500 N/s)
    # by its 1/K_O = 10 ms and 5 ms filter: 7.5 N; at the damped profile's threshold plus
    # that lag the 12 Nm wrist still holds along +-x and +-y, gravity load included
    lag_n = 500.0 * 0.015
    pushes = [sign * np.eye(3)[axis] for axis in (0, 1) for sign in (1.0, -1.0)]
    for push in pushes:
        held = wrist_torques_nm((compliance.SECURITY_THRESHOLD_N + lag_n) * push)
        assert np.abs(held).max() < 12.0, (push, held)
    # the thesis's 200 N is far beyond: the wrist gives way before such a stop
    assert all(np.abs(wrist_torques_nm(compliance.THESIS_SECURITY_THRESHOLD_N * p)).max() > 12.0
               for p in pushes)
    # docs/safety.md: "the 12 Nm wrist gives way near 110 N" at the flange along x or y
    assert [12.0 / np.abs(wrist_torques_nm(100.0 * p, gravity=False)).max() * 100.0
            for p in pushes] == pytest.approx([108.6] * 2 + [109.6] * 2, abs=0.5)


def test_ramp_past_80n_enters_safety_stop_holds_the_pose_and_stays_until_clear():
    ctrl = ComplianceController(ComplianceParams.damped(), HOME)
    hold = CountedHold()
    v = np.array([0.05, 0.0, -0.1])
    pd = np.array([7.0, 8.0, 9.0, 0.1, 0.2, 0.3])
    outs = []
    for k in range(0, 401):  # 100 Hz; -100 N/s on z for 3 s, then nothing
        t = k * 0.01
        f = [0.0, 0.0, -100.0 * t] if t <= 3.0 else ZERO3
        outs.append((t, step(ctrl, t, f, velocity=v, pd=pd, hold=hold)))
    first_stop = next(t for t, o in outs if o.mode is ComplianceMode.SAFETY_STOP)
    assert first_stop == pytest.approx(0.8)  # |f| reaches 80 N at t = 0.8 s
    assert any(o.mode is ComplianceMode.FORCE for t, o in outs if t < 0.8)
    stopped = [o for t, o in outs if t >= 0.8 - 1e-9]
    for o in stopped:
        assert o.mode is ComplianceMode.SAFETY_STOP
        # the pose hold's wrench, nothing else: no brake, no force share, no PD
        np.testing.assert_array_equal(o.wrench_6, hold.wrench)
        np.testing.assert_array_equal(o.reference_position_m, HOME)
    assert hold.calls == len(stopped)            # asked from the stop's first cycle on, only
    stop_event = next(o.event for t, o in outs if o.event and "SAFETY_STOP" in o.event)
    assert "80.0 N" in stop_event and "holding the pose" in stop_event
    assert "clear()" in stop_event
    assert ctrl.clear() is True
    out = step(ctrl, 4.01, ZERO3, position=HOME + [0.0, 0.0, -0.05], hold=hold)
    assert out.mode is ComplianceMode.RETURNING and "SAFETY_STOP -> RETURNING: cleared" in out.event
    assert hold.calls == len(stopped)            # not after the clear
    assert ctrl.clear() is False  # nothing latched any more


def test_the_thesis_stop_resists_with_the_stiffness_law_and_no_share():
    # thesis 4.3.2 / A.4: a force above the threshold is not followed, the stiffness control
    # goes on; here toward the stop position, without the k_smoothen share
    ctrl = ComplianceController(ComplianceParams.thesis_text(), HOME)
    hold = CountedHold()
    pd = np.array([7.0, 8.0, 9.0, 0.1, 0.2, 0.3])
    assert step(ctrl, 0.0, [0.0, 150.0, 0.0], pd=pd, hold=hold).mode is ComplianceMode.STIFFNESS
    out = step(ctrl, 0.01, [0.0, 210.0, 0.0], position=HOME + 0.01, pd=pd, hold=hold)
    assert out.mode is ComplianceMode.SAFETY_STOP and "200.0 N" in out.event
    np.testing.assert_array_equal(out.wrench_6, pd)
    np.testing.assert_allclose(out.reference_position_m, HOME + 0.01)   # the stop position
    assert hold.calls == 0


def test_without_a_hold_the_stop_tracks_the_stop_position():
    ctrl = ComplianceController(ComplianceParams.damped(), HOME)
    pd = np.array([7.0, 8.0, 9.0, 0.1, 0.2, 0.3])
    out = step(ctrl, 0.0, [0.0, 90.0, 0.0], position=HOME + 0.02, pd=pd)
    assert out.mode is ComplianceMode.SAFETY_STOP
    np.testing.assert_array_equal(out.wrench_6, pd)
    np.testing.assert_allclose(out.reference_position_m, HOME + 0.02)


@pytest.mark.parametrize("bad", [ValueError("mass matrix not positive definite"),
                                 [math.nan] * 6, [1.0] * 5, "hold"])
def test_a_failing_hold_is_a_fault_that_brakes(bad):
    def hold():
        if isinstance(bad, Exception):
            raise bad
        return bad
    ctrl = ComplianceController(ComplianceParams.damped(), HOME)
    out = step(ctrl, 0.0, [0.0, 90.0, 0.0], velocity=[0.0, 0.1, 0.0], hold=hold)
    assert out.mode is ComplianceMode.FAULT
    assert "SAFETY_STOP -> FAULT: the pose hold failed" in out.event
    np.testing.assert_allclose(out.wrench_6, [0.0, -400.0 * 0.1, 0.0, 0.0, 0.0, 0.0])
    assert ctrl.clear() and step(ctrl, 1.0, ZERO3).mode is not ComplianceMode.FAULT


def test_clear_with_the_force_still_too_high_stops_again():
    ctrl = ComplianceController(ComplianceParams.damped(), HOME)
    assert step(ctrl, 0.0, [250.0, 0.0, 0.0]).mode is ComplianceMode.SAFETY_STOP
    ctrl.clear()
    assert step(ctrl, 0.01, [250.0, 0.0, 0.0]).mode is ComplianceMode.SAFETY_STOP


def test_one_axis_above_the_threshold_stops():
    # The appendix's check needed all three components above 200 N (dead code).
    for params in (ComplianceParams.thesis_text(), ComplianceParams.appendix_code()):
        ctrl = ComplianceController(params, HOME)
        assert step(ctrl, 0.0, [0.0, -200.0, 0.0]).mode is ComplianceMode.SAFETY_STOP
    ctrl = ComplianceController(ComplianceParams.damped(), HOME)
    assert step(ctrl, 0.0, [0.0, -80.0, 0.0]).mode is ComplianceMode.SAFETY_STOP


def test_security_norm_euclidean_vs_per_component():
    # (150, 150, 0): |f| = 212 N stops with the text's norm, 150 N per component does not
    # (both at the thesis's 200 N).
    text = ComplianceController(ComplianceParams.thesis_text(), HOME)
    code = ComplianceController(ComplianceParams.appendix_code(), HOME)
    assert step(text, 0.0, [150.0, 150.0, 0.0]).mode is ComplianceMode.SAFETY_STOP
    assert step(code, 0.0, [150.0, 150.0, 0.0]).mode is ComplianceMode.FORCE


def test_after_clear_the_stay_behaviour_holds_the_stop_position():
    params = dataclasses.replace(ComplianceParams.damped(),
                                 release_behaviour=ReleaseBehaviour.STAY_WHERE_RELEASED)
    ctrl = ComplianceController(params, HOME)
    step(ctrl, 0.0, [0.0, 0.0, -300.0])
    ctrl.clear()
    here = HOME + [0.0, 0.0, -0.02]
    out = step(ctrl, 0.5, ZERO3, position=here)
    assert out.mode is ComplianceMode.STIFFNESS  # cleared -> RETURNING -> settled at once
    np.testing.assert_array_equal(out.home_position_m, here)


# -- bad input ---------------------------------------------------------------------------

@pytest.mark.parametrize("field", ["force", "position", "velocity", "pd", "time"])
def test_non_finite_input_is_a_latched_fault(field):
    ctrl = ComplianceController(ComplianceParams.damped(), HOME)
    step(ctrl, 0.0, ZERO3)
    args = {"t": 0.01, "force": [0.0, 0.0, 0.0], "position": HOME, "velocity": [0.1, 0.0, 0.0],
            "pd": np.zeros(6)}
    bad = {"force": [np.nan, 0.0, 0.0], "position": [0.3, np.inf, 0.5],
           "velocity": [0.1, 0.0, np.nan], "pd": [0, 0, 0, 0, 0, np.inf], "time": np.nan}
    if field == "time":
        args["t"] = bad["time"]
    else:
        args[field] = bad[field]
    out = ctrl.update(args["t"], args["force"], args["position"], args["velocity"], args["pd"])
    assert out.mode is ComplianceMode.FAULT
    assert "FAULT" in out.event and "non-finite" in out.event
    assert np.all(np.isfinite(out.wrench_6))
    expected = ZERO3 if field == "velocity" else np.array([-40.0, 0.0, 0.0])  # -400 * 0.1
    np.testing.assert_allclose(out.wrench_6[:3], expected)
    # Good input afterwards does not leave FAULT; clear() does.
    assert step(ctrl, 0.02, ZERO3).mode is ComplianceMode.FAULT
    assert ctrl.clear()
    assert step(ctrl, 0.03, ZERO3).mode in (ComplianceMode.RETURNING, ComplianceMode.STIFFNESS)


def test_time_going_backwards_is_a_fault():
    ctrl = ComplianceController(ComplianceParams.damped(), HOME)
    step(ctrl, 1.0, ZERO3)
    out = step(ctrl, 0.5, ZERO3)
    assert out.mode is ComplianceMode.FAULT and "backwards" in out.event


@pytest.mark.parametrize("bad", [
    dict(force=[1.0, 2.0]), dict(position=[[0.3, 0.0, 0.5]]), dict(velocity="fast"),
    dict(pd=np.zeros(3)), dict(t="noon"),
])
def test_wrong_shapes_raise_before_any_state_change(bad):
    ctrl = ComplianceController(ComplianceParams.damped(), HOME)
    step(ctrl, 0.0, [40.0, 0.0, 0.0])
    args = dict(t=0.1, force=[40.0, 0.0, 0.0], position=HOME, velocity=ZERO3, pd=np.zeros(6))
    args.update(bad)
    with pytest.raises(ValueError):
        ctrl.update(args["t"], args["force"], args["position"], args["velocity"], args["pd"])
    assert ctrl.mode is ComplianceMode.STIFFNESS
    assert step(ctrl, 0.3, [40.0, 0.0, 0.0]).mode is ComplianceMode.FORCE  # timer intact


def test_non_finite_reference_is_rejected():
    with pytest.raises(ValueError):
        ComplianceController(ComplianceParams.damped(), [0.3, np.nan, 0.5])


# -- sign convention ----------------------------------------------------------------------

def test_force_conversion_by_hand():
    np.testing.assert_array_equal(
        force_env_on_robot_n([1.0, -2.0, 3.0], ForceSignConvention.ROBOT_ON_ENVIRONMENT),
        [-1.0, 2.0, -3.0])
    # panda_simulator (the thesis): a -100 N push on z reads about -97.7 N: unchanged.
    np.testing.assert_array_equal(
        force_env_on_robot_n([1.09, 2.16, -97.7], "environment_on_robot"), [1.09, 2.16, -97.7])


class ReportingRobot:
    """A simulated robot that reports the physical force (environment on robot) in its own
    sign convention: unchanged (panda_simulator) or negated (libfranka's documentation)."""

    def __init__(self, convention):
        self.convention = ForceSignConvention(convention)

    def report(self, force_env_on_robot):
        f = np.asarray(force_env_on_robot, dtype=float)
        return -f if self.convention is ForceSignConvention.ROBOT_ON_ENVIRONMENT else f.copy()


def run_with_robot(convention, profile, push_at, duration_s=2.0, mass_kg=5.0, dt_s=1e-3):
    """Point mass pushed physically by ``push_at(t)``; the controller gets the robot's report
    converted with the robot's convention. Returns positions, velocities and outputs."""
    robot = ReportingRobot(convention)
    ctrl = ComplianceController(getattr(ComplianceParams, profile)(), HOME)
    x, v = HOME.copy(), ZERO3.copy()
    xs, vs, outs = [], [], []
    for k in range(int(round(duration_s / dt_s))):
        t = k * dt_s
        f_physical = np.asarray(push_at(t), dtype=float)
        f = force_env_on_robot_n(robot.report(f_physical), robot.convention)
        out = ctrl.update(t, f, x, v, pd_wrench(ctrl.reference_position_m, x, v))
        vs.append(v.copy())  # the velocity this output was computed from
        v = v + (out.wrench_6[:3] + f_physical) / mass_kg * dt_s  # the push acts physically
        x = x + v * dt_s
        xs.append(x.copy())
        outs.append(out)
    return np.array(xs), np.array(vs), outs


PUSH_DIRECTIONS = [np.array([1.0, 0.0, 0.0]), np.array([0.0, -0.6, 0.8]),
                   np.array([0.0, 0.0, -1.0])]


@pytest.mark.parametrize("profile", ["damped", "appendix_code"])
@pytest.mark.parametrize("direction", PUSH_DIRECTIONS, ids=["+x", "yz", "-z"])
def test_both_conventions_give_the_same_behaviour_and_the_arm_follows_the_push(profile,
                                                                              direction):
    """A 40 N push for 0.6 s, then release. Reported with either sign and converted with the
    matching convention, the controller must do the same thing, and that thing must be
    physical: it follows the push (moves along it in FORCE). Fails if the conversion
    ignores the convention (one robot then sees the push reversed) or swaps it (both are
    driven against the push)."""
    push = lambda t: 40.0 * direction if 0.1 <= t < 0.7 else ZERO3  # noqa: E731
    xs_env, vs_env, outs_env = run_with_robot("environment_on_robot", profile, push, 1.0)
    xs_rob, _, outs_rob = run_with_robot("robot_on_environment", profile, push, 1.0)
    assert modes_in_order(outs_env) == modes_in_order(outs_rob)
    assert ComplianceMode.FORCE in modes_in_order(outs_env)
    assert [o.event for o in outs_env] == [o.event for o in outs_rob]
    np.testing.assert_array_equal([o.wrench_6 for o in outs_env],
                                  [o.wrench_6 for o in outs_rob])
    np.testing.assert_array_equal(xs_env, xs_rob)
    # physically right: on entering FORCE the command's drive (wrench + D v, below the speed
    # limit) is k_force * 40 N = 48 N along the push, and the arm then moves with the push
    params = getattr(ComplianceParams, profile)()
    force_steps = [k for k, o in enumerate(outs_env) if o.mode is ComplianceMode.FORCE]
    k = force_steps[0]
    drive = outs_env[k].wrench_6[:3] + params.force_damping_nspm * vs_env[k]
    np.testing.assert_allclose(drive, 48.0 * direction, atol=1e-9)
    assert (xs_env[force_steps[-1]] - HOME) @ direction > 0.02  # several cm along the push


@pytest.mark.parametrize("convention", list(ForceSignConvention))
def test_a_small_push_yields_with_the_push_in_either_convention(convention):
    # 5 N along -z held: stiffness mode, k_smoothen +0.1 adds 0.1 * (-5 N) along the push,
    # so with the test PD's 1000 N/m the arm sags 5.5 N / 1000 N/m = 5.5 mm down
    xs, _, outs = run_with_robot(convention, "damped", lambda t: np.array([0.0, 0.0, -5.0]),
                                 2.0)
    assert all(o.mode is ComplianceMode.STIFFNESS for o in outs)
    assert xs[-1, 2] - HOME[2] == pytest.approx(-5.5e-3, rel=1e-3)


def test_security_stop_is_not_delayed_by_the_lowpass():
    """With a 0.5 s low-pass the smoothed force needs a long time to reach 80 N; the
    security check looks at the measured force and stops on the first sample."""
    params = dataclasses.replace(
        ComplianceParams.damped(),
        force_filter=dataclasses.replace(ComplianceParams.damped().force_filter,
                                         lowpass_time_constant_s=0.5))
    ctrl = ComplianceController(params, HOME)
    step(ctrl, 0.0, ZERO3)
    hold = CountedHold()
    out = step(ctrl, 0.001, [250.0, 0.0, 0.0], velocity=[0.1, 0.0, 0.0], hold=hold)
    assert out.mode is ComplianceMode.SAFETY_STOP
    assert out.force_magnitude_n < 1.0  # the smoothed force has hardly moved
    assert "force 250.0 N at or above the security threshold 80.0 N" in out.event
    np.testing.assert_array_equal(out.wrench_6, hold.wrench)


# -- properties of the state machine ------------------------------------------------------

inputs = st.lists(
    st.tuples(
        st.floats(0.0, 0.2),  # dt
        st.tuples(st.floats(-260.0, 260.0), st.floats(-260.0, 260.0), st.floats(-60.0, 60.0)),
        st.floats(-0.3, 0.3),  # velocity x
        st.booleans(),  # inject a NaN
    ),
    min_size=1, max_size=30)


@settings(max_examples=60, deadline=None)
@given(inputs, st.sampled_from(["damped", "thesis_text", "appendix_code"]))
def test_latched_modes_are_left_only_through_clear(samples, profile):
    params = getattr(ComplianceParams, profile)()
    norm = params.force_filter.threshold_norm
    ctrl = ComplianceController(params, HOME)
    t, latched = 0.0, False
    for dt, f, vx, nan in samples:
        t += dt
        force = np.array([np.nan, 0.0, 0.0]) if (nan and dt > 0.15) else np.array(f)
        out = step(ctrl, t, force, velocity=[vx, 0.0, 0.0])
        assert np.all(np.isfinite(out.wrench_6))
        if latched:
            assert out.mode in LATCHED_MODES
        latched = out.mode in LATCHED_MODES
        if out.mode is ComplianceMode.FORCE:
            assert out.force_magnitude_n < 200.0
        if np.all(np.isfinite(force)) and force_magnitude_n(force, norm) >= 200.0:
            assert out.mode in LATCHED_MODES


@settings(max_examples=60, deadline=None)
@given(inputs, st.sampled_from(["damped", "thesis_text"]))
def test_followed_force_never_has_components_the_filter_drops(samples, profile):
    params = getattr(ComplianceParams, profile)()
    fraction = params.force_filter.keep_fraction
    ctrl = ComplianceController(params, HOME)
    t = 0.0
    for dt, f, vx, _ in samples:
        t += dt
        out = step(ctrl, t, f, velocity=[vx, 0.0, 0.0])
        detected = out.detected_force_n
        if out.mode is not ComplianceMode.FORCE:
            assert not np.any(out.filtered_force_n)
            continue
        largest = np.max(np.abs(detected))
        for i in range(3):
            if abs(detected[i]) < fraction * largest:
                assert out.filtered_force_n[i] == 0.0
            else:
                assert out.filtered_force_n[i] in (0.0, detected[i])
        if out.force_magnitude_n > 20.0:
            # Below the speed limit's knee the drive is exactly k_force times the followed
            # force; in every case it points along it.
            drive = out.wrench_6[:3] + params.force_damping_nspm * np.array([vx, 0.0, 0.0])
            assert np.allclose(np.cross(drive, out.filtered_force_n), 0.0, atol=1e-9)


# -- point mass: the damped steady speed ---------------------------------------------------

@pytest.mark.parametrize("direction", [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, -1.0]])
def test_damped_steady_speed_on_a_point_mass(direction):
    # m = 5 kg, f = 25 N, D = 400 N s/m, k_force = 1.2:
    # v_ss = (1 + 1.2) * 25 / 400 = 0.1375 m/s, time constant 5 / 400 = 12.5 ms.
    params = ComplianceParams.damped()
    assert params.force_damping_nspm == 400.0
    unit = np.array(direction) / np.linalg.norm(direction)
    ctrl = ComplianceController(params, HOME)
    times, _, vs, outs = simulate(ctrl, lambda t: 25.0 * unit if t >= 0.1 else ZERO3, 1.2)
    window = times >= 0.9
    assert all(o.mode is ComplianceMode.FORCE for o, w in zip(outs, window) if w)
    speed = vs[window] @ unit
    np.testing.assert_allclose(speed, 0.1375, rtol=1e-2)
    assert np.max(np.linalg.norm(vs[window] - np.outer(speed, unit), axis=1)) < 1e-6


def test_speed_limit_on_a_point_mass():
    # 40 N would give 2.2 * 40 / 400 = 0.22 m/s, under the 0.25 m/s limit; 45 N (0.2475 m/s)
    # is above where the limit starts to fall (40 N, half the 80 N security threshold):
    # 0.25 (1 - 0.8 * 5 / 40) = 0.225 m/s
    for force_n, expected_mps in ((40.0, 0.22), (45.0, 0.225)):
        ctrl = ComplianceController(ComplianceParams.damped(), HOME)
        times, _, vs, _ = simulate(ctrl, lambda t: np.array([0.0, force_n, 0.0]), 1.0)
        np.testing.assert_allclose(vs[times >= 0.7, 1], expected_mps, rtol=1e-2)


@pytest.mark.parametrize("force_n, expected_mps", [(60.0, 0.15), (70.0, 0.1), (79.0, 0.055)])
def test_the_speed_limit_falls_as_the_push_nears_the_security_threshold(force_n, expected_mps):
    # 0.25 m/s at 40 N down to 0.05 m/s at the 80 N threshold, linearly
    assert compliance.speed_limit_share(force_n, 80.0) * 0.25 == pytest.approx(expected_mps)
    ctrl = ComplianceController(ComplianceParams.damped(), HOME)
    times, _, vs, _ = simulate(ctrl, lambda t: np.array([0.0, force_n, 0.0]), 1.0)
    np.testing.assert_allclose(vs[times >= 0.7, 1], expected_mps, rtol=1e-2)


def test_speed_limit_parameter_on_a_point_mass():
    params = dataclasses.replace(ComplianceParams.damped(), speed_limit_mps=0.1)
    ctrl = ComplianceController(params, HOME)
    times, _, vs, _ = simulate(ctrl, lambda t: np.array([30.0, 0.0, 0.0]), 1.0)
    np.testing.assert_allclose(vs[times >= 0.7, 0], 0.1, rtol=1e-2)


def test_thesis_profile_accelerates_a_free_point_mass():
    # Undamped: m dv/dt = f + 1.2 f = 2.2 * 25 N -> 11 m/s^2 while pushed.
    ctrl = ComplianceController(ComplianceParams.thesis_text(), HOME)
    times, _, vs, outs = simulate(ctrl, lambda t: np.array([25.0, 0.0, 0.0]), 0.6)
    i, j = np.searchsorted(times, [0.4, 0.55])
    assert outs[i].mode is ComplianceMode.FORCE and outs[j].mode is ComplianceMode.FORCE
    accel = (vs[j, 0] - vs[i, 0]) / (times[j] - times[i])
    assert accel == pytest.approx(11.0, rel=1e-3)


# -- documentation ------------------------------------------------------------------------

def test_state_diagram_in_docstring_and_docs_agree():
    root = pathlib.Path(__file__).resolve().parents[3]
    docs = root / "docs" / "compliance_state_machine.md"
    pattern = re.compile(r"```mermaid\n(.*?)\n```", re.S)
    in_doc = pattern.findall(docs.read_text())
    in_module = pattern.findall(compliance.__doc__)
    in_library_doc = pattern.findall((root / "docs" / "features.md").read_text())
    assert len(in_doc) == 1 and len(in_module) == 1 and len(in_library_doc) == 1
    assert in_doc[0] == in_module[0] == in_library_doc[0]
    assert in_doc[0].startswith("stateDiagram-v2")
    for mode in ComplianceMode:
        assert mode.name in in_doc[0]


def test_module_has_no_ros_import():
    source = pathlib.Path(compliance.__file__).read_text()
    assert "rospy" not in re.findall(r"^\s*(?:import|from)\s+(\S+)", source, re.M)
    assert math.isclose(ComplianceParams().k_force, 1.2)
