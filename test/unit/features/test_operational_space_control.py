"""The tuned profile's law (operational-space control with inertia shaping) without ROS.

The plant is a linear 7-joint arm, ``M ddq = tau + J^T f`` with a constant Jacobian and mass
matrix (so ``Jdot = 0`` and ``c = 0``): the shaped loop must then behave exactly as a unit mass
per axis, whatever ``M``, which is what the expected figures below are computed from.
"""
import math

import numpy as np
import pytest
import quaternion  # noqa: F401

from panda_sim.features.operational_space_control import (OperationalSpaceController, OscGains,
                                                          ReferenceLimits, ReferenceShaper,
                                                          orientation_error_rad)
from panda_sim.model.operational_space import (INERTIA_REGULARISATION, cartesian_inertia,
                                               dynamically_consistent_null_space)
from panda_sim.features.task_space_control import TaskSpaceController, TaskSpaceGains

DT = 1e-3
P0 = np.array([0.307, 0.0, 0.59])
Q_DOWN = np.quaternion(0.0, 1.0, 0.0, 0.0)   # the Panda's hand pointing down


def random_arm(seed=1):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(7, 7))
    M = A @ A.T / 7.0 + 0.3 * np.eye(7)
    U, _ = np.linalg.qr(rng.normal(size=(6, 6)))
    V, _ = np.linalg.qr(rng.normal(size=(7, 7)))
    J = U @ np.diag(rng.uniform(0.3, 0.8, 6)) @ V[:6]     # well conditioned, like the Panda's
    return J, M


class LinearArm:
    """``x = P0 + Jv (q - q0)``, orientation held at Q_DOWN (rotation rows see only small
    angles), stepped with semi-implicit Euler at 1 kHz."""

    def __init__(self, J, M):
        self.J, self.M = J, M
        self.q = np.zeros(7)
        self.dq = np.zeros(7)
        self.t = 0.0

    def T(self):
        T = np.eye(4)
        T[:3, :3] = quaternion.as_rotation_matrix(
            quaternion.from_rotation_vector(self.J[3:] @ self.q) * Q_DOWN)
        T[:3, 3] = P0 + self.J[:3] @ self.q
        return T

    def twist(self):
        return self.J @ self.dq

    def step(self, tau, force_n=np.zeros(3)):
        ddq = np.linalg.solve(self.M, tau + self.J[:3].T @ force_n)
        self.dq = self.dq + ddq * DT
        self.q = self.q + self.dq * DT
        self.t += DT


def test_cartesian_inertia_is_the_inverse_and_capped_near_singularities():
    J, M = random_arm()
    Lambda, Minv_Jt = cartesian_inertia(J, M, regularisation=0.0)
    exact = np.linalg.inv(J @ np.linalg.solve(M, J.T))
    np.testing.assert_allclose(Lambda, exact, rtol=1e-9, atol=1e-9)
    # the default regularisation changes Lambda by about eps Lambda^2: little away from
    # singularities
    L_reg, _ = cartesian_inertia(J, M)
    bound = INERTIA_REGULARISATION * np.linalg.eigvalsh(exact).max() * 1.01
    assert 0.0 < np.linalg.norm(L_reg - exact, 2) / np.linalg.norm(exact, 2) <= bound
    np.testing.assert_allclose(Minv_Jt, np.linalg.solve(M, J.T), atol=1e-12)
    J_singular = J.copy()
    J_singular[2] = 0.0                       # no z motion at all: infinite Cartesian mass
    L_s, _ = cartesian_inertia(J_singular, M)
    assert np.all(np.isfinite(L_s))
    assert np.linalg.eigvalsh(L_s).max() <= 1.0 / INERTIA_REGULARISATION * (1 + 1e-9)
    with pytest.raises(ValueError, match="positive definite"):
        cartesian_inertia(J, -M)
    with pytest.raises(ValueError, match="mass matrix must be finite"):
        cartesian_inertia(J, np.full((7, 7), np.nan))


