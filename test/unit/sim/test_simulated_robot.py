"""The simulated controller box on the PyBullet arm, without ROS.

Everything runs in simulated time (no wall clock), so a loaded machine only makes it slower.
"""
import itertools

import numpy as np
import pybullet
import pytest

from panda_sim.sim.joint_command import (IMPEDANCE_MODE, MODE_NAMES, POSITION_MODE, TORQUE_MODE,
                                         VELOCITY_MODE, CommandRejection, ParsedCommand,
                                         parse_joint_command)
from panda_sim.model.panda_model import (ARM_JOINT_NAMES, NEUTRAL_Q_RAD, PANDA_LIMITS,
                                         friction_torque_nm)
from panda_sim.sim.pybullet_arm import PyBulletWorld
from panda_sim.model import robot_modes
from panda_sim.sim.simulated_robot import (ERROR_JOINT_POSITION, ERROR_JOINT_REFLEX,
                                           ERROR_JOINT_VELOCITY, REFERENCE_SPEED_MARGIN,
                                           RobotParams, SimulatedRobot)
from panda_sim.sim.contact_monitor import ContactThresholds
from panda_sim.sim.external_force_estimator import EstimatorParams
from panda_sim.sim.joint_trajectory import start_execution, validate_goal
from panda_sim.sim.world import SimWorld
from pushed_arm import PushedArm

DT = 1e-3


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
    assert robot.status.robot_mode == robot_modes.MOVE
    assert np.linalg.norm(arm.T_base_ee()[:3, 3] - p0) < 0.5e-3
    # gravity is really on: the applied torque carries the gravity load
    assert np.abs(robot.status.tau_applied_nm[1:4]).max() > 5.0


def test_torque_moves_the_arm_then_timeout_holds(sim):
    world, arm, robot = sim
    # the FCI rules: the last torque is reused until the timeout
    robot.params.fci_timing = True
    t = run(world, robot, 0.3, effort=[0, 0, 0, 0, 0, 0, 0.01])  # turn joint 7 slowly (I77 ~ 0.0067 kg m^2)
    q_moving, dq = arm.joint_state()
    assert dq[6] > 0.2
    # commands stop: within the 0.2 s timeout the last command still applies, then the arm
    # holds where the hold began (it is braked back near that pose and comes to rest)
    t = run(world, robot, 0.15, t0=t)
    assert robot.status.robot_mode == robot_modes.MOVE
    t = run(world, robot, 0.1, t0=t)
    assert robot.status.robot_mode == robot_modes.IDLE
    q_hold = arm.joint_state()[0]
    run(world, robot, 1.0, t0=t)
    q_end, dq_end = arm.joint_state()
    assert np.abs(dq_end).max() < 1e-2
    assert np.abs(q_end - q_hold).max() < 0.05


def test_hold_before_any_command_resists_a_push(sim):
    world, arm, robot = sim
    p0 = arm.T_base_ee()[:3, 3].copy()
    run(world, robot, 1.0, push=[0, 0, -30.0], arm=arm)
    assert robot.status.robot_mode == robot_modes.IDLE
    assert np.linalg.norm(arm.T_base_ee()[:3, 3] - p0) < 0.03
    assert np.abs(arm.joint_state()[1]).max() < 1e-2


def test_joint_limit_crossing_is_a_reflex_that_brakes_and_holds(sim):
    world, arm, robot = sim
    # drive joint 4 up towards its upper limit (-0.0698 rad) from -2.356
    t = run(world, robot, 3.0, effort=lambda now: [0, 0, 0, 30.0, 0, 0, 0]
            if robot.status.robot_mode != robot_modes.REFLEX else np.zeros(7))
    st = robot.status
    assert st.robot_mode == robot_modes.REFLEX
    assert ERROR_JOINT_REFLEX in st.errors
    assert st.errors & {ERROR_JOINT_POSITION, ERROR_JOINT_VELOCITY}
    q, dq = arm.joint_state()
    assert np.abs(dq).max() < 0.05                  # braked
    assert q[3] < PANDA_LIMITS.q_max_rad[3] + 0.05   # never through the mechanical stop
    # commands are ignored in a reflex
    run(world, robot, 0.5, t0=t, effort=[0, 0, 0, -30.0, 0, 0, 0])
    assert np.abs(arm.joint_state()[0] - q).max() < 0.02
    assert robot.clear_reflex()
    assert robot.status.robot_mode == robot_modes.IDLE and not robot.status.errors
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
    assert robot.status.robot_mode == robot_modes.MOVE  # past dq_max, and no reflex
    world.close()


