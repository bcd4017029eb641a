"""Unit tests for panda_sim.features.task_space_control (hand-computed values + properties)."""
import dataclasses
import math

import numpy as np
import pytest
import quaternion  # noqa: F401  (registers np.quaternion)
from hypothesis import given, settings, strategies as st

from panda_sim.model.kinematics import T_base_ee
from panda_sim.model.panda_model import PANDA_LIMITS
from panda_sim.model.pose_math import pose_from_transform
from panda_sim.features.task_space_control import (
    DEFAULT_MAX_REACH_M,
    PANDA_SHOULDER_M,
    TaskSpaceController,
    TaskSpaceGains,
    damping_ratios,
    joint_torques,
    pd_wrench,
    pose_error,
)
from panda_sim.features.workspace import WallParams, WorkspaceGuard
from panda_sim.features.workspace_regions import CylinderRegion, SphereRegion

S45 = math.sqrt(0.5)
IDENTITY_Q = np.quaternion(1, 0, 0, 0)
PROPS = settings(max_examples=60, deadline=None)


def axis_angle(axis, angle):
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    return np.quaternion(math.cos(angle / 2), *(math.sin(angle / 2) * axis))


def transform(position, R=np.eye(3)):
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = position
    return T


# J whose first six columns are the identity: tau_i = F_i, tau_7 = 0
J_EYE = np.hstack([np.eye(6), np.zeros((6, 1))])



# --- gains ----------------------------------------------------------------------------------


def test_default_gains_are_the_thesis_values():
    g = TaskSpaceGains()
    assert (g.p_pos, g.p_ori, g.d_pos, g.d_ori) == (50.0, 25.0, 10.0, 1.0)
    assert g.validated() == g


@pytest.mark.parametrize("field", ["p_pos", "p_ori", "d_pos", "d_ori"])
@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -1.0, "ten", None])
def test_invalid_gain_raises_with_field_name(field, bad):
    gains = TaskSpaceGains(**{field: bad})
    with pytest.raises(ValueError, match=field):
        gains.validated()


def test_gains_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        TaskSpaceGains().p_pos = 1.0


def test_gains_are_validated_once():
    g = TaskSpaceGains(p_pos=60, d_pos=np.float64(12.0))
    checked = g.validated()
    assert checked is g.validated() and checked.validated() is checked  # cached
    assert type(checked.p_pos) is float and checked == TaskSpaceGains(60.0, 25.0, 12.0, 1.0)
    assert "_validated" not in repr(checked)  # not a field: equality and repr unchanged


# --- pose error, wrench, torques ------------------------------------------------------------


def test_pose_error_hand_example():
    e = pose_error([0.3, 0.0, 0.5], IDENTITY_Q, [0.4, -0.1, 0.5], axis_angle([0, 0, 1], math.pi / 2))
    np.testing.assert_allclose(e, [0.1, -0.1, 0.0, 0.0, 0.0, S45], atol=1e-12)


@pytest.mark.parametrize(
    "args",
    [
        ([np.nan, 0, 0], IDENTITY_Q, [0, 0, 0], IDENTITY_Q),
        ([0, 0, 0], IDENTITY_Q, [0, np.inf, 0], IDENTITY_Q),
        ([0, 0], IDENTITY_Q, [0, 0, 0], IDENTITY_Q),
        ([0, 0, 0], IDENTITY_Q, [0, 0, 0], np.quaternion(np.nan, 0, 0, 0)),
    ],
)
def test_pose_error_rejects_bad_input(args):
    with pytest.raises(ValueError):
        pose_error(*args)


def test_pd_wrench_hand_example():
    # F = [50*0.1 - 10*0.2, 50*(-0.1), 0, 0, 0, 25*0.5 - 1*1]
    F = pd_wrench([0.1, -0.1, 0, 0, 0, 0.5], [0.2, 0, 0, 0, 0, 1.0], TaskSpaceGains())
    np.testing.assert_allclose(F, [3.0, -5.0, 0.0, 0.0, 0.0, 11.5])


def test_pd_wrench_with_custom_gains():
    g = TaskSpaceGains(p_pos=100.0, p_ori=4.0, d_pos=0.0, d_ori=2.0)
    F = pd_wrench([0.01, 0.02, 0.03, 0.1, 0.2, 0.3], [1, 1, 1, 1, 1, 1], g)
    np.testing.assert_allclose(F, [1.0, 2.0, 3.0, 0.4 - 2, 0.8 - 2, 1.2 - 2])


