"""The state monitor's console line: the measured EE from tip_state, the desired one from
RobotState, the tracking error to the latest goal, the mode and errors by name; one "no
state yet" line before any (rospy's subscribers, parameters and log stubbed: no master)."""
import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped

from panda_sim.model import robot_modes
from panda_sim.msg import EndPointState, RobotState
from panda_sim.ros import state_monitor_node as smn


def _T(x, y, z):
    T = np.eye(4)
    T[:3, 3] = [x, y, z]
    return T.flatten(order="F").tolist()


@pytest.fixture
def monitor(monkeypatch):
    subs, lines = {}, []
    monkeypatch.setattr(smn.rospy, "Subscriber",
                        lambda topic, kind, callback, **kw: subs.__setitem__(kind, callback))
    monkeypatch.setattr(smn.rospy, "get_param", lambda name, default: {
        "~goal_topic": "/goal", "~period_s": 1.0}.get(name, default))
    monkeypatch.setattr(smn.rospy, "loginfo", lambda fmt, *args: lines.append(fmt % args))
    monkeypatch.setattr(smn.time, "sleep", lambda s: None)
    m = smn.StateMonitor()
    return m, subs, lines


def _spin_once(monkeypatch, m):
    answers = iter([False, True])
    monkeypatch.setattr(smn.rospy, "is_shutdown", lambda: next(answers))
    m.spin()


def test_before_any_state_it_says_so(monitor, monkeypatch):
    m, _, lines = monitor
    _spin_once(monkeypatch, m)
    assert lines[-1] == "state_monitor: no robot state yet"


def test_the_line_shows_the_measured_and_desired_pose_the_goal_error_and_the_mode(monitor,
                                                                               monkeypatch):
    m, subs, lines = monitor
    state = RobotState(time=12.5, robot_mode=robot_modes.REFLEX, O_T_EE_d=_T(0.3, 0.0, 0.6))
    state.current_errors.joint_velocity_violation = True
    tip = EndPointState(O_T_EE=_T(0.3, 0.0, 0.59))
    goal = PoseStamped()
    goal.pose.position.x, goal.pose.position.z = 0.3, 0.6
    subs[RobotState](state)
    subs[EndPointState](tip)
    subs[PoseStamped](goal)
    _spin_once(monkeypatch, m)
    line = lines[-1]
    assert line.startswith("t=  12.500 s")
    assert "EE [0.3000 0.0000 0.5900] m (desired [0.3000 0.0000 0.6000])" in line
    assert "goal |e| 10.0 mm" in line
    assert line.endswith("mode REFLEX  errors: joint_velocity_violation")
    assert m.count == 0   # counted states reset per line


def test_a_bad_parameter_is_refused_before_subscribing(monkeypatch):
    monkeypatch.setattr(smn.rospy, "get_param",
                        lambda name, default: -1.0 if name == "~period_s" else default)
    monkeypatch.setattr(smn.rospy, "Subscriber", lambda *a, **kw: pytest.fail("subscribed"))
    with pytest.raises(ValueError, match="~period_s"):
        smn.StateMonitor()
