"""The joint sensors: exact by default, quantised positions and seeded velocity noise otherwise,
the same noise again after a reset."""
import numpy as np
import pytest

from panda_sim.sim.joint_sensors import JointSensors

Q = np.array([0.1234, -0.5, 0.0, -2.0, 0.3, 1.6, 0.7])
DQ = np.full(7, 0.2)


def test_default_sensors_return_the_plants_state_itself():
    sensors = JointSensors()
    assert sensors.exact
    q, dq = sensors.measure(Q, DQ)
    assert q is Q and dq is DQ


def test_positions_are_quantised_to_the_resolution():
    q, dq = JointSensors(resolution_rad=0.01).measure(Q, DQ)
    np.testing.assert_allclose(q, np.round(Q / 0.01) * 0.01)
    assert np.max(np.abs(q - Q)) <= 0.005 + 1e-12
    np.testing.assert_array_equal(dq, DQ)


def test_velocity_noise_is_seeded_and_restarts_on_reset():
    sensors = JointSensors(velocity_noise_std_radps=0.01, seed=3)
    first = sensors.measure(Q, DQ)[1]
    second = sensors.measure(Q, DQ)[1]
    assert not np.allclose(first, DQ) and not np.allclose(first, second)
    sensors.reset()
    np.testing.assert_array_equal(sensors.measure(Q, DQ)[1], first)
    np.testing.assert_array_equal(
        JointSensors(velocity_noise_std_radps=0.01, seed=3).measure(Q, DQ)[1], first)
    assert not np.allclose(
        JointSensors(velocity_noise_std_radps=0.01, seed=4).measure(Q, DQ)[1], first)


@pytest.mark.parametrize("kwargs", [{"resolution_rad": -1e-3},
                                    {"velocity_noise_std_radps": float("nan")}])
def test_negative_or_non_finite_figures_are_refused(kwargs):
    with pytest.raises(ValueError, match="finite and >= 0"):
        JointSensors(**kwargs)
