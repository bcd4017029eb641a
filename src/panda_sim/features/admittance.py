"""Cartesian admittance hand guiding (no rospy): the comparison controller of the
reproduction's hand-guiding experiment.

The standard alternative to the thesis's threshold-based compliance (:mod:`panda_sim.features.compliance`):
the operator's force drives a virtual mass-damper, whose motion is the reference pose that the
stiff inertia-shaped task-space loop (:mod:`panda_sim.features.operational_space_control`) tracks::

    M_v a_r + D_v v_r = F_h           (base frame, translation only; the orientation is held)
    F_h = dead_band(lowpass(f))       (f: the force the environment applies to the robot)
    v_r <- sat(v_r + a_r dt, v_max),  x_r <- x_r + v_r dt

There is no detection delay and no minimum force: any force beyond the dead band moves the
arm, at once and proportionally (steady speed ``F_h / D_v``, time constant ``M_v / D_v``).
Typical values for human hand guiding in the literature are a virtual mass of a few to ten
kilograms and a damping of 20-70 N s/m (e.g. Lecours, Mayer-St-Onge and Gosselin, ICRA 2012;
Ficuciello, Villani and Siciliano, IEEE T-RO 2015); the defaults, 8 kg and 50 N s/m, give a
0.16 s time constant and 0.2 m/s for a 13 N push; the speed is capped at 0.25 m/s, the
reduced speed of ISO 10218-1 for hand guiding (the damped compliance profile's limit too,
up to half its security threshold).

Dead band: ``F_h = f (1 - d/|f|)`` for ``|f| > d``, else 0: continuous, so a force that rises
through the band does not jolt the reference. The low-pass and the security check are the
compliance module's :class:`~panda_sim.features.force_detection.ForceFilter` (first-order low-pass on the
force; the *measured* force against ``security_threshold_n``, never delayed by the low-pass),
and the stop is the compliance module's: at or above the threshold (80 N, the damped
profile's) the reference stops (velocity zero, position where the arm is), the node holds the
pose of the stop (:class:`~panda_sim.features.stop_hold.PoseHold`) and the stop is latched
until :meth:`AdmittanceController.clear`, as in
:class:`~panda_sim.features.compliance.ComplianceController`'s ``SAFETY_STOP``. A non-finite
input latches ``FAULT`` the same way (:data:`panda_sim.features.compliance.LATCHED_MODES`),
where the arm is braked with ``-D_brake v`` (the command :func:`brake_wrench`).
"""
import math
from dataclasses import dataclass, fields
from typing import Optional

import numpy as np

from panda_sim.features.compliance import LATCHED_MODES, SECURITY_THRESHOLD_N, ComplianceMode
from panda_sim.features.force_detection import ForceFilter, ForceFilterParams
from panda_sim.model.validation import finite_vector, non_negative, positive

__all__ = ["AdmittanceParams", "AdmittanceOutput", "AdmittanceController", "dead_band",
           "brake_wrench", "GUIDING"]

#: The mode while the operator guides the arm (the other modes are the compliance module's
#: ``safety_stop`` and ``fault``).
GUIDING = "guiding"

#: Longest step integrated at once (s): a stall or a gap in the states counts as this.
MAX_STEP_S = 0.02


