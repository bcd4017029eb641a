"""The joint-space control laws, alone and against the Panda's mass matrix (PyBullet)."""
import numpy as np
import pybullet
import pytest

from panda_sim.sim.joint_controller import (JointIntegrator, JointReference,
                                           SmoothedJointReference, acceleration_towards_position,
                                           acceleration_towards_velocity,
                                           closed_loop_spectral_radius, spring_damper_torque_nm)
from panda_sim.model.panda_model import NEUTRAL_Q_RAD, PANDA_LIMITS
from panda_sim.sim.pybullet_arm import PyBulletWorld
from panda_sim.sim.simulated_robot import RobotParams

DT = 1e-3
A_MAX = PANDA_LIMITS.ddq_max_radps2
V_MAX = PANDA_LIMITS.dq_max_radps


def run_profile(q0, dq0, target, v_max, a_max, steps, dq_target=None):
    """Drive a JointReference to ``target``; returns the (q, dq, ddq) history."""
    ref = JointReference(np.array(q0, float), np.array(dq0, float))
    dq_target = np.zeros_like(ref.q_rad) if dq_target is None else dq_target
    qs, dqs, ddqs = [], [], []
    for _ in range(steps):
        ddq = acceleration_towards_position(ref.q_rad, ref.dq_radps, target, dq_target, v_max,
                                            a_max, DT)
        ref.advance(ddq, DT)
        qs.append(ref.q_rad.copy()), dqs.append(ref.dq_radps.copy()), ddqs.append(ddq)
    return np.array(qs), np.array(dqs), np.array(ddqs)


# -- position profile -------------------------------------------------------------------
# The laws are elementwise: a batch of 300 random cases x 7 joints runs as one array.
N_CASES = 300


def random_cases(seed):
    rng = np.random.default_rng(seed)
    shape = (N_CASES, 7)
    q0 = np.broadcast_to(NEUTRAL_Q_RAD, shape).copy()
    target = q0 + rng.uniform(-1.0, 1.0, shape)
    ratio = rng.uniform(0.2, 1.0, (N_CASES, 1))
    return rng, q0, target, ratio * V_MAX, np.broadcast_to(A_MAX, shape)


def test_position_profile_lands_on_the_target_within_its_bounds():
    rng, q0, target, v_max, a_max = random_cases(1)
    dq0 = rng.uniform(-1.0, 1.0, q0.shape) * V_MAX   # maybe above the speed bound, any direction
    qs, dqs, ddqs = run_profile(q0, dq0, target, v_max, a_max, 4000)
    assert np.all(np.abs(ddqs) <= a_max + 1e-9)
    assert np.all(np.abs(dqs) <= np.maximum(np.abs(dq0), v_max) + 1e-9)
    np.testing.assert_allclose(qs[-1], target, atol=1e-12)
    np.testing.assert_allclose(dqs[-1], 0.0, atol=1e-12)


def test_position_profile_from_rest_never_overshoots_and_is_time_optimal():
    _, q0, target, v_max, a_max = random_cases(2)
    qs, _, _ = run_profile(q0, np.zeros_like(q0), target, v_max, a_max, 4000)
    e = target - q0
    beyond = np.sign(e) * (qs - target)       # > 0 past the target
    assert beyond.max() <= A_MAX.max() * DT ** 2
    # the fastest motion within the bounds: a trapezoid (or a triangle for short moves)
    d, v, a = np.abs(e), v_max, a_max
    t_min = np.where(d > v * v / a, d / v + v / a, 2 * np.sqrt(d / a))
    t_arrive = np.argmax(np.abs(qs - target) < 1e-9, axis=0) * DT
    assert np.all(t_arrive >= t_min - 2 * DT)
    assert np.all(t_arrive <= t_min + 0.01)


def test_position_profile_follows_a_moving_target_exactly_once_caught_up():
    v = np.array([0.4, -0.3, 0.2, 0.1, -0.5, 0.6, 1.0])
    ref = JointReference()
    ref.start(NEUTRAL_Q_RAD + 0.05, np.zeros(7))       # starts off the target
    for k in range(3000):
        target = NEUTRAL_Q_RAD + v * k * DT
        ddq = acceleration_towards_position(ref.q_rad, ref.dq_radps, target, v, V_MAX, A_MAX, DT)
        ref.advance(ddq, DT)
    np.testing.assert_allclose(ref.q_rad, NEUTRAL_Q_RAD + v * 3000 * DT, atol=1e-9)
    np.testing.assert_allclose(ref.dq_radps, v, atol=1e-9)