# -- joint-space modes --------------------------------------------------------------------
DQ_MAX = PANDA_LIMITS.dq_max_radps
#: a pose change every joint can make from the neutral pose
DELTA = np.array([0.5, 0.3, -0.4, 0.5, 0.6, -0.5, 0.8])


def position(q):
    return ParsedCommand(POSITION_MODE, position=np.asarray(q, float))


def velocity(dq):
    return ParsedCommand(VELOCITY_MODE, velocity=np.asarray(dq, float))


def impedance(q, dq=np.zeros(7), effort=None):
    return ParsedCommand(IMPEDANCE_MODE, position=np.asarray(q, float),
                         velocity=np.asarray(dq, float),
                         effort=None if effort is None else np.asarray(effort, float))


def drive(world, arm, robot, seconds, command=None, t0=0.0, record=False):
    """Step for ``seconds``, sending ``command`` (a ParsedCommand or a function of time) each
    step. With ``record``: arrays of q, dq, EE linear velocity, motor torque, rate-saturated."""
    n = int(round(seconds / DT))
    rec = {k: [] for k in ("q", "dq", "v_ee", "tau_motor", "saturated")}
    for k in range(n):
        now = t0 + k * DT
        if command is not None:
            robot.set_command(command(now) if callable(command) else command, now)
        robot.compute_torques(now)
        world.step()
        robot.check_limits()
        if record:
            q, dq = arm.joint_state()
            rec["q"].append(q)
            rec["dq"].append(dq)
            rec["v_ee"].append(arm.ee_jacobian(q)[:3] @ dq)
            rec["tau_motor"].append(robot.status.tau_motor_nm.copy())
            rec["saturated"].append(robot.status.torque_saturated.any())
    t = t0 + n * DT
    return (t, {k: np.array(v) for k, v in rec.items()}) if record else t




def test_position_mode_reaches_the_joint_target(sim):
    world, arm, robot = sim
    target = NEUTRAL_Q_RAD + DELTA
    t = drive(world, arm, robot, 4.0, position(target))
    q = arm.joint_state()[0]
    st = robot.status
    assert st.robot_mode == robot_modes.MOVE and st.control_mode == POSITION_MODE
    assert not st.errors
    assert np.abs(q - target).max() < 1e-4
    np.testing.assert_allclose(st.q_d_rad, target, atol=1e-6)   # the reference is reported
    np.testing.assert_allclose(st.dq_d_radps, 0.0, atol=1e-6)
    # the EE is where the target pose puts it, to 1 mm
    p_reached = arm.T_base_ee()[:3, 3].copy()
    robot.reset(target)
    assert np.linalg.norm(arm.T_base_ee()[:3, 3] - p_reached) < 1e-3
    # tau_J_d is the controller's output without gravity (here: the whole request, unshaped)
    t = drive(world, arm, robot, 0.2, position(NEUTRAL_Q_RAD), t0=t)
    st = robot.status
    assert np.abs(st.tau_commanded_nm).max() > 0.5 and not st.torque_saturated.any()
    np.testing.assert_allclose(st.tau_commanded_nm + st.gravity_nm, st.tau_applied_nm, atol=1e-9)


@pytest.mark.parametrize("ratio", [0.2, 0.6])
def test_the_speed_ratio_bounds_the_joint_speed(sim, ratio):
    world, arm, robot = sim
    assert robot.speed_ratio == pytest.approx(0.3)     # panda_simulator's default
    assert robot.set_speed_ratio(ratio) == ratio
    # a long move: every joint reaches its cruise speed
    target = NEUTRAL_Q_RAD + np.array([2.0, 1.5, 2.0, 1.5, 2.0, 1.5, 2.0])
    _, rec = drive(world, arm, robot, 2.0, position(target), record=True)
    peak = np.abs(rec["dq"]).max(axis=0)
    assert np.all(peak <= ratio * DQ_MAX * (1 + 1e-6))
    assert np.all(peak >= 0.95 * ratio * DQ_MAX)   # and it is the ratio that bounds it
    assert not robot.status.errors


