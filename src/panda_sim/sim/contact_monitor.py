"""Contact and collision flags from the external-force estimate, as franka's
``setCollisionBehavior`` defines them.

Each joint torque and each Cartesian wrench component has a *contact* threshold (the flag
reports a contact) and a *collision* threshold (the flag reports a collision and, if the
reflex is enabled, the robot stops in a reflex). franka_control's defaults (20 N / 20 Nm for
both) would turn every intended push into a reflex, so here contacts report from 20 N / 20 Nm
but collisions only from 300 N / 300 Nm (above the compliance feature's 200 N security
threshold) and the collision reflex is off by default.

franka_control's ``set_force_torque_collision_behavior`` service sets the thresholds at run
time (:meth:`ContactThresholds.from_collision_behavior`): its *lower* thresholds are the
contact ones, its *upper* the collision ones. It carries the *nominal* thresholds only; the
real robot has a second set for acceleration phases, which this simulator does not separate.
"""
from dataclasses import dataclass, field

import numpy as np

from panda_sim.model.validation import fail


def _full(value, n):
    return lambda: np.full(n, float(value))


#: the attribute each of ``set_force_torque_collision_behavior``'s request fields sets
COLLISION_BEHAVIOR_FIELDS = {"lower_torque_thresholds_nominal": "joint_contact_nm",
                             "upper_torque_thresholds_nominal": "joint_collision_nm",
                             "lower_force_thresholds_nominal": "cartesian_contact",
                             "upper_force_thresholds_nominal": "cartesian_collision"}


@dataclass
class ContactThresholds:
    """Thresholds on |tau_ext| (Nm, 7 joints) and |F_ext| (N and Nm, 6 components): finite,
    >= 0 (0: any non-zero estimate is flagged), collision not below contact."""

    joint_contact_nm: np.ndarray = field(default_factory=_full(20.0, 7))
    joint_collision_nm: np.ndarray = field(default_factory=_full(300.0, 7))
    cartesian_contact: np.ndarray = field(default_factory=_full(20.0, 6))
    cartesian_collision: np.ndarray = field(default_factory=_full(300.0, 6))
    collision_reflex: bool = False

    def validated(self, names=None):
        """Self, its thresholds as float arrays; ValueError (naming each value by ``names``,
        ``{attribute: shown name}``, else by its attribute) if one is not valid."""
        names = names or {}
        for name in ("joint_contact_nm", "joint_collision_nm", "cartesian_contact",
                     "cartesian_collision"):
            n = 7 if name.startswith("joint") else 6
            value = getattr(self, name)
            try:
                v = np.array(value, dtype=float)
            except (TypeError, ValueError):
                v = None
            if v is None or v.shape != (n,) or not np.all(np.isfinite(v)) or np.any(v < 0):
                fail(names.get(name, name), f"{n} finite thresholds >= 0", value)
            setattr(self, name, v)
        for contact, collision in (("joint_contact_nm", "joint_collision_nm"),
                                   ("cartesian_contact", "cartesian_collision")):
            low, high = getattr(self, contact), getattr(self, collision)
            if np.any(high < low):
                i = int(np.argmax(high < low))
                raise ValueError(f"{names.get(collision, collision)} must not be below "
                                 f"{names.get(contact, contact)}, got {high[i]:g} < {low[i]:g} "
                                 f"at component {i + 1}")
        return self

    @classmethod
    def from_collision_behavior(cls, request, collision_reflex=False):
        """The thresholds a ``set_force_torque_collision_behavior`` request (any object with
        its four fields, :data:`COLLISION_BEHAVIOR_FIELDS`) asks for, validated; ValueError
        naming the request's field otherwise."""
        fields = COLLISION_BEHAVIOR_FIELDS
        values = {attr: getattr(request, name) for name, attr in fields.items()}
        return cls(**values, collision_reflex=collision_reflex).validated(
            {attr: name for name, attr in fields.items()})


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
