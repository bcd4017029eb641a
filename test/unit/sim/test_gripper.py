"""The hand's core (panda_sim.sim.gripper) on a scripted finger model, and on the PyBullet plant
grasping a 0.2 kg box by friction and carrying it (no ROS)."""
import math

import numpy as np
import pytest

from panda_sim.sim.contact_monitor import ContactThresholds
from panda_sim.sim.external_force_estimator import EstimatorParams
from panda_sim.sim.gripper import Gripper, GripperOutcome, GripperParams, GripperTask
from panda_sim.sim.joint_trajectory import start_execution, validate_goal
from panda_sim.model.panda_model import ARM_JOINT_NAMES, NEUTRAL_Q_RAD
from panda_sim.sim.world import SimWorld
from panda_sim.sim.simulated_robot import RobotParams

DT = 1e-3


def run(gripper, task, width_m, block_at_m=None, steps=5000, t0=0.0):
    """Step ``gripper`` on ideal fingers that follow the drive within a step, stopped by an
    object at ``block_at_m`` (closing); returns the final width."""
    w, rate, t = width_m, 0.0, t0
    target = width_m
    for _ in range(steps):
        drive = gripper.update(t, w, rate)
        if drive is not None:
            target = drive.width_m
        w_next = target if block_at_m is None else max(target, block_at_m)
        rate, w = (w_next - w) / DT, w_next
        t += DT
        if task.done:
            break
    return w


def test_move_reaches_its_width_at_its_speed():
    g = Gripper(width_m=0.08)
    task = g.move(0.02, 0.05, 0.0, 0.08)
    assert isinstance(task, GripperTask)
    assert task.reference_m(0.5) == pytest.approx(0.08 - 0.025)
    w = run(g, task, 0.08)
    assert task.outcome.success and task.outcome.completed and w == pytest.approx(0.02)
    assert task.outcome.error == ""


def test_move_blocked_fails_and_holds_where_it_is():
    g = Gripper(width_m=0.08)
    task = g.move(0.0, 0.1, 0.0, 0.08)
    run(g, task, 0.08, block_at_m=0.05)
    assert not task.outcome.success and not task.outcome.completed
    assert "blocked" in task.outcome.error
    assert g._drive.width_m == pytest.approx(0.05)


def test_grasp_within_epsilon_succeeds_and_keeps_squeezing():
    g = Gripper(width_m=0.08)
    task = g.grasp(0.05, 0.1, 20.0, 0.005, 0.005, 0.0, 0.08)
    w = run(g, task, 0.08, block_at_m=0.0503)
    assert task.outcome.success and task.outcome.completed
    assert w == pytest.approx(0.0503)
    assert g._drive.force_n == 20.0 and g._drive.width_m == 0.0   # squeezing on


@pytest.mark.parametrize("block_at_m,success", [(0.0455, True), (0.0445, False),
                                                 (0.0545, True), (0.0555, False),
                                                 (None, False)])
def test_grasp_judges_the_settled_width_by_libfrankas_rule(block_at_m, success):
    """width - inner < d < width + outer, here (0.045, 0.055); None: nothing in the way."""
    g = Gripper(width_m=0.08)
    task = g.grasp(0.05, 0.1, 10.0, 0.005, 0.005, 0.0, 0.08)
    run(g, task, 0.08, block_at_m=block_at_m)
    assert task.outcome.completed and task.outcome.success == success
    if not success:
        assert "not within" in task.outcome.error


def test_closing_on_nothing_is_a_successful_grasp_of_zero():
    """FRI's close(): a grasp of about 0 with nothing in the way closes the hand."""
    g = Gripper(width_m=0.08)
    task = g.grasp(0.001, 0.05, 0.1, 0.005, 0.005, 0.0, 0.08)
    w = run(g, task, 0.08)
    assert task.outcome.success and w == pytest.approx(0.0)