def test_speed_ratio_input_is_clamped_and_nan_is_refused(sim):
    world, arm, robot = sim
    assert robot.set_speed_ratio(2.0) == 1.0
    assert robot.set_speed_ratio(-0.5) == 0.0
    robot.set_speed_ratio(0.4)
    for bad in (float("nan"), float("inf"), "fast", None):
        with pytest.raises(ValueError, match="speed ratio"):
            robot.set_speed_ratio(bad)
        assert robot.speed_ratio == 0.4
    with pytest.raises(ValueError, match="speed_ratio"):
        RobotParams(speed_ratio=1.5)
    with pytest.raises(ValueError, match="timeout"):
        robot.set_command_timeout(float("nan"))


def test_speed_ratio_zero_stops_a_position_move_smoothly(sim):
    world, arm, robot = sim
    t = drive(world, arm, robot, 0.6, position(NEUTRAL_Q_RAD + DELTA))
    assert np.abs(arm.joint_state()[1]).max() > 0.2
    robot.set_speed_ratio(0.0)
    drive(world, arm, robot, 0.5, position(NEUTRAL_Q_RAD + DELTA), t0=t)
    assert np.abs(arm.joint_state()[1]).max() < 1e-3
    assert np.abs(arm.joint_state()[0] - (NEUTRAL_Q_RAD + DELTA)).max() > 0.05  # not there


def test_velocity_mode_tracks_the_commanded_velocity(sim):
    world, arm, robot = sim
    v = np.array([0.3, -0.2, 0.25, 0.3, -0.4, 0.3, 0.5])
    _, rec = drive(world, arm, robot, 1.0, velocity(v), record=True)
    steady = rec["dq"][500:]
    assert np.all(np.abs(steady - v) <= 0.02 * np.abs(v))
    np.testing.assert_allclose(robot.status.dq_d_radps, v, rtol=1e-6)
    assert not robot.status.errors


def test_velocity_beyond_the_limit_is_clipped_to_it(sim):
    world, arm, robot = sim
    v = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 10.0])
    _, rec = drive(world, arm, robot, 0.5, velocity(v), record=True)
    assert rec["dq"][-1][6] == pytest.approx(REFERENCE_SPEED_MARGIN * DQ_MAX[6], rel=1e-3)
    assert robot.status.robot_mode == robot_modes.MOVE and not robot.status.errors


@pytest.mark.parametrize("joint", range(7))
def test_impedance_mode_settles_at_tau_over_k_under_an_external_torque(joint):
    world = PyBulletWorld(time_step_s=DT)
    tau_ext = np.zeros(7)
    tau_ext[joint] = [4.0, -5.0, 5.0, 6.0, 1.5, -1.2, 0.6][joint]
    arm = PushedArm(world.add_arm(), np.zeros(7))
    robot = SimulatedRobot(arm, DT)
    robot.reset(NEUTRAL_Q_RAD)
    k = robot.params.impedance_stiffness_nmprad
    t = drive(world, arm, robot, 0.5, impedance(NEUTRAL_Q_RAD))
    assert np.abs(arm.joint_state()[0] - NEUTRAL_Q_RAD).max() < 1e-6   # at rest on target
    arm.tau_ext_nm = tau_ext
    drive(world, arm, robot, 3.0, impedance(NEUTRAL_Q_RAD), t0=t)
    q, dq = arm.joint_state()
    deflection = q - NEUTRAL_Q_RAD
    expected = tau_ext / k
    assert deflection[joint] == pytest.approx(expected[joint], rel=0.10)
    others = np.delete(np.arange(7), joint)
    assert np.abs(deflection[others]).max() < 0.1 * abs(expected[joint])
    assert np.abs(dq).max() < 1e-3
    world.close()


@pytest.mark.parametrize("feedforward", [False, True])
def test_impedance_effort_is_ignored_unless_feed_forward_is_asked_for(feedforward):
    """By default IMPEDANCE_MODE ignores the command's effort (panda_simulator's behaviour; a
    client reusing one message still carries its last torque command's effort): the arm sits
    on the commanded pose. With ``impedance_effort_feedforward`` the effort acts like an
    applied torque: the spring settles at effort / K."""
    world = PyBulletWorld(time_step_s=DT)
    arm = world.add_arm()
    robot = SimulatedRobot(arm, DT, RobotParams(impedance_effort_feedforward=feedforward))
    robot.reset(NEUTRAL_Q_RAD)
    ff = np.array([0.0, 0.0, 0.0, 6.0, 0.0, 0.0, 0.5])
    drive(world, arm, robot, 3.0, impedance(NEUTRAL_Q_RAD, effort=ff))
    deflection = arm.joint_state()[0] - NEUTRAL_Q_RAD
    world.close()
    k = robot.params.impedance_stiffness_nmprad
    if feedforward:
        assert deflection[3] == pytest.approx(ff[3] / k[3], rel=0.1)
        assert deflection[6] == pytest.approx(ff[6] / k[6], rel=0.1)
    else:   # 6 Nm would be 0.01 rad on joint 4, 0.5 Nm 0.01 rad on joint 7
        assert np.abs(deflection).max() < 1e-3


