"""The controller's posture term: a joint spring and damper in the Jacobian's null space (no rospy)."""
import numpy as np

from panda_sim.model.operational_space import null_space_projector
from panda_sim.model.validation import all_finite


def null_space_torques(jacobian_6x7, q_rad, dq_radps, q_rest_rad, stiffness_nmprad,
                       damping_nmsprad, projector=None):
    """Posture torques that do not act on the end effector (to first order): a joint spring
    to ``q_rest_rad`` and a damper, projected into the Jacobian's null space,
    ``tau = (I - J^T (J J^T)^-1 J) (K (q_rest - q) - D dq)``.

    Not in the thesis: ``tau = J^T F`` alone leaves the Panda's seventh degree of freedom (the
    elbow's self-motion) undamped and unsprung, so after a few goal changes it drifts into a
    joint limit (a reflex on the real arm and in the simulator).

    :param projector: a recent :func:`null_space_projector` to reuse (it changes slowly).
    """
    q, dq, q_rest = (np.asarray(v, dtype=float).reshape(-1) for v in (q_rad, dq_radps, q_rest_rad))
    if q.shape != (7,) or dq.shape != (7,) or q_rest.shape != (7,):
        raise ValueError(f"q, dq and q_rest must have 7 entries, got {q.shape}, {dq.shape}, "
                         f"{q_rest.shape}")
    if not (all_finite(q) and all_finite(dq)):
        raise ValueError("q and dq must be finite")
    if projector is None:
        projector = null_space_projector(jacobian_6x7)
    return np.asarray(projector).dot(stiffness_nmprad * (q_rest - q) - damping_nmsprad * dq)
