"""The external-force estimator against forces applied in PyBullet to the simulated Panda.

The simulated robot (SimulatedRobot on a PyBulletArm) holds the neutral pose or follows a
slow joint motion; a known force is applied every step with applyExternalForce; the estimator
sees only q, dq and the applied joint torques (status.tau_applied_nm), like a real Panda.
Everything is deterministic, so the tolerances do not depend on the machine's load.
"""
from dataclasses import dataclass

import numpy as np
import pybullet
import pytest

from panda_sim.model import kinematics
from panda_sim.model.force_sign import ENVIRONMENT_ON_ROBOT, ROBOT_ON_ENVIRONMENT
from panda_sim.sim.external_force_estimator import (EstimatorParams, ExternalForceEstimator,
                                                    TorqueSensorNoise, rotate_wrench,
                                                    wrench_from_joint_torques)
from panda_sim.sim.joint_command import TORQUE_MODE, ParsedCommand
from panda_sim.sim.momentum_observer import MomentumObserverParams
from panda_sim.model.panda_model import NEUTRAL_Q_RAD
from panda_sim.sim.pybullet_arm import PyBulletWorld
from panda_sim.sim.simulated_robot import SimulatedRobot

DT = 1e-3
ONSET_S = 0.05      # the force starts after the observer has started at rest
SETTLE_S = 0.3      # the estimate must be within tolerance this long after the onset
WINDOW_S = 0.2      # ... and stay there for this long
REL_TOL = 0.02      # 2 % of the applied force, on its axis and as leakage into the others
MOMENT_LEVER_TOL_M = 0.005  # spurious moment at the EE point below |F| * 5 mm
KP = np.array([600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0])
KD = np.array([50.0, 50.0, 50.0, 40.0, 15.0, 10.0, 4.0])
OTHER_POSE = NEUTRAL_Q_RAD + np.array([0.4, 0.3, -0.5, 0.6, 0.7, -0.4, 0.2])


@pytest.fixture(scope="module")
def rig():
    world = PyBulletWorld(time_step_s=DT)
    arm = world.add_arm()
    robot = SimulatedRobot(arm, DT)
    yield world, arm, robot
    world.close()


@pytest.fixture(scope="module")
def estimator():
    est = ExternalForceEstimator(EstimatorParams(time_step_s=DT))
    yield est
    est.close()


@pytest.fixture(scope="module")
def estimator_libfranka_sign():
    est = ExternalForceEstimator(EstimatorParams(time_step_s=DT, force_sign=ROBOT_ON_ENVIRONMENT))
    yield est
    est.close()


@pytest.fixture(scope="module")
def estimator_mass_error():
    est = ExternalForceEstimator(EstimatorParams(time_step_s=DT, mass_error_fraction=0.05))
    yield est
    est.close()


def moving_effort(t, q, dq):
    """A small joint-impedance command tracking a sine about the neutral pose (1 Hz, 0.05 rad
    on most joints): the arm moves at up to about 0.3 rad/s and still resists a push."""
    amp = 0.05 * np.array([1.0, 0.5, 1.0, -0.5, 1.0, 0.5, 1.0])
    w = 2.0 * np.pi * 1.0
    return KP * (NEUTRAL_Q_RAD + amp * np.sin(w * t) - q) + KD * (amp * w * np.cos(w * t) - dq)


@dataclass
class Run:
    t_s: np.ndarray
    outputs: list          # per estimator: list of EstimatorOutput
    dq_radps: np.ndarray
    samples: list          # (q, dq, tau_applied) fed to the estimators
    lever_m: np.ndarray    # point of application minus EE point, per step (world frame)
    R_o_ee: np.ndarray     # EE orientation from the simulated arm, per step
    saturated: bool        # the drives clipped a torque after the force was settled

    def wrench_o(self, i=0):
        return np.array([o.wrench_o for o in self.outputs[i]])

    def wrench_k(self, i=0):
        return np.array([o.wrench_k for o in self.outputs[i]])

    def window(self, onset_s=ONSET_S):
        return (self.t_s >= onset_s + SETTLE_S - 1e-9) & (self.t_s <= onset_s + SETTLE_S + WINDOW_S)


