"""The arm's translational Cartesian inertia: from a Jacobian and a mass matrix, and the Panda's
at the neutral pose from the identified model (Gaz et al. 2019).

The inertia a task-space law acting on the end effector moves: what the path feasibility check
and the tracking prediction (:mod:`panda_sim.features.tracking_prediction`) put into the
closed loop. No ROS.
"""
import functools

import numpy as np

from panda_sim.model.dynamics import PandaDynamics
from panda_sim.model.operational_space import cartesian_inertia
from panda_sim.model.panda_model import NEUTRAL_Q_RAD

__all__ = ["cartesian_inertia_kg", "neutral_cartesian_inertia_kg"]


def cartesian_inertia_kg(jacobian, mass_matrix):
    """Translational Cartesian inertia (3x3, kg): the translational block of the exact 6x6
    ``Lambda = (J M^-1 J^T)^-1`` (:func:`~panda_sim.model.operational_space.cartesian_inertia`
    without regularisation), the inertia felt with the orientation held (the thesis's
    controller also servoes orientation). ``jacobian`` is 6xn (linear rows first),
    ``mass_matrix`` nxn.
    """
    return cartesian_inertia(jacobian, mass_matrix, regularisation=0.0)[0][:3, :3]


@functools.lru_cache(maxsize=1)
def _neutral_inertia():
    terms = PandaDynamics().evaluate(NEUTRAL_Q_RAD, np.zeros(len(NEUTRAL_Q_RAD)))
    inertia = cartesian_inertia_kg(terms.jacobian_ee, terms.mass_matrix)
    inertia = 0.5 * (inertia + inertia.T)
    inertia.setflags(write=False)
    return inertia


def neutral_cartesian_inertia_kg():
    """The Panda's translational Cartesian inertia at the neutral pose (3x3, kg, base frame).

    ``cartesian_inertia_kg(J, M)`` at franka_ros_interface's neutral pose
    (``panda_model.NEUTRAL_Q_RAD``) for the panda_hand point (panda_simulator's EE), with the
    identified model's Jacobian and mass matrix (:class:`~panda_sim.model.dynamics.PandaDynamics`): about ``diag(11.0, 4.3, 5.1)`` kg
    with a 1.1 kg x-z coupling, i.e. 4.7 kg along a circle in the y-z plane. The default of
    :func:`~panda_sim.features.path_feasibility.check_path_feasibility` and
    :func:`~panda_sim.features.tracking_prediction.predict_tracking` when no inertia is given.
    Computed once (a few ms); returns a copy.
    """
    return _neutral_inertia().copy()
