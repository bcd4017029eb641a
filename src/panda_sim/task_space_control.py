"""Task-space PD control of the end effector (the thesis's base script, appendix A.1).

The law (thesis chapter 4, eq. before 4.1)::

    F   = [P_pos (x_goal - x)      ]   [D_pos v    ]
          [P_ori e_ori(q, q_goal)  ] - [D_ori omega]
    tau = J^T F

with everything in the robot base frame: ``x`` the EE position (m), ``q`` its orientation,
``[v; omega]`` the EE twist (m/s, rad/s; Franka's ``O_dP_EE``), ``J`` the 6x7 geometric
Jacobian of the EE in the base frame (Franka's ``O_Jac_EE``, rows ``[linear; angular]``),
and ``e_ori`` the thesis's orientation error :func:`panda_sim.pose_math.quatdiff_in_euler`
(``sin(theta/2)`` times the base-frame axis from current to goal).

This module is the only PD loop of the code base; nodes call :class:`TaskSpaceController`.
Gravity and Coriolis terms are not added here (panda_simulator, like the real Franka in
torque mode, compensates gravity itself).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Optional, Protocol, Sequence

import numpy as np

from panda_sim.pose_math import (
    as_unit_quaternion,
    pose_from_transform,
    quatdiff_in_euler,
)

__all__ = [
    "TaskSpaceGains",
    "pose_error",
    "pd_wrench",
    "joint_torques",
    "damping_ratios",
    "WorkspaceFilter",
    "TaskSpaceController",
]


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

        :raises ValueError: a gain that is not a real number, is NaN/inf, or is negative.
        """
        values = {}
        for f in fields(self):
            raw = getattr(self, f.name)
            if isinstance(raw, bool):
                raise ValueError(f"TaskSpaceGains.{f.name} must be a number, got bool {raw!r}")
            try:
                value = float(raw)
            except (TypeError, ValueError):
                raise ValueError(
                    f"TaskSpaceGains.{f.name} must be a number, got {raw!r}"
                ) from None
            if not math.isfinite(value):
                raise ValueError(f"TaskSpaceGains.{f.name} must be finite, got {value!r}")
            if value < 0.0:
                raise ValueError(f"TaskSpaceGains.{f.name} must be >= 0, got {value!r}")
            values[f.name] = value
        return TaskSpaceGains(**values)