def simulate(rig, estimators, seconds, force_n=None, point="ee", effort=None, q0=NEUTRAL_Q_RAD,
             onset_s=ONSET_S):
    """Step the simulated robot, pushing with ``force_n`` (world frame) from ``onset_s``."""
    world, arm, robot = rig
    robot.reset(q0)
    for est in estimators:
        est.reset()
    link = arm.hand_link if point == "ee" else arm.link_ids["panda_link7"]
    n = int(round(seconds / DT))
    t = np.arange(n) * DT
    outputs = [[] for _ in estimators]
    dqs, samples, levers, rots, saturated = [], [], [], [], False
    for k in range(n):
        q, dq = arm.joint_state()
        if effort is not None:
            robot.set_command(ParsedCommand(TORQUE_MODE, effort=effort(t[k], q, dq)), t[k])
        T_ee = arm.link_pose("panda_hand")
        p_ee = T_ee[:3, 3]
        if point == "ee":
            p_apply = p_ee
        else:  # the link7 centre of mass, where Gazebo applies a body wrench
            p_apply = np.array(pybullet.getLinkState(arm.body, link, physicsClientId=arm.client)[0])
        if force_n is not None and t[k] >= onset_s - 1e-9:
            pybullet.applyExternalForce(arm.body, link, [float(f) for f in force_n],
                                        p_apply.tolist(), pybullet.WORLD_FRAME,
                                        physicsClientId=arm.client)
        levers.append(p_apply - p_ee)
        rots.append(T_ee[:3, :3])
        robot.compute_torques(t[k])
        tau = robot.status.tau_applied_nm.copy()
        if t[k] >= onset_s + SETTLE_S:
            saturated |= bool(robot.status.torque_saturated.any())
        # the order the simulator node must keep: torques decided, estimator, physics step
        for est, out in zip(estimators, outputs):
            out.append(est.update(q, dq, tau))
        world.step()
        robot.check_limits()
        dqs.append(dq)
        samples.append((q, dq, tau))
    return Run(t, outputs, np.array(dqs), samples, np.array(levers), np.array(rots), saturated)


def force_errors(wrench, force_n):
    """Per sample: error along the force's axis and the largest leakage, both / |F|."""
    f = np.asarray(force_n, float)
    axis = int(np.argmax(np.abs(f)))
    err = wrench[:, :3] - f
    others = [i for i in range(3) if i != axis]
    mag = np.linalg.norm(f)
    return np.abs(err[:, axis]) / mag, np.abs(err[:, others]).max(axis=1) / mag


# +-30/60/100 N along x, y, z at the flange point, except -100 N along x: joint 6's gravity load
# (2.2 Nm) adds to that push, and joint 6 saturates at 12 Nm from about 89 N on (the arm gives
# way), so -80 N there.
AXIS_FORCES = [(axis, mag) for axis in range(3)
               for mag in ((-80.0 if axis == 0 else -100.0), -60.0, -30.0, 30.0, 60.0, 100.0)]


# -- accuracy at the EE point -----------------------------------------------------------------
@pytest.mark.parametrize("axis, magnitude_n", AXIS_FORCES,
                         ids=[f"{'xyz'[a]}{m:+.0f}N" for a, m in AXIS_FORCES])
def test_force_at_the_ee_point_is_estimated_within_2_percent_after_0_3_s(rig, estimator, axis,
                                                                         magnitude_n):
    force = np.zeros(3)
    force[axis] = magnitude_n
    run = simulate(rig, [estimator], ONSET_S + SETTLE_S + WINDOW_S, force)
    assert not run.saturated, "the hold must resist this force for the test to mean anything"
    w = run.wrench_o()[run.window()]
    on_axis, leakage = force_errors(w, force)
    assert on_axis.max() < REL_TOL
    assert leakage.max() < REL_TOL
    assert np.abs(w[:, 3:]).max() < abs(magnitude_n) * MOMENT_LEVER_TOL_M
    # before the onset nothing is read, and right after it the estimate is still rising
    before = run.wrench_o()[run.t_s < ONSET_S]
    assert np.abs(before).max() < 1e-3
    just_after = run.wrench_o()[np.searchsorted(run.t_s, ONSET_S + 0.002)]
    assert abs(just_after[axis]) < 0.5 * abs(magnitude_n)


