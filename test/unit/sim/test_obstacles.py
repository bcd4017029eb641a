"""Obstacles: the ``~obstacles`` parameter and a box the arm really hits (no ROS)."""
import numpy as np
import pybullet
import pytest

from panda_sim.sim.joint_command import TORQUE_MODE, ParsedCommand
from panda_sim.sim.obstacles import obstacles_from_param
from panda_sim.model.panda_model import NEUTRAL_Q_RAD
from panda_sim.sim.pybullet_arm import PyBulletWorld
from panda_sim.sim.simulated_robot import SimulatedRobot

DT = 1e-3


def test_param_defaults_and_valid_boxes():
    assert obstacles_from_param([]) == [] and obstacles_from_param(None) == []
    boxes = obstacles_from_param([{"name": "table", "position": [0.5, 0, 0.2],
                                   "size": [0.4, 0.8, 0.4]},
                                  {"position": [0, 0.5, 0.5], "size": [1, 0.02, 1],
                                   "orientation_xyzw": [0, 0, 0.7071068, 0.7071068]}])
    assert [b.name for b in boxes] == ["table", "obstacle1"]
    assert boxes[0].size_m == (0.4, 0.8, 0.4)


@pytest.mark.parametrize("bad", [
    "a wall", [42], [{"position": [0, 0], "size": [1, 1, 1]}],
    [{"position": [0, 0, 0], "size": [1, 0, 1]}],
    [{"position": [0, 0, float("nan")], "size": [1, 1, 1]}],
    [{"position": [0, 0, 0], "size": [1, 1, 1], "type": "sphere"}],
    [{"position": [0, 0, 0], "size": [1, 1, 1], "colour": "red"}],
    [{"position": [0, 0, 0], "size": [1, 1, 1], "orientation_xyzw": [0, 0, 0, 2]}],
    [{"name": "a", "position": [0, 0, 0], "size": [1, 1, 1]},
     {"name": "a", "position": [1, 0, 0], "size": [1, 1, 1]}],
    [{"position": [1e6, 0, 0], "size": [1, 1, 1]}],
])
def test_param_refuses_bad_boxes(bad):
    with pytest.raises(ValueError):
        obstacles_from_param(bad)


def test_a_box_with_mass_and_friction_is_a_dynamic_object():
    box, table = obstacles_from_param([
        {"name": "box", "position": [0.3, 0, 0.5], "size": [0.05] * 3, "mass_kg": 0.2,
         "friction": 1.0},
        {"name": "table", "position": [0.3, 0, 0.2], "size": [0.4] * 3}])
    assert box.dynamic and box.mass_kg == 0.2 and box.friction == 1.0
    assert not table.dynamic and table.friction is None


@pytest.mark.parametrize("extra", [{"mass_kg": -0.1}, {"mass_kg": float("nan")},
                                   {"mass_kg": 1e3}, {"friction": -1.0}, {"friction": "grippy"},
                                   {"friction": 50.0}])
def test_param_refuses_bad_mass_or_friction(extra):
    with pytest.raises(ValueError, match="mass_kg|friction"):
        obstacles_from_param([dict({"position": [0, 0, 0], "size": [1, 1, 1]}, **extra)])


def _press_down(with_table):
    """Push the hand down with 30 N (tau = J^T F) for 1 s; returns the lowest EE z and the
    number of arm-table contact points at the end."""
    world = PyBulletWorld(time_step_s=DT)
    arm = world.add_arm()
    table = None
    if with_table:  # top surface 0.1 m below the hand's fingertips' reach at the neutral pose
        table = world.add_box((0.4, 0.0, 0.25), (0.4, 0.6, 0.3))
    robot = SimulatedRobot(arm, DT)
    robot.reset(NEUTRAL_Q_RAD)
    lowest = np.inf
    for k in range(1000):
        q, _ = arm.joint_state()
        J = arm.ee_jacobian(q)
        f = np.array([0.0, 0.0, -30.0, 0.0, 0.0, 0.0])
        _, dq = arm.joint_state()
        tau = J.T @ f - 2.0 * dq   # a little joint damping, as any controller has
        robot.set_command(ParsedCommand(TORQUE_MODE, effort=tau), k * DT)
        robot.compute_torques(k * DT)
        world.step()
        robot.check_limits()
        lowest = min(lowest, arm.T_base_ee()[2, 3])
    contacts = 0 if table is None else len(pybullet.getContactPoints(
        arm.body, table, physicsClientId=world.client))
    world.close()
    return lowest, contacts


def test_the_arm_hits_a_table_and_stops_on_it():
    free_z, _ = _press_down(with_table=False)
    blocked_z, contacts = _press_down(with_table=True)
    assert contacts > 0
    assert free_z < 0.40                  # without the table the hand goes well below its top
    assert blocked_z > free_z + 0.05      # the table stops it
    assert blocked_z > 0.40 - 0.01        # on the top (0.40 m) plus the hand's length
