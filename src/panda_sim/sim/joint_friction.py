"""Joint friction between a drive and its link-side torque sensor: the identified sliding
friction and a stick-slip (static friction) model.

On a Panda each joint's friction sits in the drive (motor, harmonic gear), before the
link-side torque sensor: the sensor reads the torque that reaches the link, motor torque minus
friction. At rest the friction holds whatever the motor torque and the link's load do not
balance, up to a breakaway torque, so the sensor still reads the link's load (gravity, a push)
and the momentum observer still sees the model's error. :class:`DriveFriction` computes that
friction torque once per step, from the plant's true joint velocity, inside the simulator's
own torque path (no engine motor, which would be solved after the sensor is read).

The static part is a LuGre-type bristle model per joint (Canudas de Wit et al., IEEE TAC 1995),
with its internal state ``z`` (rad) integrated exactly over one step for the step's velocity
(stable for any stiffness-to-speed ratio at a fixed step)::

    g(v)  = F_b exp(-(v / v_s)^2)                 the static share, falling with speed
    dz/dt = v - sigma0 |v| z / g(v)
    F     = sigma0 z + sigma1 exp(-(v / v_s)^2) dz/dt

At rest the bristle is a stiff spring-damper (``sigma0``, ``sigma1``) anchored where the joint
stuck, whose force cannot exceed the breakaway torque ``F_b``: a joint pushed harder slips.
Above a few ``v_s`` the static share is gone and only the identified sliding friction
(:func:`~panda_sim.model.panda_model.friction_torque_nm`, zero at rest by construction) acts, so
moving joints keep the identified model.

No ROS, no PyBullet.
"""
from dataclasses import dataclass

import numpy as np

from panda_sim.model.panda_model import N_JOINTS, friction_torque_nm

#: Below this fraction of ``F_b`` the static share counts as gone (numerical floor of g(v)).
_STATIC_SHARE_FLOOR = 1e-9


@dataclass(frozen=True)
class StaticFrictionParams:
    """The stick-slip model of each joint.

    ``breakaway_nm``: the largest torque friction holds at rest (F_b, Nm, > 0 per joint);
    ``stiffness_nmprad``: the bristle's stiffness at rest (sigma0, Nm/rad, > 0);
    ``damping_nmsprad``: its damping at rest (sigma1, Nm s/rad, >= 0);
    ``stribeck_speed_radps``: the speed over which the static share falls (v_s, rad/s, > 0).
    """

    breakaway_nm: np.ndarray
    stiffness_nmprad: np.ndarray
    damping_nmsprad: np.ndarray
    stribeck_speed_radps: float

    def __post_init__(self):
        for name, lowest in (("breakaway_nm", 0.0), ("stiffness_nmprad", 0.0),
                             ("damping_nmsprad", None)):
            a = np.asarray(getattr(self, name), dtype=float)
            if a.shape != (N_JOINTS,) or not np.all(np.isfinite(a)) or np.any(a < 0.0) or (
                    lowest is not None and np.any(a <= lowest)):
                raise ValueError(f"static friction {name} must be {N_JOINTS} finite values "
                                 f"{'> 0' if lowest is not None else '>= 0'}, got {a!r}")
            object.__setattr__(self, name, a)
        v = float(self.stribeck_speed_radps)
        if not np.isfinite(v) or v <= 0.0:
            raise ValueError(f"static friction stribeck_speed_radps must be > 0, got {v!r}")
        object.__setattr__(self, "stribeck_speed_radps", v)

    @property
    def presliding_displacement_rad(self):
        """How far a joint deflects at rest before it slips: ``F_b / sigma0`` (rad)."""
        return self.breakaway_nm / self.stiffness_nmprad


class DriveFriction:
    """The friction torque of the seven drives, one step at a time.

    :param identified: apply the identified sliding friction (True), or that friction scaled by
        a float (0 or False: none).
    :param static: :class:`StaticFrictionParams`, or None for no static friction.
    :param dt_s: the step (s).
    """

    def __init__(self, identified, static, dt_s):
        self.identified_scale = float(identified)
        self.identified = self.identified_scale != 0.0
        self.static = static
        self.dt_s = float(dt_s)
        #: the bristles' deflection (rad)
        self.z_rad = np.zeros(N_JOINTS)

    @property
    def active(self):
        return self.identified or self.static is not None

    def reset(self):
        """At rest with relaxed bristles (after a teleport)."""
        self.z_rad[:] = 0.0

    def torque_nm(self, dq_radps):
        """The friction torque for the coming step at the joints' true velocities ``dq_radps``
        (Nm): it has the sign of the motion it resists, so the link receives the motor torque
        minus it. Advances the bristles by one step."""
        v = np.asarray(dq_radps, dtype=float)
        tau = (self.identified_scale * friction_torque_nm(v) if self.identified
               else np.zeros(N_JOINTS))
        s = self.static
        if s is None:
            return tau
        share = np.exp(-np.square(v / s.stribeck_speed_radps))
        g = np.maximum(s.breakaway_nm * share, _STATIC_SHARE_FLOOR)
        rate = s.stiffness_nmprad * np.abs(v) / g          # 1/s
        z_steady = np.sign(v) * g / s.stiffness_nmprad
        z_old = self.z_rad
        z = z_steady + (z_old - z_steady) * np.exp(-rate * self.dt_s)
        self.z_rad = z
        return tau + s.stiffness_nmprad * z + s.damping_nmsprad * share * (z - z_old) / self.dt_s