def test_pd_wrench_rejects_bad_input():
    with pytest.raises(ValueError, match="twist_6"):
        pd_wrench(np.zeros(6), [0, 0, 0, 0, 0, np.nan], TaskSpaceGains())
    with pytest.raises(ValueError, match="error_6"):
        pd_wrench(np.zeros(5), np.zeros(6), TaskSpaceGains())
    with pytest.raises(ValueError, match="d_pos"):
        pd_wrench(np.zeros(6), np.zeros(6), TaskSpaceGains(d_pos=-1))


def test_joint_torques_small_hand_made_jacobian():
    J = np.zeros((6, 7))
    J[0, 0], J[5, 0] = 1.0, 3.0  # joint 1 moves the EE along x and turns it about z
    J[1, 1] = 2.0
    J[2, 6] = -0.5
    F = [1.0, 2.0, 4.0, 0.0, 0.0, 10.0]
    # tau1 = 1*1 + 3*10, tau2 = 2*2, tau7 = -0.5*4
    np.testing.assert_allclose(joint_torques(J, F), [31.0, 4.0, 0, 0, 0, 0, -2.0])


def test_joint_torques_rejects_bad_shapes_and_nan():
    with pytest.raises(ValueError, match=r"\(6, 7\)"):
        joint_torques(np.zeros((7, 6)), np.zeros(6))
    with pytest.raises(ValueError, match="non-finite"):
        joint_torques(np.full((6, 7), np.nan), np.zeros(6))
    with pytest.raises(ValueError, match="wrench_6"):
        joint_torques(np.zeros((6, 7)), [0, 0, 0, np.inf, 0, 0])


@PROPS
@given(st.integers(0, 2**32 - 1), st.floats(1e-3, 1e3))
def test_joint_torques_do_the_same_virtual_work(seed, scale):
    # tau . dq == F . (J dq): J^T maps wrenches to torques with equal power
    rng = np.random.default_rng(seed)
    J, F, dq = rng.normal(size=(6, 7)), scale * rng.normal(size=6), rng.normal(size=7)
    tau = joint_torques(J, F)
    assert tau.shape == (7,)
    assert float(tau @ dq) == pytest.approx(float(F @ (J @ dq)), rel=1e-9, abs=1e-9)


@PROPS
@given(st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: np.linalg.norm(v) > 0.1), st.floats(1e-4, 1e-2))
def test_small_rotation_gives_half_angle_stiffness(axis, angle):
    u = np.asarray(axis) / np.linalg.norm(axis)
    e = pose_error([0, 0, 0], IDENTITY_Q, [0, 0, 0], axis_angle(u, angle))
    F = pd_wrench(e, np.zeros(6), TaskSpaceGains())
    np.testing.assert_allclose(F[3:], 25.0 * math.sin(angle / 2) * u, rtol=1e-9, atol=1e-14)
    np.testing.assert_allclose(F[3:], 12.5 * angle * u, rtol=1e-4, atol=1e-9)


# --- damping ratios ---------------------------------------------------------------------------


def test_damping_ratios_hand_example():
    L = np.diag([2.0, 2.0, 2.0, 0.02, 0.02, 0.02])
    # translation: 10 / (2 sqrt(50 * 2)) = 0.5 ; rotation: 1 / (2 sqrt(12.5 * 0.02)) = 1.0
    np.testing.assert_allclose(damping_ratios(TaskSpaceGains(), L), [0.5] * 3 + [1.0] * 3)


def test_damping_ratios_edge_gains():
    L = np.eye(6)
    z = damping_ratios(TaskSpaceGains(p_pos=0.0, d_ori=0.0), L)
    assert np.all(np.isinf(z[:3])) and np.all(z[3:] == 0.0)


@pytest.mark.parametrize(
    "L",
    [np.zeros((6, 6)), np.diag([1, 1, 1, 1, 1, -1.0]), np.full((6, 6), np.nan), np.eye(5)],
)
def test_damping_ratios_rejects_bad_inertia(L):
    with pytest.raises(ValueError, match="cartesian_inertia"):
        damping_ratios(TaskSpaceGains(), L)


