"""The state messages of one published instant (ros/state_messages.py on an in-process arm):
O_T_EE_d is the desired EE pose, tip_state's O_T_EE the measured one, both column-major; the
simulator's state fields fill every field of franka_msgs/FrankaState."""
from types import SimpleNamespace

import numpy as np
import pytest

from unit.sim.test_franka_state import _terms_at

from panda_sim.model.dynamics import PandaDynamics
from panda_sim.model.force_sign import ENVIRONMENT_ON_ROBOT
from panda_sim.model.kinematics import T_flange_hand
from panda_sim.model.panda_model import NEUTRAL_Q_RAD
from panda_sim.ros.state_messages import StateMessageBuilder
from panda_sim.sim import franka_state as fs
from panda_sim.sim.contact_monitor import ContactThresholds, contact_flags
from panda_sim.sim.external_force_estimator import EstimatorParams
from panda_sim.sim.joint_command import POSITION_MODE, TORQUE_MODE, ParsedCommand
from panda_sim.sim.simulated_robot import RobotParams, RobotStatus
from panda_sim.sim.world import SimWorld

DT = 1e-3


@pytest.fixture
def arm():
    world = SimWorld(DT)
    arm = world.add_arm(RobotParams(), EstimatorParams(), ContactThresholds().validated())
    arm.reset(NEUTRAL_Q_RAD)
    arm.world = world
    yield arm
    world.close()


def publish(arm, command, steps=50):
    """``steps`` steps under ``command``, then the messages of the state they left."""
    for _ in range(steps):
        now = arm.world.sim_time_s
        arm.robot.set_command(command, now)
        arm.world.step()
    builder = StateMessageBuilder(ee_tcp=False, finger_opening_m=0.04)
    return builder.fill(None, arm.world.sim_time_s, arm.terms, arm.robot.status,
                        T_base_ee_d=arm.T_base_ee_d)


def pose(values):
    return np.asarray(values).reshape(4, 4, order="F")


def test_position_command_desired_pose_is_its_target_and_o_t_ee_the_measured_pose(arm):
    target = NEUTRAL_Q_RAD + [0.0, 0.2, 0.0, 0.3, 0.0, -0.2, 0.0]
    rs, tip, js = publish(arm, ParsedCommand(POSITION_MODE, position=target))
    np.testing.assert_allclose(pose(rs.O_T_EE_d), arm.model.T_base_ee(target), atol=1e-12)
    np.testing.assert_allclose(pose(tip.O_T_EE), arm.model.T_base_ee(js.position[:7]),
                               atol=1e-12)
    assert np.linalg.norm(pose(rs.O_T_EE_d)[:3, 3] - pose(tip.O_T_EE)[:3, 3]) > 0.02


def test_torque_command_desired_pose_is_the_measured_pose(arm):
    rs, tip, _ = publish(arm, ParsedCommand(TORQUE_MODE, effort=np.zeros(7)))
    assert list(rs.O_T_EE_d) == list(tip.O_T_EE)


def test_state_fields_fill_every_field_of_franka_msgs_frankastate():
    from panda_sim.msg import FrankaState
    q = NEUTRAL_Q_RAD
    model = PandaDynamics()
    terms = _terms_at(q, model)
    est = SimpleNamespace(wrench_o=np.zeros(6), tau_ext_filtered_nm=np.zeros(7))
    contact = contact_flags(np.zeros(7), np.zeros(6), ContactThresholds().validated())
    f = fs.franka_state_fields(0.0, terms, RobotStatus(q_d_rad=q, dq_d_radps=np.zeros(7)),
                               T_flange_hand(False), terms.T_base_ee, est, contact,
                               fs.FrankaFrames(), (0.73, np.zeros(3), np.zeros((3, 3))),
                               ENVIRONMENT_ON_ROBOT, 1.0)
    assert set(f) == set(FrankaState.__slots__) - {"header"}
    for name, kind in zip(FrankaState.__slots__, FrankaState._slot_types):
        size = kind.partition("[")[2].rstrip("]")
        if size:
            assert len(f[name]) == int(size), name
