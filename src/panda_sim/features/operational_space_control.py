"""Operational-space control with inertia shaping: the ``tuned`` task-space profile (no rospy).

The thesis's law (:mod:`panda_sim.features.task_space_control`) is a spring-damper on the end effector,
``F = P e - D v`` with P = 50 N/m: its stiffness and bandwidth depend on the arm's Cartesian
inertia, it lags a moving goal (no feed-forward) and a 5 N push moves it by 10 cm. This module
is the alternative (Khatib 1987, "A unified approach for motion and force control of robot
manipulators: the operational space formulation")::

    Lambda  = (J M^-1 J^T)^-1                                   (6x6 Cartesian inertia)
    a_cmd   = a_d + Kd (v_d - v) + Kp e                         (per axis, 1/s^2 and 1/s)
    F       = Lambda a_cmd                                      (N, Nm)
    tau     = J^T F + c(q, dq) + N^T tau_0                      (Nm)
    N^T     = I - J^T Jbar^T,   Jbar = M^-1 J^T Lambda          (dynamically consistent)

``e = [x_r - x; 2 vec(q_r q^-1)]`` (m; rad for small angles: ``2 sin(theta/2) axis``), ``v``
the measured twist (Franka's ``O_dP_EE``), ``c`` the Coriolis/centrifugal torques that
``RobotState.coriolis`` carries (gravity is the robot's own compensation, as on the Panda in
torque mode), ``tau_0`` a joint posture torque. Substituting into ``M ddq + c = tau`` gives
``ddx = a_cmd + Jdot dq``: every axis behaves as a unit mass with stiffness ``Kp`` and damping
``Kd``, whatever the configuration, critically damped for ``Kd = 2 sqrt(Kp)``. ``Jdot dq`` is
neglected (on the thesis's circle it is below 0.1 m/s^2, i.e. a few hundredths of a millimetre
at the default gains). An external force ``f`` deflects the end effector by
``(Lambda Kp)^-1 f``; at the default pose ``Lambda_zz`` is about 5 kg, so ``Kp`` 1600 1/s^2
gives 8000 N/m on z.

Near a singularity ``J M^-1 J^T`` loses rank and ``Lambda`` grows without bound;
:func:`~panda_sim.model.operational_space.cartesian_inertia` inverts ``J M^-1 J^T + epsilon I`` (``epsilon`` =
:data:`~panda_sim.model.operational_space.INERTIA_REGULARISATION`), which caps every principal Cartesian mass at
``1 / epsilon`` = 1000 kg (or kg m^2) and changes nothing measurable away from singularities
(the heaviest principal mass at the default pose is 11 kg).

Reference shaping
-----------------
Gains of this size turn a step of the goal (a marker drag, the approach to a path's start)
into thousands of m/s^2. A goal that is not a trajectory point therefore passes through
:class:`ReferenceShaper` first: the reference position moves towards the goal along the
braking curve ``speed = min(v_max, sqrt(2 a_max d))`` (its discrete-time form) with its
acceleration bounded by
``a_max`` (no overshoot), and the reference orientation turns towards the goal at
``omega_max`` at most; their velocity and acceleration are the feed-forward terms. A
trajectory point (a path: position, velocity and acceleration from
:mod:`panda_sim.features.paths`) is tracked directly with its own feed-forward, and the shaper follows
it so that the next step goal starts from there. The shaper never limits the stiffness: a
push deflects the arm from a reference that does not move.

Errors: ``ValueError`` on bad gains or a mis-shaped / non-finite measurement, nothing changed
(as :mod:`panda_sim.features.task_space_control`, whose goal handling, reach check and workspace hooks
:class:`OperationalSpaceController` inherits).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Optional, Sequence

import numpy as np
import quaternion  # noqa: F401  (registers np.quaternion)

from panda_sim.model.pose_math import _quatdiff_wxyz, _transform_parts, as_unit_quaternion
from panda_sim.model.operational_space import cartesian_inertia, dynamically_consistent_null_space
from panda_sim.model.validation import finite_vector, non_negative, positive
from panda_sim.features.task_space_control import (DEFAULT_MAX_REACH_M, PANDA_SHOULDER_M,
                                                   TaskSpaceController)

__all__ = [
    "OscGains",
    "ReferenceLimits",
    "ReferenceShaper",
    "orientation_error_rad",
    "osc_acceleration",
    "OperationalSpaceController",
]


#: Longest time step the shaper integrates at once (s); longer gaps (a stall, a new run)
#: count as this.
MAX_SHAPER_STEP_S = 0.02


def _number_fields(obj, name, *, positive_fields=()):
    """Float copies of a frozen dataclass's fields (>= 0, or > 0 where named); ValueError
    names a bad one."""
    return {f.name: (positive if f.name in positive_fields else non_negative)(
        f"{name}.{f.name}", getattr(obj, f.name)) for f in fields(obj)}


@dataclass(frozen=True)
class OscGains:
    """Per-axis gains of the shaped loop (``ddx = a_d + Kd (v_d - v) + Kp e``).

    Defaults: natural frequency 40 rad/s, critically damped (``Kd = 2 sqrt(Kp)``), for
    position and orientation. With a delay ``tau`` in the loop the phase margin of a
    critically damped pair at ``omega_n`` is 76 deg at the crossover ``2.06 omega_n``:
    about 16 ms of delay at 40 rad/s.
    """

    kp_pos_per_s2: float = 1600.0
    kd_pos_per_s: float = 80.0
    kp_ori_per_s2: float = 1600.0
    kd_ori_per_s: float = 80.0

    @classmethod
    def critically_damped(cls, pos_natural_frequency_radps, ori_natural_frequency_radps=None):
        """``Kp = omega^2``, ``Kd = 2 omega`` (orientation: the same unless given)."""
        w_p = float(pos_natural_frequency_radps)
        w_o = w_p if ori_natural_frequency_radps is None else float(ori_natural_frequency_radps)
        return cls(w_p * w_p, 2.0 * w_p, w_o * w_o, 2.0 * w_o).validated()

    def validated(self) -> "OscGains":
        """A float copy, or ValueError for a gain that is NaN/inf, negative or not a number."""
        return OscGains(**_number_fields(self, "OscGains"))

    def damping_ratios(self):
        """``(zeta_pos, zeta_ori) = Kd / (2 sqrt(Kp))`` (inf for Kp = 0 with Kd > 0)."""
        def zeta(kp, kd):
            if kd == 0.0:
                return 0.0
            return math.inf if kp == 0.0 else kd / (2.0 * math.sqrt(kp))
        return zeta(self.kp_pos_per_s2, self.kd_pos_per_s), zeta(self.kp_ori_per_s2,
                                                                  self.kd_ori_per_s)

    def as_arrays(self):
        """``(Kp (6,), Kd (6,))``, read-only, made once per gains object."""
        arrays = self.__dict__.get("_arrays")
        if arrays is None:
            arrays = (np.array([self.kp_pos_per_s2] * 3 + [self.kp_ori_per_s2] * 3),
                      np.array([self.kd_pos_per_s] * 3 + [self.kd_ori_per_s] * 3))
            for a in arrays:
                a.setflags(write=False)
            object.__setattr__(self, "_arrays", arrays)   # a cache, not a field
        return arrays


@dataclass(frozen=True)
class ReferenceLimits:
    """How fast :class:`ReferenceShaper` moves a reference towards a step goal."""

    max_speed_mps: float = 0.15
    max_acceleration_mps2: float = 1.0
    max_angular_speed_radps: float = 0.5

    def validated(self) -> "ReferenceLimits":
        """A float copy, or ValueError unless every limit is finite and > 0."""
        return ReferenceLimits(**_number_fields(
            self, "ReferenceLimits",
            positive_fields=("max_speed_mps", "max_acceleration_mps2", "max_angular_speed_radps")))



def orientation_error_rad(wxyz, goal_wxyz):
    """``2 vec(q_goal q^-1)`` on the ``w >= 0`` hemisphere (base frame): the rotation vector
    to the goal for small angles (``2 sin(theta/2) axis``), twice the thesis's error."""
    return [2.0 * v for v in _quatdiff_wxyz(wxyz, goal_wxyz)]


