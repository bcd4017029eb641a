"""Unit tests for panda_sim.model.pose_math (hand-computed values + properties)."""
import math

import numpy as np
import pytest
import quaternion
from hypothesis import given, settings, strategies as st

from panda_sim.model.pose_math import (
    Pose,
    as_unit_quaternion,
    continuous_quaternion,
    continuous_quaternion_sequence,
    is_finite_pose,
    pose_from_column_major,
    pose_from_transform,
    quat_from_xyzw,
    quat_to_xyzw,
    quatdiff_in_euler,
    quaternion_from_rotation_matrix,
    rotation_matrix_from_quaternion,
    transform_from_pose,
)

S45 = math.sqrt(0.5)
PROPS = settings(max_examples=60, deadline=None)


def axis_angle(axis, angle):
    axis = np.asarray(axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    s = math.sin(angle / 2.0)
    return np.quaternion(math.cos(angle / 2.0), *(s * axis))


def thesis_quatdiff(quat_curr, quat_des):
    """Appendix A.1 of the thesis, verbatim (the reference implementation)."""
    curr_mat = quaternion.as_rotation_matrix(quat_curr)
    des_mat = quaternion.as_rotation_matrix(quat_des)
    rel_mat = des_mat.T.dot(curr_mat)
    rel_quat = quaternion.from_rotation_matrix(rel_mat)
    vec = quaternion.as_float_array(rel_quat)[1:]
    if rel_quat.w < 0.0:
        vec = -vec
    return -des_mat.dot(vec)


def _unit(v, fallback):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v) if np.linalg.norm(v) > 0.1 else np.asarray(fallback, dtype=float)


unit_vectors = st.tuples(*[st.floats(-1, 1)] * 3).map(lambda v: _unit(v, [0.0, 0.0, 1.0]))
quats = st.tuples(*[st.floats(-1, 1)] * 4).map(lambda v: np.quaternion(*_unit(v, [1.0, 0.0, 0.0, 0.0])))


def same_rotation(q1, q2, atol=1e-9):
    a, b = quaternion.as_float_array(q1), quaternion.as_float_array(q2)
    return np.allclose(a, b, atol=atol) or np.allclose(a, -b, atol=atol)


# --- quatdiff_in_euler ------------------------------------------------------------------


def test_quatdiff_goal_rotated_about_z():
    # current = identity, goal = 90 deg about z: error = sin(45 deg) * z
    e = quatdiff_in_euler(np.quaternion(1, 0, 0, 0), axis_angle([0, 0, 1], math.pi / 2))
    np.testing.assert_allclose(e, [0.0, 0.0, S45], atol=1e-12)


def test_quatdiff_current_rotated_about_x():
    # current = 90 deg about x, goal = identity: rotate back about -x
    e = quatdiff_in_euler(axis_angle([1, 0, 0], math.pi / 2), np.quaternion(1, 0, 0, 0))
    np.testing.assert_allclose(e, [-S45, 0.0, 0.0], atol=1e-12)


def test_quatdiff_is_in_base_frame():
    # current = Rz(90); goal = current followed by 60 deg about the EE x axis, which points
    # along base y: the base-frame error is sin(30 deg) * y = [0, 0.5, 0].
    q_c = axis_angle([0, 0, 1], math.pi / 2)
    q_d = q_c * axis_angle([1, 0, 0], math.pi / 3)
    np.testing.assert_allclose(quatdiff_in_euler(q_c, q_d), [0.0, 0.5, 0.0], atol=1e-12)


def test_quatdiff_zero_for_equal_and_opposite_sign_quaternions():
    q = axis_angle([1, 2, 3], 1.1)
    np.testing.assert_allclose(quatdiff_in_euler(q, q), 0.0, atol=1e-12)
    np.testing.assert_allclose(quatdiff_in_euler(q, -q), 0.0, atol=1e-12)