def test_impedance_reference_is_the_streamed_command(sim):
    world, arm, robot = sim
    v = np.array([0.2, -0.1, 0.15, 0.2, -0.3, 0.25, 0.4])
    cmd = lambda now: impedance(NEUTRAL_Q_RAD + v * now, v)   # starts at the arm's state
    t, rec = drive(world, arm, robot, 1.0, cmd, record=True)
    np.testing.assert_allclose(robot.status.q_d_rad, NEUTRAL_Q_RAD + v * (t - DT), atol=1e-9)
    np.testing.assert_allclose(robot.status.dq_d_radps, v, atol=1e-9)
    assert np.abs(rec["q"][-1] - (NEUTRAL_Q_RAD + v * t)).max() < 0.01   # a spring's lag
    # entering from a pose away from the command: the reference starts at the arm and gets
    # to the command within its speed bound
    robot.reset(NEUTRAL_Q_RAD + 0.2)
    drive(world, arm, robot, 0.001, impedance(NEUTRAL_Q_RAD))
    np.testing.assert_allclose(robot.status.q_d_rad, NEUTRAL_Q_RAD + 0.2, atol=1e-12)
    drive(world, arm, robot, 2.0, impedance(NEUTRAL_Q_RAD))
    np.testing.assert_allclose(robot.status.q_d_rad, NEUTRAL_Q_RAD, atol=1e-12)


# -- mode switches --------------------------------------------------------------------------
V_MOVE = np.array([0.3, -0.2, 0.3, 0.25, -0.3, 0.3, 0.4])


def moving_command(mode):
    """A command that keeps the arm moving in ``mode``."""
    return {POSITION_MODE: lambda now: position(NEUTRAL_Q_RAD + 2.0 * V_MOVE),
            VELOCITY_MODE: lambda now: velocity(V_MOVE),
            IMPEDANCE_MODE: lambda now: impedance(NEUTRAL_Q_RAD + V_MOVE * now, V_MOVE),
            TORQUE_MODE: lambda now: ParsedCommand(TORQUE_MODE,
                                                   effort=np.array([1.5, 0, 1.0, 0.5, 0, 0, 0])),
            }[mode]


def new_command(mode):
    """A command for the mode switched to, unrelated to the current motion."""
    return {POSITION_MODE: position(NEUTRAL_Q_RAD - 0.3 * V_MOVE),
            VELOCITY_MODE: velocity(-0.5 * V_MOVE),
            IMPEDANCE_MODE: impedance(NEUTRAL_Q_RAD),
            TORQUE_MODE: ParsedCommand(TORQUE_MODE, effort=np.zeros(7))}[mode]


MODES = (POSITION_MODE, VELOCITY_MODE, TORQUE_MODE, IMPEDANCE_MODE)


@pytest.mark.parametrize("before,after", list(itertools.permutations(MODES, 2)),
                         ids=lambda m: MODE_NAMES[m].split("_")[0])
def test_switching_modes_mid_motion_does_not_jerk_the_arm(sim, before, after):
    world, arm, robot = sim
    t, rec0 = drive(world, arm, robot, 0.4, moving_command(before), record=True)
    assert np.linalg.norm(rec0["v_ee"][-1]) > 0.03             # really moving
    _, rec1 = drive(world, arm, robot, 0.1, new_command(after), t0=t, record=True)
    assert robot.status.control_mode == after and not robot.status.errors
    tau = np.vstack((rec0["tau_motor"], rec1["tau_motor"]))
    # the drive's rate limit is kept through the switch
    assert np.abs(np.diff(tau, axis=0)).max() <= PANDA_LIMITS.dtau_max_nmps.max() * DT + 1e-9
    # the request is continuous: the rate limiter does not have to catch up for long (only
    # a user's effort appearing or vanishing at TORQUE_MODE is a torque step)
    assert rec1["saturated"].sum() <= 5
    # no EE velocity jump: the per-step change right at the switch is at most 1.5 mm/s more
    # than just before it, and the new motion builds up gradually: within 6 m/s^2 for 20 ms
    v = np.vstack((rec0["v_ee"], rec1["v_ee"]))
    dv = np.linalg.norm(np.diff(v, axis=0), axis=1)            # m/s per step
    k = len(rec0["v_ee"]) - 1                                  # dv[k]: first step after switch
    assert dv[k:k + 5].max() <= dv[k - 20:k].max() + 1.5e-3
    assert dv[k:k + 20].max() <= 6.0 * DT


