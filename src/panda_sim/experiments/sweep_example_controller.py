"""A user's own controller as a sweep takes one
(``controllers: ["panda_sim.experiments.sweep_example_controller:damp_hand"]``): a function of
the state snapshot (:class:`panda_sim.experiments.inprocess.StateSnapshot`) to seven joint
torques (Nm), on top of the robot's own gravity compensation. A class there instead
(``module:Class``) is made anew for each run, so it may keep state (and have ``reset(snapshot)``).
"""
import numpy as np

HAND_DAMPING_NSPM = 40.0
JOINT_DAMPING_NMSPRAD = 0.5


def damp_hand(snap):
    """A damper on the hand's velocity through the Jacobian's transpose, and on the joints."""
    force_n = -HAND_DAMPING_NSPM * np.asarray(snap.twist[:3])
    return snap.jacobian[:3].T @ force_n - JOINT_DAMPING_NMSPRAD * np.asarray(snap.dq_radps)
