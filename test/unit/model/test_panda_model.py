"""The Panda's model numbers: the identified friction is zero at rest and has the sign of the
velocity, the limits are ordered and the neutral pose lies within them."""
import numpy as np
from hypothesis import given, strategies as st

from panda_sim.model.panda_model import (GAZEBO_INERTIALS, IDENTIFIED_INERTIALS,
                                         MECHANICAL_STOP_MARGIN_RAD, N_JOINTS, NEUTRAL_Q_RAD,
                                         PANDA_LIMITS, friction_torque_nm)


def test_friction_is_zero_at_rest():
    np.testing.assert_allclose(friction_torque_nm(np.zeros(N_JOINTS)), np.zeros(N_JOINTS),
                               atol=1e-15)


@given(st.floats(1e-3, 3.0))
def test_friction_has_the_sign_of_the_velocity_and_grows_with_it(speed):
    up = friction_torque_nm(np.full(N_JOINTS, speed))
    assert np.all(up > 0.0) and np.all(friction_torque_nm(np.full(N_JOINTS, -speed)) < 0.0)
    assert np.all(friction_torque_nm(np.full(N_JOINTS, 1.5 * speed)) >= up)


def test_the_limits_are_ordered_and_the_neutral_pose_within_them():
    lim = PANDA_LIMITS
    assert np.all(lim.q_min_rad < lim.q_max_rad)
    for a in (lim.dq_max_radps, lim.ddq_max_radps2, lim.dddq_max_radps3, lim.tau_max_nm,
              lim.dtau_max_nmps):
        assert a.shape == (N_JOINTS,) and np.all(a > 0.0)
    assert np.all(NEUTRAL_Q_RAD > lim.q_min_rad + MECHANICAL_STOP_MARGIN_RAD)
    assert np.all(NEUTRAL_Q_RAD < lim.q_max_rad - MECHANICAL_STOP_MARGIN_RAD)


def test_the_gazebo_arm_is_the_identified_one_apart_from_its_base_link1_and_hand():
    changed = {k for k in GAZEBO_INERTIALS if GAZEBO_INERTIALS[k] != IDENTIFIED_INERTIALS.get(k)}
    assert changed == {"panda_link0", "panda_link1", "panda_hand", "panda_leftfinger",
                       "panda_rightfinger"}
    assert GAZEBO_INERTIALS["panda_link1"].mass_kg == IDENTIFIED_INERTIALS["panda_link1"].mass_kg