def _vector(value, size: int, name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (size,):
        arr = arr.reshape(-1) if arr.size == size else arr
    if arr.shape != (size,):
        raise ValueError(f"{name} must have {size} elements, got shape {np.shape(value)}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} has non-finite entries: {arr.tolist()}")
    return arr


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
    p = _vector(position_m, 3, "position_m")
    p_goal = _vector(goal_position_m, 3, "goal_position_m")
    e_ori = quatdiff_in_euler(orientation_quat, goal_orientation_quat)
    return np.concatenate([p_goal - p, e_ori])


def pd_wrench(error_6: Sequence[float], twist_6: Sequence[float], gains: TaskSpaceGains) -> np.ndarray:
    """Task-space PD wrench ``F = P e - D twist`` in the base frame.

    :param error_6: ``[dp (m); e_ori]`` as from :func:`pose_error`.
    :param twist_6: EE twist ``[v (m/s); omega (rad/s)]`` in the base frame.
    :param gains: the PD gains (validated here).
    :returns: (6,) ``[force_n; torque_nm]``.
    :raises ValueError: mis-shaped or non-finite inputs, invalid gains.
    """
    e = _vector(error_6, 6, "error_6")
    v = _vector(twist_6, 6, "twist_6")
    g = gains.validated()
    F = np.empty(6)
    F[:3] = g.p_pos * e[:3] - g.d_pos * v[:3]
    F[3:] = g.p_ori * e[3:] - g.d_ori * v[3:]
    return F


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
    F = _vector(wrench_6, 6, "wrench_6")
    return J.T @ F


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
    (``panda_sim.workspace.WorkspaceGuard`` implements it)."""

    def filter_goal(self, position_m: np.ndarray) -> np.ndarray:
        """Legal goal position for a requested one."""

    def correct_wrench(
        self, position_m: np.ndarray, velocity_mps: np.ndarray, wrench_6: np.ndarray
    ) -> np.ndarray:
        """Commanded wrench corrected so the EE does not leave the region."""


class TaskSpaceController:
    """Holds gains and a goal pose; turns the measured state into joint torques.

    :param gains: PD gains (validated on construction).
    :param workspace: optional workspace limiter (see :class:`WorkspaceFilter`): goals are
        passed through its ``filter_goal`` and each wrench through ``correct_wrench``.

    Until a goal is set, the first call to :meth:`torques` adopts the measured pose as the
    goal (the thesis starts with the goal at the start pose).
    """

    def __init__(self, gains: TaskSpaceGains = TaskSpaceGains(), workspace: Optional[WorkspaceFilter] = None):
        self._gains = gains.validated()
        self._workspace = workspace
        self._goal_position_m: Optional[np.ndarray] = None
        self._goal_orientation_quat: Optional[np.quaternion] = None
        self.last_error_6: Optional[np.ndarray] = None
        self.last_wrench_6: Optional[np.ndarray] = None

    # -- parameters ---------------------------------------------------------------------
    @property
    def gains(self) -> TaskSpaceGains:
        return self._gains

    def set_gains(self, gains: TaskSpaceGains) -> None:
        """Replace the gains; on invalid gains raise ValueError and keep the old ones."""
        self._gains = gains.validated()

    @property
    def workspace(self) -> Optional[WorkspaceFilter]:
        return self._workspace

    def set_workspace(self, workspace: Optional[WorkspaceFilter]) -> None:
        """Replace the workspace limiter (``None`` to remove); re-filters the current goal."""
        if workspace is not None and self._goal_position_m is not None:
            new_goal = np.asarray(workspace.filter_goal(self._goal_position_m.copy()), dtype=float)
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

    def set_goal(self, position_m: Sequence[float], orientation_quat: np.quaternion) -> np.ndarray:
        """Set the goal pose (base frame).

        The position is passed through the workspace limiter, if any.

        :returns: the goal position actually used (after workspace clamping).
        :raises ValueError: NaN/inf or mis-shaped position, invalid quaternion; the previous
            goal stays in place.
        """
        try:
            p = _vector(position_m, 3, "goal position_m")
        except ValueError as exc:
            raise ValueError(f"goal refused, previous goal kept: {exc}") from None
        try:
            q = as_unit_quaternion(orientation_quat, "goal orientation_quat")
        except ValueError as exc:
            raise ValueError(f"goal refused, previous goal kept: {exc}") from None
        if self._workspace is not None:
            p = np.asarray(self._workspace.filter_goal(p), dtype=float)
        self._goal_position_m = p.copy()
        self._goal_orientation_quat = q
        return p.copy()

    def clear_goal(self) -> None:
        """Forget the goal; the next :meth:`torques` call holds the pose it measures."""
        self._goal_position_m = None
        self._goal_orientation_quat = None

    # -- control ----------------------------------------------------------------------------
    def torques(self, T_base_ee_4x4: np.ndarray, twist_6: Sequence[float], jacobian_6x7: np.ndarray) -> np.ndarray:
        """Joint torques (7,) in Nm for the measured state.

        :param T_base_ee_4x4: measured EE transform in the base frame.
        :param twist_6: measured EE twist ``[v (m/s); omega (rad/s)]`` in the base frame.
        :param jacobian_6x7: EE geometric Jacobian in the base frame.
        :raises ValueError: mis-shaped or non-finite measurements (nothing is updated).
        """
        pose = pose_from_transform(T_base_ee_4x4)
        twist = _vector(twist_6, 6, "twist_6")
        J = np.asarray(jacobian_6x7, dtype=float)
        if J.shape != (6, 7) or not np.all(np.isfinite(J)):
            raise ValueError(f"jacobian_6x7 must be a finite (6, 7) array, got shape {J.shape}")
        if self._goal_position_m is None:
            self.set_goal(pose.position_m, pose.orientation_quat)
        error = pose_error(
            pose.position_m, pose.orientation_quat, self._goal_position_m, self._goal_orientation_quat
        )
        wrench = pd_wrench(error, twist, self._gains)
        if self._workspace is not None:
            wrench = np.asarray(
                self._workspace.correct_wrench(pose.position_m, twist[:3], wrench), dtype=float
            )
        tau = J.T @ wrench
        self.last_error_6 = error
        self.last_wrench_6 = wrench
        return tau
