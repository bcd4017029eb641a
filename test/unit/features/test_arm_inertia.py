"""The translational Cartesian inertia: the translational block of the exact Lambda, and the
Panda's at the neutral pose as documented (about diag(11.0, 4.3, 5.1) kg)."""
import numpy as np

from panda_sim.features.arm_inertia import cartesian_inertia_kg, neutral_cartesian_inertia_kg


def test_a_point_mass_arm_has_its_mass_along_every_axis():
    J = np.hstack([np.eye(6), np.zeros((6, 1))])
    M = np.diag([3.0, 3.0, 3.0, 1.0, 1.0, 1.0, 1.0])
    np.testing.assert_allclose(cartesian_inertia_kg(J, M), 3.0 * np.eye(3), atol=1e-12)


def test_the_neutral_inertia_is_the_documented_one_and_a_copy():
    inertia = neutral_cartesian_inertia_kg()
    np.testing.assert_allclose(np.diag(inertia), [11.0, 4.3, 5.1], atol=0.15)
    assert abs(inertia[0, 2]) == np.float64(abs(inertia[2, 0]))
    assert 0.9 < abs(inertia[0, 2]) < 1.3
    np.testing.assert_array_equal(inertia, inertia.T)
    inertia[0, 0] = 0.0
    assert neutral_cartesian_inertia_kg()[0, 0] > 10.0