@PROPS
@given(quats, quats)
def test_quatdiff_matches_thesis_code(q_c, q_d):
    w = abs((q_d * q_c.conjugate()).w)
    if w < 1e-3:  # ~180 deg: both sides are free to pick either hemisphere
        return
    np.testing.assert_allclose(quatdiff_in_euler(q_c, q_d), thesis_quatdiff(q_c, q_d), atol=1e-9)


@PROPS
@given(quats, unit_vectors, st.floats(0.0, math.pi - 0.01))
def test_quatdiff_is_sin_half_angle_times_base_axis(q_c, axis, angle):
    u = np.asarray(axis) / np.linalg.norm(axis)
    q_d = axis_angle(u, angle) * q_c  # rotate the current pose by `angle` about base axis u
    np.testing.assert_allclose(quatdiff_in_euler(q_c, q_d), math.sin(angle / 2) * u, atol=1e-9)


@PROPS
@given(quats, quats, st.floats(0.1, 10.0))
def test_quatdiff_ignores_sign_and_scale(q_c, q_d, k):
    ref = quatdiff_in_euler(q_c, q_d)
    if abs((q_d * q_c.conjugate()).w) < 1e-6:
        return
    np.testing.assert_allclose(quatdiff_in_euler(-q_c * k, q_d), ref, atol=1e-9)
    np.testing.assert_allclose(quatdiff_in_euler(q_c, -q_d), ref, atol=1e-9)


@pytest.mark.parametrize(
    "bad",
    [np.quaternion(np.nan, 0, 0, 0), np.quaternion(1, np.inf, 0, 0), np.quaternion(0, 0, 0, 0), [1, 0, 0, 0]],
)
def test_quatdiff_rejects_bad_quaternions(bad):
    with pytest.raises(ValueError):
        quatdiff_in_euler(bad, np.quaternion(1, 0, 0, 0))
    with pytest.raises(ValueError):
        quatdiff_in_euler(np.quaternion(1, 0, 0, 0), bad)


# --- rotation matrices and transforms -----------------------------------------------------


def test_pose_from_column_major_hand_example():
    # R = Rz(90): columns (0,1,0), (-1,0,0), (0,0,1); p = (0.3, -0.1, 0.5)
    o_t_ee = [0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 0.3, -0.1, 0.5, 1]
    pose = pose_from_column_major(o_t_ee)
    assert isinstance(pose, Pose)
    np.testing.assert_allclose(pose.position_m, [0.3, -0.1, 0.5])
    assert same_rotation(pose.orientation_quat, np.quaternion(S45, 0, 0, S45))


def test_pose_from_column_major_refuses_row_major_input():
    T = np.eye(4)
    T[:3, 3] = [0.3, -0.1, 0.5]
    with pytest.raises(ValueError, match="bottom row"):
        pose_from_column_major(T.reshape(-1))  # row-major flattening: wrong
    np.testing.assert_allclose(pose_from_column_major(T.reshape(-1, order="F")).position_m, [0.3, -0.1, 0.5])


@pytest.mark.parametrize(
    "bad, match",
    [
        ([0.0] * 15, "16 values"),
        ([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, np.nan, 0, 0, 1], "non-finite"),
        ([2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1], "not a rotation"),  # scaled
        ([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1], "not a rotation"),  # reflection
    ],
)
def test_pose_from_column_major_rejects_bad_input(bad, match):
    with pytest.raises(ValueError, match=match):
        pose_from_column_major(bad)


@pytest.mark.parametrize("axis", [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [0, 1, -1]])
def test_rotation_matrix_to_quaternion_at_180_degrees(axis):
    # trace = -1: exercises the non-trace branches of Shepperd's method
    q = axis_angle(axis, math.pi)
    R = quaternion.as_rotation_matrix(q)  # library, independent of our code
    assert same_rotation(quaternion_from_rotation_matrix(R), q)


