"""The safety stop's pose hold: the arm stays where it stopped, position and orientation (no rospy).

What the compliance's ``SAFETY_STOP`` (:mod:`panda_sim.features.compliance`, stop law
``HOLD_POSE``) and the admittance's stop (:mod:`panda_sim.features.admittance`) command until
the documented recovery (``~clear_stop``, ``~reset``). The pose at the stop is latched
(:meth:`PoseHold.latch`) and held with the operational-space law of the tuned profile
(:mod:`panda_sim.features.operational_space_control`) plus an integral term, on every axis a
unit mass::

    e       = [x_r - x; 2 vec(q_stop q^-1)]             (m; rad for small angles)
    a_cmd   = a_r + Kp e + Ki integral(e) + Kd (v_r - v)   (per axis, 1/s^2, 1/s^3, 1/s)
    F       = Lambda a_cmd,   Lambda = (J M^-1 J^T)^-1   (N, Nm)

``x_r`` is the stop's braking curve: from the position and linear velocity ``v0`` at the stop
it decelerates at ``a_stop`` (:attr:`PoseHoldGains.stop_deceleration_mps2`, 10 m/s^2) to rest
``|v0|^2 / (2 a_stop)`` further on, and stays there (``v_r``, ``a_r`` its velocity and
acceleration; zero once at rest). An arm caught at speed is so stopped with a bounded force
(``Lambda a_stop``, 50 N on 5 kg) rather than a damping kick (``Lambda Kd v0``: 180 N at
0.36 m/s), which the whole-command torque scaling would pay for with the wrist's share.

Why not the brake ``-D_brake v``: a brake only slows a push down; a sustained push at the
security threshold carries a braked arm away at ``f / D_brake`` (0.5 m/s at 200 N and
400 N s/m). Why not the PD of the stiffness mode: the thesis's 50 N/m yield 2 m under 100 N.
Why the integral: a spring alone yields ``f / (Lambda Kp)`` (100 N along y, about 4.3 kg at the
neutral pose: 7 mm at Kp 3200); with the integral nothing is left in steady state, and a push
ramping at ``r`` N/s lags by ``r / (Lambda Ki)`` (500 N/s, a human push to 100 N in 0.2 s:
2.4 mm). The closed loop of each axis, ``s^3 + Kd s^2 + Kp s + Ki``, has its poles at -60 and
-20 +- 20j rad/s for the defaults (stable for ``Kd Kp > Ki``); on a unit mass behind a pure
delay it stays stable up to about 10 ms of delay (the controller's loop has 1-2 ms). No
velocity saturation of the correction (the tuned law's ``osc_max_speed_mps``): saturated,
the spring could not push back harder than ``Lambda Kd v_max`` (60 N on 5 kg) and a stronger
push would run the arm away slowly.

The integral is bounded (anti-windup, :attr:`PoseHoldGains.max_integral_mps2`): when a push
beats the drives (beyond about 110 N at the flange along x or y the 12 Nm wrist saturates,
docs/safety.md) the arm gives way and the simulator's joint reflex is the stop; the bound
keeps the hold from storing a large correction meanwhile.
"""
import math
from dataclasses import dataclass, fields

import numpy as np

from panda_sim.features.operational_space_control import orientation_error_rad
from panda_sim.model.operational_space import cartesian_inertia
from panda_sim.model.pose_math import _transform_parts
from panda_sim.model.validation import finite_vector, non_negative, positive

__all__ = ["PoseHoldGains", "PoseHold", "MAX_HOLD_STEP_S"]

#: Longest time step the integral takes at once (s): a stall counts as this.
MAX_HOLD_STEP_S = 0.02


@dataclass(frozen=True)
class PoseHoldGains:
    """Per-axis gains of the hold (per unit mass / inertia; see the module docstring).

    ``max_integral_mps2`` / ``max_integral_radps2`` bound the size of the integral's
    acceleration ``Ki integral(e)`` on the position / orientation axes: 50 m/s^2 is 150 N on
    3 kg and 215 N on the neutral pose's 4.3 kg along y, more than the wrist can give;
    1000 rad/s^2 is 7 Nm on the 0.007 kg m^2 about the hand's axis.
    """

    kp_per_s2: float = 3200.0
    ki_per_s3: float = 48000.0
    kd_per_s: float = 100.0
    max_integral_mps2: float = 50.0
    max_integral_radps2: float = 1000.0
    stop_deceleration_mps2: float = 10.0

    def __post_init__(self):
        strict = ("max_integral_mps2", "max_integral_radps2", "stop_deceleration_mps2")
        for f in fields(self):
            (positive if f.name in strict else non_negative)(f.name, getattr(self, f.name))
        if self.ki_per_s3 > 0.0 and not self.kd_per_s * self.kp_per_s2 > self.ki_per_s3:
            raise ValueError(f"unstable hold: Kd Kp ({self.kd_per_s * self.kp_per_s2:g}) must "
                             f"exceed Ki ({self.ki_per_s3:g})")


def _bounded(vector, limit):
    n = math.sqrt(float(vector.dot(vector)))
    return vector * (limit / n) if n > limit else vector


