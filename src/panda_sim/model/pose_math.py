"""Quaternion and pose helpers (no ROS): the thesis's orientation error and friends.

Conventions used throughout this module
---------------------------------------
* Quaternions are ``numpy.quaternion`` objects (numpy-quaternion, ``import quaternion``)
  in scalar-first order ``(w, x, y, z)``.  ROS messages (``geometry_msgs``) use
  ``(x, y, z, w)``: convert with :func:`quat_from_xyzw` / :func:`quat_to_xyzw`; functions
  here never guess the order of a plain 4-vector.
* A quaternion ``q_base_ee`` and its rotation matrix ``R_base_ee`` map vectors given in
  the end-effector (EE) frame to the base frame: ``v_base = R_base_ee @ v_ee``.
* ``T_base_ee`` is the 4x4 homogeneous transform of the EE in the base frame, as in
  Franka's ``O_T_EE``; ``O_T_EE`` arrives on the wire as 16 floats in column-major order.
* Positions are in metres (``position_m``).

The thesis's orientation error
------------------------------
Appendix A.1 of the thesis computes the orientation error as::

    curr_mat = quaternion.as_rotation_matrix(quat_curr)
    des_mat = quaternion.as_rotation_matrix(quat_des)
    rel_mat = des_mat.T.dot(curr_mat)
    rel_quat = quaternion.from_rotation_matrix(rel_mat)
    vec = quaternion.as_float_array(rel_quat)[1:]
    if rel_quat.w < 0.0:
        vec = -vec
    return -des_mat.dot(vec)

``rel_mat = R_des^T R_curr`` is the rotation from the desired to the current frame,
expressed in the desired frame; ``-R_des @ vec`` re-expresses its vector part in the base
frame and flips its direction.  Algebraically the result is the vector part of the
*base-frame* error quaternion ``q_err = q_des * conj(q_curr)`` (the rotation that takes
the current orientation to the desired one, ``R_des = R(q_err) R_curr``), taken on the
hemisphere ``w >= 0``::

    quatdiff_in_euler(q_curr, q_des) = sin(theta / 2) * u_base

where ``u_base`` is the unit rotation axis in the base frame and ``theta`` in ``[0, pi]``
the rotation angle from current to desired.  Despite its name it is *not* a set of Euler
angles, and its magnitude is ``sin(theta/2)`` (about ``theta/2`` for small errors), so the
thesis's ``P_ori = 25`` acts as a small-angle rotational stiffness of about 12.5 Nm/rad.
Sign: a positive component means "rotate positively about that base axis to reach the
goal", the same sense as the position error ``goal - current``.  :func:`quatdiff_in_euler`
computes exactly this with quaternion products (about 50x faster than the matrix route,
which goes through numpy-quaternion's eigen-solver).
"""
from __future__ import annotations

import math
from typing import Iterable, NamedTuple, Sequence

import numpy as np
import quaternion  # noqa: F401 (numpy-quaternion: registers np.quaternion)

from panda_sim.model.validation import finite_array

__all__ = [
    "Pose",
    "as_unit_quaternion",
    "quat_from_xyzw",
    "quat_to_xyzw",
    "quaternion_from_rotation_matrix",
    "rotation_matrix_from_quaternion",
    "quatdiff_in_euler",
    "pose_from_transform",
    "pose_from_column_major",
    "transform_from_pose",
    "continuous_quaternion",
    "continuous_quaternion_sequence",
    "is_finite_pose",
]

#: Smallest quaternion norm accepted before normalisation.
_MIN_QUAT_NORM = 1e-9


class Pose(NamedTuple):
    """A pose in the base frame: position in metres and unit orientation quaternion."""

    position_m: np.ndarray
    orientation_quat: np.quaternion


