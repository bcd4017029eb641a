"""Contact and collision flags from the external-force estimate, as franka's
``setCollisionBehavior`` defines them.

Each joint torque and each Cartesian wrench component has a *contact* threshold (the flag
reports a contact) and a *collision* threshold (the flag reports a collision and, if the
reflex is enabled, the robot stops in a reflex). franka_control's defaults (20 N / 20 Nm for
both) would turn every intended push into a reflex, so here contacts report from 20 N / 20 Nm
but collisions only from 300 N / 300 Nm (above the compliance feature's 200 N security
threshold) and the collision reflex is off by default.
"""
from dataclasses import dataclass, field

import numpy as np


def _full(value, n):
    return lambda: np.full(n, float(value))


@dataclass
class ContactThresholds:
    """Thresholds on |tau_ext| (Nm, 7 joints) and |F_ext| (N and Nm, 6 components)."""

    joint_contact_nm: np.ndarray = field(default_factory=_full(20.0, 7))
    joint_collision_nm: np.ndarray = field(default_factory=_full(300.0, 7))
    cartesian_contact: np.ndarray = field(default_factory=_full(20.0, 6))
    cartesian_collision: np.ndarray = field(default_factory=_full(300.0, 6))
    collision_reflex: bool = False

    def validated(self):
        for name in ("joint_contact_nm", "joint_collision_nm", "cartesian_contact",
                     "cartesian_collision"):
            v = np.asarray(getattr(self, name), dtype=float)
            n = 7 if name.startswith("joint") else 6
            if v.shape != (n,) or not np.all(np.isfinite(v)) or np.any(v <= 0):
                raise ValueError(f"{name} must be {n} finite positive thresholds, got {v.tolist()}")
            setattr(self, name, v)
        if np.any(self.joint_collision_nm < self.joint_contact_nm) or \
                np.any(self.cartesian_collision < self.cartesian_contact):
            raise ValueError("collision thresholds must not be below the contact thresholds")
        return self


@dataclass(frozen=True)
class ContactFlags:
    joint_contact: np.ndarray
    joint_collision: np.ndarray
    cartesian_contact: np.ndarray
    cartesian_collision: np.ndarray

    @property
    def collision(self):
        return bool(self.joint_collision.any() or self.cartesian_collision.any())


def contact_flags(tau_ext_nm, wrench_k, thresholds: ContactThresholds):
    """Flags (1.0 / 0.0 per component, as RobotState carries them) for one estimate."""
    tau = np.abs(np.asarray(tau_ext_nm, dtype=float))
    w = np.abs(np.asarray(wrench_k, dtype=float))
    return ContactFlags(
        joint_contact=(tau > thresholds.joint_contact_nm).astype(float),
        joint_collision=(tau > thresholds.joint_collision_nm).astype(float),
        cartesian_contact=(w > thresholds.cartesian_contact).astype(float),
        cartesian_collision=(w > thresholds.cartesian_collision).astype(float),
    )