@dataclass(frozen=True)
class AdmittanceParams:
    """Constants of the admittance; every one finite, the mass, damping and speed > 0.

    ``brake_damping_nspm`` and ``security_threshold_n`` are the compliance profile's
    (the node takes them from the same dynamic_reconfigure entries).
    """

    virtual_mass_kg: float = 8.0
    virtual_damping_nspm: float = 50.0
    dead_band_n: float = 3.0
    force_time_constant_s: float = 0.02      # 0 = no low-pass
    max_speed_mps: float = 0.25              # ISO 10218-1 reduced speed for hand guiding
    security_threshold_n: float = SECURITY_THRESHOLD_N
    brake_damping_nspm: float = 400.0                # the FAULT brake

    def __post_init__(self):
        strict = ("virtual_mass_kg", "virtual_damping_nspm", "max_speed_mps")
        for f in fields(self):
            (positive if f.name in strict else non_negative)(f.name, getattr(self, f.name))
        if not self.dead_band_n < self.security_threshold_n:
            raise ValueError(f"dead_band_n ({self.dead_band_n}) must be below "
                             f"security_threshold_n ({self.security_threshold_n})")

    def force_filter_params(self):
        """The :class:`ForceFilterParams` whose low-pass and security check this uses (the
        minimum force and the delay are the filter's own business and unused here)."""
        return ForceFilterParams(
            detection_delay_s=0.0, drift_threshold_n=self.dead_band_n,
            minimum_force_n=0.5 * (self.dead_band_n + self.security_threshold_n),
            security_threshold_n=self.security_threshold_n,
            lowpass_time_constant_s=self.force_time_constant_s or None)

    @property
    def steady_speed_per_n(self):
        """``1 / D_v`` (m/s per N beyond the dead band), below the speed cap."""
        return 1.0 / self.virtual_damping_nspm


def dead_band(force_n, band_n):
    """``f (1 - d/|f|)`` for ``|f| > d``, else zeros (continuous in ``f``)."""
    f = np.asarray(force_n, dtype=float)
    n = float(np.linalg.norm(f))
    if n <= band_n:
        return np.zeros_like(f)
    return f * (1.0 - band_n / n)


def brake_wrench(velocity_mps, damping_nspm):
    """``[-D v, 0, 0, 0]``: the compliance module's ``FAULT`` brake (zeros for a non-finite
    velocity)."""
    v = np.asarray(velocity_mps, dtype=float)
    out = np.zeros(6)
    if np.isfinite(v).all():
        out[:3] = -float(damping_nspm) * v
    return out


@dataclass(frozen=True)
class AdmittanceOutput:
    """One update (base frame, SI): the reference to track (with its feed-forward), or a stop."""

    time_s: float
    mode: str                        # GUIDING, "safety_stop" or "fault"
    reference_position_m: np.ndarray
    reference_velocity_mps: np.ndarray
    reference_acceleration_mps2: np.ndarray
    detected_force_n: np.ndarray     # after the low-pass
    driving_force_n: np.ndarray      # after the dead band: what moves the virtual mass
    event: Optional[str] = None

    @property
    def stopped(self):
        return self.mode != GUIDING