# --- controller ------------------------------------------------------------------------------


def test_controller_position_error_gives_hand_computed_torques():
    ctrl = TaskSpaceController()
    ctrl.set_goal([0.4, 0.0, 0.5], IDENTITY_Q)
    tau = ctrl.torques(transform([0.3, 0.0, 0.5]), np.zeros(6), J_EYE)
    np.testing.assert_allclose(tau, [5.0, 0, 0, 0, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(ctrl.last_wrench_6, [5.0, 0, 0, 0, 0, 0], atol=1e-12)


def test_controller_orientation_error_and_damping():
    ctrl = TaskSpaceController()
    ctrl.set_goal([0.3, 0.0, 0.5], axis_angle([0, 0, 1], math.pi / 2))
    twist = [0.1, 0.0, 0.0, 0.0, 0.0, 2.0]
    tau = ctrl.torques(transform([0.3, 0.0, 0.5]), twist, J_EYE)
    # fx = -10 * 0.1 ; tz = 25 sin(45 deg) - 1 * 2
    np.testing.assert_allclose(tau, [-1.0, 0, 0, 0, 0, 25 * S45 - 2.0, 0], atol=1e-12)


def test_controller_without_goal_holds_the_measured_pose():
    ctrl = TaskSpaceController()
    assert not ctrl.has_goal
    T = transform([0.3, 0.1, 0.5], np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]]))
    np.testing.assert_allclose(ctrl.torques(T, np.zeros(6), J_EYE), 0.0, atol=1e-12)
    assert ctrl.has_goal
    np.testing.assert_allclose(ctrl.goal_position_m, [0.3, 0.1, 0.5])
    # the goal stays there when the arm moves away
    tau = ctrl.torques(transform([0.3, 0.1, 0.6], T[:3, :3]), np.zeros(6), J_EYE)
    np.testing.assert_allclose(tau[:3], [0.0, 0.0, -5.0], atol=1e-12)


@pytest.mark.parametrize(
    "position, quat",
    [
        ([np.nan, 0.0, 0.5], IDENTITY_Q),
        ([0.3, np.inf, 0.5], IDENTITY_Q),
        ([0.3, 0.0], IDENTITY_Q),
        ([0.3, 0.0, 0.5], np.quaternion(np.nan, 0, 0, 0)),
        ([0.3, 0.0, 0.5], np.quaternion(0, 0, 0, 0)),
    ],
)
def test_set_goal_refuses_bad_goal_and_keeps_the_old_one(position, quat):
    ctrl = TaskSpaceController()
    ctrl.set_goal([0.4, 0.0, 0.5], IDENTITY_Q)
    with pytest.raises(ValueError, match="goal refused"):
        ctrl.set_goal(position, quat)
    np.testing.assert_allclose(ctrl.goal_position_m, [0.4, 0.0, 0.5])
    tau = ctrl.torques(transform([0.3, 0.0, 0.5]), np.zeros(6), J_EYE)
    np.testing.assert_allclose(tau[:3], [5.0, 0.0, 0.0], atol=1e-12)


def test_controller_rejects_bad_gains_and_keeps_old():
    with pytest.raises(ValueError, match="p_pos"):
        TaskSpaceController(TaskSpaceGains(p_pos=float("nan")))
    ctrl = TaskSpaceController()
    with pytest.raises(ValueError, match="d_ori"):
        ctrl.set_gains(TaskSpaceGains(d_ori=-0.1))
    assert ctrl.gains == TaskSpaceGains()


@pytest.mark.parametrize(
    "T, twist, J",
    [
        (transform([np.nan, 0, 0]), np.zeros(6), J_EYE),
        (transform([0.3, 0, 0.5]), [0, 0, 0, np.nan, 0, 0], J_EYE),
        (transform([0.3, 0, 0.5]), np.zeros(6), np.full((6, 7), np.inf)),
        (transform([0.3, 0, 0.5]), np.zeros(6), np.zeros((7, 6))),
        (np.eye(3), np.zeros(6), J_EYE),
    ],
)
def test_torques_rejects_bad_measurements_without_side_effects(T, twist, J):
    ctrl = TaskSpaceController()
    with pytest.raises(ValueError):
        ctrl.torques(T, twist, J)
    assert not ctrl.has_goal and ctrl.last_wrench_6 is None


