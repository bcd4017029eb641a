from types import SimpleNamespace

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


def collision_behavior(lower_torque=(20.0,) * 7, upper_torque=(300.0,) * 7,
                       lower_force=(20.0,) * 6, upper_force=(300.0,) * 6):
    """A set_force_torque_collision_behavior request's four fields."""
    return SimpleNamespace(lower_torque_thresholds_nominal=lower_torque,
                           upper_torque_thresholds_nominal=upper_torque,
                           lower_force_thresholds_nominal=lower_force,
                           upper_force_thresholds_nominal=upper_force)


def test_collision_behavior_lower_is_contact_and_upper_is_collision():
    push = ([0, 25.0, 0, 0, 0, 0, 0], [0, 0, -40.0, 0, 0, 0])
    t = ContactThresholds.from_collision_behavior(collision_behavior(
        lower_torque=(10.0,) * 7, upper_torque=(24.0,) * 7, lower_force=(50.0,) * 6,
        upper_force=(60.0,) * 6), collision_reflex=True)
    assert t.collision_reflex
    np.testing.assert_array_equal(t.joint_contact_nm, [10.0] * 7)
    np.testing.assert_array_equal(t.cartesian_collision, [60.0] * 6)
    flags = contact_flags(*push, t)
    np.testing.assert_array_equal(flags.joint_collision, [0, 1, 0, 0, 0, 0, 0])   # 25 > 24
    np.testing.assert_array_equal(flags.cartesian_contact, np.zeros(6))          # 40 < 50
    # the same push against the defaults: a contact in both, no collision
    flags = contact_flags(*push, ContactThresholds.from_collision_behavior(collision_behavior()))
    assert not flags.collision and flags.cartesian_contact[2] == 1.0
    # zero thresholds are allowed: any non-zero estimate is flagged
    zero = ContactThresholds.from_collision_behavior(collision_behavior(
        (0.0,) * 7, (0.0,) * 7, (0.0,) * 6, (0.0,) * 6))
    assert contact_flags(*push, zero).collision


@pytest.mark.parametrize("fields, named", [
    (dict(lower_torque=(20.0,) * 6), "lower_torque_thresholds_nominal"),
    (dict(upper_force=(300.0,) * 5 + (np.nan,)), "upper_force_thresholds_nominal"),
    (dict(lower_force=(20.0,) * 5 + (-1.0,)), "lower_force_thresholds_nominal"),
    (dict(upper_torque=(300.0,) * 6 + (np.inf,)), "upper_torque_thresholds_nominal"),
    (dict(lower_force=(20.0,) * 3 + (40.0,) * 3, upper_force=(30.0,) * 6),
     "upper_force_thresholds_nominal must not be below lower_force_thresholds_nominal"),
    (dict(upper_torque=("a",) * 7), "upper_torque_thresholds_nominal"),
])
def test_bad_collision_behavior_is_refused_naming_its_field(fields, named):
    with pytest.raises(ValueError, match=named):
        ContactThresholds.from_collision_behavior(collision_behavior(**fields))
