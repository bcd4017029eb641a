"""The experiment plan's defaults: the neutral pose's hand where panda_simulator puts it."""
import numpy as np
import pytest

from panda_sim.experiments.plan import DEFAULT_EE_M
from panda_sim.model.kinematics import T_base_ee
from panda_sim.model.panda_model import NEUTRAL_Q_RAD


def test_neutral_pose_hand_position_matches_panda_simulator():
    # panda_simulator's tip at its neutral pose: about (0.311, 0.006, 0.587), the hand pointing
    # down within 0.05 rad (the thesis's goals start at x 0.3109)
    T = T_base_ee(NEUTRAL_Q_RAD)
    np.testing.assert_allclose(T[:3, 3], [0.3106, 0.0057, 0.5865], atol=1e-3)
    assert T[2, 2] == pytest.approx(-1.0, abs=1.5e-3)
    np.testing.assert_allclose(DEFAULT_EE_M, T[:3, 3], atol=1e-4)
