"""The Panda's rigid-body model: M, C, g, J and the EE pose at one state (pinocchio).

A real Panda's controller box evaluates a model of the arm (libfranka's model library) at the
measured state; it is not the arm itself. :class:`PandaDynamics` is that model for the
simulator: built with pinocchio from the same URDF writer as the simulated plant
(:func:`~panda_sim.model.urdf_model.build_urdf`, fingers fixed, so 7 DoF), from whichever link
inertials it is given. The plant (PyBullet) keeps contact and integration; everything the robot
computes with (gravity compensation, the joint controllers' inverse dynamics, the momentum
observer, the published M, C dq, g, J, O_T_EE) comes from one :meth:`PandaDynamics.evaluate`
per step, shared.

Frames: the model's root is ``panda_link0`` (the robot's base O); the EE point is
``panda_hand`` (panda_simulator's tip) or the hand TCP 0.1034 m further along the hand's z.
Jacobians are the geometric ones of that point, linear rows first, expressed in O.

No ROS, no PyBullet.
"""
from dataclasses import dataclass

import numpy as np
import pinocchio

from panda_sim.model.panda_model import HAND_TCP_OFFSET_M, IDENTIFIED_INERTIALS, N_JOINTS
from panda_sim.model.urdf_model import build_urdf

EE_HAND_FRAME = "panda_hand"
EE_TCP_FRAME = "panda_sim_tcp"
FLANGE_FRAME = "panda_link8"

_LOWER = np.tril_indices(N_JOINTS, -1)
#: the same entries as flat indices of a C-ordered 7x7 (row, column) and of its transpose
_LOWER_FLAT = np.ravel_multi_index(_LOWER, (N_JOINTS, N_JOINTS))
_UPPER_FLAT = np.ravel_multi_index(_LOWER[::-1], (N_JOINTS, N_JOINTS))


@dataclass(frozen=True)
class DynamicsTerms:
    """The model evaluated at one state ``(q, dq)``; arrays are owned (not views).

    Attributes
    ----------
    q_rad, dq_radps : ndarray of 7
        The state the terms belong to.
    mass_matrix : (7, 7) ndarray
        M(q), kg m^2, symmetric.
    gravity_nm : ndarray of 7
        g(q), Nm.
    coriolis_nm : ndarray of 7
        C(q, dq) dq, Nm.
    coriolis_transpose_nm : ndarray of 7
        C(q, dq)^T dq, Nm (what the momentum observer needs).
    jacobian_ee : (6, 7) ndarray
        Geometric Jacobian of the EE point in O (linear rows, then angular).
    T_base_ee : (4, 4) ndarray
        EE pose in O.
    """

    q_rad: np.ndarray
    dq_radps: np.ndarray
    mass_matrix: np.ndarray
    gravity_nm: np.ndarray
    coriolis_nm: np.ndarray
    coriolis_transpose_nm: np.ndarray
    jacobian_ee: np.ndarray
    T_base_ee: np.ndarray


def scaled_inertials(inertials, factors):
    """``inertials`` with each listed link's mass and inertia scaled by its factor (the density
    changes uniformly; centres of mass stay)."""
    out = dict(inertials)
    for name, f in factors.items():
        li = inertials[name]
        out[name] = type(li)(li.mass_kg * f, li.com_m, tuple(v * f for v in li.inertia))
    return out