@PROPS
@given(quats)
def test_rotation_matrix_round_trip_against_library(q):
    R = quaternion.as_rotation_matrix(q)
    q2 = quaternion_from_rotation_matrix(R)
    assert q2.w >= 0.0
    assert same_rotation(q2, q)
    np.testing.assert_allclose(rotation_matrix_from_quaternion(q), R, atol=1e-12)


@PROPS
@given(quats, st.tuples(*[st.floats(-2, 2)] * 3))
def test_transform_round_trip(q, p):
    T = transform_from_pose(p, q)
    pose = pose_from_transform(T)
    np.testing.assert_allclose(pose.position_m, p, atol=1e-12)
    assert same_rotation(pose.orientation_quat, q)
    pose2 = pose_from_column_major(T.reshape(-1, order="F"))
    np.testing.assert_allclose(pose2.position_m, p, atol=1e-12)


# --- ROS order, continuity, finiteness -----------------------------------------------------


def test_xyzw_conversion():
    q = quat_from_xyzw([0.0, 0.0, S45, S45])  # 90 deg about z in ROS order
    assert (q.w, q.x, q.y, q.z) == pytest.approx((S45, 0.0, 0.0, S45))
    np.testing.assert_allclose(quat_to_xyzw(np.quaternion(0.5, 0.5, 0.5, 0.5)), [0.5, 0.5, 0.5, 0.5])
    np.testing.assert_allclose(quat_to_xyzw(np.quaternion(S45, S45, 0, 0)), [S45, 0, 0, S45])
    with pytest.raises(ValueError):
        quat_from_xyzw([0, 0, 1])
    with pytest.raises(ValueError):
        quat_from_xyzw([0, 0, 0, 0])


def test_as_unit_quaternion_normalises_and_refuses_plain_arrays():
    q = as_unit_quaternion(np.quaternion(2, 0, 0, 0))
    assert (q.w, q.x, q.y, q.z) == (1.0, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="quat_from_xyzw"):
        as_unit_quaternion(np.array([1.0, 0, 0, 0]))


def test_continuous_quaternion_picks_the_near_hemisphere():
    ref = np.quaternion(S45, 0, 0, S45)
    q = np.quaternion(-0.6, 0, 0, -0.8)  # near -ref
    out = continuous_quaternion(q, ref)
    assert (out.w, out.z) == pytest.approx((0.6, 0.8))
    same = continuous_quaternion(np.quaternion(0.6, 0, 0, 0.8), ref)
    assert (same.w, same.z) == pytest.approx((0.6, 0.8))


@PROPS
@given(quats, st.lists(st.booleans(), min_size=2, max_size=20))
def test_continuous_sequence_has_no_hemisphere_jumps(q, flips):
    # a slowly varying rotation with random sign flips
    seq = []
    step = axis_angle([0.3, -0.2, 0.9], 0.2)
    for flip in flips:
        q = step * q
        seq.append(-q if flip else q)
    out = continuous_quaternion_sequence(seq)
    for a, b, orig in zip(out[:-1], out[1:], seq[1:]):
        dot = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z
        assert dot > 0.0
        assert same_rotation(b, orig)


@pytest.mark.parametrize(
    "position, quat, expected",
    [
        ([0.3, 0.0, 0.5], np.quaternion(1, 0, 0, 0), True),
        ([0.3, np.nan, 0.5], np.quaternion(1, 0, 0, 0), False),
        ([0.3, 0.0, np.inf], np.quaternion(1, 0, 0, 0), False),
        ([0.3, 0.0, 0.5], np.quaternion(np.nan, 0, 0, 0), False),
        ([0.3, 0.0, 0.5], np.quaternion(0, 0, 0, 0), False),
        ([0.3, 0.0], np.quaternion(1, 0, 0, 0), False),
        ([0.3, 0.0, 0.5], [1, 0, 0, 0], False),
        (None, np.quaternion(1, 0, 0, 0), False),
        ("abc", np.quaternion(1, 0, 0, 0), False),
    ],
)
def test_is_finite_pose(position, quat, expected):
    assert is_finite_pose(position, quat) is expected