class AdmittanceController:
    """The virtual mass-damper and its stop; see the module docstring.

    :param params: :class:`AdmittanceParams`.
    :param reference_position_m: the start reference (None: the first update's position).
    """

    def __init__(self, params=None, reference_position_m=None):
        self.set_params(AdmittanceParams() if params is None else params)
        self._x = None if reference_position_m is None else \
            np.asarray(reference_position_m, dtype=float).copy()
        self._v = np.zeros(3)
        self._mode = GUIDING
        self._t_prev = None
        self._pending_event = None

    @property
    def params(self):
        return self._params

    def set_params(self, params):
        """New constants (the low-pass state restarts if its constants change)."""
        if not isinstance(params, AdmittanceParams):
            raise ValueError(f"params must be AdmittanceParams, got {type(params).__name__}")
        old = getattr(self, "_params", None)
        self._params = params
        if old is None or old.force_filter_params() != params.force_filter_params():
            self._filter = ForceFilter(params.force_filter_params())

    @property
    def mode(self):
        return self._mode

    @property
    def reference_position_m(self):
        return None if self._x is None else self._x.copy()

    def set_reference_position(self, position_m):
        """Move the reference (at rest) to ``position_m`` (e.g. after a reset)."""
        x = finite_vector("reference position", position_m, 3)
        self._x, self._v = x.copy(), np.zeros(3)

    def clear(self):
        """Leave a latched stop: guiding again from where the arm is. True if there was one."""
        if self._mode == GUIDING:
            return False
        self._pending_event = f"{self._mode.upper()} -> GUIDING: cleared"
        self._mode = GUIDING
        self._filter.reset()
        self._t_prev = None
        self._x = None
        return True

    def update(self, time_s, force_env_on_robot_n, ee_position_m, ee_velocity_mps=None,
               clamp=None):
        """Advance the virtual mass by one sample.

        :param force_env_on_robot_n: (3,) external force, base frame, environment on robot.
        :param ee_position_m: (3,) the arm's position (the reference starts, and a stop holds,
            there).
        :param clamp: optional ``f(position) -> legal position`` (a workspace's
            ``filter_goal``): a reference it moves loses its velocity.
        :raises ValueError: wrong shapes (non-finite values latch ``fault`` instead).
        """
        t = float(time_s)
        f = np.array(force_env_on_robot_n, dtype=float).reshape(-1)   # copies: the filter
        x_arm = np.array(ee_position_m, dtype=float).reshape(-1)     # keeps f
        if f.shape != (3,) or x_arm.shape != (3,):
            raise ValueError(f"force and position must have 3 entries, got {f.shape}, "
                             f"{x_arm.shape}")
        events = [self._pending_event] if self._pending_event else []
        self._pending_event = None
        if not (math.isfinite(t) and np.isfinite(f).all() and np.isfinite(x_arm).all()) or \
                (self._t_prev is not None and t < self._t_prev):
            if self._mode != ComplianceMode.FAULT.value:
                why = "time went backwards" if math.isfinite(t) and np.isfinite(f).all() \
                    and np.isfinite(x_arm).all() else "non-finite input"
                events.append(f"{self._mode.upper()} -> FAULT: {why}; braking, call clear()")
                self._stop(ComplianceMode.FAULT.value, x_arm)
            return self._out(t, np.full(3, np.nan), np.zeros(3), events)
        if self._x is None:
            self._x = x_arm.copy()
        dt = 0.0 if self._t_prev is None else min(t - self._t_prev, MAX_STEP_S)
        self._t_prev = t
        reading = self._filter._step(t, f, f.tolist())
        detected = np.asarray(reading.detected_force_n, dtype=float)
        if self._mode in (m.value for m in LATCHED_MODES):
            return self._out(t, detected, np.zeros(3), events)
        if reading.above_security:
            events.append(f"GUIDING -> SAFETY_STOP: force {reading.measured_magnitude_n:.1f} N "
                          f"at or above the security threshold "
                          f"{self._params.security_threshold_n:.1f} N; holding the pose, "
                          "call clear()")
            self._stop(ComplianceMode.SAFETY_STOP.value, x_arm)
            return self._out(t, detected, np.zeros(3), events)
        p = self._params
        drive = dead_band(detected, p.dead_band_n)
        a = (drive - p.virtual_damping_nspm * self._v) / p.virtual_mass_kg
        v = self._v + a * dt
        speed = float(np.linalg.norm(v))
        if speed > p.max_speed_mps:
            v *= p.max_speed_mps / speed
        a = (v - self._v) / dt if dt > 0.0 else np.zeros(3)
        x = self._x + v * dt
        if clamp is not None:
            legal = np.asarray(clamp(x), dtype=float)
            if not np.allclose(legal, x, atol=1e-12):
                x, v, a = legal, np.zeros(3), np.zeros(3)
        self._x, self._v = x, v
        self._accel = a
        return self._out(t, detected, drive, events, a)

    def _stop(self, mode, x_arm):
        self._mode = mode
        if np.isfinite(x_arm).all():
            self._x = x_arm.copy()
        self._v = np.zeros(3)

    def _out(self, t, detected, drive, events, accel=None):
        x = self._x if self._x is not None else np.full(3, np.nan)
        return AdmittanceOutput(
            time_s=t, mode=self._mode, reference_position_m=x.copy(),
            reference_velocity_mps=self._v.copy(),
            reference_acceleration_mps2=np.zeros(3) if accel is None else np.asarray(accel),
            detected_force_n=np.asarray(detected, dtype=float).copy(),
            driving_force_n=np.asarray(drive, dtype=float).copy(),
            event="; ".join(events) if events else None)