def test_open_beyond_the_travel_is_clamped_and_judged_there():
    g = Gripper(width_m=0.03)
    task = g.move(0.2, 0.5, 0.0, 0.03)
    assert task.target_width_m == 0.08 and task.speed_mps == GripperParams().max_speed_mps
    assert run(g, task, 0.03) == pytest.approx(0.08) and task.outcome.success


def test_homing_opens_fully():
    g = Gripper(width_m=0.01)
    task = g.homing(0.0, 0.01)
    assert run(g, task, 0.01) == pytest.approx(0.08) and task.outcome.success


def test_grasp_force_is_clamped_to_the_hands_continuous_force():
    g = Gripper()
    assert g.grasp(0.05, 0.1, 500.0, 0.005, 0.005, 0.0, 0.08).force_n == 70.0


@pytest.mark.parametrize("args", [(float("nan"), 0.1), (-0.01, 0.1), (0.04, 0.0),
                                  (0.04, -1.0), ("wide", 0.1), (0.04, float("inf"))])
def test_bad_move_is_refused_and_changes_nothing(args):
    g = Gripper(width_m=0.08)
    before = g._drive
    out = g.move(*args, 0.0, 0.08)
    assert isinstance(out, GripperOutcome) and not out.success and not out.completed
    assert "refused" in out.error
    assert g.task is None and g._drive == before


@pytest.mark.parametrize("field", [2, 3, 4])
def test_bad_grasp_is_refused(field):
    args = [0.05, 0.1, 20.0, 0.005, 0.005]
    args[field] = -1.0
    out = Gripper().grasp(*args, 0.0, 0.08)
    assert isinstance(out, GripperOutcome) and not out.success


def test_stop_ends_the_running_command_and_holds():
    g = Gripper(width_m=0.08)
    task = g.move(0.0, 0.1, 0.0, 0.08)
    run(g, task, 0.08, steps=100)
    out = g.stop(0.07)
    assert out.success and out.completed
    assert not task.outcome.success and "stopped" in task.outcome.error
    assert g._drive.width_m == 0.07 and not g.busy


def test_a_new_command_replaces_the_running_one():
    g = Gripper(width_m=0.08)
    first = g.move(0.0, 0.1, 0.0, 0.08)
    second = g.move(0.08, 0.1, 0.01, 0.079)
    assert not first.outcome.success and "replaced" in first.outcome.error
    assert g.task is second and not second.done


def test_an_unfinished_command_times_out():
    g = Gripper(GripperParams(timeout_margin_s=0.1), width_m=0.08)
    task = g.move(0.04, 0.1, 0.0, 0.08)
    # fingers that creep (never still, never there)
    t, w = 0.0, 0.08
    while not task.done and t < 5.0:
        w -= 0.004 * DT
        g.update(t, w, -0.004)
        t += DT
    assert not task.outcome.success and "after" in task.outcome.error
    assert t == pytest.approx(0.4 + 0.1, abs=0.01)


def test_idle_gripper_needs_no_update():
    g = Gripper(width_m=0.08)
    assert g.needs_update and g.update(0.0, 0.08, 0.0) is not None   # the initial hold
    assert not g.needs_update
    task = g.move(0.06, 0.1, 0.0, 0.08)
    assert g.needs_update
    run(g, task, 0.08)
    g.update(1.0, 0.06, 0.0)
    assert not g.needs_update


# -- on the plant -----------------------------------------------------------------------------
BOX_M = 0.05


@pytest.fixture(scope="module")
def grasped():
    """The identified arm at its start pose over a pedestal, a 0.05 m box of 0.2 kg with
    friction 1.0 between the open fingers, grasped with 20 N."""
    world = SimWorld(DT)
    arm = world.add_arm(RobotParams(), EstimatorParams(), ContactThresholds().validated())
    arm.reset(NEUTRAL_Q_RAD)
    hand = arm.arm.link_pose("panda_hand")[:3, 3]
    top = 0.465
    world.physics.add_box([hand[0], hand[1], top / 2], [0.1, 0.1, top])
    box = world.physics.add_box([hand[0], hand[1], top + BOX_M / 2], [BOX_M] * 3, mass_kg=0.2,
                                lateral_friction=1.0)
    for _ in range(200):
        world.step()
    task = arm.gripper.grasp(BOX_M, 0.1, 20.0, 0.005, 0.005, world.sim_time_s,
                             arm.arm.finger_width_m)
    for _ in range(3000):
        world.step()
        if task.done:
            break
    yield world, arm, box, task
    world.close()


