"""Which way round an external force is signed: the one definition (no ROS).

``environment_on_robot``: the force the environment applies to the robot, which panda_simulator
reports and the thesis's laws work in (pushing the hand with -100 N along z reads about -100 N
along z). ``robot_on_environment``: libfranka's documented sign of ``O_F_ext_hat_K`` ("forces
applied by the robot to the environment are positive"), the exact negative. The simulator's
estimator reports in either (its ``~force_sign``); the controller converts what it reads into
the first (:func:`force_env_on_robot_n`), so that flipping both changes no behaviour.
"""
import enum

import numpy as np


class ForceSignConvention(str, enum.Enum):
    """Which way round a reported external force is signed."""

    #: The force the environment applies to the robot (panda_simulator, the thesis; ours).
    ENVIRONMENT_ON_ROBOT = "environment_on_robot"
    #: The force the robot applies to the environment (libfranka's documented sign).
    ROBOT_ON_ENVIRONMENT = "robot_on_environment"


ENVIRONMENT_ON_ROBOT = ForceSignConvention.ENVIRONMENT_ON_ROBOT.value
ROBOT_ON_ENVIRONMENT = ForceSignConvention.ROBOT_ON_ENVIRONMENT.value
#: convention -> the factor from environment-on-robot to it
FORCE_SIGNS = {ENVIRONMENT_ON_ROBOT: 1.0, ROBOT_ON_ENVIRONMENT: -1.0}
#: the conventions' names, in the parameter tables' order
FORCE_SIGN_NAMES = tuple(c.value for c in ForceSignConvention)
#: a convention (its name or member: a str enum hashes as its value) -> its factor
_SIGN_OF = {c.value: FORCE_SIGNS[c.value] for c in ForceSignConvention}


def force_env_on_robot_n(reported_force_n, convention):
    """Convert a reported force to the environment-on-robot convention.

    Parameters
    ----------
    reported_force_n : array_like
        Force (or wrench) as reported, in newtons (newton metres for torques).
    convention : ForceSignConvention or str
        The reporting convention.

    Returns
    -------
    numpy.ndarray
        The force the environment applies to the robot, same shape and frame.
    """
    try:
        sign = _SIGN_OF.get(convention)
    except TypeError:  # unhashable: not a convention either
        sign = None
    if sign is None:   # not a convention: ForceSignConvention's ValueError
        sign = FORCE_SIGNS[ForceSignConvention(convention).value]
    return sign * np.array(reported_force_n, dtype=float)
