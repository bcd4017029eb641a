"""A PyBullet arm pushed by a known external joint torque (shared by the unit tests)."""
import numpy as np


class PushedArm:
    """The arm with a known external joint torque added to whatever the drives apply."""

    def __init__(self, arm, tau_ext_nm):
        self._arm = arm
        self.tau_ext_nm = np.asarray(tau_ext_nm, float)

    def __getattr__(self, name):
        return getattr(self._arm, name)

    def apply_joint_torques(self, tau_nm):
        self._arm.apply_joint_torques(np.asarray(tau_nm) + self.tau_ext_nm)