def test_velocity_profile_reaches_the_clipped_velocity_at_the_acceleration_bound():
    dq = np.zeros(7)
    v_cmd = np.array([1.0, -1.0, 5.0, -5.0, 0.0, 0.5, 2.0])
    for k in range(1000):
        ddq = acceleration_towards_velocity(dq, v_cmd, V_MAX, A_MAX, DT)
        assert np.all(np.abs(ddq) <= A_MAX + 1e-9)
        dq = dq + ddq * DT
    np.testing.assert_allclose(dq, np.clip(v_cmd, -V_MAX, V_MAX), atol=1e-12)


# -- smoothed reference -----------------------------------------------------------------
def test_smoothed_reference_starts_bumpless_and_keeps_the_profile_bounds():
    tau_s = 0.05
    ref = SmoothedJointReference(tau_s, DT)
    q0, dq0 = NEUTRAL_Q_RAD.copy(), np.array([0.5, -0.3, 0.2, 0.0, 0.4, -0.6, 1.0])
    ref.start(q0, dq0)
    target = NEUTRAL_Q_RAD + np.array([0.8, 0.5, -0.6, 0.7, -0.9, 0.9, -1.2])
    v_max = 0.3 * V_MAX
    q, dq = q0.copy(), dq0.copy()                  # an ideal arm fed the feed-forward
    ddqs = []
    for k in range(8000):
        x = ref.profile
        ref.advance(acceleration_towards_position(x.q_rad, x.dq_radps, target, np.zeros(7),
                                                  v_max, A_MAX, DT))
        dq = dq + ref.ddq_radps2 * DT
        q = q + dq * DT
        np.testing.assert_allclose((q, dq), (ref.q_rad, ref.dq_radps), atol=1e-9)
        ddqs.append(ref.ddq_radps2.copy())
    ddqs = np.array(ddqs)
    # entering at a constant velocity: the first accelerations are those of the profile's
    # first steps, smoothed: no step of dq0 / tau or similar
    assert np.abs(ddqs[0]).max() <= A_MAX.max() * DT / tau_s + 1e-9
    assert np.all(np.abs(ddqs) <= A_MAX + 1e-9)
    jerk = np.abs(np.diff(ddqs, axis=0)) / DT
    assert np.all(jerk <= 2 * A_MAX / tau_s + 1e-6)
    np.testing.assert_allclose(ref.q_rad, target, atol=1e-9)


# -- spring-damper ----------------------------------------------------------------------
def test_spring_damper_static_stiffness_is_k_and_the_damper_matches_backward_euler():
    rng = np.random.default_rng(3)
    A = rng.normal(size=(7, 7))
    M = A @ A.T + 0.05 * np.eye(7)
    k = RobotParams().impedance_stiffness_nmprad
    d = RobotParams().impedance_damping_nmsprad
    q = NEUTRAL_Q_RAD + rng.normal(scale=0.1, size=7)
    # at rest: exactly K (q_r - q), with or without the implicit damper
    for mm in (M, None):
        np.testing.assert_allclose(spring_damper_torque_nm(q, np.zeros(7), NEUTRAL_Q_RAD,
                                                           np.zeros(7), k, d, mm, DT),
                                   k * (NEUTRAL_Q_RAD - q), atol=1e-12)
    dq = rng.normal(size=7)
    tau = spring_damper_torque_nm(q, dq, q, np.zeros(7), k, d, M, DT)
    # the damper alone then gives what backward Euler gives: (M + dt D) v+ = M v
    v_next = dq + DT * np.linalg.solve(M, tau)
    np.testing.assert_allclose((M + DT * np.diag(d)) @ v_next, M @ dq, atol=1e-9)
    # heavy joints: the same as the explicit damper
    heavy = 1e3 * np.eye(7)
    np.testing.assert_allclose(spring_damper_torque_nm(q, dq, q, np.zeros(7), k, d, heavy, DT),
                               -d * dq, rtol=1e-3)


@pytest.fixture(scope="module")
def mass_matrices():
    """M(q) at many poses (and at poses where two joint axes line up), for the simulator's
    model and for the identified inertias alone (panda_link8 / panda_grasptarget carry no
    inertia)."""
    world = PyBulletWorld(time_step_s=DT)
    arm = world.add_arm()
    rng = np.random.default_rng(7)
    poses = [NEUTRAL_Q_RAD] + [rng.uniform(PANDA_LIMITS.q_min_rad, PANDA_LIMITS.q_max_rad)
                               for _ in range(150)]
    for q2, q6 in ((0.0, 1.571), (0.0, 0.0), (-0.785, 0.0), (-0.785, 3.75)):
        q = NEUTRAL_Q_RAD.copy()
        q[1], q[5] = q2, q6
        poses.append(q)
    sim = [arm.mass_matrix(q) for q in poses]
    for name in ("panda_link8", "panda_grasptarget"):
        pybullet.changeDynamics(arm.body, arm.link_ids[name], localInertiaDiagonal=[0, 0, 0],
                                physicsClientId=arm.client)
    identified = [arm.mass_matrix(q) for q in poses]
    world.close()
    return {"simulator": sim, "identified": identified}


