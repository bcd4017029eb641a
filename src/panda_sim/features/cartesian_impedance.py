"""franka_example_controllers' cartesian impedance example controller (franka_ros 0.7.1), as a
law of one controller tick (no rospy).

Per tick, with the EE pose ``O_T_EE``, its zero Jacobian J (linear rows first, in O), the
joints q, dq and the Coriolis torque c:

* error e = [p - p_d; -R (x, y, z of q^-1 q_d)] (the quaternion's sign chosen nearest q_d);
* tau = J^T (-K e - D J dq) + (I - J^T pinv(J^T)) (k_n (q_n - q) - 2 sqrt(k_n) dq) + c, with
  D = 2 sqrt(K) and pinv damped (lambda 0.2, franka's ``pseudoInverse``); q_n the joints at
  the start;
* tau saturated to within :data:`TORQUE_RATE_MAX_NM_PER_TICK` of the last tick's command;
* then K, D, k_n and the equilibrium pose move towards their targets by
  :data:`FILTER_PER_TICK` of the way (the orientation by slerp), so that a new target or new
  gains are taken over smoothly (the gains start from zero, as franka's do).

Gravity is the robot's own (the simulator adds it, as the Panda does). The gains' targets are
franka's dynamic_reconfigure set :data:`COMPLIANCE_PARAMETERS`.
"""
import math

import numpy as np
import quaternion  # noqa: F401  (registers np.quaternion)

from panda_sim.model.pose_math import quaternion_from_rotation_matrix

#: the filter's share per tick (franka's ``filter_params_``)
FILTER_PER_TICK = 0.005
#: the torque rate limit per tick (franka's ``delta_tau_max_``, Nm)
TORQUE_RATE_MAX_NM_PER_TICK = 1.0
#: franka's pseudo-inverse damping
PINV_DAMPING = 0.2
#: compliance_param.cfg of franka_example_controllers 0.7.1: name -> (default, min, max, unit)
COMPLIANCE_PARAMETERS = {
    "translational_stiffness": (200.0, 0.0, 400.0, "N/m"),
    "rotational_stiffness": (10.0, 0.0, 30.0, "Nm/rad"),
    "nullspace_stiffness": (0.0, 0.0, 100.0, "Nm/rad"),
}


def compliance_values(values):
    """``{name: value}`` of the three gains, checked (finite, within franka's ranges);
    ValueError naming the first bad one."""
    out = {}
    for name, (_default, low, high, unit) in COMPLIANCE_PARAMETERS.items():
        v = float(values[name])
        if not (math.isfinite(v) and low <= v <= high):
            raise ValueError(f"{name} must be in [{low:g}, {high:g}] {unit}, got {v}")
        out[name] = v
    return out


def default_compliance():
    return {name: spec[0] for name, spec in COMPLIANCE_PARAMETERS.items()}


def gain_matrices(values):
    """(K 6x6, D 6x6, k_null) of checked gains: D = 2 sqrt(K)."""
    kt, kr = values["translational_stiffness"], values["rotational_stiffness"]
    k = np.r_[np.full(3, kt), np.full(3, kr)]
    return np.diag(k), np.diag(2.0 * np.sqrt(k)), values["nullspace_stiffness"]


def damped_pinv(a, damping=PINV_DAMPING):
    """franka's damped pseudo-inverse: V diag(s / (s^2 + lambda^2)) U^T."""
    u, s, vt = np.linalg.svd(a, full_matrices=False)
    return vt.T @ np.diag(s / (s * s + damping * damping)) @ u.T


def pose_error(T_O_EE, position_d_m, orientation_d):
    """franka's 6-vector error of the pose ``T_O_EE`` from the equilibrium pose."""
    R = T_O_EE[:3, :3]
    q = quaternion_from_rotation_matrix(R)
    qd = orientation_d
    if q.w * qd.w + q.x * qd.x + q.y * qd.y + q.z * qd.z < 0.0:
        q = -q
    e = q.inverse() * qd
    return np.r_[T_O_EE[:3, 3] - position_d_m, -R @ np.array([e.x, e.y, e.z])]