def test_k_frame_wrench_is_the_o_frame_wrench_rotated_into_the_ee_frame(rig, estimator):
    force = np.array([40.0, -50.0, -60.0])
    run = simulate(rig, [estimator], ONSET_S + SETTLE_S + WINDOW_S, force, q0=OTHER_POSE)
    wo, wk = run.wrench_o(), run.wrench_k()
    for k in range(0, len(run.t_s), 50):
        R = run.R_o_ee[k]  # from the simulated arm (PyBullet FK), not the estimator's
        # the estimator's DH rotation and PyBullet's FK agree to about 1e-7 rad
        np.testing.assert_allclose(wk[k, :3], R.T @ wo[k, :3], atol=1e-4)
        np.testing.assert_allclose(wk[k, 3:], R.T @ wo[k, 3:], atol=1e-5)
    last = len(run.t_s) - 1
    f_k = run.R_o_ee[last].T @ force
    assert np.abs(wk[last, :3] - f_k).max() < REL_TOL * np.linalg.norm(force)
    assert not np.allclose(wk[last, :3], wo[last, :3], atol=5.0)  # the frames really differ


# -- while the arm moves ------------------------------------------------------------------------
@pytest.mark.parametrize("force", [(0.0, 0.0, -100.0), (100.0, 0.0, 0.0), (0.0, -100.0, 0.0),
                                   (0.0, 60.0, 0.0), (-60.0, 0.0, 0.0)])
def test_force_is_estimated_within_2_percent_while_the_arm_moves(rig, estimator, force):
    run = simulate(rig, [estimator], ONSET_S + SETTLE_S + WINDOW_S, np.array(force),
                   effort=moving_effort)
    win = run.window()
    assert np.abs(run.dq_radps[win]).max() > 0.15  # it really moves
    assert not run.saturated
    on_axis, leakage = force_errors(run.wrench_o()[win], force)
    assert on_axis.max() < REL_TOL
    assert leakage.max() < REL_TOL


# -- sign convention ----------------------------------------------------------------------------
def test_default_sign_is_the_environment_on_the_robot(estimator):
    assert estimator.params.force_sign == ENVIRONMENT_ON_ROBOT


def test_the_two_sign_conventions_negate_every_output_exactly(rig, estimator,
                                                              estimator_libfranka_sign):
    run = simulate(rig, [estimator, estimator_libfranka_sign], 0.4, np.array([0.0, 0.0, -100.0]),
                   effort=moving_effort)
    for env, rob in zip(*run.outputs):
        for field in ("tau_ext_nm", "tau_ext_filtered_nm", "wrench_o", "wrench_k"):
            np.testing.assert_array_equal(getattr(rob, field), -getattr(env, field))
    last_env, last_rob = run.outputs[0][-1], run.outputs[1][-1]
    assert last_env.wrench_o[2] < -90.0  # pushed down with 100 N: reads about -100 N
    assert last_rob.wrench_o[2] > 90.0   # libfranka: the robot pushes up on the environment


# -- at rest -------------------------------------------------------------------------------------
@pytest.mark.parametrize("q0", [NEUTRAL_Q_RAD, OTHER_POSE], ids=["neutral", "other"])
def test_at_rest_residual_without_model_error_is_tiny(rig, estimator, q0, record_property):
    run = simulate(rig, [estimator], 0.5, q0=q0)
    w = run.wrench_o()
    force, moment = np.linalg.norm(w[:, :3], axis=1).max(), np.linalg.norm(w[:, 3:], axis=1).max()
    record_property("residual_force_n", force)
    record_property("residual_moment_nm", moment)
    assert force < 1e-3
    assert moment < 1e-4


