"""The simulated world: its clock counts steps, every arm steps together with one event record
each, an idle arm holds where it was reset, a dynamic box falls and reports its pose while a
static one reports none."""
import numpy as np
import pytest

from panda_sim.model.panda_model import NEUTRAL_Q_RAD
from panda_sim.sim.contact_monitor import ContactThresholds
from panda_sim.sim.external_force_estimator import EstimatorParams
from panda_sim.sim.obstacles import Box
from panda_sim.sim.simulated_robot import RobotParams
from panda_sim.sim.world import StepEvents, SimWorld

DT = 1e-3


@pytest.fixture
def world():
    w = SimWorld(DT)
    yield w
    w.close()


def _arm(world, **kwargs):
    arm = world.add_arm(RobotParams(), EstimatorParams(), ContactThresholds().validated(),
                        **kwargs)
    arm.reset(NEUTRAL_Q_RAD)
    return arm


def test_the_clock_counts_steps_and_every_arm_steps_together(world):
    arms = [_arm(world), _arm(world, base_position_m=(0.0, 1.0, 0.0))]
    assert world.arms == arms and world.sim_time_s == 0.0
    for _ in range(200):
        events = world.step()
    assert world.sim_time_s == pytest.approx(0.2) and world.step_count == 200
    assert len(events) == 2 and all(isinstance(e, StepEvents) for e in events)
    assert all(e.reflex_errors == set() and e.estimator_error == "" for e in events)
    for arm in arms:   # no command: each arm holds where it was reset
        q, _ = arm.arm.joint_state()
        np.testing.assert_allclose(q, NEUTRAL_Q_RAD, atol=2e-3)


def test_a_dynamic_box_falls_and_reports_its_pose_a_static_one_none(world):
    world.add_obstacle(Box("table", (0.6, 0.0, 0.1), (0.3, 0.3, 0.2)))
    world.add_obstacle(Box("cube", (0.6, 0.6, 0.5), (0.05, 0.05, 0.05), mass_kg=0.2))
    for _ in range(300):
        world.step()
    table, cube = world.obstacle_poses()
    assert table is None
    (x, y, z), q = cube
    assert (x, y) == (pytest.approx(0.6, abs=1e-3), pytest.approx(0.6, abs=1e-3))
    assert z < 0.2 and len(q) == 4