def _saturated(vector, limit):
    n = math.sqrt(float(vector.dot(vector)))
    return vector * (limit / n) if n > limit else vector


def osc_acceleration(error_6, twist_6, gains, velocity_ff_6=None, acceleration_ff_6=None,
                     limits=None):
    """``a_cmd = a_d + Kd (v_d - v) + Kp e`` (6,), m/s^2 and rad/s^2.

    With ``limits`` (:class:`ReferenceLimits`) the correction is velocity-saturated (Khatib
    1987): ``a_cmd = a_d + Kd (v_d + sat(Kp/Kd e, v_max) - v)``, the same law while
    ``|Kp/Kd e| <= v_max`` (7.5 mm at the defaults, 1.4 deg for the orientation), and beyond
    it the arm is pulled back towards its reference at ``v_max`` at most (relative to
    ``v_d``), however large the error: after a stall of the commands, or a push that moved the
    arm far, no catch-up at the joints' velocity limits.
    """
    # read only below (every result is a new array): no copies of the callers' arrays
    e = finite_vector("error_6", error_6, 6)
    v = finite_vector("twist_6", twist_6, 6)
    vd = (np.zeros(6) if velocity_ff_6 is None
          else finite_vector("velocity_ff_6", velocity_ff_6, 6))
    ad = (np.zeros(6) if acceleration_ff_6 is None
          else finite_vector("acceleration_ff_6", acceleration_ff_6, 6))
    return _osc_acceleration(e, v, gains, vd, ad, limits)