@pytest.mark.parametrize("q0", [NEUTRAL_Q_RAD, OTHER_POSE], ids=["neutral", "other"])
def test_at_rest_residual_with_5_percent_mass_error(rig, estimator_mass_error, q0,
                                                    record_property):
    run = simulate(rig, [estimator_mass_error], 0.5, q0=q0)
    w = run.wrench_o()[-1]
    force, moment = np.linalg.norm(w[:3]), np.linalg.norm(w[3:])
    record_property("residual_force_n", force)
    record_property("residual_moment_nm", moment)
    # the alternating +-5 % pattern reads about 0.7 N, 0.05 Nm (the real Panda 1.4-1.7 N)
    assert 0.3 < force < 3.0
    assert 0.01 < moment < 0.5


def test_mass_error_changes_only_the_estimators_model(rig, estimator_mass_error):
    _, arm, _ = rig
    q = OTHER_POSE
    m, g, _, jac = estimator_mass_error.model_terms(q, np.zeros(7))
    np.testing.assert_allclose(jac, arm.ee_jacobian(q), atol=1e-12)  # kinematics unchanged
    g_sim = arm.gravity_nm(q)
    rel = np.abs(g - g_sim)[1:4] / np.abs(g_sim)[1:4]
    assert (rel > 0.005).all() and (rel < 0.1).all()
    assert np.abs(m - arm.mass_matrix(q)).max() > 1e-3
    factors = estimator_mass_error.link_mass_factors
    assert factors["panda_link1"] == pytest.approx(1.05)
    assert factors["panda_link2"] == pytest.approx(0.95)
    assert factors["panda_hand"] == pytest.approx(0.95)


def test_mass_error_patterns_are_deterministic():
    def factors(**kw):
        with ExternalForceEstimator(EstimatorParams(mass_error_fraction=0.1, **kw)) as est:
            return est.link_mass_factors
    uniform = factors(mass_error_pattern="uniform")
    assert all(f == pytest.approx(1.1) for f in uniform.values())
    a, b = factors(mass_error_pattern="random", mass_error_seed=3), \
        factors(mass_error_pattern="random", mass_error_seed=3)
    assert a == b
    assert a != factors(mass_error_pattern="random", mass_error_seed=4)
    assert all(0.9 <= f <= 1.1 for f in a.values())


# -- a body wrench at the link7 centre of mass --------------------------------------------------
# -100 N along z at the COM saturates joint 6 for a moment on the way down (it holds 10.4 Nm
# once settled, but the transient needs more than 12 Nm): -80 N there.
@pytest.mark.parametrize("force", [(100.0, 0.0, 0.0), (0.0, -100.0, 0.0), (0.0, 0.0, -80.0)])
def test_force_at_the_link7_com_gives_the_same_force_and_its_moment_about_the_ee(
        rig, estimator, force):
    """tau_ext = J_c^T F = J_ee^T [F; (c - p) x F]: the force part is F, the moment is that of F
    about the EE point p (the estimate is the equivalent wrench at the EE point)."""
    force = np.array(force)
    run = simulate(rig, [estimator], ONSET_S + SETTLE_S + WINDOW_S, force, point="com")
    assert not run.saturated
    win = run.window()
    w = run.wrench_o()[win]
    on_axis, leakage = force_errors(w, force)
    assert on_axis.max() < REL_TOL
    assert leakage.max() < REL_TOL
    expected_moment = np.cross(run.lever_m[win], force)
    assert np.linalg.norm(expected_moment, axis=1).min() > 1.0  # a real, visible difference
    assert np.abs(w[:, 3:] - expected_moment).max() < np.linalg.norm(force) * MOMENT_LEVER_TOL_M


