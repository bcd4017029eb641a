"""The sweep's example controller: a damper on the hand's velocity through J^T and on the
joints, nothing at rest."""
from types import SimpleNamespace

import numpy as np

from panda_sim.experiments.sweep_example_controller import (HAND_DAMPING_NSPM,
                                                            JOINT_DAMPING_NMSPRAD, damp_hand)


def test_it_damps_the_hands_velocity_and_the_joints():
    J = np.random.default_rng(0).standard_normal((6, 7))
    dq = np.random.default_rng(1).standard_normal(7)
    twist = J @ dq
    tau = damp_hand(SimpleNamespace(jacobian=J, twist=twist, dq_radps=dq))
    np.testing.assert_allclose(tau, -HAND_DAMPING_NSPM * J[:3].T @ twist[:3]
                               - JOINT_DAMPING_NMSPRAD * dq)
    assert tau @ dq < 0.0   # it takes energy out
    rest = SimpleNamespace(jacobian=J, twist=np.zeros(6), dq_radps=np.zeros(7))
    np.testing.assert_array_equal(damp_hand(rest), np.zeros(7))
