"""The drives' friction: the identified sliding friction (scaled or off), the stick-slip
bristles that hold up to the breakaway torque at rest and let go above it, relaxed on reset,
and bad parameters refused."""
import numpy as np
import pytest

from panda_sim.model.panda_model import friction_torque_nm
from panda_sim.sim.joint_friction import DriveFriction, StaticFrictionParams

DT = 1e-3
STATIC = StaticFrictionParams(breakaway_nm=np.full(7, 0.5), stiffness_nmprad=np.full(7, 1e4),
                              damping_nmsprad=np.zeros(7), stribeck_speed_radps=0.01)


def test_the_identified_friction_scaled_or_off_without_static_friction():
    dq = np.linspace(-1.0, 1.0, 7)
    np.testing.assert_allclose(DriveFriction(True, None, DT).torque_nm(dq), friction_torque_nm(dq))
    np.testing.assert_allclose(DriveFriction(0.5, None, DT).torque_nm(dq),
                               0.5 * friction_torque_nm(dq))
    off = DriveFriction(False, None, DT)
    assert not off.active and np.all(off.torque_nm(dq) == 0.0)
    assert DriveFriction(False, STATIC, DT).active


def test_the_bristles_resist_a_slow_creep_up_to_the_breakaway_torque():
    friction = DriveFriction(False, STATIC, DT)
    creep = np.full(7, 1e-4)     # far below the Stribeck speed: the joint sticks
    taus = [friction.torque_nm(creep) for _ in range(2000)]
    # the bristle deflects with the motion and holds it with the sign of the motion
    assert np.all(taus[1] > taus[0]) and np.all(taus[0] > 0.0)
    # and never more than the breakaway torque
    assert np.all(np.array(taus) <= STATIC.breakaway_nm + 1e-9)
    assert taus[-1][0] == pytest.approx(0.5, rel=0.02)   # 1 - e^-4 of it after 2 s
    assert STATIC.presliding_displacement_rad[0] == pytest.approx(0.5 / 1e4)


def test_above_the_stribeck_speed_only_the_sliding_friction_is_left():
    friction = DriveFriction(True, STATIC, DT)
    fast = np.full(7, 0.5)
    for _ in range(50):
        tau = friction.torque_nm(fast)
    np.testing.assert_allclose(tau, friction_torque_nm(fast), atol=1e-6)


def test_reset_relaxes_the_bristles():
    friction = DriveFriction(False, STATIC, DT)
    friction.torque_nm(np.full(7, 1e-4))
    assert np.all(friction.z_rad > 0.0)
    friction.reset()
    assert np.all(friction.z_rad == 0.0)
    np.testing.assert_array_equal(friction.torque_nm(np.zeros(7)), np.zeros(7))


@pytest.mark.parametrize("field, value", [("breakaway_nm", np.zeros(7)),
                                          ("stiffness_nmprad", np.full(6, 1.0)),
                                          ("damping_nmsprad", np.full(7, -1.0)),
                                          ("stribeck_speed_radps", 0.0)])
def test_bad_static_friction_is_refused(field, value):
    kwargs = dict(breakaway_nm=np.full(7, 0.5), stiffness_nmprad=np.full(7, 1e4),
                  damping_nmsprad=np.zeros(7), stribeck_speed_radps=0.01)
    kwargs[field] = value
    with pytest.raises(ValueError, match=field):
        StaticFrictionParams(**kwargs)