def saturate_torque_rate(tau_nm, tau_last_nm, max_step_nm=TORQUE_RATE_MAX_NM_PER_TICK):
    return tau_last_nm + np.clip(tau_nm - tau_last_nm, -max_step_nm, max_step_nm)


def _slerp(q0, q1, t):
    if q0.w * q1.w + q0.x * q1.x + q0.y * q1.y + q0.z * q1.z < 0.0:
        q1 = -q1
    return quaternion.slerp_evaluate(q0, q1, t).normalized()


class CartesianImpedanceLaw:
    """The law's state: the equilibrium pose and gains (targets and filtered values), the
    null-space rest and the last command.

    :param T_O_EE: the EE pose at the start (the first equilibrium pose).
    :param q_rad: the joints at the start (the null-space rest).
    :param compliance: the gains' targets (default franka's).
    """

    def __init__(self, T_O_EE, q_rad, compliance=None):
        self.K, self.D, self.k_null = np.zeros((6, 6)), np.zeros((6, 6)), 0.0
        self.set_compliance(compliance or default_compliance())
        self.tau_last_nm = np.zeros(7)
        self.start(T_O_EE, q_rad)

    def start(self, T_O_EE, q_rad):
        """franka's ``starting()``: the equilibrium pose and its target at ``T_O_EE``, the
        null-space rest at ``q_rad``; the gains and the last command stay."""
        self.position_d_m = np.array(T_O_EE[:3, 3], float)
        self.orientation_d = quaternion_from_rotation_matrix(T_O_EE[:3, :3])
        self.position_target_m = self.position_d_m.copy()
        self.orientation_target = self.orientation_d
        self.q_null_rad = np.array(q_rad, float)

    def set_compliance(self, values):
        """New gain targets (checked: ValueError and nothing changed)."""
        self.compliance = compliance_values(values)
        self.K_target, self.D_target, self.k_null_target = gain_matrices(self.compliance)

    def set_target(self, position_m, orientation):
        """A new equilibrium pose (base frame; a unit ``np.quaternion``), its sign kept
        nearest the last target's, as franka's callback does. ValueError if not finite."""
        p = np.asarray(position_m, dtype=float)
        o = orientation
        if p.shape != (3,) or not np.all(np.isfinite(p)) or not np.isfinite(
                [o.w, o.x, o.y, o.z]).all() or abs(o.norm() - 1.0) > 1e-3:
            raise ValueError(f"equilibrium pose must be a finite position and a unit "
                             f"quaternion, got {p.tolist()} and {o}")
        last = self.orientation_target
        if last.w * o.w + last.x * o.x + last.y * o.y + last.z * o.z < 0.0:
            o = -o
        self.position_target_m = p.copy()
        self.orientation_target = o.normalized()

    def step(self, T_O_EE, jacobian, q_rad, dq_radps, coriolis_nm, twist=None):
        """This tick's joint torques (without gravity); then the filters advance.

        ``twist``: the EE twist J dq of the same instant, if the state carries it (else J dq
        of ``dq_radps``)."""
        J = np.asarray(jacobian, float)
        q, dq = np.asarray(q_rad, float), np.asarray(dq_radps, float)
        e = pose_error(T_O_EE, self.position_d_m, self.orientation_d)
        v = J @ dq if twist is None else np.asarray(twist, float)
        tau_task = J.T @ (-self.K @ e - self.D @ v)
        projector = np.eye(7) - J.T @ damped_pinv(J.T)
        k = self.k_null
        tau_null = projector @ (k * (self.q_null_rad - q) - 2.0 * math.sqrt(k) * dq)
        tau = saturate_torque_rate(tau_task + tau_null + np.asarray(coriolis_nm, float),
                                   self.tau_last_nm)
        self.tau_last_nm = tau
        a = FILTER_PER_TICK
        self.K = a * self.K_target + (1.0 - a) * self.K
        self.D = a * self.D_target + (1.0 - a) * self.D
        self.k_null = a * self.k_null_target + (1.0 - a) * self.k_null
        self.position_d_m = a * self.position_target_m + (1.0 - a) * self.position_d_m
        self.orientation_d = _slerp(self.orientation_d, self.orientation_target, a)
        return tau