def test_controller_with_workspace_clamps_goal_onto_sphere():
    guard = WorkspaceGuard(SphereRegion([0.3, 0.0, 0.5], 0.5), mode="goal_only")
    ctrl = TaskSpaceController(workspace=guard)
    used = ctrl.set_goal([1.3, 0.0, 0.5], IDENTITY_Q)  # 1 m out along +x
    np.testing.assert_allclose(used, [0.8, 0.0, 0.5])
    tau = ctrl.torques(transform([0.3, 0.0, 0.5]), np.zeros(6), J_EYE)
    np.testing.assert_allclose(tau[:3], [25.0, 0.0, 0.0], atol=1e-12)


def test_controller_with_enforcing_workspace_applies_the_wall():
    guard = WorkspaceGuard(SphereRegion([0.3, 0.0, 0.5], 0.5), wall=WallParams(stiffness_npm=3000.0))
    assert guard.mode == "enforce"  # the default
    ctrl = TaskSpaceController(workspace=guard)
    ctrl.set_goal([0.8, 0.0, 0.5], IDENTITY_Q)
    # pushed 1 cm beyond the surface, at rest: the PD pulls back 0.5 N, the wall 3000 N/m * 0.01 m
    tau = ctrl.torques(transform([0.81, 0.0, 0.5]), np.zeros(6), J_EYE)
    np.testing.assert_allclose(tau[:3], [-0.5 - 30.0, 0.0, 0.0], atol=1e-9)


def test_set_workspace_reclamps_the_current_goal():
    ctrl = TaskSpaceController()
    ctrl.set_goal([0.95, 0.0, 0.5], IDENTITY_Q)  # 0.965 m from the shoulder: reachable
    ctrl.set_workspace(WorkspaceGuard(SphereRegion([0.3, 0.0, 0.5], 0.5)))
    np.testing.assert_allclose(ctrl.goal_position_m, [0.8, 0.0, 0.5])


def test_set_gains_refuses_a_non_gains_object():
    ctrl = TaskSpaceController()
    with pytest.raises(ValueError, match="TaskSpaceGains"):
        ctrl.set_gains({"p_pos": 50.0})
    assert ctrl.gains == TaskSpaceGains()


# --- reach ------------------------------------------------------------------------------------


def test_a_goal_beyond_the_reach_is_refused_and_the_old_one_kept():
    ctrl = TaskSpaceController()
    ctrl.set_goal([0.4, 0.0, 0.5], IDENTITY_Q)
    with pytest.raises(ValueError, match=r"goal refused, previous goal kept: .*beyond the reach"):
        ctrl.set_goal([50.0, 0.0, 0.0], IDENTITY_Q)  # would pull with 50 N/m * 50 m = 2500 N
    np.testing.assert_allclose(ctrl.goal_position_m, [0.4, 0.0, 0.5])
    tau = ctrl.torques(transform([0.3, 0.0, 0.5]), np.zeros(6), J_EYE)
    np.testing.assert_allclose(tau[:3], [5.0, 0.0, 0.0], atol=1e-12)


def test_reach_bound_is_the_panda_reach_plus_margin_from_the_shoulder():
    assert PANDA_SHOULDER_M == (0.0, 0.0, 0.333)
    assert DEFAULT_MAX_REACH_M == pytest.approx(0.855 + 0.15)
    ctrl = TaskSpaceController()
    shoulder = np.array(PANDA_SHOULDER_M)
    direction = np.array([0.6, -0.48, 0.64])  # unit
    ctrl.set_goal(shoulder + 1.004 * direction, IDENTITY_Q)  # just inside
    with pytest.raises(ValueError, match="1.006 m from the shoulder"):
        ctrl.set_goal(shoulder + 1.006 * direction, IDENTITY_Q)
    # parameters: a tighter bound, another shoulder, or none
    with pytest.raises(ValueError, match="beyond the reach bound 0.5 m"):
        TaskSpaceController(max_reach_m=0.5).set_goal([0.3, 0.0, 0.9], IDENTITY_Q)
    TaskSpaceController(shoulder_m=(10.0, 0.0, 0.0)).set_goal([10.5, 0, 0], IDENTITY_Q)
    TaskSpaceController(max_reach_m=None).set_goal([50.0, 0.0, 0.0], IDENTITY_Q)
    for bad in (0.0, -1.0, math.nan, "far"):
        with pytest.raises(ValueError):
            TaskSpaceController(max_reach_m=bad)


