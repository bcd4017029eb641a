"""Task-space PD control of the end effector (the thesis's base script, appendix A.1).

The law (thesis chapter 4, eq. before 4.1)::

    F   = [P_pos (x_goal - x)      ]   [D_pos v    ]
          [P_ori e_ori(q, q_goal)  ] - [D_ori omega]
    tau = J^T F

with everything in the robot base frame: ``x`` the EE position (m), ``q`` its orientation,
``[v; omega]`` the EE twist (m/s, rad/s; Franka's ``O_dP_EE``), ``J`` the 6x7 geometric
Jacobian of the EE in the base frame (Franka's ``O_Jac_EE``, rows ``[linear; angular]``),
and ``e_ori`` the thesis's orientation error :func:`panda_sim.model.pose_math.quatdiff_in_euler`
(``sin(theta/2)`` times the base-frame axis from current to goal).

This module is the only PD loop of the code base; nodes call :class:`TaskSpaceController`.
Gravity and Coriolis terms are not added here (panda_simulator, like the real Franka in
torque mode, compensates gravity itself).

Errors (what a node should expect)
----------------------------------
Everything here **raises** ``ValueError`` on a bad input and changes nothing: a mis-shaped or
non-finite measurement (:meth:`TaskSpaceController.torques`, :func:`pose_error`,
:func:`pd_wrench`, :func:`joint_torques`), a bad goal (:meth:`TaskSpaceController.set_goal`,
also a goal beyond the arm's reach) or bad gains. A node catches it, sends no command for that
cycle and reports it. This differs on purpose from
:class:`panda_sim.features.compliance.ComplianceController`, a state machine, which turns non-finite
input into its latched ``FAULT`` mode (braking until ``clear()``) and raises ``ValueError``
only for wrong shapes; a node that composes both sees the ``ValueError`` from this module
first, because it computes the PD wrench before calling ``ComplianceController.update``.

Reach
-----
:class:`TaskSpaceController` refuses a goal farther than ``max_reach_m`` (default
:data:`DEFAULT_MAX_REACH_M` = 1.005 m) from the shoulder :data:`PANDA_SHOULDER_M`, the point
on joint 2's axis above the base: the Panda reaches :data:`PANDA_REACH_M` = 0.855 m from there
to the flange, and the margin :data:`GOAL_REACH_MARGIN_M` covers the hand's TCP (0.1034 m
beyond the flange) with 5 cm to spare. Without it a goal at 50 m would command
``P_pos * 50 m`` = 2500 N. The check applies to the goal actually used (after the workspace
limiter's clamp); ``max_reach_m=None`` disables it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Optional, Protocol, Sequence

import numpy as np

from panda_sim.model.panda_model import DH_CRAIG
from panda_sim.model.pose_math import (
    _quatdiff_wxyz,
    _transform_parts,
    as_unit_quaternion,
    quatdiff_in_euler,
)
from panda_sim.model.validation import all_finite, finite_vector, non_negative, positive

__all__ = [
    "PANDA_SHOULDER_M",
    "PANDA_REACH_M",
    "GOAL_REACH_MARGIN_M",
    "DEFAULT_MAX_REACH_M",
    "TaskSpaceGains",
    "pose_error",
    "pd_wrench",
    "joint_torques",
    "damping_ratios",
    "WorkspaceFilter",
    "TaskSpaceController",
]


#: The Panda's shoulder in its base frame (m): joint 2's axis crosses joint 1's at d1 = 0.333 m.
PANDA_SHOULDER_M = (0.0, 0.0, DH_CRAIG[0][1])
#: Franka's datasheet reach of the Panda (m), shoulder to flange.
PANDA_REACH_M = 0.855
#: Slack on top of the reach for a goal (m): the hand's TCP sits 0.1034 m beyond the flange.
GOAL_REACH_MARGIN_M = 0.15
#: Farthest goal from :data:`PANDA_SHOULDER_M` that :class:`TaskSpaceController` accepts (m).
DEFAULT_MAX_REACH_M = PANDA_REACH_M + GOAL_REACH_MARGIN_M


@dataclass(frozen=True)
class TaskSpaceGains:
    """PD gains of the task-space law; defaults are the thesis's (appendix A.1).

    Construction does not check values (so a parameter set can be built from ROS params
    first); call :meth:`validated` before use.  ``p_ori`` multiplies the thesis's
    orientation error, whose magnitude is ``sin(theta/2)``: its small-angle rotational
    stiffness is ``p_ori / 2`` Nm/rad.
    """

    p_pos: float = 50.0  # N/m
    p_ori: float = 25.0  # Nm per unit of sin(theta/2), i.e. ~p_ori/2 Nm/rad for small angles
    d_pos: float = 10.0  # N s/m
    d_ori: float = 1.0  # Nm s/rad

    def validated(self) -> "TaskSpaceGains":
        """Return a copy with float fields, or raise if any gain is unusable.

        The instance is frozen, so the result is computed once and cached on it; later calls
        (e.g. every :func:`pd_wrench`) cost an attribute lookup.

        :raises ValueError: a gain that is not a real number, is NaN/inf, or is negative.
        """
        cached = self.__dict__.get("_validated")
        if cached is not None:
            return cached
        values = {}
        for f in fields(self):
            values[f.name] = non_negative(f"TaskSpaceGains.{f.name}", getattr(self, f.name))
        checked = TaskSpaceGains(**values)
        object.__setattr__(checked, "_validated", checked)
        object.__setattr__(self, "_validated", checked)
        return checked


def _pd_floats(e: list, v: list, g: tuple) -> list:
    """``F = P e - D v`` on plain floats; ``g = (p_pos, p_ori, d_pos, d_ori)``, no checks."""
    p_pos, p_ori, d_pos, d_ori = g
    return [p_pos * e[0] - d_pos * v[0], p_pos * e[1] - d_pos * v[1],
            p_pos * e[2] - d_pos * v[2], p_ori * e[3] - d_ori * v[3],
            p_ori * e[4] - d_ori * v[4], p_ori * e[5] - d_ori * v[5]]


def pose_error(
    position_m: Sequence[float],
    orientation_quat: np.quaternion,
    goal_position_m: Sequence[float],
    goal_orientation_quat: np.quaternion,
) -> np.ndarray:
    """Pose error ``[goal - position; quatdiff_in_euler(orientation, goal)]`` (base frame).

    :returns: (6,) array: position error in m, then the thesis's orientation error
        (``sin(theta/2)`` times the base-frame axis that rotates current onto goal).
    :raises ValueError: non-finite or mis-shaped positions, invalid quaternions.
    """
    p = finite_vector("position_m", position_m, 3)
    p_goal = finite_vector("goal_position_m", goal_position_m, 3)
    e_ori = quatdiff_in_euler(orientation_quat, goal_orientation_quat)
    return np.concatenate([p_goal - p, e_ori])


def pd_wrench(error_6: Sequence[float], twist_6: Sequence[float], gains: TaskSpaceGains) -> np.ndarray:
    """Task-space PD wrench ``F = P e - D twist`` in the base frame.

    :param error_6: ``[dp (m); e_ori]`` as from :func:`pose_error`.
    :param twist_6: EE twist ``[v (m/s); omega (rad/s)]`` in the base frame.
    :param gains: the PD gains (validated here; the check is cached on the frozen gains).
    :returns: (6,) ``[force_n; torque_nm]``.
    :raises ValueError: mis-shaped or non-finite inputs, invalid gains.
    """
    e = finite_vector("error_6", error_6, 6).tolist()
    v = finite_vector("twist_6", twist_6, 6).tolist()
    g = gains.validated()
    return np.array(_pd_floats(e, v, (g.p_pos, g.p_ori, g.d_pos, g.d_ori)))


def joint_torques(jacobian_6x7: np.ndarray, wrench_6: Sequence[float]) -> np.ndarray:
    """Joint torques ``tau = J^T F`` (Nm) realising a base-frame EE wrench.

    :param jacobian_6x7: geometric Jacobian, rows ``[linear; angular]``, base frame.
    :param wrench_6: ``[force_n; torque_nm]`` in the base frame.
    :returns: (7,) torques.
    :raises ValueError: mis-shaped or non-finite inputs.
    """
    J = np.asarray(jacobian_6x7, dtype=float)
    if J.shape != (6, 7):
        raise ValueError(f"jacobian_6x7 must have shape (6, 7), got {J.shape}")
    if not np.all(np.isfinite(J)):
        raise ValueError("jacobian_6x7 has non-finite entries")
    F = finite_vector("wrench_6", wrench_6, 6)
    return J.T.dot(F)


def damping_ratios(gains: TaskSpaceGains, cartesian_inertia_6x6: np.ndarray) -> np.ndarray:
    """Approximate per-axis damping ratio ``zeta_i = D_i / (2 sqrt(K_i Lambda_ii))``.

    An approximation: it treats each task-space axis as a decoupled mass-spring-damper with
    the diagonal element ``Lambda_ii`` of the Cartesian inertia
    ``Lambda = (J M^-1 J^T)^-1`` and ignores its off-diagonal coupling and its change with
    the configuration.  ``K_i`` is the small-angle stiffness: ``p_pos`` for the three
    translational axes and ``p_ori / 2`` for the rotational ones (the thesis's orientation
    error is ``sin(theta/2) ~ theta/2``).  A zero stiffness with non-zero damping gives
    ``inf``; zero damping gives 0.

    :param gains: PD gains (validated here).
    :param cartesian_inertia_6x6: ``Lambda`` in kg (translation) and kg m^2 (rotation).
    :returns: (6,) damping ratios ``[x, y, z, rx, ry, rz]``.
    :raises ValueError: bad gains, mis-shaped or non-finite ``Lambda``, or a diagonal
        element that is not positive.
    """
    g = gains.validated()
    L = np.asarray(cartesian_inertia_6x6, dtype=float)
    if L.shape != (6, 6):
        raise ValueError(f"cartesian_inertia_6x6 must have shape (6, 6), got {L.shape}")
    if not np.all(np.isfinite(L)):
        raise ValueError("cartesian_inertia_6x6 has non-finite entries")
    diag = np.diag(L)
    if np.any(diag <= 0.0):
        raise ValueError(f"cartesian_inertia_6x6 diagonal must be > 0, got {diag.tolist()}")
    K = np.array([g.p_pos] * 3 + [0.5 * g.p_ori] * 3)
    D = np.array([g.d_pos] * 3 + [g.d_ori] * 3)
    zeta = np.empty(6)
    for i in range(6):
        if D[i] == 0.0:
            zeta[i] = 0.0
        elif K[i] == 0.0:
            zeta[i] = math.inf
        else:
            zeta[i] = D[i] / (2.0 * math.sqrt(K[i] * diag[i]))
    return zeta


class WorkspaceFilter(Protocol):
    """What :class:`TaskSpaceController` needs from a workspace limiter
    (``panda_sim.features.workspace.WorkspaceGuard`` implements it)."""

    def filter_goal(self, position_m: np.ndarray) -> np.ndarray:
        """Legal goal position for a requested one."""

    def correct_wrench(
        self, position_m: np.ndarray, velocity_mps: np.ndarray, wrench_6: np.ndarray
    ) -> np.ndarray:
        """Commanded wrench corrected so the EE does not leave the region."""


class TaskSpaceController:
    """Holds gains and a goal pose; turns the measured state into joint torques.

    :param gains: PD gains (validated once, here and in :meth:`set_gains`).
    :param workspace: optional workspace limiter (see :class:`WorkspaceFilter`): goals are
        passed through its ``filter_goal`` and each wrench through ``correct_wrench``.
    :param max_reach_m: refuse goals farther than this from ``shoulder_m`` (m; default
        :data:`DEFAULT_MAX_REACH_M`, see the module docstring); ``None``: no reach check.
    :param shoulder_m: the centre of the reach check, base frame (m).
    :raises ValueError: invalid gains or reach parameters.

    Until a goal is set, the first call to :meth:`torques` adopts the measured pose as the
    goal (the thesis starts with the goal at the start pose); that goal is not reach-checked
    (the arm is there).
    """

    def __init__(self, gains: TaskSpaceGains = TaskSpaceGains(), workspace: Optional[WorkspaceFilter] = None,
                 *, max_reach_m: Optional[float] = DEFAULT_MAX_REACH_M,
                 shoulder_m: Sequence[float] = PANDA_SHOULDER_M):
        self.set_gains(gains)
        if max_reach_m is not None:
            max_reach_m = positive("max_reach_m", max_reach_m)
        self._max_reach_m = max_reach_m
        self._shoulder_m = tuple(finite_vector("shoulder_m", shoulder_m, 3).tolist())
        self._workspace = workspace
        self._goal_position_m: Optional[np.ndarray] = None
        self._goal_orientation_quat: Optional[np.quaternion] = None
        self._goal_wxyz: Optional[tuple] = None
        self.last_error_6: Optional[np.ndarray] = None
        self.last_wrench_6: Optional[np.ndarray] = None

    # -- parameters ---------------------------------------------------------------------
    @property
    def gains(self) -> TaskSpaceGains:
        return self._gains

    def set_gains(self, gains: TaskSpaceGains) -> None:
        """Replace the gains; on invalid gains raise ValueError and keep the old ones."""
        if not isinstance(gains, TaskSpaceGains):
            raise ValueError(f"gains must be a TaskSpaceGains, got {type(gains).__name__}")
        g = gains.validated()
        self._gains = g
        self._g = (g.p_pos, g.p_ori, g.d_pos, g.d_ori)

    @property
    def max_reach_m(self) -> Optional[float]:
        """Reach bound of goals from :attr:`shoulder_m` (m), ``None`` if unchecked."""
        return self._max_reach_m

    @property
    def shoulder_m(self) -> np.ndarray:
        return np.array(self._shoulder_m)

    @property
    def workspace(self) -> Optional[WorkspaceFilter]:
        return self._workspace

    def set_workspace(self, workspace: Optional[WorkspaceFilter]) -> None:
        """Replace the workspace limiter (``None`` to remove); re-filters the current goal.

        :raises ValueError: the re-filtered goal is refused (e.g. beyond the reach); the
            previous limiter and goal stay in place.
        """
        if workspace is not None and self._goal_position_m is not None:
            new_goal = np.asarray(workspace.filter_goal(self._goal_position_m.copy()), dtype=float)
            self._check_reach(new_goal.tolist())
            self._workspace = workspace
            self._goal_position_m = new_goal
        else:
            self._workspace = workspace

    # -- goal -----------------------------------------------------------------------------
    @property
    def has_goal(self) -> bool:
        return self._goal_position_m is not None

    @property
    def goal_position_m(self) -> Optional[np.ndarray]:
        return None if self._goal_position_m is None else self._goal_position_m.copy()

    @property
    def goal_orientation_quat(self) -> Optional[np.quaternion]:
        return self._goal_orientation_quat

    def _check_reach(self, p: list) -> None:
        if self._max_reach_m is None:
            return
        distance = math.dist(p, self._shoulder_m)
        if not distance <= self._max_reach_m:
            raise ValueError(
                f"goal {[round(v, 4) for v in p]} m is {distance:.4g} m from the shoulder "
                f"{list(self._shoulder_m)} m, beyond the reach bound {self._max_reach_m:g} m "
                f"(the Panda reaches {PANDA_REACH_M} m): unreachable")

    def set_goal(self, position_m: Sequence[float], orientation_quat: np.quaternion) -> np.ndarray:
        """Set the goal pose (base frame).

        The position is passed through the workspace limiter, if any, then checked against
        the reach (``max_reach_m``).

        :returns: the goal position actually used (after workspace clamping).
        :raises ValueError: NaN/inf or mis-shaped position, invalid quaternion, a position the
            workspace limiter refuses, or a goal beyond the reach; the previous goal stays in
            place and the message starts with "goal refused, previous goal kept".
        """
        try:
            p = finite_vector("goal position_m", position_m, 3).copy()
            q = as_unit_quaternion(orientation_quat, "goal orientation_quat")
            if self._workspace is not None:
                p = np.array(self._workspace.filter_goal(p), dtype=float)
            self._check_reach(p.tolist())
        except ValueError as exc:
            raise ValueError(f"goal refused, previous goal kept: {exc}") from None
        self._store_goal(p, q)
        return p.copy()

    def _store_goal(self, p: np.ndarray, q: np.quaternion) -> None:
        self._goal_position_m = p
        self._goal_orientation_quat = q
        self._goal_wxyz = (q.w, q.x, q.y, q.z)

    def clear_goal(self) -> None:
        """Forget the goal; the next :meth:`torques` call holds the pose it measures."""
        self._goal_position_m = None
        self._goal_orientation_quat = None
        self._goal_wxyz = None

    # -- control ----------------------------------------------------------------------------
    def torques(self, T_base_ee_4x4: np.ndarray, twist_6: Sequence[float], jacobian_6x7: np.ndarray) -> np.ndarray:
        """Joint torques (7,) in Nm for the measured state.

        Each input is checked once (shape, finiteness, a rigid transform); the law then runs
        on plain floats with the gains validated in :meth:`set_gains`.

        :param T_base_ee_4x4: measured EE transform in the base frame.
        :param twist_6: measured EE twist ``[v (m/s); omega (rad/s)]`` in the base frame.
        :param jacobian_6x7: EE geometric Jacobian in the base frame.
        :raises ValueError: mis-shaped or non-finite measurements, or a transform that is not
            rigid (nothing is updated). Unlike ``ComplianceController.update`` there is no
            fault state: a node must catch this, skip the command and report it.
        """
        position, wxyz = _transform_parts(T_base_ee_4x4)
        twist = finite_vector("twist_6", twist_6, 6).tolist()
        J = np.asarray(jacobian_6x7, dtype=float)
        if J.shape != (6, 7) or not all_finite(J):
            raise ValueError(f"jacobian_6x7 must be a finite (6, 7) array, got shape {J.shape}")
        if self._goal_position_m is None:  # hold the measured pose (through the limiter)
            p = np.array(position)
            if self._workspace is not None:
                p = np.array(self._workspace.filter_goal(p), dtype=float)
            self._store_goal(p, np.quaternion(*wxyz))
        gx, gy, gz = self._goal_position_m.tolist()
        error = [gx - position[0], gy - position[1], gz - position[2]]
        error += _quatdiff_wxyz(wxyz, self._goal_wxyz)
        wrench = np.array(_pd_floats(error, twist, self._g))
        if self._workspace is not None:
            wrench = np.asarray(
                self._workspace.correct_wrench(np.array(position), np.array(twist[:3]), wrench),
                dtype=float)
        tau = wrench.dot(J)
        self.last_error_6 = np.array(error)
        self.last_wrench_6 = wrench
        return tau
