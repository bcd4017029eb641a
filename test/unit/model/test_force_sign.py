"""The force-sign conversion on its own: forces and whole wrenches keep their shape and frame,
the conventions by name or enum, an unknown convention refused. (Both nodes naming the same
conventions: package/test_force_sign_conventions.py.)"""
import numpy as np
import pytest

from panda_sim.model.force_sign import (ENVIRONMENT_ON_ROBOT, FORCE_SIGN_NAMES,
                                        ROBOT_ON_ENVIRONMENT, ForceSignConvention,
                                        force_env_on_robot_n)


def test_a_wrench_or_a_batch_keeps_its_shape_and_a_new_array_is_returned():
    wrenches = np.arange(12.0).reshape(2, 6)
    out = force_env_on_robot_n(wrenches, ROBOT_ON_ENVIRONMENT)
    np.testing.assert_array_equal(out, -wrenches)
    same = force_env_on_robot_n(wrenches, ENVIRONMENT_ON_ROBOT)
    np.testing.assert_array_equal(same, wrenches)
    assert same is not wrenches
    assert force_env_on_robot_n([1, 2, 3], ENVIRONMENT_ON_ROBOT).dtype == float


def test_the_conventions_by_name_or_enum_in_the_tables_order():
    assert FORCE_SIGN_NAMES == (ENVIRONMENT_ON_ROBOT, ROBOT_ON_ENVIRONMENT)
    f = [0.0, 0.0, -100.0]
    np.testing.assert_array_equal(
        force_env_on_robot_n(f, ForceSignConvention.ROBOT_ON_ENVIRONMENT),
        force_env_on_robot_n(f, ROBOT_ON_ENVIRONMENT))
    with pytest.raises(ValueError):
        force_env_on_robot_n(f, "libfranka")