def test_dynamically_consistent_null_space_causes_no_task_acceleration():
    J, M = random_arm(4)
    Lambda, Minv_Jt = cartesian_inertia(J, M, regularisation=0.0)
    Nt = dynamically_consistent_null_space(J, Lambda, Minv_Jt)
    tau0 = np.random.default_rng(0).normal(size=7)
    assert np.linalg.norm(J @ np.linalg.solve(M, Nt @ tau0)) < 1e-9 * np.linalg.norm(tau0)
    assert np.linalg.norm(Nt @ tau0) > 0.1 * np.linalg.norm(tau0)   # not the zero matrix


def test_gains_validation_and_critical_damping():
    g = OscGains.critically_damped(40.0)
    assert (g.kp_pos_per_s2, g.kd_pos_per_s) == (1600.0, 80.0)
    assert g.damping_ratios() == (1.0, 1.0)
    assert OscGains().damping_ratios() == (1.0, 1.0)
    for bad in (dict(kp_pos_per_s2=-1.0), dict(kd_ori_per_s=math.nan), dict(kd_pos_per_s="x"),
                dict(kp_ori_per_s2=True)):
        with pytest.raises(ValueError):
            OscGains(**bad).validated()
    with pytest.raises(ValueError, match="max_speed_mps"):
        ReferenceLimits(max_speed_mps=0.0).validated()


def test_orientation_error_is_the_small_angle_rotation_vector():
    q = Q_DOWN
    goal = quaternion.from_rotation_vector([0.0, 0.0, 0.02]) * q
    e = orientation_error_rad((q.w, q.x, q.y, q.z), (goal.w, goal.x, goal.y, goal.z))
    np.testing.assert_allclose(e, [0.0, 0.0, 0.02], atol=1e-6)


def _track(ctrl, arm, seconds, goal_fn=None, force_fn=lambda t: np.zeros(3), log=None):
    for _ in range(int(round(seconds / DT))):
        t = arm.t
        ff = {}
        if goal_fn is not None:
            p, v, a = goal_fn(t)
            ctrl.set_goal(p, Q_DOWN)
            ff = dict(velocity_ff_3=v, acceleration_ff_3=a)
        tau = ctrl.torques(arm.T(), arm.twist(), arm.J, arm.M, np.zeros(7), time_s=t, **ff)
        if log is not None:
            log.append((t, arm.T()[:3, 3].copy(), ctrl.last_reference[0].copy()))
        arm.step(tau, force_fn(t))


def circle(t, r=0.05, w=2 * math.pi / 2.0):
    """A 2 s circle in the y-z plane with its exact velocity and acceleration."""
    c, s = math.cos(w * t), math.sin(w * t)
    return (P0 + r * np.array([0.0, s, 1.0 - c]), r * w * np.array([0.0, c, s]),
            r * w * w * np.array([0.0, -s, c]))


@pytest.mark.parametrize("seed", [1, 2])
def test_feed_forward_tracks_a_fast_circle_exactly_where_the_thesis_pd_lags(seed):
    J, M = random_arm(seed)
    arm, log = LinearArm(J, M), []
    osc = OperationalSpaceController(OscGains(), max_reach_m=None)
    osc.set_goal(P0, Q_DOWN)
    _track(osc, arm, 2.0, circle, log=log)
    err = max(np.linalg.norm(x - circle(t)[0]) for t, x, _ in log[100:])
    # the same circle with the thesis's PD on the same arm (no feed-forward, no shaping)
    arm_pd, err_pd = LinearArm(J, M), []
    pd = TaskSpaceController(TaskSpaceGains(), max_reach_m=None)
    for _ in range(2000):
        p, _, _ = circle(arm_pd.t)
        pd.set_goal(p, Q_DOWN)
        x = arm_pd.T()[:3, 3]
        err_pd.append(np.linalg.norm(x - p))
        arm_pd.step(pd.torques(arm_pd.T(), arm_pd.twist(), J))
    assert err < 0.5e-3, err                    # exact model: only the 1 ms step's error
    assert max(err_pd) > 50 * err