@pytest.mark.parametrize("model", ["simulator", "identified"])
@pytest.mark.parametrize("gains", ["impedance", "hold"])
def test_default_gains_are_stable_at_1khz_at_every_pose(mass_matrices, model, gains):
    p = RobotParams()
    k, d = ((p.impedance_stiffness_nmprad, p.impedance_damping_nmsprad) if gains == "impedance"
            else (p.hold_stiffness_nmprad, p.hold_damping_nmsprad))
    radii = [closed_loop_spectral_radius(M, k, d, DT) for M in mass_matrices[model]]
    assert max(radii) < 1.0


def test_the_explicit_damper_would_be_unstable_where_joint_axes_line_up(mass_matrices):
    p = RobotParams()
    q2_zero = mass_matrices["identified"][-4]   # joint 2 at 0: joints 1 and 3 aligned
    assert closed_loop_spectral_radius(q2_zero, p.impedance_stiffness_nmprad,
                                       p.impedance_damping_nmsprad, DT,
                                       implicit_damper=False) > 1.0
    assert closed_loop_spectral_radius(q2_zero, p.impedance_stiffness_nmprad,
                                       p.impedance_damping_nmsprad, DT) < 1.0


# -- integral action ----------------------------------------------------------------------

def test_integrator_integrates_at_rest_is_clamped_and_forgets_while_moving():
    ki, limit = np.full(7, 1000.0), np.full(7, 2.0)
    integ = JointIntegrator(ki, limit, speed_radps=0.05, decay_s=0.2)
    e = np.full(7, 1e-3)
    for _ in range(100):                         # 0.1 s of 1 mrad at rest: 1000 * 1e-3 * 0.1
        tau = integ.update(e, np.zeros(7), DT)
    np.testing.assert_allclose(tau, 0.1)
    for _ in range(10_000):                      # clamped
        tau = integ.update(e, np.zeros(7), DT)
    np.testing.assert_allclose(tau, limit)
    before = integ.torque_nm.copy()
    integ.update(-e, np.full(7, 0.025), DT)     # half the speed: half the rate, half the decay
    np.testing.assert_allclose(integ.torque_nm,
                               before * (1 - 0.5 * DT / 0.2) - 0.5 * 1000 * 1e-3 * DT)
    for _ in range(1000):                        # moving fast for 5 time constants: forgotten
        integ.update(e, np.full(7, 0.5), DT)
    assert np.abs(integ.torque_nm).max() < 2.0 * np.exp(-4.9)
    integ.reset()
    np.testing.assert_array_equal(integ.torque_nm, 0.0)


def test_integrator_anti_windup_saturation_and_band():
    integ = JointIntegrator(np.full(7, 1000.0), np.full(7, 5.0), 0.05, 0.2,
                            band_rad=np.full(7, 0.01))
    integ.torque_nm[:] = 1.0
    saturated = np.array([True] * 3 + [False] * 4)
    integ.update(np.full(7, 1e-3), np.zeros(7), DT, saturated)   # no growth where saturated
    np.testing.assert_allclose(integ.torque_nm, [1.0] * 3 + [1.001] * 4)
    integ.update(np.full(7, -1e-3), np.zeros(7), DT, saturated)  # shrinking is allowed
    np.testing.assert_allclose(integ.torque_nm, [0.999] * 3 + [1.0] * 4)
    integ.update(np.full(7, 0.02), np.zeros(7), DT)              # beyond the band: still
    np.testing.assert_allclose(integ.torque_nm, [0.999] * 3 + [1.0] * 4)


def test_default_hold_integral_is_stable_at_every_pose_and_triple_would_not_be(mass_matrices):
    p = RobotParams()
    k, d, ki = p.hold_stiffness_nmprad, p.hold_damping_nmsprad, p.hold_integral_gain_nmpradps
    for model in ("simulator", "identified"):
        radii = [closed_loop_spectral_radius(M, k, d, DT, integral_gain_nmpradps=ki)
                 for M in mass_matrices[model]]
        assert max(radii) < 1.0, model
    # config/sim.yaml's "stable at every pose up to about twice these": three times is not
    assert max(closed_loop_spectral_radius(M, k, d, DT, integral_gain_nmpradps=3.0 * ki)
               for M in mass_matrices["simulator"]) > 1.0
