import numpy as np
import pytest

from panda_sim.sim.contact_monitor import ContactThresholds, contact_flags


def test_push_reports_contact_but_no_collision_by_default():
    flags = contact_flags(np.r_[0, 25.0, 0, 0, 0, 0, 0], [0, 0, -40.0, 0, 0, 0],
                          ContactThresholds().validated())
    np.testing.assert_array_equal(flags.joint_contact, [0, 1, 0, 0, 0, 0, 0])
    np.testing.assert_array_equal(flags.cartesian_contact, [0, 0, 1, 0, 0, 0])
    assert not flags.collision


def test_collision_above_its_threshold():
    flags = contact_flags(np.zeros(7), [350.0, 0, 0, 0, 0, 0], ContactThresholds().validated())
    assert flags.collision and flags.cartesian_collision[0] == 1.0


@pytest.mark.parametrize("kwargs", [
    dict(joint_contact_nm=np.full(7, -1.0)),
    dict(cartesian_collision=np.full(6, np.nan)),
    dict(cartesian_contact=np.full(6, 50.0), cartesian_collision=np.full(6, 40.0)),
    dict(joint_contact_nm=np.full(6, 20.0)),
])
def test_bad_thresholds_are_refused(kwargs):
    with pytest.raises(ValueError):
        ContactThresholds(**kwargs).validated()
