"""The controller node's cycle around its core: one command per robot state with the state's
stamp echoed, none while the robot is stopped or when the state is refused; a restart of robot
time starting over; the force source; the throttled reports and the control-period warning.
The node is built with object.__new__ around a stub of franka's law (no master)."""
import threading
from types import SimpleNamespace

import numpy as np
import pytest
from geometry_msgs.msg import WrenchStamped

from panda_sim.features.controller.robot_availability import RobotAvailability
from panda_sim.model import robot_modes
from panda_sim.model.force_sign import ENVIRONMENT_ON_ROBOT, ROBOT_ON_ENVIRONMENT
from panda_sim.model.panda_model import ARM_JOINT_NAMES
from panda_sim.model.throttle import ThrottledReporter
from panda_sim.msg import JointCommand
from panda_sim.ros import controller_node as cn

TAU = np.arange(7.0)


class Impedance:
    """franka's law in place of the features: a fixed torque, or a ValueError."""

    def __init__(self):
        self.restarts, self.error = 0, None

    def step(self, snap, joints):
        if self.error:
            raise ValueError(self.error)
        return TAU

    def restart(self):
        self.restarts += 1


@pytest.fixture
def node(monkeypatch):
    n = object.__new__(cn.ControllerNode)
    n.lock = threading.RLock()
    n.reporter = ThrottledReporter(period_s=2.0)
    n.availability = RobotAvailability()
    n.silence = SimpleNamespace(heard=lambda: None)
    n.joints = SimpleNamespace(latest=None)
    n.impedance, n.core = Impedance(), None
    n.sent = []
    n.pub_cmd = SimpleNamespace(publish=lambda msg: n.sent.append((msg.header.stamp,
                                                                  list(msg.effort))))
    n.cmd = JointCommand(mode=JointCommand.TORQUE_MODE, names=list(ARM_JOINT_NAMES))
    n.logged = []
    for level in ("logerr", "logwarn", "loginfo"):
        monkeypatch.setattr(cn.rospy, level,
                            lambda fmt, *args, lv=level: n.logged.append((lv, fmt % args)))
    return n


def _snap(time_s, mode=robot_modes.MOVE, stamp="stamp"):
    return SimpleNamespace(time_s=time_s, robot_mode=mode, stamp=stamp, T_base_ee=np.eye(4),
                           wrench_ext_o=np.array([1.0, -2.0, 3.0, 0.0, 0.0, 0.0]))


def test_each_state_gets_a_command_with_its_stamp_echoed(node):
    node._on_state(_snap(0.001, stamp="s1"))
    node._on_state(_snap(0.002, stamp="s2"))
    assert node.sent == [("s1", TAU.tolist()), ("s2", TAU.tolist())]
    assert node.latest.stamp == "s2"


def test_no_command_while_the_robot_is_stopped_and_it_starts_over_when_back(node):
    node._on_state(_snap(0.001, mode=robot_modes.REFLEX))
    assert node.sent == []
    assert any("the robot stopped (robot_mode 4)" in text for _lv, text in node.logged)
    node._on_state(_snap(0.002))
    assert len(node.sent) == 1 and node.impedance.restarts == 1


def test_robot_time_going_back_starts_over(node):
    node._on_state(_snap(5.0))
    node._on_state(_snap(0.5))
    assert node.impedance.restarts == 1 and len(node.sent) == 2
    assert any("robot time went back to 0.500 s" in text for _lv, text in node.logged)


def test_a_refused_state_sends_nothing_and_is_reported_once_per_period(node, caplog):
    node.impedance.error = "non-finite pose"
    node._on_state(_snap(0.001))
    node._on_state(_snap(0.002))
    assert node.sent == []
    # report's level defaults to rospy.logerr itself (bound at import): read rospy's log
    errors = [r.getMessage() for r in caplog.records if r.levelname == "ERROR"]
    assert errors == ["panda_controller: robot state refused, no command sent: non-finite pose"]


def test_the_force_is_the_applied_wrench_or_the_estimate_in_the_robots_convention(node):
    snap = _snap(0.0)
    node.config = SimpleNamespace(force_source="estimate", force_sign=ENVIRONMENT_ON_ROBOT)
    assert node._force(snap).tolist() == [1.0, -2.0, 3.0]
    node.config.force_sign = ROBOT_ON_ENVIRONMENT
    assert node._force(snap).tolist() == [-1.0, 2.0, -3.0]
    node.config.force_source = "applied_wrench"
    msg = WrenchStamped()
    msg.wrench.force.x, msg.wrench.force.z = 4.0, -5.0
    node._on_applied_wrench(msg)
    force = node._force(snap)
    assert force.tolist() == [4.0, 0.0, -5.0]
    force[0] = 99.0   # a copy: the stored wrench stays
    assert node._force(snap)[0] == 4.0


def test_a_slow_control_period_is_warned_about_from_the_second_computed_state(node):
    node.period_limits = {"damping_d": (0.004, 50.0, 0.1)}
    node._last_computed_s = None
    node._check_period(1.0)
    node._check_period(1.001)   # 1 ms: within the limit
    assert node.logged == []
    node._check_period(1.011)   # 10 ms: at or above 4 ms
    ((level, text),) = node.logged
    assert level == "logwarn" and "control period 10.0 ms" in text
    assert "damping_d = 50 N s/m's stability limit" in text