def box_in_hand(world, arm, box):
    T = arm.arm.link_pose("panda_hand")
    return T[:3, :3].T @ (np.asarray(world.physics.body_pose(box)[0]) - T[:3, 3])


def test_plant_grasps_the_box_within_epsilon(grasped):
    world, arm, box, task = grasped
    assert task.outcome.success, task.outcome.error
    assert abs(arm.arm.finger_width_m - BOX_M) < 0.005
    # the fingers stay mirrored (the gear constraint)
    q1, q2 = arm.arm.finger_q_m
    assert abs(q1 - q2) < 1e-3


def test_plant_carries_the_box_at_0p3_mps_without_slip(grasped):
    world, arm, box, _ = grasped
    offset0 = box_in_hand(world, arm, box)
    p0 = np.asarray(world.physics.body_pose(box)[0])
    duration = 1.8
    goal = validate_goal(list(ARM_JOINT_NAMES), [duration],
                         [list(NEUTRAL_Q_RAD + [0.6, -0.25, 0, 0.2, 0, 0.45, 0])], [[]],
                         goal_time_tolerance_s=0.5)
    ex = start_execution(goal, None, world.sim_time_s, *arm.arm.joint_state())
    arm.robot.set_trajectory(ex, world.sim_time_s)
    peak, worst = 0.0, 0.0
    prev = arm.arm.link_pose("panda_hand")[:3, 3]
    for _ in range(int(duration * 1000) + 300):
        world.step()
        p = arm.arm.link_pose("panda_hand")[:3, 3]
        peak = max(peak, np.linalg.norm(p - prev) / DT)
        prev = p
        worst = max(worst, np.linalg.norm(box_in_hand(world, arm, box) - offset0))
    assert ex.outcome is not None and ex.outcome.succeeded
    assert 0.2 < peak <= 0.3
    assert worst < 0.002                                        # no slip along the way
    assert np.linalg.norm(np.asarray(world.physics.body_pose(box)[0]) - p0) > 0.2
    assert abs(arm.arm.finger_width_m - BOX_M) < 0.005
    # the box's weight is seen by the force estimate as an external force (about 2 N down)
    assert arm.estimate.wrench_o[2] == pytest.approx(-0.2 * 9.81, abs=0.3)


def test_plant_model_stays_the_7dof_lumped_hand():
    world = SimWorld(DT)
    try:
        arm = world.add_arm(RobotParams(), EstimatorParams(), ContactThresholds().validated())
        assert arm.model.model.nv == 7
        assert arm.lumped["panda_leftfinger"] == "panda_link7"
        assert arm.lumped["panda_rightfinger"] == "panda_link7"
        assert math.isclose(arm.arm.finger_width_m, 0.08, abs_tol=1e-9)
    finally:
        world.close()


def test_gripper_command_plan_is_franka_grippers():
    from panda_sim.sim.gripper import GRASP, MOVE, gripper_command_plan
    assert gripper_command_plan(0.03, 0.02, 0.08) == (MOVE, 0.06)       # opening: width 2 x
    assert gripper_command_plan(0.0, 0.08, 0.08) == (GRASP, 0.0)        # closing: a grasp
    assert gripper_command_plan(0.04, 0.08, 0.08)[0] == "done"           # already there
    assert gripper_command_plan(0.05, 0.02, 0.08)[0] == "refused"        # beyond max width
    assert gripper_command_plan(-0.01, 0.02, 0.08)[0] == "refused"
    assert gripper_command_plan(float("nan"), 0.02, 0.08)[0] == "refused"