# -- robustness -----------------------------------------------------------------------------------
def test_nan_input_is_refused_and_the_state_kept(rig):
    run_samples = simulate(rig, [], 0.3, np.array([0.0, 30.0, 0.0]), effort=moving_effort).samples
    with ExternalForceEstimator() as ref, ExternalForceEstimator() as est:
        for k, (q, dq, tau) in enumerate(run_samples):
            if k == 150:
                for bad in ((np.full(7, np.nan), dq, tau), (q, dq * np.inf, tau),
                            (q, dq, np.r_[tau[:6], np.nan]), (q[:6], dq, tau)):
                    with pytest.raises(ValueError):
                        est.update(*bad)
            a, b = ref.update(q, dq, tau), est.update(q, dq, tau)
            np.testing.assert_array_equal(a.wrench_o, b.wrench_o)
            np.testing.assert_array_equal(a.tau_ext_nm, b.tau_ext_nm)
        assert np.abs(ref.output.wrench_o[1]) > 20.0


def test_reset_after_a_teleport_avoids_a_phantom_force(rig, estimator):
    world, arm, robot = rig
    simulate(rig, [estimator], 0.5, effort=moving_effort)  # moving (sine at peak speed) when teleported
    assert np.abs(arm.joint_state()[1]).max() > 0.1

    def after_teleport(reset):
        robot.reset(OTHER_POSE)  # at rest somewhere else: the momentum jumps
        if reset:
            estimator.reset()
        worst = 0.0
        for k in range(100):
            q, dq = arm.joint_state()
            robot.compute_torques(k * DT)
            worst = max(worst, np.linalg.norm(estimator.update(q, dq, robot.status.tau_applied_nm)
                                              .wrench_o[:3]))
            world.step()
        return worst

    assert after_teleport(reset=False) > 5.0
    simulate(rig, [estimator], 0.3, effort=moving_effort)
    assert after_teleport(reset=True) < 1e-3


# -- model copy, frames, wrench mapping ----------------------------------------------------------
@pytest.mark.parametrize("ee_tcp", [False, True])
def test_estimator_model_matches_the_simulated_arm(ee_tcp):
    """Without a model error the estimator's model is the plant's (PyBullet's) to 1e-9."""
    world = PyBulletWorld(time_step_s=DT)
    try:
        arm = world.add_arm(ee_tcp=ee_tcp)
        with ExternalForceEstimator(EstimatorParams(ee_tcp=ee_tcp)) as est:
            for q in (NEUTRAL_Q_RAD, OTHER_POSE):
                dq = np.linspace(-0.5, 0.5, 7)
                m, g, c_dq, jac = est.model_terms(q, dq)
                np.testing.assert_allclose(m, arm.mass_matrix(q), atol=1e-9)
                np.testing.assert_allclose(g, arm.gravity_nm(q), atol=1e-9)
                np.testing.assert_allclose(c_dq + g, arm.inverse_dynamics(q, dq, np.zeros(7)),
                                           atol=1e-9)
                np.testing.assert_allclose(jac, arm.ee_jacobian(q), atol=1e-9)
                T = kinematics.T_base_ee(q, tcp=ee_tcp)
                np.testing.assert_allclose(est.rotation_o_k(q), T[:3, :3], atol=1e-9)
                arm.reset(q)
                np.testing.assert_allclose(est.rotation_o_k(q), arm.T_base_ee()[:3, :3],
                                           atol=1e-7)
    finally:
        world.close()


def test_wrench_mapping_is_the_pseudo_inverse_away_from_singularities():
    rng = np.random.default_rng(1)
    jac = kinematics.geometric_jacobian(OTHER_POSE)
    for _ in range(5):
        tau = rng.normal(size=7) * 5.0
        np.testing.assert_allclose(wrench_from_joint_torques(jac, tau),
                                   np.linalg.pinv(jac.T) @ tau, atol=1e-10)
    wrench = np.array([10.0, -20.0, 30.0, 1.0, -2.0, 0.5])
    np.testing.assert_allclose(wrench_from_joint_torques(jac, jac.T @ wrench), wrench, atol=1e-10)


