"""The force-sign convention, defined once: the conversion undoes the estimator's factor.
(Both nodes declare the same conventions: package/test_config_consistency.py.)"""
import numpy as np
import pytest

from panda_sim.model.force_sign import (ENVIRONMENT_ON_ROBOT, FORCE_SIGN_NAMES, FORCE_SIGNS,
                                        ROBOT_ON_ENVIRONMENT, force_env_on_robot_n)


@pytest.mark.parametrize("convention", FORCE_SIGN_NAMES)
def test_reading_a_report_undoes_its_sign(convention):
    f = np.array([1.0, -2.0, 3.0])
    np.testing.assert_allclose(force_env_on_robot_n(FORCE_SIGNS[convention] * f, convention), f)


def test_libfranka_sign_is_the_negative():
    assert FORCE_SIGNS[ROBOT_ON_ENVIRONMENT] == -FORCE_SIGNS[ENVIRONMENT_ON_ROBOT] == -1.0
    with pytest.raises(ValueError):
        force_env_on_robot_n([1.0, 0.0, 0.0], "robot")
