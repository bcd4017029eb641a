"""The admittance hand-guiding law (virtual mass-damper, dead band, security stop) without ROS.

Expected figures come from the parameters: steady speed ``(|f| - dead band) / D_v``, time
constant ``M_v / D_v``, the speed cap, the security threshold.
"""
import math

import numpy as np
import pytest

from panda_sim.features.admittance import (GUIDING, AdmittanceController, AdmittanceParams,
                                           brake_wrench, dead_band)

DT = 1e-3
X0 = np.array([0.307, 0.0, 0.59])


def drive(ctrl, seconds, force, t0=0.0, x=X0):
    """Feed a constant force with the arm at ``x``; returns the outputs."""
    outs = []
    for k in range(int(round(seconds / DT))):
        outs.append(ctrl.update(t0 + k * DT, force, x))
    return outs


def test_steady_speed_and_time_constant_follow_the_virtual_mass_damper():
    p = AdmittanceParams(virtual_mass_kg=8.0, virtual_damping_nspm=50.0, dead_band_n=3.0,
                         force_time_constant_s=0.0, max_speed_mps=1.0)
    ctrl = AdmittanceController(p)
    outs = drive(ctrl, 2.0, [0.0, 23.0, 0.0])
    v_ss = (23.0 - 3.0) / 50.0                                   # 0.4 m/s
    assert outs[-1].reference_velocity_mps[1] == pytest.approx(v_ss, rel=1e-3)
    tau = 8.0 / 50.0
    assert outs[int(tau / DT)].reference_velocity_mps[1] == pytest.approx(
        v_ss * (1 - math.exp(-1)), rel=0.02)
    # the reference integrates the velocity; x and z stay put
    y = [o.reference_position_m[1] for o in outs]
    assert y[-1] == pytest.approx(sum(o.reference_velocity_mps[1] for o in outs) * DT, rel=1e-6)
    assert outs[-1].reference_position_m[0] == X0[0] and outs[-1].reference_position_m[2] == X0[2]
    # acceleration feed-forward is the velocity's derivative
    a = outs[100].reference_acceleration_mps2[1]
    assert a == pytest.approx((outs[100].reference_velocity_mps[1]
                               - outs[99].reference_velocity_mps[1]) / DT, rel=1e-9)
    assert outs[-1].mode == GUIDING


def test_dead_band_speed_cap_and_lowpass():
    ctrl = AdmittanceController(AdmittanceParams(dead_band_n=3.0))
    outs = drive(ctrl, 0.5, [2.9, 0.0, 0.0])
    assert not np.any(outs[-1].reference_velocity_mps)
    np.testing.assert_array_equal(outs[-1].reference_position_m, X0)
    np.testing.assert_allclose(dead_band([0.0, 0.0, -10.0], 3.0), [0.0, 0.0, -7.0])
    assert np.linalg.norm(dead_band([3.0001, 0.0, 0.0], 3.0)) < 1e-3   # continuous at the band
    ctrl = AdmittanceController(AdmittanceParams(max_speed_mps=0.5, security_threshold_n=200.0))
    outs = drive(ctrl, 2.0, [150.0, 0.0, 0.0])
    speeds = [np.linalg.norm(o.reference_velocity_mps) for o in outs]
    assert max(speeds) <= 0.5 + 1e-12 and speeds[-1] == pytest.approx(0.5)
    # low-pass 0.02 s: after one time constant about 63 % of a step
    ctrl = AdmittanceController(AdmittanceParams(force_time_constant_s=0.02))
    drive(ctrl, 0.01, [0.0, 0.0, 0.0])           # the low-pass starts from its first sample
    outs = drive(ctrl, 0.05, [10.0, 0.0, 0.0], t0=0.0099)
    assert outs[20].detected_force_n[0] == pytest.approx(10.0 * (1 - math.exp(-1)), rel=0.05)


def test_security_threshold_stops_latches_and_clear_resumes():
    ctrl = AdmittanceController(AdmittanceParams(security_threshold_n=200.0))
    drive(ctrl, 0.5, [40.0, 0.0, 0.0])
    x_arm = X0 + [0.05, 0.0, 0.0]
    out = ctrl.update(0.5, [250.0, 0.0, 0.0], x_arm)
    assert out.mode == "safety_stop" and out.stopped and "SAFETY_STOP" in out.event
    np.testing.assert_array_equal(out.reference_position_m, x_arm)   # stops where the arm is
    assert not np.any(out.reference_velocity_mps)
    out = drive(ctrl, 0.5, [0.0, 0.0, 0.0], t0=0.501, x=x_arm)[-1]   # latched
    assert out.mode == "safety_stop" and not np.any(out.reference_velocity_mps)
    assert ctrl.clear() and not ctrl.clear()
    out = ctrl.update(1.1, [30.0, 0.0, 0.0], x_arm + 0.01)
    assert out.mode == GUIDING and "cleared" in out.event
    np.testing.assert_array_equal(out.reference_position_m, x_arm + 0.01)  # from the arm


def test_the_low_pass_never_delays_the_security_stop():
    ctrl = AdmittanceController(AdmittanceParams(force_time_constant_s=1.0))
    drive(ctrl, 0.1, [0.0, 0.0, 0.0])
    assert ctrl.update(0.1, [0.0, 0.0, -200.0], X0).mode == "safety_stop"


def test_non_finite_input_and_time_going_back_latch_fault():
    ctrl = AdmittanceController()
    drive(ctrl, 0.1, [10.0, 0.0, 0.0])
    out = ctrl.update(0.2, [np.nan, 0.0, 0.0], X0)
    assert out.mode == "fault" and "FAULT" in out.event
    assert np.all(np.isfinite(out.reference_position_m))
    ctrl = AdmittanceController()
    drive(ctrl, 0.1, [10.0, 0.0, 0.0])
    assert ctrl.update(0.05, [10.0, 0.0, 0.0], X0).mode == "fault"
    with pytest.raises(ValueError):
        ctrl.update(0.3, [1.0, 2.0], X0)


@pytest.mark.parametrize("bad, needle", [
    (dict(virtual_mass_kg=0.0), "virtual_mass_kg"),
    (dict(virtual_damping_nspm=-5.0), "virtual_damping_nspm"),
    (dict(dead_band_n=math.nan), "dead_band_n"),
    (dict(max_speed_mps=math.inf), "max_speed_mps"),
    (dict(dead_band_n=250.0), "below security_threshold_n"),
    (dict(force_time_constant_s=-0.1), "force_time_constant_s"),
])
def test_params_are_validated(bad, needle):
    with pytest.raises(ValueError, match=needle):
        AdmittanceParams(**bad)


def test_brake_is_the_compliance_stop_law():
    np.testing.assert_allclose(brake_wrench([0.1, -0.2, 0.0], 400.0), [-40, 80, 0, 0, 0, 0])
    np.testing.assert_array_equal(brake_wrench([np.nan, 0, 0], 400.0), np.zeros(6))