def test_a_steady_push_deflects_by_lambda_kp_inverse():
    J, M = random_arm(3)
    arm = LinearArm(J, M)
    osc = OperationalSpaceController(OscGains(), max_reach_m=None)
    f = np.array([0.0, 0.0, -5.0])
    _track(osc, arm, 1.5, force_fn=lambda t: f)
    Lambda, _ = cartesian_inertia(J, M)
    wrench = np.concatenate([f, np.zeros(3)])
    expected = np.linalg.solve(Lambda * 1600.0, wrench)[:3]
    deflection = arm.T()[:3, 3] - P0
    np.testing.assert_allclose(deflection, expected, atol=0.02 * np.linalg.norm(expected))


def test_a_step_goal_is_shaped_no_overshoot_bounded_speed_and_acceleration():
    limits = ReferenceLimits(max_speed_mps=0.25, max_acceleration_mps2=1.0,
                             max_angular_speed_radps=0.5)
    s = ReferenceShaper(limits)
    s.reset(P0, Q_DOWN)
    goal = P0 + [0.2, -0.1, 0.05]
    goal_q = quaternion.from_rotation_vector([0.0, 0.0, 0.3]) * Q_DOWN
    speeds, accels, dist, angles = [], [], [], []
    for k in range(3000):
        p, q, tw, acc = s.step(DT, goal, goal_q)
        speeds.append(np.linalg.norm(tw[:3]))
        accels.append(np.linalg.norm(acc[:3]))
        dist.append(np.linalg.norm(goal - p))
        angles.append(np.linalg.norm(orientation_error_rad((q.w, q.x, q.y, q.z),
                                                           (goal_q.w, goal_q.x, goal_q.y,
                                                            goal_q.z))))
    assert max(speeds) <= 0.25 + 1e-9 and max(speeds) > 0.24
    assert max(accels) <= 1.0 + 1e-6 and max(accels) > 0.9
    np.testing.assert_array_equal(s.position_m, goal)       # arrived and at rest
    assert not s.velocity_mps.any()
    assert angles[-1] == 0.0
    # turns at 0.5 rad/s: 0.3 rad take 0.6 s
    assert angles[int(0.3 / DT)] == pytest.approx(0.15, abs=5e-3)
    # never past the goal along the way (monotone distance, up to a_max dt^2)
    assert all(b <= a + 1e-6 for a, b in zip(dist, dist[1:]))


def test_step_goal_on_the_arm_arrives_without_overshoot_and_bad_state_changes_nothing():
    J, M = random_arm(5)
    arm, log = LinearArm(J, M), []
    osc = OperationalSpaceController(OscGains(), max_reach_m=None)
    osc.set_goal(P0 + [0.0, 0.05, 0.0], Q_DOWN)
    _track(osc, arm, 1.5, log=log)
    y = np.array([x[1] for _, x, _ in log])
    assert y[-1] == pytest.approx(0.05, abs=1e-4)
    assert y.max() < 0.05 + 0.5e-3
    assert max(np.linalg.norm(x - r) for _, x, r in log) < 3e-3   # the arm stays on its reference
    goal = osc.goal_position_m
    with pytest.raises(ValueError):
        osc.torques(arm.T(), arm.twist(), J, np.full((7, 7), np.nan), np.zeros(7), time_s=arm.t)
    with pytest.raises(ValueError):
        osc.torques(arm.T(), [np.nan] * 6, J, M, np.zeros(7), time_s=arm.t)
    with pytest.raises(ValueError, match="needs"):
        osc.torques(arm.T(), arm.twist(), J)
    np.testing.assert_array_equal(osc.goal_position_m, goal)