def test_entering_a_mode_from_the_timeout_hold_is_bumpless(sim):
    world, arm, robot = sim
    t = drive(world, arm, robot, 0.5, position(NEUTRAL_Q_RAD + DELTA))
    t = drive(world, arm, robot, 0.5, t0=t)                     # timed out: holds
    assert robot.status.robot_mode == robot_modes.IDLE
    q_hold = arm.joint_state()[0]
    t = drive(world, arm, robot, 0.001, velocity(np.zeros(7)), t0=t)
    np.testing.assert_allclose(robot.status.q_d_rad, q_hold, atol=1e-5)


# -- user stop ------------------------------------------------------------------------------
def test_user_stop_brakes_holds_and_release_does_not_resume_the_old_command(sim):
    world, arm, robot = sim
    far = NEUTRAL_Q_RAD + DELTA
    t = drive(world, arm, robot, 0.5, position(far))
    assert np.abs(arm.joint_state()[1]).max() > 0.2
    assert robot.set_user_stop(True)
    assert not robot.set_user_stop(True)                       # no change
    assert robot.status.robot_mode == robot_modes.USER_STOPPED
    q_pressed = arm.joint_state()[0]
    t = drive(world, arm, robot, 1.0, t0=t)
    q_stop, dq = arm.joint_state()
    assert np.abs(dq).max() < 0.01                              # braked
    assert np.abs(q_stop - q_pressed).max() < 0.02              # held where it was pressed
    # commands are ignored, recovery is refused while the stop is active
    assert not robot.set_command(position(far), t)
    t = drive(world, arm, robot, 0.5, position(far), t0=t)
    assert robot.status.robot_mode == robot_modes.USER_STOPPED and not robot.status.commanding
    assert np.abs(arm.joint_state()[0] - q_stop).max() < 1e-3
    assert not robot.clear_reflex()
    # released: IDLE, holding the pose, not going back to the old target
    assert robot.set_user_stop(False)
    assert robot.status.robot_mode == robot_modes.IDLE
    t = drive(world, arm, robot, 1.0, t0=t)
    assert np.abs(arm.joint_state()[0] - q_stop).max() < 1e-3
    # error recovery after the release is accepted (franka_ros clients call it) ...
    assert robot.clear_reflex()
    assert not robot.clear_reflex()                             # ... once; nothing left
    assert robot.status.robot_mode == robot_modes.IDLE
    # and new commands move the arm again, without a jump
    t = drive(world, arm, robot, 4.0, position(far), t0=t)
    assert np.abs(arm.joint_state()[0] - far).max() < 1e-4


def drive_into_joint4_upper_limit(world, arm, robot):
    """VELOCITY_MODE at 1 rad/s up joint 4 until the position-limit reflex; returns the time."""
    push = velocity([0, 0, 0, 1.0, 0, 0, 0])
    t = 0.0
    while robot.status.robot_mode != robot_modes.REFLEX and t < 5.0:
        t = drive(world, arm, robot, 0.01, push, t0=t)
    assert robot.status.errors == {ERROR_JOINT_POSITION, ERROR_JOINT_REFLEX}
    return t


def test_user_stop_keeps_pending_errors_and_release_returns_to_reflex(sim):
    world, arm, robot = sim
    drive_into_joint4_upper_limit(world, arm, robot)
    robot.set_user_stop(True)
    assert robot.status.robot_mode == robot_modes.USER_STOPPED and robot.status.errors
    assert not robot.clear_reflex()
    robot.set_user_stop(False)
    assert robot.status.robot_mode == robot_modes.REFLEX
    assert robot.clear_reflex()
    assert robot.status.robot_mode == robot_modes.IDLE
    assert ERROR_JOINT_POSITION in robot.status.last_motion_errors


