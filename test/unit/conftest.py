"""pytest settings and shared fixtures for the unit tests (no ROS master needed)."""
import pytest
from hypothesis import HealthCheck, settings

from panda_sim.model.panda_model import NEUTRAL_Q_RAD
from panda_sim.sim.pybullet_arm import PyBulletWorld
from panda_sim.sim.simulated_robot import SimulatedRobot

# No example database (a shared one made hypothesis 6.88 raise data_too_large between runs),
# no per-example deadline (a loaded 2-core CI machine), and reproducible examples in CI.
settings.register_profile("panda_sim", database=None, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("panda_sim")


#: the physics step of the simulated-robot tests (s)
SIM_DT_S = 1e-3


@pytest.fixture
def sim():
    """A PyBullet world with one Panda and its SimulatedRobot at the neutral pose, 1 kHz."""
    world = PyBulletWorld(time_step_s=SIM_DT_S)
    arm = world.add_arm()
    robot = SimulatedRobot(arm, SIM_DT_S)
    robot.reset(NEUTRAL_Q_RAD)
    yield world, arm, robot
    world.close()
