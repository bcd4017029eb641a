"""A path against the Panda's limits (Franka's control-parameters documentation).

Cartesian translation 1.7 m/s and 13 m/s^2, rotation 2.5 rad/s, and the joint velocity and
acceleration limits, the latter through a Jacobian at the path's pose
(``dq = pinv(J) [v; 0]``, ``ddq = pinv(J) [a; 0]``) or a function ``q -> J`` integrated along
the path from ``q0_rad`` (then the joint range is checked too). A violation is fixed by slowing
the path down: velocities scale with ``1/f`` and accelerations with ``1/f^2``, so each
peak-over-limit ratio comes with its power (0: no slow-down fixes it).

Approximations: the joint check uses the minimum-norm ``pinv(J)`` solution, whereas the
thesis's ``tau = J^T F`` leaves null-space motion to the dynamics; with a constant Jacobian
``ddq`` neglects ``dJ/dt dq``. No ROS.
"""
import math
from dataclasses import dataclass

import numpy as np

from panda_sim.model.panda_model import (
    CARTESIAN_MAX_ACCEL_MPS2,
    CARTESIAN_MAX_ANGULAR_SPEED_RADPS,
    CARTESIAN_MAX_SPEED_MPS,
)

__all__ = ["CartesianLimits", "limit_ratios", "limit_slow_down_factor"]


@dataclass(frozen=True)
class CartesianLimits:
    """The Panda's Cartesian limits (Franka's control-parameters documentation)."""

    translation_velocity_mps: float = CARTESIAN_MAX_SPEED_MPS
    translation_acceleration_mps2: float = CARTESIAN_MAX_ACCEL_MPS2
    rotation_velocity_radps: float = CARTESIAN_MAX_ANGULAR_SPEED_RADPS


def limit_ratios(path, times, cartesian_limits, joint_limits, jacobian, q0_rad):
    """Peak-over-limit ratios of ``path`` sampled at ``times``; returns (ratios, metrics, notes):
    ``ratios`` maps a limit's name to (peak / limit, power), ``metrics`` the peaks, ``notes``
    what was and was not checked."""
    v = path.velocity(times)
    a = path.acceleration(times)
    angular = getattr(path, "angular_velocity", None)
    w = angular(times) if callable(angular) else np.zeros_like(v)
    metrics = {
        "peak_speed_mps": float(np.max(np.linalg.norm(v, axis=-1))),
        "peak_acceleration_mps2": float(np.max(np.linalg.norm(a, axis=-1))),
        "peak_angular_speed_radps": float(np.max(np.linalg.norm(w, axis=-1))),
    }
    ratios = {
        "translation speed": (metrics["peak_speed_mps"]
                              / cartesian_limits.translation_velocity_mps, 1),
        "translation acceleration": (metrics["peak_acceleration_mps2"]
                                     / cartesian_limits.translation_acceleration_mps2, 2),
        "rotation speed": (metrics["peak_angular_speed_radps"]
                           / cartesian_limits.rotation_velocity_radps, 1),
    }
    notes = []
    if jacobian is None:
        notes.append("joint limits not checked: no Jacobian given")
        return ratios, metrics, notes
    twist = np.concatenate([v, w], axis=-1)
    accel = np.concatenate([a, np.zeros_like(a)], axis=-1)
    dq_max = np.asarray(joint_limits.dq_max_radps, dtype=float)
    ddq_max = np.asarray(joint_limits.ddq_max_radps2, dtype=float)
    if callable(jacobian):
        if q0_rad is None:
            raise ValueError("a Jacobian function q -> J needs q0_rad, the joint position at "
                             "the path's start")
        q = np.asarray(q0_rad, dtype=float).copy()
        qs, dqs = [q.copy()], []
        for k in range(len(times)):
            dq = _joint_rates(jacobian(q), twist[k])
            dqs.append(dq)
            if k + 1 < len(times):
                dt = times[k + 1] - times[k]
                predictor = q + dt * dq
                q = q + 0.5 * dt * (dq + _joint_rates(jacobian(predictor), twist[k + 1]))
                qs.append(q.copy())
        qs, dqs = np.array(qs), np.array(dqs)
        ddqs = np.gradient(dqs, times, axis=0)
        q_min = np.asarray(joint_limits.q_min_rad, dtype=float)
        q_max = np.asarray(joint_limits.q_max_rad, dtype=float)
        outside = (qs < q_min) | (qs > q_max)
        metrics["joint_position_outside"] = bool(np.any(outside))
        if np.any(outside):
            joint = int(np.argmax(np.any(outside, axis=0))) + 1
            ratios[f"joint {joint} position range"] = (math.inf, 0)
        notes.append("joint rates from pinv(J(q)) integrated along the path from q0_rad "
                     "(minimum-norm, no null-space motion)")
    else:
        dqs = _joint_rates(np.asarray(jacobian, dtype=float), twist)
        ddqs = _joint_rates(np.asarray(jacobian, dtype=float), accel)
        notes.append("joint rates from pinv(J) at one pose: ddq = pinv(J) a neglects "
                     "dJ/dt dq")
    dq_ratio = np.max(np.abs(dqs), axis=0) / dq_max
    ddq_ratio = np.max(np.abs(ddqs), axis=0) / ddq_max
    metrics["joint_velocity_ratio"] = float(np.max(dq_ratio))
    metrics["joint_acceleration_ratio"] = float(np.max(ddq_ratio))
    j_v, j_a = int(np.argmax(dq_ratio)), int(np.argmax(ddq_ratio))
    ratios[f"joint {j_v + 1} velocity"] = (float(dq_ratio[j_v]), 1)
    ratios[f"joint {j_a + 1} acceleration"] = (float(ddq_ratio[j_a]), 2)
    return ratios, metrics, notes


def _joint_rates(jacobian, twist):
    """``pinv(J) twist`` for one J and one or many twists (6 or 3 rows)."""
    J = np.asarray(jacobian, dtype=float)
    if J.ndim != 2 or J.shape[0] not in (3, 6):
        raise ValueError(f"the Jacobian must be 3xn or 6xn, got shape {J.shape}")
    x = np.asarray(twist, dtype=float)[..., :J.shape[0]]
    return x @ np.linalg.pinv(J).T


def limit_slow_down_factor(ratios):
    """Smallest time scale making every ratio <= 1 (``ratio ** (1/power)``)."""
    factor = 1.0
    for ratio, power in ratios.values():
        if power == 0 and ratio > 1.0:
            return math.inf
        if power and ratio > 1.0:
            factor = max(factor, ratio ** (1.0 / power))
    return factor