def test_every_pose_the_arm_reaches_is_an_accepted_goal():
    # the flange (panda_hand) and the hand TCP over random joint positions stay inside
    rng = np.random.default_rng(7)
    ctrl = TaskSpaceController()
    for q in rng.uniform(PANDA_LIMITS.q_min_rad, PANDA_LIMITS.q_max_rad, size=(300, 7)):
        for tcp in (False, True):
            ctrl.set_goal(T_base_ee(q, tcp)[:3, 3], IDENTITY_Q)


def test_the_reach_applies_to_the_clamped_goal():
    guard = WorkspaceGuard(SphereRegion([0.3, 0.0, 0.5], 0.5), mode="goal_only")
    ctrl = TaskSpaceController(workspace=guard)
    np.testing.assert_allclose(ctrl.set_goal([50.0, 0.0, 0.5], IDENTITY_Q), [0.8, 0.0, 0.5])
    # a region reaching past the arm does not make an unreachable goal acceptable
    wide = WorkspaceGuard(SphereRegion([0.3, 0.0, 0.5], 2.0), mode="goal_only")
    ctrl = TaskSpaceController(workspace=wide)
    with pytest.raises(ValueError, match="beyond the reach"):
        ctrl.set_goal([2.0, 0.0, 0.5], IDENTITY_Q)
    assert not ctrl.has_goal


@pytest.mark.parametrize("region", [SphereRegion([0.3, 0.0, 0.5], 0.5),
                                    CylinderRegion([0.3, 0.0, 0.5], 0.3, 0.6)])
@pytest.mark.parametrize("huge", [1e7, 1e200, -1e308])
def test_a_non_physical_goal_is_refused_not_clamped_to_the_centre(region, huge):
    ctrl = TaskSpaceController(workspace=WorkspaceGuard(region))
    ctrl.set_goal([0.4, 0.0, 0.5], IDENTITY_Q)
    with pytest.raises(ValueError, match="goal refused.*not a physical position"):
        ctrl.set_goal([huge, 0.0, 0.5], IDENTITY_Q)
    np.testing.assert_allclose(ctrl.goal_position_m, [0.4, 0.0, 0.5])


def test_set_workspace_refusing_the_refiltered_goal_keeps_the_old_state():
    ctrl = TaskSpaceController()
    ctrl.set_goal([0.4, 0.0, 0.5], IDENTITY_Q)
    far = WorkspaceGuard(SphereRegion([5.0, 0.0, 0.5], 0.5))  # entirely out of reach
    with pytest.raises(ValueError, match="beyond the reach"):
        ctrl.set_workspace(far)
    assert ctrl.workspace is None
    np.testing.assert_allclose(ctrl.goal_position_m, [0.4, 0.0, 0.5])


# --- the controller's unchecked fast path equals the public functions ------------------------



@PROPS
@given(st.integers(0, 2**32 - 1))
def test_torques_equal_the_public_law_step_by_step(seed):
    rng = np.random.default_rng(seed)
    q = rng.uniform(PANDA_LIMITS.q_min_rad, PANDA_LIMITS.q_max_rad)
    T = T_base_ee(q)
    goal_q = np.quaternion(*rng.normal(size=4)).normalized()
    goal_p = T[:3, 3] + rng.uniform(-0.2, 0.2, size=3)
    twist, J = rng.normal(size=6), rng.normal(size=(6, 7))
    gains = TaskSpaceGains(*rng.uniform(0.0, 100.0, size=4))
    ctrl = TaskSpaceController(gains, max_reach_m=None)  # goals up to 0.35 m off the arm
    ctrl.set_goal(goal_p, goal_q)
    tau = ctrl.torques(T, twist, J)
    pose = pose_from_transform(T)
    error = pose_error(pose.position_m, pose.orientation_quat, goal_p, goal_q)
    wrench = pd_wrench(error, twist, gains)
    np.testing.assert_allclose(ctrl.last_error_6, error, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ctrl.last_wrench_6, wrench, rtol=1e-12, atol=1e-10)
    np.testing.assert_allclose(tau, joint_torques(J, wrench), rtol=1e-12, atol=1e-9)
