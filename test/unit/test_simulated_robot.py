"""The simulated controller box on the PyBullet arm, without ROS."""
import numpy as np
import pybullet
import pytest

from panda_sim.joint_command import TORQUE_MODE, ParsedCommand
from panda_sim.panda_model import NEUTRAL_Q_RAD, PANDA_LIMITS
from panda_sim.pybullet_arm import PyBulletWorld
from panda_sim.simulated_robot import (ERROR_JOINT_POSITION, ERROR_JOINT_REFLEX,
                                       ERROR_JOINT_VELOCITY, ROBOT_MODE_IDLE, ROBOT_MODE_MOVE,
                                       ROBOT_MODE_REFLEX, RobotParams, SimulatedRobot)

DT = 1e-3


@pytest.fixture
def sim():
    world = PyBulletWorld(time_step_s=DT)
    arm = world.add_arm()
    robot = SimulatedRobot(arm, DT)
    robot.reset(NEUTRAL_Q_RAD)
    yield world, arm, robot
    world.close()


def run(world, robot, seconds, t0=0.0, effort=None, push=None, arm=None):
    """Step for ``seconds``; with ``effort`` a fresh torque command every step."""
    n = int(round(seconds / DT))
    for k in range(n):
        now = t0 + k * DT
        if effort is not None:
            e = effort(now) if callable(effort) else effort
            robot.set_command(ParsedCommand(TORQUE_MODE, effort=np.asarray(e, float)), now)
        if push is not None:
            pybullet.applyExternalForce(arm.body, arm.hand_link, list(push),
                                        arm.link_pose("panda_hand")[:3, 3].tolist(),
                                        pybullet.WORLD_FRAME, physicsClientId=arm.client)
        robot.compute_torques(now)
        world.step()
        robot.check_limits()
    return t0 + n * DT


@pytest.mark.parametrize("q0", [NEUTRAL_Q_RAD, NEUTRAL_Q_RAD + [0.4, 0.3, -0.5, 0.6, 0.7, -0.4, 0.2]])
def test_zero_torque_command_holds_the_pose(sim, q0):
    world, arm, robot = sim
    robot.reset(q0)
    p0 = arm.T_base_ee()[:3, 3].copy()
    run(world, robot, 10.0, effort=np.zeros(7))
    assert robot.status.robot_mode == ROBOT_MODE_MOVE
    assert np.linalg.norm(arm.T_base_ee()[:3, 3] - p0) < 0.5e-3
    # gravity is really on: the applied torque carries the gravity load
    assert np.abs(robot.status.tau_applied_nm[1:4]).max() > 5.0


def test_torque_moves_the_arm_then_timeout_holds(sim):
    world, arm, robot = sim
    t = run(world, robot, 0.3, effort=[0, 0, 0, 0, 0, 0, 0.2])  # turn joint 7 slowly
    q_moving, dq = arm.joint_state()
    assert dq[6] > 0.2
    # commands stop: within the 0.2 s timeout the last command still applies, then the arm
    # holds where the hold began (it is braked back near that pose and comes to rest)
    t = run(world, robot, 0.15, t0=t)
    assert robot.status.robot_mode == ROBOT_MODE_MOVE
    t = run(world, robot, 0.1, t0=t)
    assert robot.status.robot_mode == ROBOT_MODE_IDLE
    q_hold = arm.joint_state()[0]
    run(world, robot, 1.0, t0=t)
    q_end, dq_end = arm.joint_state()
    assert np.abs(dq_end).max() < 1e-2
    assert np.abs(q_end - q_hold).max() < 0.05


def test_hold_before_any_command_resists_a_push(sim):
    world, arm, robot = sim
    p0 = arm.T_base_ee()[:3, 3].copy()
    run(world, robot, 1.0, push=[0, 0, -30.0], arm=arm)
    assert robot.status.robot_mode == ROBOT_MODE_IDLE
    assert np.linalg.norm(arm.T_base_ee()[:3, 3] - p0) < 0.03
    assert np.abs(arm.joint_state()[1]).max() < 1e-2


def test_joint_limit_crossing_is_a_reflex_that_brakes_and_holds(sim):
    world, arm, robot = sim
    # drive joint 4 up towards its upper limit (-0.0698 rad) from -2.356
    t = run(world, robot, 3.0, effort=lambda now: [0, 0, 0, 30.0, 0, 0, 0]
            if robot.status.robot_mode != ROBOT_MODE_REFLEX else np.zeros(7))
    st = robot.status
    assert st.robot_mode == ROBOT_MODE_REFLEX
    assert ERROR_JOINT_REFLEX in st.errors
    assert st.errors & {ERROR_JOINT_POSITION, ERROR_JOINT_VELOCITY}
    q, dq = arm.joint_state()
    assert np.abs(dq).max() < 0.05                  # braked
    assert q[3] < PANDA_LIMITS.q_max_rad[3] + 0.05   # never through the mechanical stop
    # commands are ignored in a reflex
    run(world, robot, 0.5, t0=t, effort=[0, 0, 0, -30.0, 0, 0, 0])
    assert np.abs(arm.joint_state()[0] - q).max() < 0.02
    assert robot.clear_reflex()
    assert robot.status.robot_mode == ROBOT_MODE_IDLE and not robot.status.errors
    assert ERROR_JOINT_REFLEX in robot.status.last_motion_errors


def test_torques_are_clipped_with_the_gravity_share(sim):
    world, arm, robot = sim
    # the controller box alone, without physics steps: the request ramps at 1 Nm per step up
    # to joint 7's 12 Nm, whatever part of it is gravity compensation
    robot.set_command(ParsedCommand(TORQUE_MODE, effort=np.array([0, 0, 0, 0, 0, 0, 500.0])), 0.0)
    for _ in range(30):
        robot.compute_torques(0.0)
    assert robot.status.tau_applied_nm[6] == pytest.approx(12.0)
    assert robot.status.torque_saturated[6]
    # and their rate: one step from rest can change by 1 Nm only
    robot.reset(NEUTRAL_Q_RAD)
    before = robot.status.tau_applied_nm.copy()
    run(world, robot, DT, effort=[0, 0, 0, 0, 0, 50.0, 0])
    assert robot.status.tau_applied_nm[5] - before[5] == pytest.approx(1.0, abs=1e-6)


def test_unphysical_parameter_lifts_limits_and_reflexes():
    world = PyBulletWorld(time_step_s=DT)
    arm = world.add_arm()
    robot = SimulatedRobot(arm, DT, RobotParams(lift_limits_unphysical=True))
    robot.reset(NEUTRAL_Q_RAD)
    run(world, robot, DT, effort=[0, 0, 0, 0, 0, 0, 40.0])
    assert robot.status.tau_applied_nm[6] > 39.0  # no clip, no rate limit
    for k in range(200):
        run(world, robot, DT, t0=k * DT, effort=[0, 0, 0, 0, 0, 0, 40.0])
        if abs(arm.joint_state()[1][6]) > 1.5 * PANDA_LIMITS.dq_max_radps[6]:
            break
    assert abs(arm.joint_state()[1][6]) > 1.5 * PANDA_LIMITS.dq_max_radps[6]
    assert robot.status.robot_mode == ROBOT_MODE_MOVE  # past dq_max, and no reflex
    world.close()