def _osc_acceleration(e, v, gains, vd, ad, limits):
    """:func:`osc_acceleration` of checked float arrays (6,) (the controller's cycle, whose
    inputs are checked where they enter)."""
    kp, kd = gains.as_arrays()
    if limits is None or gains.kd_pos_per_s == 0.0 or gains.kd_ori_per_s == 0.0:
        return ad + kd * (vd - v) + kp * e
    correction = (kp / kd) * e
    correction = np.concatenate([_saturated(correction[:3], limits.max_speed_mps),
                                 _saturated(correction[3:], limits.max_angular_speed_radps)])
    return ad + kd * (vd + correction - v)


class ReferenceShaper:
    """A reference pose that moves towards a goal with bounded speed and acceleration.

    Position: each step the reference velocity moves by at most ``a_max dt`` towards the
    braking-curve velocity ``min(v_max, sqrt(2 a_max d)) (g - r)/d``; the reference never
    overshoots by more than ``a_max dt^2``. Orientation: it turns towards the goal by at most
    ``omega_max dt``. :meth:`step` returns the reference and its feed-forward twist and
    acceleration (angular acceleration 0).
    """

    def __init__(self, limits: ReferenceLimits = ReferenceLimits()):
        self.set_limits(limits)
        self.position_m = None
        self.velocity_mps = np.zeros(3)
        self.orientation_quat = None

    def set_limits(self, limits):
        if not isinstance(limits, ReferenceLimits):
            raise ValueError(f"limits must be a ReferenceLimits, got {type(limits).__name__}")
        self.limits = limits.validated()

    @property
    def started(self):
        return self.position_m is not None

    def reset(self, position_m, orientation_quat, velocity_mps=(0.0, 0.0, 0.0)):
        """Start from this pose and linear velocity."""
        self.position_m = np.asarray(position_m, dtype=float).copy()
        self.velocity_mps = np.asarray(velocity_mps, dtype=float).copy()
        if orientation_quat is not None:
            self.orientation_quat = as_unit_quaternion(orientation_quat)

    def follow(self, position_m, velocity_mps):
        """A trajectory point was tracked directly: continue from it."""
        self.position_m = np.asarray(position_m, dtype=float).copy()
        self.velocity_mps = np.asarray(velocity_mps, dtype=float).copy()

    def step(self, dt_s, goal_position_m, goal_quat):
        """Advance by ``dt_s`` (clamped to [0, :data:`MAX_SHAPER_STEP_S`]).

        :returns: ``(position (3,), quat, twist_ff (6,), acceleration_ff (6,))``.
        """
        dt = min(max(float(dt_s), 0.0), MAX_SHAPER_STEP_S)
        r, v, a = self.step_position(dt, goal_position_m)
        q, omega = self.step_orientation(dt, goal_quat)
        return (r.copy(), q, np.concatenate([v, omega]), np.concatenate([a, np.zeros(3)]))

    def step_position(self, dt, goal_position_m):
        """The position part of :meth:`step` (``dt`` already clamped): ``(r, v, a)``."""
        lim = self.limits
        g = np.asarray(goal_position_m, dtype=float)
        r, v = self.position_m, self.velocity_mps
        if dt <= 0.0:
            return r, v, np.zeros(3)
        if not v.any() and np.array_equal(r, g):      # at rest on the goal: the usual case
            return r, v, np.zeros(3)
        gap = g - r
        d = math.sqrt(float(gap.dot(gap)))
        adt = lim.max_acceleration_mps2 * dt
        if d <= adt * dt and math.sqrt(float(v.dot(v))) <= adt:
            r_new, v_new = g.copy(), np.zeros(3)
        else:
            # the braking curve sqrt(2 a d) in discrete time: braking by a dt per step
            # from this speed stops on the goal (no overshoot, no chatter)
            speed = min(lim.max_speed_mps, adt * (math.sqrt(0.25 + 2.0 * d / (adt * dt)) - 0.5))
            v_want = gap * (speed / d) if d > 0.0 else np.zeros(3)
            dv = v_want - v
            n = math.sqrt(float(dv.dot(dv)))
            if n > adt:
                dv = dv * (adt / n)
            v_new = v + dv
            r_new = r + v_new * dt
        a = (v_new - v) / dt
        self.position_m, self.velocity_mps = r_new, v_new
        return r_new, v_new, a

    def step_orientation(self, dt, goal_quat):
        """The orientation part of :meth:`step`: ``(quat, omega (3,))``."""
        q = self.orientation_quat
        goal_q = q if goal_quat is None else goal_quat
        if q is None:
            self.orientation_quat = as_unit_quaternion(goal_q)
            return self.orientation_quat, np.zeros(3)
        if dt <= 0.0 or goal_q is q or goal_q == q:
            return q, np.zeros(3)
        goal_q = as_unit_quaternion(goal_q)
        rotvec = np.asarray(orientation_error_rad(
            (q.w, q.x, q.y, q.z), (goal_q.w, goal_q.x, goal_q.y, goal_q.z)))
        s = math.sqrt(float(rotvec.dot(rotvec)))
        if s == 0.0:
            return q, np.zeros(3)
        # 2 vec(q_err) = 2 sin(theta/2) u: the exact angle from its size
        theta = 2.0 * math.asin(min(1.0, 0.5 * s))
        turn = min(theta, self.limits.max_angular_speed_radps * dt)
        if turn >= theta:
            q = goal_q
        else:
            q = quaternion.from_rotation_vector(rotvec * (turn / s)) * q
        self.orientation_quat = q
        return q, rotvec * (turn / (s * dt))


