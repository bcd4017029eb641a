"""The plants: a realistic arm that is not its model, what its sensors measure, and a plant file
of draws (nominal numbers: the identified arm; a bad one named)."""
import numpy as np
import pytest

from panda_sim.sim.contact_monitor import ContactThresholds
from panda_sim.model.dynamics import PandaDynamics
from panda_sim.sim.external_force_estimator import EstimatorParams, wrench_from_joint_torques
from panda_sim.sim import plants
from panda_sim.sim.joint_sensors import JointSensors
from panda_sim.model.panda_model import IDENTIFIED_INERTIALS, NEUTRAL_Q_RAD
from panda_sim.sim.plants import (PERTURBED_LINKS, PLANT_NAMES, REAL_PANDA_AT_REST_RESIDUAL_N,
                                  REALISTIC_PERTURBATION, perturbed_inertials, plant_by_name,
                                  with_payload)
from panda_sim.sim.world import SimWorld
from panda_sim.sim.simulated_robot import RobotParams


#: how many times a joint's breakaway torque exceeds the largest gravity error it must hold
STATIC_MARGIN = 1.5


def _poses(n=5, seed=5):
    rng = np.random.default_rng(seed)
    return [NEUTRAL_Q_RAD] + [NEUTRAL_Q_RAD + rng.uniform(-0.4, 0.4, 7) for _ in range(n)]


def test_every_named_plant_builds_and_unknown_names_are_refused():
    for name in PLANT_NAMES:
        assert plant_by_name(name).name == name
    with pytest.raises(ValueError, match="unknown plant"):
        plant_by_name("perfect")


def test_only_the_realistic_plant_differs_from_its_model():
    assert plant_by_name("identified").inertials is plant_by_name("identified").model_inertials
    gz = plant_by_name("gazebo")
    assert gz.inertials is gz.model_inertials
    r = plant_by_name("realistic", seed=3)
    assert r.model_inertials is IDENTIFIED_INERTIALS
    assert r.identified_friction and not r.sensors.exact_state
    p = REALISTIC_PERTURBATION
    for name in PERTURBED_LINKS:
        nominal, actual = IDENTIFIED_INERTIALS[name], r.inertials[name]
        assert actual != nominal
        assert abs(actual.mass_kg / nominal.mass_kg - 1.0) <= p.mass_fraction
        assert np.max(np.abs(np.subtract(actual.com_m, nominal.com_m))) <= p.com_offset_m
        nonzero = np.asarray(nominal.inertia) != 0.0
        ratio = np.asarray(actual.inertia)[nonzero] / np.asarray(nominal.inertia)[nonzero]
        np.testing.assert_allclose(ratio, ratio[0])          # one factor: still physical
        assert abs(ratio[0] - 1.0) <= p.inertia_fraction


def test_the_realistic_plant_is_reproducible_per_seed_and_differs_between_seeds():
    a, b, c = (plant_by_name("realistic", seed=s) for s in (7, 7, 8))
    assert a.inertials == b.inertials
    np.testing.assert_array_equal(a.sensors.torque_bias_nm, b.sensors.torque_bias_nm)
    assert a.inertials != c.inertials
    assert not np.array_equal(a.sensors.torque_bias_nm, c.sensors.torque_bias_nm)


def test_the_at_rest_offset_of_the_estimate_is_reported_against_the_real_pandas():
    """The wrench the nominal model reads at rest on realistic plants (gravity mismatch plus
    sensor offsets through pinv(J^T)), as docs/plants.md states it: median about 0.85 N over
    seeds and poses, below the real Panda's reported 1.4-1.7 N."""
    nominal = PandaDynamics()
    forces = []
    for seed in range(12):
        plant = plant_by_name("realistic", seed=seed)
        true = PandaDynamics(plant.inertials)
        for q in _poses():
            tau = true.gravity_nm(q) - nominal.gravity_nm(q) + plant.sensors.torque_bias_nm
            w = wrench_from_joint_torques(nominal.evaluate(q, np.zeros(7)).jacobian_ee, tau)
            forces.append(np.linalg.norm(w[:3]))
    median = float(np.median(forces))
    print(f"at-rest offset over 12 seeds x 6 poses: median {median:.2f} N, "
          f"p10 {np.percentile(forces, 10):.2f}, p90 {np.percentile(forces, 90):.2f}")
    assert 0.7 < median < 1.0
    assert median < REAL_PANDA_AT_REST_RESIDUAL_N[0]


