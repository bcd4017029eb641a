"""The joint trajectory action of one arm: a valid goal accepted and handed to the arm, a
second one replacing it, a bad one rejected and named, a cancel holding the pose, the outcome
reported (actionlib's server and rospy's timer stubbed: no master)."""
import threading
from types import SimpleNamespace

import numpy as np
import pytest
import rospy
from trajectory_msgs.msg import JointTrajectoryPoint

from panda_sim.model.interface_names import RobotNames
from panda_sim.model.panda_model import ARM_JOINT_NAMES, NEUTRAL_Q_RAD
from panda_sim.msg import FollowJointTrajectoryGoal
from panda_sim.ros import trajectory_action as ta


class Handle:
    def __init__(self, goal):
        self.goal, self.events = goal, []

    def get_goal(self):
        return self.goal

    def __getattr__(self, name):   # set_accepted, set_rejected, set_canceled, ...
        if not name.startswith("set_"):
            raise AttributeError(name)
        return lambda *args: self.events.append((name[4:], args))


def _goal(names=ARM_JOINT_NAMES, offset_rad=0.1):
    g = FollowJointTrajectoryGoal()
    g.trajectory.joint_names = list(names)
    g.trajectory.points = [JointTrajectoryPoint(positions=(NEUTRAL_Q_RAD + offset_rad).tolist(),
                                                velocities=[0.0] * 7,
                                                time_from_start=rospy.Duration(2.0))]
    return g


@pytest.fixture
def server(monkeypatch):
    class ActionServer:
        def __init__(self, name, kind, on_goal, on_cancel, auto_start):
            self.name = name

        def start(self):
            pass
    monkeypatch.setattr(ta.actionlib, "ActionServer", ActionServer)
    monkeypatch.setattr(ta.rospy, "Timer", lambda period, callback: None)
    rejected = []
    robot = SimpleNamespace(trajectories=[], holds=0)
    robot.set_trajectory = lambda execution, now: robot.trajectories.append(execution)
    robot.hold_here = lambda: setattr(robot, "holds", robot.holds + 1)
    arm = SimpleNamespace(joint_state=lambda: (NEUTRAL_Q_RAD.copy(), np.zeros(7)))
    context = SimpleNamespace(lock=threading.Lock(), clock=SimpleNamespace(sim_time_s=1.0),
                              reject=lambda kind, message: rejected.append(kind))
    s = ta.TrajectoryActionServer(context, SimpleNamespace(arm=arm, robot=robot), RobotNames(),
                                  "")
    return s, robot, rejected


def test_a_valid_goal_is_accepted_and_a_new_one_replaces_it(server):
    s, robot, rejected = server
    first, second = Handle(_goal()), Handle(_goal(offset_rad=0.05))
    s._on_goal(first)
    assert first.events == [("accepted", ())] and len(robot.trajectories) == 1
    s._on_goal(second)
    assert second.events == [("accepted", ())] and len(robot.trajectories) == 2
    assert first.events[-1][0] == "canceled" and first.events[-1][1][1] == "replaced by a new goal"
    assert s.active[0] is second and rejected == []


def test_a_bad_goal_is_rejected_and_named(server):
    s, robot, rejected = server
    bad = Handle(_goal(names=["joint_a"] * 7))
    s._on_goal(bad)
    ((what, (result, message)),) = bad.events
    assert what == "rejected" and result.error_code != 0 and message == result.error_string
    assert rejected == ["follow_joint_trajectory"] and robot.trajectories == []


def test_a_cancel_of_the_active_goal_holds_the_pose(server):
    s, robot, _ = server
    handle, other = Handle(_goal()), Handle(_goal())
    s._on_goal(handle)
    s._on_cancel(other)                    # not the active goal: nothing
    assert robot.holds == 0
    s._on_cancel(handle)
    assert robot.holds == 1 and s.active is None
    assert handle.events[-1] == ("canceled", (handle.events[-1][1][0],
                                              "canceled: holding the pose"))


def test_the_outcome_is_reported_once(server):
    s, _, _ = server
    handle = Handle(_goal())
    s._on_goal(handle)
    s.active[1].outcome = SimpleNamespace(succeeded=True, code=0, message="reached")
    s._monitor(None)
    s._monitor(None)
    assert [e[0] for e in handle.events] == ["accepted", "succeeded"]
    assert handle.events[1][1][1] == "reached" and s.active is None
