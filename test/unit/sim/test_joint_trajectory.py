"""Trajectory goals: validation, the sampled reference, the result decision, and the controller
box following one (control_msgs FollowJointTrajectory semantics, franka_interface_compat.md)."""
import numpy as np
import pytest

from panda_sim.sim.joint_trajectory import (DEFAULT_PATH_TOLERANCE_RAD, GOAL_TOLERANCE_VIOLATED,
                                            INVALID_GOAL, INVALID_JOINTS, PATH_TOLERANCE_VIOLATED,
                                            SUCCESSFUL, Outcome, start_execution, validate_goal)
from panda_sim.model.panda_model import ARM_JOINT_NAMES, NEUTRAL_Q_RAD
from panda_sim.model import robot_modes

Q0 = np.asarray(NEUTRAL_Q_RAD, float)
Q1 = Q0 + np.array([0.3, -0.2, 0.25, 0.3, -0.3, 0.2, 0.4])
ZERO = np.zeros(7)


def goal(times=(1e-4, 2.0), points=(Q0, Q1), velocities=None, names=ARM_JOINT_NAMES, **kw):
    velocities = velocities or [[1e-4] * 7] * len(points)
    return validate_goal(list(names), list(times), [list(p) for p in points], velocities, **kw)


def test_any_joint_order_is_reordered():
    names = list(reversed(ARM_JOINT_NAMES))
    g = goal(points=(Q0[::-1], Q1[::-1]), names=names)
    assert np.allclose(g.positions_rad[1], Q1)


@pytest.mark.parametrize("names", [ARM_JOINT_NAMES[:6], list(ARM_JOINT_NAMES[:6]) * 2 + ["x"],
                                   list(ARM_JOINT_NAMES[:6]) + ["panda_joint1"]])
def test_wrong_joints_are_invalid_joints(names):
    out = goal(names=names)
    assert isinstance(out, Outcome) and out.code == INVALID_JOINTS


@pytest.mark.parametrize("kw", [dict(times=()), dict(times=(1.0, 1.0)),
                                dict(points=(Q0, Q1 + 10.0)),
                                dict(points=(Q0, [np.nan] * 7)),
                                dict(velocities=[[0.0] * 3, [0.0] * 7]),
                                dict(goal_time_tolerance_s=-1.0),
                                dict(goal_tolerance=[("nope", 0.1)])])
def test_bad_goals_are_invalid_goal(kw):
    if "times" in kw and not kw["times"]:
        kw["points"] = ()
    out = goal(**kw)
    assert isinstance(out, Outcome) and out.code == INVALID_GOAL


def test_reference_starts_from_the_measured_state_and_is_smooth():
    g = goal()
    q_now = Q0 + 0.01
    ex = start_execution(g, start_s=10.0, now_s=10.01, q=q_now, dq=ZERO)  # late: drop point 0
    q_d, dq_d, _ = ex.reference(10.01, q_now, ZERO)
    assert np.allclose(q_d, q_now) and np.allclose(dq_d, 0.0)
    ts = np.arange(10.01, 12.0, 1e-3)
    qs = np.array([ex.reference(t, q_now, ZERO)[0] for t in ts])
    assert np.max(np.abs(np.diff(qs, axis=0))) < 1e-3       # continuous, no jump
    assert np.allclose(ex.reference(12.0, Q1, ZERO)[0], Q1)


def test_future_start_holds_until_then():
    ex = start_execution(goal(), start_s=5.0, now_s=4.0, q=Q0, dq=ZERO)
    assert np.allclose(ex.reference(4.5, Q0, ZERO)[0], Q0)
    assert ex.t_end_s == pytest.approx(7.0)


def test_every_point_in_the_past_is_invalid():
    out = start_execution(goal(), start_s=0.0, now_s=5.0, q=Q0, dq=ZERO)
    assert isinstance(out, Outcome) and out.code == INVALID_GOAL


