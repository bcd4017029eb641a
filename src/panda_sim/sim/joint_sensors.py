"""What the robot measures of its joints: quantised encoder positions and noisy velocities.

The simulated plant's joint state is exact; a real Panda's controller sees it through encoders
(a position quantum) and a velocity signal with noise. :class:`JointSensors` turns the plant's
``(q, dq)`` into the measured one, from a seed; with the default
:class:`~panda_sim.sim.plants.SensorSpec` it returns the state unchanged. Everything the robot
computes (model terms, control laws, the observer, the published state) uses the measured
state. No ROS, no PyBullet.
"""
import numpy as np


class JointSensors:
    """Encoders and velocity sensing of one arm.

    :param resolution_rad: position quantum (0: exact).
    :param velocity_noise_std_radps: Gaussian velocity noise (0: exact).
    :param seed: the noise generator's seed (restarted by :meth:`reset`).
    """

    def __init__(self, resolution_rad=0.0, velocity_noise_std_radps=0.0, seed=0):
        for name, v in (("resolution_rad", resolution_rad),
                        ("velocity_noise_std_radps", velocity_noise_std_radps)):
            if not (np.isfinite(v) and v >= 0.0):
                raise ValueError(f"{name} must be finite and >= 0, got {v!r}")
        self.resolution_rad = float(resolution_rad)
        self.velocity_noise_std_radps = float(velocity_noise_std_radps)
        self.seed = int(seed)
        self.exact = self.resolution_rad == 0.0 and self.velocity_noise_std_radps == 0.0
        self.reset()

    def reset(self):
        self._rng = np.random.default_rng([self.seed, 2])

    def measure(self, q_rad, dq_radps):
        """The measured ``(q, dq)`` of the plant's ``(q, dq)`` (new arrays unless exact)."""
        if self.exact:
            return q_rad, dq_radps
        q, dq = q_rad, dq_radps
        if self.resolution_rad > 0.0:
            q = np.rint(q / self.resolution_rad) * self.resolution_rad   # np.round's rounding
        if self.velocity_noise_std_radps > 0.0:
            dq = dq + self.velocity_noise_std_radps * self._rng.standard_normal(dq.shape)
        return q, dq