class PoseHold:
    """Holds the end-effector pose latched at a stop (see the module docstring).

    :param gains: :class:`PoseHoldGains`.
    """

    def __init__(self, gains=None):
        self.gains = PoseHoldGains() if gains is None else gains
        if not isinstance(self.gains, PoseHoldGains):
            raise ValueError(f"gains must be PoseHoldGains, got {type(self.gains).__name__}")
        self._forget()

    @property
    def latched(self):
        """Is a pose latched (between :meth:`latch` and :meth:`release`)?"""
        return self._position_m is not None

    @property
    def position_m(self):
        """The held position, where the stop's braking curve ends (copy); None when nothing
        is latched."""
        if self._position_m is None:
            return None
        return self._position_m + self._v0 * (self._brake_s / 2.0)

    @property
    def orientation_wxyz(self):
        """The held orientation (w, x, y, z), None when nothing is latched."""
        return self._wxyz

    def latch(self, T_base_ee_4x4, twist_6=None, initial_force_n=None,
              cartesian_inertia_6x6=None):
        """Hold this pose from now on, braking from the twist's linear velocity (None: at rest)
        along the braking curve.

        The integral starts at zero, or, given a linear force (base frame, N) and the
        Cartesian inertia there, at the value whose wrench is that force (within the
        integral's bound): the controller hands over the force its force mode commanded
        against a push, so that the push is not handed to the arm when the hold takes over
        (a bumpless transfer; without it 80 N accelerate the arm until the integral has caught
        up, millimetres at rest and more at the force mode's speed). Without an integral gain
        the force is checked and not used.

        :raises ValueError: not a finite 4x4 transform, twist, force (3,) or inertia (6x6), or
            a force without an inertia (nothing changed).
        """
        position, wxyz = _transform_parts(T_base_ee_4x4)
        v0 = np.zeros(3) if twist_6 is None else finite_vector("twist_6", twist_6, 6)[:3].copy()
        integral = np.zeros(6)
        if initial_force_n is not None:
            force = finite_vector("initial_force_n", initial_force_n, 3)
            Lambda = np.asarray(cartesian_inertia_6x6, dtype=float)
            if Lambda.shape != (6, 6) or not np.isfinite(Lambda).all():
                raise ValueError("cartesian_inertia_6x6 must be a finite 6x6 array")
            if self.gains.ki_per_s3 > 0.0:
                accel = np.linalg.solve(Lambda, np.concatenate([force, np.zeros(3)]))
                integral = self._bounded_integral(accel / self.gains.ki_per_s3)
        self._position_m = np.array(position, dtype=float)
        self._wxyz = tuple(wxyz)
        self._v0 = v0
        self._brake_s = math.sqrt(float(v0.dot(v0))) / self.gains.stop_deceleration_mps2
        self._integral = integral
        self._t_prev_s = None
        self._t0_s = None

    def _bounded_integral(self, integral):
        g = self.gains
        return np.concatenate([_bounded(integral[:3], g.max_integral_mps2 / g.ki_per_s3),
                               _bounded(integral[3:], g.max_integral_radps2 / g.ki_per_s3)])

    def release(self):
        """Forget the latched pose (the next stop latches a new one). Called every cycle
        outside a stop: nothing is done (nor allocated) when nothing is latched."""
        if self._position_m is not None:
            self._forget()

    def _forget(self):
        self._position_m = None
        self._wxyz = None
        self._v0 = np.zeros(3)
        self._brake_s = 0.0
        self._integral = np.zeros(6)
        self._t_prev_s = None
        self._t0_s = None

    def reference(self, time_s):
        """``(x_r, v_r, a_r)`` of the braking curve at ``time_s`` (its first call is t = 0)."""
        tau = 0.0 if self._t0_s is None else max(time_s - self._t0_s, 0.0)
        if tau >= self._brake_s:
            return self.position_m, np.zeros(3), np.zeros(3)
        speed = self._brake_s * self.gains.stop_deceleration_mps2
        decel = self._v0 * (self.gains.stop_deceleration_mps2 / speed)
        return (self._position_m + self._v0 * tau - 0.5 * decel * tau * tau,
                self._v0 - decel * tau, -decel)

    def wrench(self, time_s, T_base_ee_4x4, twist_6, jacobian_6x7, mass_matrix_7x7,
               initial_force_n=None):
        """The wrench (6,) holding the latched pose; latches the measured pose (and brakes
        from the measured velocity, starting from ``initial_force_n``, see :meth:`latch`) if
        none is.

        :raises ValueError: a malformed or non-finite measurement or time (nothing changed).
        """
        t = float(time_s)
        if not math.isfinite(t):
            raise ValueError(f"time_s must be finite, got {time_s!r}")
        position, wxyz = _transform_parts(T_base_ee_4x4)
        twist = finite_vector("twist_6", twist_6, 6)
        Lambda, _ = cartesian_inertia(jacobian_6x7, mass_matrix_7x7)
        if not self.latched:
            self.latch(T_base_ee_4x4, twist, initial_force_n, Lambda)
        if self._t0_s is None:
            self._t0_s = t
        g = self.gains
        x_r, v_r, a_r = self.reference(t)
        error = np.array([x_r[i] - position[i] for i in range(3)]
                         + orientation_error_rad(wxyz, self._wxyz))
        dt = 0.0 if self._t_prev_s is None else min(max(t - self._t_prev_s, 0.0),
                                                     MAX_HOLD_STEP_S)
        integral = self._integral + error * dt
        if g.ki_per_s3 > 0.0:
            integral = self._bounded_integral(integral)
        accel = (g.kp_per_s2 * error + g.ki_per_s3 * integral
                 + g.kd_per_s * (np.concatenate([v_r, np.zeros(3)]) - twist))
        accel[:3] += a_r
        self._integral, self._t_prev_s = integral, t
        return Lambda.dot(accel)