def test_success_at_the_end_within_the_goal_tolerance():
    g = goal(goal_tolerance=[(n, 1e-3) for n in ARM_JOINT_NAMES], goal_time_tolerance_s=0.1)
    ex = start_execution(g, None, 0.0, Q0, ZERO)
    ex.reference(1.0, ex.reference(1.0, Q0, ZERO)[0], ZERO)
    assert ex.outcome is None
    ex.reference(2.05, Q1 + 5e-3, ZERO)     # not there yet, within goal_time_tolerance
    assert ex.outcome is None
    ex.reference(2.06, Q1 + 5e-4, ZERO)
    assert ex.outcome.code == SUCCESSFUL


def test_goal_tolerance_violated_after_the_goal_time_tolerance():
    g = goal(goal_tolerance=[("panda_joint3", 1e-3)], goal_time_tolerance_s=0.1)
    ex = start_execution(g, None, 0.0, Q0, ZERO)
    ex.reference(2.2, Q1 + 0.01, ZERO)
    assert ex.outcome.code == GOAL_TOLERANCE_VIOLATED and "panda_joint3" in ex.outcome.message


def test_path_tolerance_default_and_given():
    ex = start_execution(goal(), None, 0.0, Q0, ZERO)
    q_d = ex.reference(1.0, Q0, ZERO)[0]
    ex.reference(1.0, q_d + DEFAULT_PATH_TOLERANCE_RAD * 0.9, ZERO)
    assert ex.outcome is None
    ex.reference(1.0, q_d + DEFAULT_PATH_TOLERANCE_RAD * 1.1, ZERO)
    assert ex.outcome.code == PATH_TOLERANCE_VIOLATED
    ex = start_execution(goal(path_tolerance=[(n, -1.0) for n in ARM_JOINT_NAMES]), None, 0.0,
                         Q0, ZERO)
    ex.reference(1.0, Q0 + 1.0, ZERO)
    assert ex.outcome is None           # negative: no limit


def test_abort_once():
    ex = start_execution(goal(), None, 0.0, Q0, ZERO)
    ex.abort("reflex")
    ex.abort("other")
    assert ex.outcome.code == PATH_TOLERANCE_VIOLATED and ex.outcome.message == "reflex"


def _step(world, robot, t):
    robot.compute_torques(t)
    world.step()
    robot.check_limits()


def test_the_controller_box_follows_a_trajectory_and_holds_its_end(sim):
    world, arm, robot = sim
    g = goal(times=(1e-4, 2.0), goal_tolerance=[(n, 1e-3) for n in ARM_JOINT_NAMES],
             goal_time_tolerance_s=0.1)
    ex = start_execution(g, None, 0.0, *arm.joint_state())
    assert robot.set_trajectory(ex, 0.0)
    t, worst = 0.0, 0.0
    for _ in range(2600):
        _step(world, robot, t)
        q = arm.joint_state()[0]
        worst = max(worst, float(np.max(np.abs(robot.status.q_d_rad - q))))
        t += 1e-3
    assert ex.outcome is not None and ex.outcome.code == SUCCESSFUL
    assert np.max(np.abs(arm.joint_state()[0] - Q1)) < 1e-3
    assert worst < 1e-2                       # tracked, model = plant
    assert robot.status.robot_mode == robot_modes.MOVE
    assert robot.command_info(t)[0] == 1      # reported as POSITION_MODE


def test_a_user_stop_aborts_the_trajectory_and_brakes(sim):
    world, arm, robot = sim
    ex = start_execution(goal(), None, 0.0, *arm.joint_state())
    robot.set_trajectory(ex, 0.0)
    for k in range(300):
        _step(world, robot, k * 1e-3)
    robot.set_user_stop(True)
    assert ex.outcome.code == PATH_TOLERANCE_VIOLATED
    assert robot.command_info(0.3)[0] is None
    robot.set_user_stop(False)   # released: a new trajectory is followed again
    assert robot.set_trajectory(start_execution(goal(), None, 0.3, *arm.joint_state()), 0.3)


def test_hold_here_aborts(sim):
    world, arm, robot = sim
    ex = start_execution(goal(), None, 0.0, *arm.joint_state())
    robot.set_trajectory(ex, 0.0)
    robot.hold_here()
    assert ex.outcome is not None and robot.command_info(0.0)[0] is None