class PandaDynamics:
    """pinocchio model of one Panda; see the module docstring.

    :param inertials: ``{link name: LinkInertial}`` (default: the identified ones of Gaz et
        al. 2019, :data:`~panda_sim.model.panda_model.IDENTIFIED_INERTIALS`).
    :param ee_tcp: EE point at the hand TCP (True) or at ``panda_hand`` (False).
    :param finger_opening_m: finger opening (the fingers are rigid parts of the hand).
    :param gravity_mps2: gravity along -z of O.
    """

    def __init__(self, inertials=IDENTIFIED_INERTIALS, ee_tcp=False, finger_opening_m=0.04,
                 gravity_mps2=9.81):
        self.inertials = dict(inertials)
        urdf = build_urdf(for_simulator=True, finger_opening_m=finger_opening_m,
                          inertials=self.inertials)
        model = pinocchio.buildModelFromXML(urdf)
        if model.nv != N_JOINTS:
            raise ValueError(f"expected a {N_JOINTS}-DoF model, got {model.nv}")
        model.gravity.linear = np.array([0.0, 0.0, -float(gravity_mps2)])
        hand = model.getFrameId(EE_HAND_FRAME)
        if ee_tcp:
            f = model.frames[hand]
            offset = pinocchio.SE3(np.eye(3), np.array([0.0, 0.0, HAND_TCP_OFFSET_M]))
            hand = model.addFrame(pinocchio.Frame(EE_TCP_FRAME, f.parent, hand,
                                                  f.placement * offset,
                                                  pinocchio.FrameType.OP_FRAME))
        self.model = model
        self.data = model.createData()
        self.ee_frame_id = hand
        self.ee_tcp = bool(ee_tcp)
        flange = model.frames[model.getFrameId(FLANGE_FRAME)]
        self._flange_joint = flange.parent
        self._flange_placement = flange.placement
        self._unloaded_inertia = model.inertias[flange.parent].copy()
        self.load_mass_kg = 0.0

    def set_load(self, mass_kg, com_flange_m, inertia_kgm2):
        """Add a payload to the model from now on, replacing the previous one (franka's
        set_load): ``mass_kg`` at ``com_flange_m`` (panda_link8's frame, m) with the 3x3
        ``inertia_kgm2`` about it; a mass of 0 removes it. The plant is not changed."""
        load = pinocchio.Inertia(float(mass_kg), np.asarray(com_flange_m, float),
                                 np.asarray(inertia_kgm2, float))
        self.model.inertias[self._flange_joint] = (
            self._unloaded_inertia + self._flange_placement.act(load))
        self.load_mass_kg = float(mass_kg)

    def evaluate(self, q_rad, dq_radps):
        """Every term at ``(q, dq)``: a :class:`DynamicsTerms` (about 20 us)."""
        m, d = self.model, self.data
        q = np.array(q_rad, dtype=float)
        dq = np.array(dq_radps, dtype=float)
        pinocchio.computeJointJacobians(m, d, q)  # also the joint placements
        pinocchio.updateFramePlacement(m, d, self.ee_frame_id)
        jac = pinocchio.getFrameJacobian(m, d, self.ee_frame_id,
                                         pinocchio.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        T = d.oMf[self.ee_frame_id].homogeneous
        M = pinocchio.crba(m, d, q).copy()   # upper triangle only
        flat = M.reshape(-1)                 # a view: M is a fresh C-ordered copy
        flat[_LOWER_FLAT] = flat[_UPPER_FLAT]
        g = pinocchio.computeGeneralizedGravity(m, d, q).copy()
        C = pinocchio.computeCoriolisMatrix(m, d, q, dq)
        return DynamicsTerms(q, dq, M, g, C.dot(dq), C.T.dot(dq), jac, T)

    def inverse_dynamics(self, q_rad, dq_radps, ddq_radps2):
        """M(q) ddq + C(q, dq) dq + g(q) (Nm)."""
        return pinocchio.rnea(self.model, self.data, np.asarray(q_rad, float),
                              np.asarray(dq_radps, float), np.asarray(ddq_radps2, float)).copy()

    def gravity_nm(self, q_rad):
        """g(q) (Nm)."""
        return pinocchio.computeGeneralizedGravity(self.model, self.data,
                                                   np.asarray(q_rad, float)).copy()

    def mass_matrix(self, q_rad):
        """M(q), symmetric (kg m^2)."""
        M = pinocchio.crba(self.model, self.data, np.asarray(q_rad, float)).copy()
        M[_LOWER] = M.T[_LOWER]
        return M

    def T_base_ee(self, q_rad):
        """EE pose in O."""
        pinocchio.forwardKinematics(self.model, self.data, np.asarray(q_rad, float))
        pinocchio.updateFramePlacement(self.model, self.data, self.ee_frame_id)
        return self.data.oMf[self.ee_frame_id].homogeneous.copy()