class OperationalSpaceController(TaskSpaceController):
    """Inertia-shaped task-space control towards a goal pose (see the module docstring).

    Goal handling (``set_goal``, the reach check, the workspace limiter's ``filter_goal`` and
    ``correct_wrench``) is :class:`~panda_sim.features.task_space_control.TaskSpaceController`'s.

    :param gains: :class:`OscGains`.
    :param limits: :class:`ReferenceLimits` of the step-goal shaper.
    """

    def __init__(self, gains: OscGains = OscGains(), workspace=None, *,
                 limits: ReferenceLimits = ReferenceLimits(),
                 max_reach_m: Optional[float] = DEFAULT_MAX_REACH_M,
                 shoulder_m: Sequence[float] = PANDA_SHOULDER_M):
        self.shaper = ReferenceShaper(limits)
        super().__init__(gains, workspace, max_reach_m=max_reach_m, shoulder_m=shoulder_m)
        self._t_prev_s = None
        self.last_inertia_6x6 = None
        self.last_reference = None
        self._Minv_Jt = None
        self._J = None

    def set_gains(self, gains) -> None:
        """Replace the gains; on invalid gains raise ValueError and keep the old ones."""
        if not isinstance(gains, OscGains):
            raise ValueError(f"gains must be OscGains, got {type(gains).__name__}")
        self._gains = gains.validated()

    def set_limits(self, limits: ReferenceLimits) -> None:
        self.shaper.set_limits(limits)

    def restart_shaper(self):
        """The next cycle's reference starts from the measured pose (after a reset)."""
        self.shaper = ReferenceShaper(self.shaper.limits)
        self._t_prev_s = None

    def _dt(self, time_s):
        t = float(time_s)
        if not math.isfinite(t):
            raise ValueError(f"time_s must be finite, got {time_s!r}")
        dt = 0.0 if self._t_prev_s is None or t < self._t_prev_s else t - self._t_prev_s
        return t, dt

    def wrench(self, time_s, T_base_ee_4x4, twist_6, jacobian_6x7, mass_matrix_7x7, *,
               reference=None, velocity_ff_3=None, acceleration_ff_3=None):
        """The shaped wrench ``F = Lambda a_cmd`` (6,) for the measured state.

        :param reference: ``(position_m, quat)`` to hold instead of the goal (a compliance
            reference); None: the goal.
        :param velocity_ff_3, acceleration_ff_3: given, the reference position is a
            trajectory point tracked directly with these feed-forward terms; None, it is a
            step goal and goes through the shaper.
        :raises ValueError: a malformed or non-finite measurement (nothing changed).
        """
        position, wxyz = _transform_parts(T_base_ee_4x4)
        twist = finite_vector("twist_6", twist_6, 6)
        Lambda, Minv_Jt = cartesian_inertia(jacobian_6x7, mass_matrix_7x7)
        t, dt = self._dt(time_s)
        if self._goal_position_m is None:  # hold the measured pose (through the limiter)
            p = np.array(position)
            if self._workspace is not None:
                p = np.array(self._workspace.filter_goal(p), dtype=float)
            self._store_goal(p, np.quaternion(*wxyz))
        if reference is None:
            goal_p, goal_q = self._goal_position_m, self._goal_orientation_quat
        else:
            goal_p = finite_vector("reference position", reference[0], 3).copy()
            goal_q = self._goal_orientation_quat if reference[1] is None else reference[1]
        if not self.shaper.started:
            self.shaper.reset(position, np.quaternion(*wxyz), twist[:3])
        trajectory = velocity_ff_3 is not None
        if trajectory:
            vd = finite_vector("velocity_ff_3", velocity_ff_3, 3).copy()
            ad = (np.zeros(3) if acceleration_ff_3 is None
                  else finite_vector("acceleration_ff_3", acceleration_ff_3, 3).copy())
            ref_q, omega = self.shaper.step_orientation(min(dt, MAX_SHAPER_STEP_S), goal_q)
            self.shaper.follow(goal_p, vd)
            ref_p = np.asarray(goal_p, dtype=float)
            ff_v = np.concatenate([vd, omega])
            ff_a = np.concatenate([ad, np.zeros(3)])
        else:
            ref_p, ref_q, ff_v, ff_a = self.shaper.step(dt, goal_p, goal_q)
        error = [ref_p[0] - position[0], ref_p[1] - position[1], ref_p[2] - position[2]]
        error += orientation_error_rad(wxyz, (ref_q.w, ref_q.x, ref_q.y, ref_q.z))
        error = np.array(error)
        # the reference and its feed-forward are finite (checked where they entered)
        accel = _osc_acceleration(error, twist, self._gains, ff_v, ff_a, self.shaper.limits)
        F = Lambda.dot(accel)
        self._t_prev_s = t
        self.last_inertia_6x6 = Lambda
        self._Minv_Jt, self._J = Minv_Jt, np.asarray(jacobian_6x7, dtype=float)
        self.last_reference = (ref_p.copy(), ref_q)
        self.last_error_6 = error
        return F

    def shaper_at(self, position_m):
        """Has the shaped reference come to rest exactly on ``position_m``?"""
        s = self.shaper
        # numpy's array_equal on lists (1 kHz): equal shapes (nesting) and entries
        return bool(s.started and s.position_m.tolist() == np.asarray(position_m, dtype=float)
                    .tolist() and not any(s.velocity_mps.tolist()))

    def hold_arm_state(self, T_base_ee_4x4, twist_6, time_s):
        """The shaper continues from the arm's pose and velocity (while another law, e.g. a
        compliance force mode, commands the arm), so that the return is bumpless."""
        position, wxyz = _transform_parts(T_base_ee_4x4)
        twist = finite_vector("twist_6", twist_6, 6).tolist()
        if self.shaper.orientation_quat is None:
            self.shaper.reset(position, np.quaternion(*wxyz), twist[:3])
        else:
            self.shaper.follow(position, twist[:3])
        self._t_prev_s = float(time_s)

    def torques(self, T_base_ee_4x4, twist_6, jacobian_6x7, mass_matrix_7x7=None,
                coriolis_nm=None, *, time_s=None, velocity_ff_3=None, acceleration_ff_3=None):
        """``tau = J^T F + c`` (7,) with the workspace correction of ``F`` (if any).

        Unlike the base class it needs the mass matrix, the Coriolis torques and the time.
        """
        if mass_matrix_7x7 is None or coriolis_nm is None or time_s is None:
            raise ValueError("OperationalSpaceController.torques needs mass_matrix_7x7, "
                             "coriolis_nm and time_s")
        c = finite_vector("coriolis_nm", coriolis_nm, 7).copy()
        F = self.wrench(time_s, T_base_ee_4x4, twist_6, jacobian_6x7, mass_matrix_7x7,
                        velocity_ff_3=velocity_ff_3, acceleration_ff_3=acceleration_ff_3)
        if self._workspace is not None:
            position = np.asarray(T_base_ee_4x4, dtype=float)[:3, 3]
            F = np.asarray(self._workspace.correct_wrench(
                position, np.asarray(twist_6, dtype=float).reshape(-1)[:3], F), dtype=float)
        self.last_wrench_6 = F
        return F.dot(self._J) + c

    def null_space_projector(self):
        """``N^T`` of the last :meth:`wrench` call (7x7), None before one."""
        if self._J is None:
            return None
        return dynamically_consistent_null_space(self._J, self.last_inertia_6x6, self._Minv_Jt)