def test_breakaway_exceeds_the_gravity_error_with_a_margin_on_a_thousand_arms():
    """Statically: on seeds 0-999 at these poses, every joint's breakaway torque is at least
    STATIC_MARGIN times the gravity torque the nominal model gets wrong, so a zero-torque
    client's arm rests."""
    nominal = PandaDynamics()
    breakaway = plant_by_name("realistic").static_friction.breakaway_nm
    poses = _poses()
    g_nominal = [nominal.gravity_nm(q) for q in poses]
    worst = np.zeros(7)
    for seed in range(1000):
        true = PandaDynamics(perturbed_inertials(IDENTIFIED_INERTIALS, seed))
        for q, g in zip(poses, g_nominal):
            worst = np.maximum(worst, np.abs(true.gravity_nm(q) - g))
    print("largest |g_true - g_nominal| (Nm):", np.round(worst, 3), "breakaway:",
          np.round(breakaway, 3))
    assert np.all(breakaway >= STATIC_MARGIN * worst)


def test_a_payload_is_in_the_plant_not_in_the_model():
    r = plant_by_name("realistic", seed=1, payload_kg=0.5)
    r0 = plant_by_name("realistic", seed=1)
    assert r.inertials["panda_hand"].mass_kg == pytest.approx(
        r0.inertials["panda_hand"].mass_kg + 0.5)
    assert r.model_inertials["panda_hand"] == IDENTIFIED_INERTIALS["panda_hand"]
    with pytest.raises(ValueError):
        with_payload(IDENTIFIED_INERTIALS, -1.0)


def test_joint_sensors_quantise_positions_and_add_velocity_noise():
    exact = JointSensors()
    q, dq = NEUTRAL_Q_RAD.copy(), np.full(7, 0.2)
    assert exact.measure(q, dq)[0] is q
    res = 2 * np.pi / 2 ** 20
    s = JointSensors(res, 1e-3, seed=4)
    qm, dqm = s.measure(q, dq)
    np.testing.assert_allclose(qm / res, np.round(qm / res), atol=1e-6)
    assert np.max(np.abs(qm - q)) <= res / 2 + 1e-12
    draws = np.array([s.measure(q, dq)[1] - dq for _ in range(2000)])
    assert draws.std() == pytest.approx(1e-3, rel=0.1)
    s.reset()
    np.testing.assert_array_equal(s.measure(q, dq)[1], JointSensors(res, 1e-3, 4).measure(q, dq)[1])
    with pytest.raises(ValueError):
        JointSensors(-1.0)


def test_the_realistic_arm_holds_and_its_estimate_shows_the_offset():
    """In-process: the realistic arm held at the neutral pose by the controller box on the
    nominal model stays put (sub-millimetre) and the observer reads the plant's offset."""
    plant = plant_by_name("realistic", seed=2)
    world = SimWorld(1e-3)
    try:
        s = plant.sensors
        arm = world.add_arm(
            RobotParams(friction=True, static_friction=plant.static_friction,
                        torque_sensor_noise_std_nm=s.torque_noise_std_nm,
                        torque_sensor_bias_nm=s.torque_bias_nm),
            EstimatorParams(inertials=plant.model_inertials), ContactThresholds().validated(),
            model=PandaDynamics(plant.model_inertials),
            sensors=JointSensors(s.encoder_resolution_rad, s.velocity_noise_std_radps, 2),
            plant=plant)
        arm.reset(NEUTRAL_Q_RAD)
        p0 = arm.terms.T_base_ee[:3, 3].copy()
        for _ in range(1000):
            world.step()
        drift_mm = 1e3 * np.linalg.norm(arm.terms.T_base_ee[:3, 3] - p0)
        f = np.linalg.norm(arm.estimate.wrench_o[:3])
        print(f"realistic seed 2: drift {drift_mm:.3f} mm, at-rest estimate {f:.2f} N")
        assert drift_mm < 1.0
        assert 0.2 < f < 5.0
    finally:
        world.close()


def test_a_plant_file_of_nominal_numbers_is_the_identified_arm_and_bad_ones_are_named():
    links = plants.PERTURBED_LINKS
    nominal = dict(mass_factor={k: 1.0 for k in links}, inertia_factor={k: 1.0 for k in links},
                   com_offset_m={k: [0.0, 0.0, 0.0] for k in links}, payload_kg=0.0,
                   friction_scale=1.0, static_friction_scale=1.0, torque_noise_std_nm=0.0,
                   torque_bias_nm=[0.0] * 7, velocity_noise_std_radps=0.0, noise_seed=3)
    p = plants.plant_from_draws(nominal)
    assert p.inertials == IDENTIFIED_INERTIALS
    assert np.allclose(p.static_friction.breakaway_nm, plants.REALISTIC_BREAKAWAY_NM)
    with pytest.raises(ValueError, match="missing"):
        plants.plant_from_draws({k: v for k, v in nominal.items() if k != "payload_kg"})
    with pytest.raises(ValueError, match="panda_link2"):
        plants.plant_from_draws(dict(nominal, mass_factor=dict(nominal["mass_factor"],
                                                               panda_link2=-1.0)))
