"""The translational Cartesian inertia: the translational block of the exact Lambda, and the
Panda's at the neutral pose from the identified model (about 4.7 kg along a y-z circle)."""
import numpy as np
import pytest

from unit.features.test_path_feasibility import PANDA_NEUTRAL_INERTIA_KG

from panda_sim.features.arm_inertia import cartesian_inertia_kg, neutral_cartesian_inertia_kg
from panda_sim.features.paths import CubicCircleParams
from panda_sim.features.tracking_prediction import effective_inertia_kg


def test_a_point_mass_arm_has_its_mass_along_every_axis():
    J = np.hstack([np.eye(6), np.zeros((6, 1))])
    M = np.diag([3.0, 3.0, 3.0, 1.0, 1.0, 1.0, 1.0])
    np.testing.assert_allclose(cartesian_inertia_kg(J, M), 3.0 * np.eye(3), atol=1e-12)


def test_neutral_inertia_is_the_identified_model_at_the_neutral_pose():
    inertia = neutral_cartesian_inertia_kg()
    # the rounded values computed once outside these tests (Gaz et al. + DH Jacobian)
    np.testing.assert_allclose(inertia, PANDA_NEUTRAL_INERTIA_KG, rtol=0.02, atol=0.02)
    np.testing.assert_array_equal(inertia, inertia.T)
    # about 4.7 kg along a circle in the y-z plane (brief: "about 4.7 kg")
    circle = CubicCircleParams().build()
    assert effective_inertia_kg(circle, inertia) == pytest.approx(4.7, abs=0.1)
    inertia[0, 0] = 0.0  # a copy: the cached model is not touched
    assert neutral_cartesian_inertia_kg()[0, 0] > 10.0


def test_cartesian_inertia_by_hand():
    J = np.zeros((6, 7))
    J[:, :6] = np.eye(6)
    M = np.diag([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0])
    np.testing.assert_allclose(cartesian_inertia_kg(J, M), np.diag([1.0, 2.0, 3.0]), atol=1e-12)
    with pytest.raises(ValueError, match="6xn"):
        cartesian_inertia_kg(J[:3], M)