def as_unit_quaternion(quat: np.quaternion, name: str = "quaternion") -> np.quaternion:
    """Validate a quaternion and return it normalised.

    :param quat: a ``numpy.quaternion`` (scalar-first). Plain sequences are refused
        because their component order (ROS ``xyzw`` or ``wxyz``) would be a guess.
    :param name: what to call the argument in error messages.
    :raises ValueError: if ``quat`` is not a ``numpy.quaternion``, is not finite, or has
        (near) zero norm.
    """
    if not isinstance(quat, np.quaternion):
        raise ValueError(
            f"{name} must be a numpy.quaternion (w, x, y, z), got {type(quat).__name__}; "
            "convert ROS (x, y, z, w) with quat_from_xyzw()"
        )
    w, x, y, z = quat.w, quat.x, quat.y, quat.z
    if not (math.isfinite(w) and math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
        raise ValueError(f"{name} has non-finite components: {quat!r}")
    # scaled by the largest component first: no overflow for components near 1e308
    scale = max(abs(w), abs(x), abs(y), abs(z))
    if scale < _MIN_QUAT_NORM:
        norm = math.hypot(w, x, y, z)
        raise ValueError(f"{name} has (near) zero norm {norm:.3g}; it is not a rotation")
    w, x, y, z = w / scale, x / scale, y / scale, z / scale
    n = math.hypot(w, x, y, z)   # in [1, 2]
    return np.quaternion(w / n, x / n, y / n, z / n)


def quat_from_xyzw(xyzw: Sequence[float]) -> np.quaternion:
    """Build a unit ``numpy.quaternion`` from ROS order ``(x, y, z, w)``.

    :raises ValueError: wrong length, non-finite or zero-norm input.
    """
    values = np.asarray(xyzw, dtype=float).reshape(-1)
    if values.shape != (4,):
        raise ValueError(f"expected 4 values (x, y, z, w), got shape {np.shape(xyzw)}")
    x, y, z, w = (float(v) for v in values)
    return as_unit_quaternion(np.quaternion(w, x, y, z), name="xyzw quaternion")


def quat_to_xyzw(quat: np.quaternion) -> np.ndarray:
    """Return the components of ``quat`` in ROS order ``(x, y, z, w)`` as a (4,) array."""
    q = as_unit_quaternion(quat)
    return np.array([q.x, q.y, q.z, q.w])


def _rotation_to_wxyz(m00, m01, m02, m10, m11, m12, m20, m21, m22, tol):
    """Shepperd's method on the nine (finite) entries of a rotation matrix, in scalars.

    Checks ``det R = 1`` and ``max |R^T R - I| <= tol`` (the six distinct entries of the
    symmetric ``R^T R``, column dot products) without building any array.

    :returns: ``(w, x, y, z)``, unit norm, ``w >= 0``.
    :raises ValueError: not a proper rotation within ``tol``.
    """
    det = (
        m00 * (m11 * m22 - m12 * m21)
        - m01 * (m10 * m22 - m12 * m20)
        + m02 * (m10 * m21 - m11 * m20)
    )
    ortho_err = max(
        abs(m00 * m00 + m10 * m10 + m20 * m20 - 1.0),
        abs(m01 * m01 + m11 * m11 + m21 * m21 - 1.0),
        abs(m02 * m02 + m12 * m12 + m22 * m22 - 1.0),
        abs(m00 * m01 + m10 * m11 + m20 * m21),
        abs(m00 * m02 + m10 * m12 + m20 * m22),
        abs(m01 * m02 + m11 * m12 + m21 * m22),
    )
    if abs(det - 1.0) > tol or ortho_err > tol:
        raise ValueError(
            f"matrix is not a rotation: max|R^T R - I| = {ortho_err:.3g}, det = {det:.6g} "
            f"(tolerance {tol:g})"
        )
    trace = m00 + m11 + m22
    if trace > 0.0:
        s = 2.0 * math.sqrt(1.0 + trace)
        w, x, y, z = 0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s
    elif m00 > m11 and m00 > m22:
        s = 2.0 * math.sqrt(1.0 + m00 - m11 - m22)
        w, x, y, z = (m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s
    elif m11 > m22:
        s = 2.0 * math.sqrt(1.0 + m11 - m00 - m22)
        w, x, y, z = (m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s
    else:
        s = 2.0 * math.sqrt(1.0 + m22 - m00 - m11)
        w, x, y, z = (m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    return w / norm, x / norm, y / norm, z / norm


def quaternion_from_rotation_matrix(R: np.ndarray, tol: float = 1e-5) -> np.quaternion:
    """Unit quaternion (``w >= 0``) of a 3x3 rotation matrix (Shepperd's method).

    :param R: 3x3 rotation matrix, orthonormal with determinant +1 to within ``tol``.
    :param tol: accepted max-abs deviation of ``R^T R`` from identity and of ``det R`` from 1.
    :raises ValueError: wrong shape, non-finite entries, or not a proper rotation.
    """
    R = np.asarray(R, dtype=float)
    if R.shape != (3, 3):
        raise ValueError(f"rotation matrix must be 3x3, got shape {R.shape}")
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = rows = R.tolist()
    if not all(map(math.isfinite, rows[0] + rows[1] + rows[2])):
        raise ValueError("rotation matrix has non-finite entries")
    return np.quaternion(*_rotation_to_wxyz(m00, m01, m02, m10, m11, m12, m20, m21, m22, tol))


def rotation_matrix_from_quaternion(quat: np.quaternion) -> np.ndarray:
    """3x3 rotation matrix ``R_base_ee`` of a (normalised) quaternion."""
    q = as_unit_quaternion(quat)
    w, x, y, z = q.w, q.x, q.y, q.z
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def quatdiff_in_euler(quat_curr: np.quaternion, quat_des: np.quaternion) -> np.ndarray:
    """The thesis's orientation error (appendix A.1), in the base frame.

    Returns ``sin(theta/2) * u_base``: the vector part of ``q_des * conj(q_curr)`` on the
    ``w >= 0`` hemisphere, i.e. the rotation from the current to the desired orientation,
    axis in the base frame (see the module docstring for the derivation from the thesis's
    matrix formulation, which this reproduces to rounding error).

    :param quat_curr: current EE orientation ``q_base_ee`` (need not be normalised).
    :param quat_des: desired EE orientation (need not be normalised).
    :returns: (3,) array; magnitude in ``[0, 1]``, not radians (``~theta/2`` when small).
    :raises ValueError: non-quaternion, non-finite or zero-norm input.
    """
    q_c = as_unit_quaternion(quat_curr, "quat_curr")
    q_d = as_unit_quaternion(quat_des, "quat_des")
    return np.array(_quatdiff_wxyz((q_c.w, q_c.x, q_c.y, q_c.z), (q_d.w, q_d.x, q_d.y, q_d.z)))


def _quatdiff_wxyz(curr, des):
    """:func:`quatdiff_in_euler` on unit ``(w, x, y, z)`` tuples, as a list of 3 floats.

    The vector part of ``q_des * conj(q_curr)``, negated when its scalar part is negative.
    No validation: the caller passes unit quaternions (e.g. from :func:`_transform_parts`).
    """
    cw, cx, cy, cz = curr
    dw, dx, dy, dz = des
    # q_des * (cw, -cx, -cy, -cz)
    w = dw * cw + dx * cx + dy * cy + dz * cz
    x = -dw * cx + dx * cw - dy * cz + dz * cy
    y = -dw * cy + dx * cz + dy * cw - dz * cx
    z = -dw * cz - dx * cy + dy * cx + dz * cw
    if w < 0.0:
        return [-x, -y, -z]
    return [x, y, z]


def _transform_parts(T_base_ee, tol: float = 1e-5):
    """Validated position and orientation of a 4x4 transform, as plain floats.

    The one check of a measured transform: shape, finiteness (one pass over the 16 values),
    bottom row and rotation block (see :func:`_rotation_to_wxyz`).

    :returns: ``([x, y, z], (w, qx, qy, qz))``.
    :raises ValueError: as :func:`pose_from_transform`.
    """
    T = np.asarray(T_base_ee, dtype=float)
    if T.shape != (4, 4):
        raise ValueError(f"T_base_ee must have shape (4, 4), got {T.shape}")
    r0, r1, r2, r3 = T.tolist()
    if not all(map(math.isfinite, r0 + r1 + r2 + r3)):
        raise ValueError(f"T_base_ee has non-finite entries: {[r0, r1, r2, r3]}")
    if max(abs(r3[0]), abs(r3[1]), abs(r3[2]), abs(r3[3] - 1.0)) > tol:
        raise ValueError(f"T_base_ee bottom row must be [0, 0, 0, 1], got {r3}")
    wxyz = _rotation_to_wxyz(r0[0], r0[1], r0[2], r1[0], r1[1], r1[2], r2[0], r2[1], r2[2], tol)
    return [r0[3], r1[3], r2[3]], wxyz


def pose_from_transform(T_base_ee: np.ndarray, tol: float = 1e-5) -> Pose:
    """Position and orientation of a 4x4 homogeneous transform.

    :param T_base_ee: 4x4 transform; bottom row must be ``[0, 0, 0, 1]`` and the upper-left
        3x3 block a rotation, both within ``tol``.
    :raises ValueError: wrong shape, non-finite entries, bad bottom row or rotation block.
    """
    position, wxyz = _transform_parts(T_base_ee, tol)
    return Pose(np.array(position), np.quaternion(*wxyz))


def pose_from_column_major(o_t_ee: Sequence[float], tol: float = 1e-5) -> Pose:
    """Pose from Franka's ``O_T_EE``: 16 floats of a 4x4 transform in column-major order.

    This is what ``franka_core_msgs/EndPointState.O_T_EE`` carries; the thesis reshapes it
    with ``reshape(4, 4, order='F')``.  Translation is elements 12, 13, 14.

    :returns: :class:`Pose` ``(position_m (3,), orientation_quat)`` in the base frame.
    :raises ValueError: not 16 values, non-finite values, or not a rigid transform.
    """
    flat = np.asarray(o_t_ee, dtype=float).reshape(-1)
    if flat.shape != (16,):
        raise ValueError(f"O_T_EE must have 16 values, got {flat.size}")
    return pose_from_transform(flat.reshape(4, 4, order="F"), tol=tol)


def transform_from_pose(position_m: Sequence[float], orientation_quat: np.quaternion) -> np.ndarray:
    """4x4 homogeneous transform ``T_base_ee`` from a position (m) and a quaternion."""
    p = finite_array("position_m", position_m, (3,))
    T = np.eye(4)
    T[:3, :3] = rotation_matrix_from_quaternion(orientation_quat)
    T[:3, 3] = p
    return T


def continuous_quaternion(quat: np.quaternion, reference_quat: np.quaternion) -> np.quaternion:
    """Return ``quat`` or ``-quat`` (same rotation), whichever is closer to the reference.

    Use it on successive samples (reference = previous output) so that a published or
    interpolated quaternion stream does not jump between the two hemispheres.
    """
    q = as_unit_quaternion(quat, "quat")
    r = as_unit_quaternion(reference_quat, "reference_quat")
    dot = q.w * r.w + q.x * r.x + q.y * r.y + q.z * r.z
    return -q if dot < 0.0 else q


def continuous_quaternion_sequence(quats: Iterable[np.quaternion]) -> list:
    """Sign-continuous copy of a sequence: each element on the previous one's hemisphere.

    The first element is kept as given (normalised).
    """
    out: list = []
    for i, q in enumerate(quats):
        if not out:
            out.append(as_unit_quaternion(q, f"quats[{i}]"))
        else:
            out.append(continuous_quaternion(q, out[-1]))
    return out


def is_finite_pose(position_m, orientation_quat) -> bool:
    """True if ``position_m`` is a finite 3-vector and ``orientation_quat`` a finite,
    non-zero ``numpy.quaternion``; never raises."""
    try:
        p = np.asarray(position_m, dtype=float)
    except (TypeError, ValueError):
        return False
    if p.shape != (3,) or not bool(np.all(np.isfinite(p))):
        return False
    try:
        as_unit_quaternion(orientation_quat)
    except ValueError:
        return False
    return True