def test_reset_keeps_an_active_user_stop(sim):
    world, arm, robot = sim
    robot.set_user_stop(True)
    robot.reset(NEUTRAL_Q_RAD)
    assert robot.status.robot_mode == robot_modes.USER_STOPPED
    assert not robot.set_command(velocity(np.ones(7)), 0.0)


def test_after_a_position_reflex_recovery_the_arm_can_leave_the_limit(sim):
    world, arm, robot = sim
    t = drive_into_joint4_upper_limit(world, arm, robot)
    t = drive(world, arm, robot, 2.0, t0=t)
    assert arm.joint_state()[0][3] > PANDA_LIMITS.q_max_rad[3]  # held beyond the limit
    assert robot.clear_reflex()
    t = drive(world, arm, robot, 0.5, t0=t)                     # pulled back inside, no reflex
    assert robot.status.robot_mode == robot_modes.IDLE and not robot.status.errors
    assert arm.joint_state()[0][3] <= PANDA_LIMITS.q_max_rad[3]
    drive(world, arm, robot, 4.0, position(NEUTRAL_Q_RAD), t0=t)
    assert not robot.status.errors
    assert np.abs(arm.joint_state()[0] - NEUTRAL_Q_RAD).max() < 1e-4


def test_hold_where_joint_axes_line_up_does_not_chatter(sim):
    world, arm, robot = sim
    q0 = NEUTRAL_Q_RAD.copy()
    q0[1] = 0.0                       # joints 1 and 3 coaxial
    robot.reset(q0)
    _, rec = drive(world, arm, robot, 1.0, record=True)
    assert np.abs(np.diff(rec["tau_motor"][500:], axis=0)).max() < 1e-3   # quiet
    assert np.abs(rec["dq"][-1]).max() < 1e-4


# -- command validation in the loop ---------------------------------------------------------
def test_out_of_limit_positions_are_rejected_before_the_robot(sim):
    world, arm, robot = sim
    q = NEUTRAL_Q_RAD.copy()
    q[3] = 0.5                                     # joint 4's limit is -0.0698
    out = parse_joint_command(POSITION_MODE, ARM_JOINT_NAMES, position=q)
    assert isinstance(out, CommandRejection) and out.kind == "position_limits"
    # a ParsedCommand made by hand beyond the limits: approached to the limit, no reflex
    drive(world, arm, robot, 4.0, position(q))
    assert not robot.status.errors
    assert arm.joint_state()[0][3] == pytest.approx(PANDA_LIMITS.q_max_rad[3], abs=1e-4)
    assert arm.joint_state()[0][3] <= PANDA_LIMITS.q_max_rad[3]


def test_a_command_missing_its_arrays_is_a_caller_error(sim):
    _, _, robot = sim
    with pytest.raises(ValueError, match="parse_joint_command"):
        robot.set_command(ParsedCommand(POSITION_MODE, velocity=np.zeros(7)), 0.0)
    with pytest.raises(ValueError):
        robot.set_command(ParsedCommand(42, effort=np.zeros(7)), 0.0)


# -- friction and torque sensor -------------------------------------------------------------
def coast(friction):
    """Spin joint 7 up to 1 rad/s in VELOCITY_MODE, then let it coast in TORQUE_MODE."""
    world = PyBulletWorld(time_step_s=DT)
    arm = world.add_arm()
    robot = SimulatedRobot(arm, DT, RobotParams(friction=friction))
    robot.reset(NEUTRAL_Q_RAD)
    t = drive(world, arm, robot, 0.6, velocity([0, 0, 0, 0, 0, 0, 1.0]))
    dq0 = arm.joint_state()[1][6]
    zero = ParsedCommand(TORQUE_MODE, effort=np.zeros(7))
    t, rec = drive(world, arm, robot, 0.5, zero, t0=t, record=True)
    st = robot.status
    world.close()
    return dq0, rec["dq"][:, 6], st


def test_friction_decelerates_a_coasting_joint_and_is_off_by_default():
    assert RobotParams().friction is False
    dq0, dq7, st = coast(friction=False)
    assert dq0 == pytest.approx(1.0, rel=0.02)
    assert dq7.min() > 0.97 * dq0                       # no friction: it keeps turning
    np.testing.assert_array_equal(st.tau_applied_nm, st.tau_motor_nm)
    dq0, dq7, st = coast(friction=True)
    assert dq0 == pytest.approx(1.0, rel=0.02)          # the controller overcame friction
    assert dq7[-1] < 0.6 * dq0                           # coasting, friction slows it down
    assert np.all(np.diff(dq7) < 0)


