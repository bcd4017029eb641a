"""franka_gripper's actions of one hand: a goal started on the hand's core and answered when it
ends, a refused goal aborted with the core's reason, gripper_action's width 2 x position (out
of range aborted, already there succeeded), a cancel stopping the fingers, joint_states at half
the width per finger (actionlib's servers, rospy's publisher and timers stubbed: no master)."""
import threading
from types import SimpleNamespace

import pytest
from unit.ros.test_trajectory_action import Handle

from panda_sim.model.interface_names import GRIPPER_ACTION, RobotNames
from panda_sim.msg import GripperCommandGoal, MoveGoal
from panda_sim.ros import gripper_actions as ga
from panda_sim.sim.gripper import GRASP, MOVE, STOP, Gripper


class Sink:
    def __init__(self, *args, **kwargs):
        self.sent = []

    def publish(self, msg):
        self.sent.append(msg)


@pytest.fixture
def servers(monkeypatch):
    monkeypatch.setattr(ga.actionlib, "ActionServer",
                        lambda *args, **kwargs: SimpleNamespace(start=lambda: None))
    monkeypatch.setattr(ga.rospy, "Timer", lambda period, callback: None)
    monkeypatch.setattr(ga.rospy, "Publisher", Sink)
    rejected = []
    arm = SimpleNamespace(finger_width_m=0.08, finger_width_rate_mps=-0.02,
                          finger_force_n=(30.0, 30.0))
    context = SimpleNamespace(lock=threading.RLock(),
                              clock=SimpleNamespace(sim_time_s=1.0, stamp=lambda: "stamp"),
                              reject=lambda kind, message: rejected.append((kind, message)))
    s = ga.GripperActionServers(context, SimpleNamespace(arm=arm, gripper=Gripper()),
                                RobotNames(), "robot1/", 100.0)
    return s, rejected


def _command(position, max_effort=20.0):
    g = GripperCommandGoal()
    g.command.position, g.command.max_effort = position, max_effort
    return Handle(g)


def test_every_action_has_a_server_named_under_the_hands_namespace(servers):
    s, _ = servers
    assert set(s.servers) == set(ga.ACTIONS) | {GRIPPER_ACTION}
    assert s.js.name == ["robot1/panda_finger_joint1", "robot1/panda_finger_joint2"]


def test_a_move_runs_until_the_core_ends_it_then_succeeds(servers):
    s, rejected = servers
    h = Handle(MoveGoal(width=0.04, speed=0.1))
    s._on_goal(MOVE, h)
    assert h.events == [("accepted", ())]
    assert [(kind, handle) for kind, handle, _task in s.active] == [(MOVE, h)]
    task = s.active[0][2]
    task.end(True, "", completed=True)
    s._monitor(None)
    assert s.active == []
    assert h.events[-1][0] == "succeeded" and h.events[-1][1][0].success
    assert rejected == []


def test_a_refused_move_is_aborted_with_the_cores_reason(servers):
    s, rejected = servers
    h = Handle(MoveGoal(width=0.04, speed=0.0))
    s._on_goal(MOVE, h)
    kind, (result, text) = h.events[-1]
    assert kind == "aborted" and not result.success and "speed" in result.error
    assert text == result.error
    assert rejected[0][0] == "franka_gripper/" + MOVE and s.active == []


def test_a_stop_succeeds_at_once_and_a_cancel_stops_the_running_command(servers):
    s, _ = servers
    h = Handle(MoveGoal(width=0.02, speed=0.05))
    s._on_goal(MOVE, h)
    task = s.active[0][2]
    s._on_cancel(h)
    assert task.done and not task.outcome.success and s.active == []
    kind, (result, _text) = h.events[-1]
    assert kind == "canceled" and result.error == "canceled"
    stop = Handle(SimpleNamespace())
    s._on_goal(STOP, stop)
    assert stop.events[-1][0] == "succeeded" and stop.events[-1][1][0].success


def test_gripper_action_closes_with_a_grasp_of_twice_the_position(servers):
    s, _ = servers
    h = _command(0.01)
    s._on_gripper_command(h)
    kind, _handle, task = s.active[0]
    assert kind == GRIPPER_ACTION and task.kind == GRASP
    assert task.target_width_m == pytest.approx(0.02)
    task.end(True, "", completed=True)
    task.width_m = 0.021
    s._monitor(None)
    result = h.events[-1][1][0]
    assert h.events[-1][0] == "succeeded" and result.reached_goal


def test_gripper_action_out_of_range_is_aborted_and_already_there_succeeds(servers):
    s, rejected = servers
    far = _command(0.05)   # 0.1 m: wider than the hand opens
    s._on_gripper_command(far)
    kind, (result, text) = far.events[-1]
    assert kind == "aborted" and "out of" in text and not result.reached_goal
    assert rejected[-1][0] == "franka_gripper/" + GRIPPER_ACTION
    here = _command(0.04)  # 0.08 m: where the fingers are
    s._on_gripper_command(here)
    kind, (result,) = here.events[-1]
    assert kind == "succeeded" and result.reached_goal
    assert result.position == pytest.approx(0.08) and s.active == []


def test_joint_states_carry_half_the_width_rate_and_force_per_finger(servers):
    s, _ = servers
    s._publish_joint_states(None)
    js = s.pub_js.sent[-1]
    assert js.header.stamp == "stamp"
    assert list(js.position) == [0.04, 0.04]
    assert list(js.velocity) == [-0.01, -0.01]
    assert list(js.effort) == [15.0, 15.0]