def test_wrench_mapping_is_damped_and_continuous_near_a_singularity():
    u, s, vt = np.linalg.svd(kinematics.geometric_jacobian(NEUTRAL_Q_RAD), full_matrices=False)
    tau = vt.T @ np.ones(6)  # excites every singular direction

    def with_s_min(value):
        return wrench_from_joint_torques(u @ np.diag(np.r_[s[:5], value]) @ vt, tau,
                                         singular_value_threshold=0.05, max_damping=0.05)
    above, below = with_s_min(0.05 + 1e-9), with_s_min(0.05 - 1e-9)
    np.testing.assert_allclose(above, below, rtol=1e-6)  # fast path vs SVD path
    singular = with_s_min(0.0)
    assert np.isfinite(singular).all()
    # the undamped pseudo-inverse would divide by ~1e-6 here; damped, each gain
    # s / (s^2 + lambda^2) stays below 1 / (2 lambda), lambda ~ 0.05
    assert np.linalg.norm(with_s_min(1e-6)) <= np.linalg.norm(tau) / (2 * 0.05 * (1 - 1e-6))
    undamped = wrench_from_joint_torques(u @ np.diag(np.r_[s[:5], 1e-6]) @ vt, tau,
                                         singular_value_threshold=0.0)
    assert np.linalg.norm(undamped) > 1e5


def test_rotate_wrench():
    c, s = np.cos(0.3), np.sin(0.3)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    w = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    np.testing.assert_allclose(rotate_wrench(w, R), np.r_[R @ w[:3], R @ w[3:]])
    np.testing.assert_allclose(rotate_wrench(rotate_wrench(w, R), R.T), w)
    with pytest.raises(ValueError):
        rotate_wrench(np.ones(5), R)


# -- parameters and the noise model ---------------------------------------------------------------
@pytest.mark.parametrize("kwargs, match", [
    (dict(force_sign="robot"), "force_sign"),
    (dict(mass_error_fraction=1.0), "mass_error_fraction"),
    (dict(mass_error_fraction=np.nan), "mass_error_fraction"),
    (dict(mass_error_pattern="zigzag"), "mass_error_pattern"),
    (dict(time_step_s=0.0), "time_step_s"),
    (dict(max_damping=-1.0), "max_damping"),
])
def test_bad_parameters_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        EstimatorParams(**kwargs)


def test_a_gain_too_high_for_the_time_step_is_refused_at_construction():
    with pytest.raises(ValueError, match="gain_per_s"):
        ExternalForceEstimator(EstimatorParams(
            time_step_s=0.01, observer=MomentumObserverParams(gain_per_s=150.0)))


def test_torque_sensor_noise():
    tau = np.linspace(-5.0, 5.0, 7)
    off = TorqueSensorNoise()
    np.testing.assert_array_equal(off(tau), tau)
    assert off(tau) is not tau
    a, b = TorqueSensorNoise(0.05, seed=7), TorqueSensorNoise(0.05, seed=7)
    draws = np.array([a(tau) for _ in range(3000)])
    np.testing.assert_array_equal(draws[-1], [b(tau) for _ in range(3000)][-1])
    np.testing.assert_allclose(draws.mean(axis=0), tau, atol=0.005)
    np.testing.assert_allclose(draws.std(axis=0), 0.05, rtol=0.1)
    per_joint = TorqueSensorNoise([0.0] * 6 + [0.1], seed=1)
    d = np.array([per_joint(tau) for _ in range(200)])
    np.testing.assert_array_equal(d[:, :6], np.tile(tau[:6], (200, 1)))
    for bad in (-0.1, np.nan, [0.1] * 6):
        with pytest.raises(ValueError):
            TorqueSensorNoise(bad)
    with pytest.raises(ValueError):
        a(np.ones(6))


def test_sensor_noise_reaches_the_estimate_attenuated(rig, estimator):
    run = simulate(rig, [], 0.5)
    noise = TorqueSensorNoise(0.05, seed=2)
    estimator.reset()
    r = np.array([estimator.update(q, dq, noise(tau)).tau_ext_nm for q, dq, tau in run.samples])
    std = r[100:].std(axis=0)
    # K_O dt = 0.1: the residual's noise is sqrt(K dt / (2 - K dt)) = 0.23 times the sensor's
    np.testing.assert_allclose(std, 0.05 * np.sqrt(0.1 / 1.9), rtol=0.25)