def test_the_link_gets_the_motor_torque_minus_friction():
    world = PyBulletWorld(time_step_s=DT)
    arm = world.add_arm()
    robot = SimulatedRobot(arm, DT, RobotParams(friction=True))
    robot.reset(NEUTRAL_Q_RAD)
    t = drive(world, arm, robot, 0.5, velocity(V_MOVE))
    dq = arm.joint_state()[1]
    robot.set_command(velocity(V_MOVE), t)
    tau = robot.compute_torques(t)
    st = robot.status
    np.testing.assert_allclose(st.tau_applied_nm, st.tau_motor_nm - friction_torque_nm(dq))
    np.testing.assert_array_equal(tau, st.tau_applied_nm)
    assert np.all(np.sign(st.tau_motor_nm - st.tau_applied_nm) == np.sign(dq))
    world.close()


def hold_with_noise(std, seed=0, seconds=2.0):
    world = PyBulletWorld(time_step_s=DT)
    arm = world.add_arm()
    robot = SimulatedRobot(arm, DT, RobotParams(torque_sensor_noise_std_nm=std,
                                                torque_sensor_noise_seed=seed))
    robot.reset(NEUTRAL_Q_RAD)
    measured, applied = [], []
    for k in range(int(seconds / DT)):
        robot.set_command(velocity(V_MOVE if k < 500 else np.zeros(7)), k * DT)
        robot.compute_torques(k * DT)
        world.step()
        measured.append(robot.status.tau_measured_nm.copy())
        applied.append(robot.status.tau_applied_nm.copy())
    world.close()
    return np.array(measured), np.array(applied)


def test_torque_sensor_noise_has_the_set_std_and_does_not_touch_the_motion():
    assert RobotParams().torque_sensor_noise_std_nm == 0.0
    measured0, applied0 = hold_with_noise(0.0)
    np.testing.assert_array_equal(measured0, applied0)    # off: the sensor reads the truth
    measured, applied = hold_with_noise(0.3)
    np.testing.assert_array_equal(applied, applied0)      # the motion is the same
    noise = measured - applied
    np.testing.assert_allclose(noise.std(axis=0), 0.3, rtol=0.2)
    assert np.abs(noise.mean(axis=0)).max() < 0.05
    again, _ = hold_with_noise(0.3)
    np.testing.assert_array_equal(again, measured)        # reproducible from its seed
    other, _ = hold_with_noise(0.3, seed=1)
    assert np.abs(other - measured).max() > 0.1


# -- the desired end-effector pose (RobotState's O_T_EE_d) -------------------------------------
@pytest.fixture
def sim_arm():
    """A SimWorld with one arm (plant, model, controller box) at the neutral pose, 1 kHz."""
    world = SimWorld(DT)
    arm = world.add_arm(RobotParams(), EstimatorParams(), ContactThresholds().validated())
    arm.reset(NEUTRAL_Q_RAD)
    calls = []
    fk = arm.model.T_base_ee
    arm.model.T_base_ee = lambda q: calls.append(1) or fk(q)   # counts the extra kinematics
    arm.fk_uncounted = fk
    yield world, arm, calls
    world.close()


def step_world(world, arm, n, command=None):
    """``n`` steps, ``command`` (a ParsedCommand or a function of time) sent before each;
    the desired pose is asked for after each step, as every published state asks for it.
    Returns the last one."""
    for _ in range(n):
        if command is not None:
            now = world.sim_time_s
            arm.robot.set_command(command(now) if callable(command) else command, now)
        world.step()
        T_d = arm.T_base_ee_d
    return T_d


def fk(arm, q):
    """The model's kinematics of ``q``, not counted."""
    return arm.fk_uncounted(q)


