"""The force-sign convention, defined once: the simulator's estimate and the controller's
reading of it name the same conventions, and the conversion undoes the estimator's factor."""
import numpy as np
import pytest

from panda_sim.features.controller.controller_parameters import CONTROLLER_PARAMETERS
from panda_sim.model.force_sign import (ENVIRONMENT_ON_ROBOT, FORCE_SIGN_NAMES, FORCE_SIGNS,
                                        ROBOT_ON_ENVIRONMENT, force_env_on_robot_n)
from panda_sim.sim.parameters import SIMULATOR_PARAMETERS


def test_both_nodes_declare_the_same_conventions_and_default():
    sim, ctrl = SIMULATOR_PARAMETERS["force_sign"], CONTROLLER_PARAMETERS["force_sign"]
    assert sim.choices == ctrl.choices == FORCE_SIGN_NAMES == (
        "environment_on_robot", "robot_on_environment")
    assert sim.default == ctrl.default == ENVIRONMENT_ON_ROBOT


@pytest.mark.parametrize("convention", FORCE_SIGN_NAMES)
def test_reading_a_report_undoes_its_sign(convention):
    f = np.array([1.0, -2.0, 3.0])
    np.testing.assert_allclose(force_env_on_robot_n(FORCE_SIGNS[convention] * f, convention), f)


def test_libfranka_sign_is_the_negative():
    assert FORCE_SIGNS[ROBOT_ON_ENVIRONMENT] == -FORCE_SIGNS[ENVIRONMENT_ON_ROBOT] == -1.0
    with pytest.raises(ValueError):
        force_env_on_robot_n([1.0, 0.0, 0.0], "robot")