@pytest.mark.parametrize("make", [position, impedance], ids=["POSITION", "IMPEDANCE"])
def test_desired_ee_pose_is_the_kinematics_of_the_commanded_position(sim_arm, make):
    world, arm, calls = sim_arm
    target = NEUTRAL_Q_RAD + 0.3 * DELTA
    T_d = step_world(world, arm, 100, make(target))
    np.testing.assert_allclose(T_d, fk(arm, target), atol=1e-9)
    # the measured pose is the state's own, still far from the target
    T = arm.terms.T_base_ee
    np.testing.assert_allclose(T, fk(arm, arm.terms.q_rad), atol=1e-9)
    assert np.linalg.norm(T[:3, 3] - T_d[:3, 3]) > 0.02
    # the kinematics ran once for the command, not once per state
    assert len(calls) == 1
    # a new target (close by: a jump of an impedance command is a jump of its spring)
    target2 = target + [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.02]
    T_d = step_world(world, arm, 10, make(target2))
    assert arm.robot.status.robot_mode == robot_modes.MOVE
    np.testing.assert_allclose(T_d, fk(arm, target2), atol=1e-9)
    assert len(calls) == 2                             # once more


def test_desired_ee_pose_is_the_measured_one_under_torque_commands(sim_arm):
    world, arm, calls = sim_arm
    T_d = step_world(world, arm, 50, ParsedCommand(TORQUE_MODE, effort=np.r_[np.zeros(6), 0.05]))
    assert arm.robot.status.robot_mode == robot_modes.MOVE
    assert T_d is arm.terms.T_base_ee    # the state's measured pose, no kinematics of its own
    assert calls == []


def test_desired_ee_pose_of_the_hold_is_where_the_hold_began(sim_arm):
    world, arm, calls = sim_arm
    # before any command: the pose the arm was reset to, held
    T_d = step_world(world, arm, 20)
    np.testing.assert_allclose(T_d, fk(arm, NEUTRAL_Q_RAD), atol=1e-9)
    assert np.linalg.norm(T_d[:3, 3] - arm.terms.T_base_ee[:3, 3]) < 1e-3
    # a torque stream that stops: the hold begins where the arm is then
    step_world(world, arm, 200, ParsedCommand(TORQUE_MODE, effort=np.r_[np.zeros(6), 0.02]))
    q_left = arm.terms.q_rad.copy()
    T_d = step_world(world, arm, 400)
    assert arm.robot.status.robot_mode == robot_modes.IDLE
    q_hold = arm.robot.status.q_d_rad
    assert np.abs(q_hold - q_left).max() < 0.02       # the hold began about there
    np.testing.assert_allclose(T_d, fk(arm, q_hold), atol=1e-9)
    assert len(calls) == 2                             # once per hold


def test_desired_ee_pose_follows_a_velocity_reference(sim_arm):
    world, arm, calls = sim_arm
    T_d = step_world(world, arm, 100, velocity(np.r_[0.0, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0]))
    st = arm.robot.status
    assert st.control_mode == VELOCITY_MODE and st.dq_d_radps[3] > 0.1
    np.testing.assert_allclose(T_d, fk(arm, st.q_d_rad), atol=1e-9)
    assert len(calls) > 50                             # the reference moves every step


def test_desired_ee_pose_of_a_trajectory_is_its_reference(sim_arm):
    world, arm, calls = sim_arm
    q0 = arm.terms.q_rad
    target = q0 + 0.2 * DELTA
    goal = validate_goal(list(ARM_JOINT_NAMES), [1e-4, 1.0], [q0.tolist(), target.tolist()],
                         [[1e-4] * 7] * 2)
    now = world.sim_time_s
    assert arm.robot.set_trajectory(start_execution(goal, None, now, q0, np.zeros(7)), now)
    T_d = step_world(world, arm, 300)
    st = arm.robot.status
    assert st.control_mode == POSITION_MODE
    assert np.abs(st.q_d_rad - q0).max() > 0.01 and np.abs(st.q_d_rad - target).max() > 0.01
    np.testing.assert_allclose(T_d, fk(arm, st.q_d_rad), atol=1e-9)


def test_the_extra_kinematics_leaves_the_states_model_terms_alone(sim_arm):
    world, arm, _ = sim_arm
    step_world(world, arm, 20, position(NEUTRAL_Q_RAD + 0.3 * DELTA))
    t = arm.terms
    before = [a.copy() for a in (t.T_base_ee, t.jacobian_ee, t.mass_matrix, t.gravity_nm)]
    arm.model.T_base_ee(NEUTRAL_Q_RAD - 0.3 * DELTA)
    for a, b in zip(before, (t.T_base_ee, t.jacobian_ee, t.mass_matrix, t.gravity_nm)):
        np.testing.assert_array_equal(a, b)
