"""One arm's ROS interface, its callbacks on messages and requests: a JointCommand parsed (the
robot's prefix stripped), refused when malformed, when its controller is stopped or when the
arm refuses it (a late answer still counts for lockstep); the timeout, reset and collision
thresholds validated; lockstep's wait; a reflex's report naming the joints out of limits. The
interface is built with object.__new__ and stubs of the arm (no publishers: no master)."""
import threading
import warnings
from types import SimpleNamespace

import numpy as np
import pytest
from std_msgs.msg import Float64

from panda_sim.model.panda_model import ARM_JOINT_NAMES, NEUTRAL_Q_RAD
from panda_sim.msg import JointCommand
from panda_sim.ros import robot_interface as ri
from panda_sim.sim.command_watchdog import LATE_ANSWER
from panda_sim.sim.contact_monitor import ContactThresholds
from panda_sim.srv import ResetArmRequest, SetForceTorqueCollisionBehaviorRequest

ACCEPT = SimpleNamespace(accept=True, kind="", message="")


class Sim:
    """The simulated arm's side the callbacks use."""

    def __init__(self):
        self.taken, self.resets = [], []
        self.verdict, self.reflex = ACCEPT, ""
        self.contact_thresholds = ContactThresholds().validated()

    def take_command(self, parsed, now, stamp_ns, age_s):
        self.taken.append(parsed)
        return self.verdict, self.reflex

    def reset(self, q):
        self.resets.append(list(q))

    def set_contact_thresholds(self, thresholds):
        self.contact_thresholds = thresholds


@pytest.fixture
def robot():
    r = object.__new__(ri.RobotInterface)
    r.rejected = []
    r.context = SimpleNamespace(
        lock=threading.Condition(threading.RLock()),
        clock=SimpleNamespace(sim_time_s=2.0, wall_age_s=lambda stamp: None,
                              stamp_age_s=lambda stamp, now, wall: 0.0, stamp=lambda: "stamp"),
        stats=SimpleNamespace(command_latency=lambda s: None),
        reject=lambda kind, message: r.rejected.append((kind, message)))
    r.sim = Sim()
    r.robot = SimpleNamespace(timeouts=[])
    r.robot.set_command_timeout = r.robot.timeouts.append
    r.prefix, r.ns = "robot1/", "/robot1/"
    r.controller_manager = SimpleNamespace(accepts=lambda mode: True)
    r.commands_since_state, r.controller_quiet = 0, True
    r.published = []
    r.publish_state = r.published.append
    return r


def _torque_command(names=ARM_JOINT_NAMES, prefix="robot1/"):
    return JointCommand(mode=JointCommand.TORQUE_MODE, names=[prefix + n for n in names],
                        effort=[float(i) for i in range(len(names))])


def test_state_topics_are_published_without_a_queue_and_without_a_warning(monkeypatch):
    made = []
    monkeypatch.setattr(ri.rospy, "Publisher", lambda *args, **kwargs: made.append(
        (args, kwargs)) or warnings.warn("queue_size=None"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ri.state_topic_publisher("/joint_states", JointCommand)
    assert made == [(("/joint_states", JointCommand), {"queue_size": None, "tcp_nodelay": True})]


def test_a_command_with_the_robots_prefix_is_taken_in_joint_order(robot):
    order = list(reversed(ARM_JOINT_NAMES))
    robot._on_command(_torque_command(order))
    (parsed,) = robot.sim.taken
    assert parsed.mode == JointCommand.TORQUE_MODE
    assert parsed.effort.tolist() == [6.0, 5.0, 4.0, 3.0, 2.0, 1.0, 0.0]
    assert robot.commands_since_state == 1 and not robot.controller_quiet
    assert robot.rejected == []
    robot._on_command(_torque_command(prefix=""))   # plain names are accepted too
    assert len(robot.sim.taken) == 2


def test_a_malformed_command_is_refused_before_the_arm_sees_it(robot):
    robot._on_command(JointCommand(mode=99, names=list(ARM_JOINT_NAMES)))
    assert robot.sim.taken == [] and robot.commands_since_state == 0
    kind, message = robot.rejected[0]
    assert kind == "joint_command/unknown_mode"
    assert message.startswith("/robot1/ JointCommand: unknown mode 99")
    assert message.endswith("; the arm keeps doing what it did")


def test_a_command_for_a_stopped_controller_is_refused(robot):
    robot.controller_manager.accepts = lambda mode: False
    robot._on_command(_torque_command())
    assert robot.sim.taken == [] and robot.rejected[0][0] == "joint_command/controller_stopped"


def test_a_refused_command_does_not_count_but_a_late_answer_does(robot):
    robot.sim.verdict = SimpleNamespace(accept=False, kind="stale", message="too old")
    robot._on_command(_torque_command())
    assert robot.commands_since_state == 0 and robot.rejected[-1][0] == "joint_command/stale"
    robot.sim.verdict = SimpleNamespace(accept=False, kind=LATE_ANSWER, message="late")
    robot._on_command(_torque_command())
    assert robot.commands_since_state == 1
    assert robot.rejected[-1][0] == "joint_command/" + LATE_ANSWER


def test_a_timeout_must_be_finite(robot):
    robot._on_timeout(Float64(float("nan")))
    assert robot.robot.timeouts == [] and robot.rejected[0][0] == "joint_command_timeout"
    robot._on_timeout(Float64(0.25))
    assert robot.robot.timeouts == [0.25]


def test_reset_goes_to_neutral_by_default_and_refuses_positions_out_of_limits(robot):
    answer = robot._srv_reset(ResetArmRequest(joint_positions=[]))
    assert answer.success and robot.sim.resets == [NEUTRAL_Q_RAD.tolist()]
    assert robot.published == ["stamp"]
    far = NEUTRAL_Q_RAD.copy()
    far[3] = 1.0   # panda_joint4 is below 0 everywhere in its range
    answer = robot._srv_reset(ResetArmRequest(joint_positions=far.tolist()))
    assert not answer.success and "panda_joint4" in answer.message
    assert len(robot.sim.resets) == 1 and robot.rejected[0][0] == "reset"


def _collision_request(lower_nm, upper_nm, lower_n=10.0, upper_n=20.0):
    return SetForceTorqueCollisionBehaviorRequest(
        lower_torque_thresholds_nominal=[lower_nm] * 7,
        upper_torque_thresholds_nominal=[upper_nm] * 7,
        lower_force_thresholds_nominal=[lower_n] * 6,
        upper_force_thresholds_nominal=[upper_n] * 6)


def test_collision_thresholds_are_set_and_a_bad_request_changes_nothing(robot):
    answer = robot._srv_collision_behavior(_collision_request(5.0, 15.0))
    assert answer.success and answer.error == ""
    thresholds = robot.sim.contact_thresholds
    assert thresholds.joint_contact_nm.tolist() == [5.0] * 7
    assert thresholds.cartesian_collision.tolist() == [20.0] * 6
    answer = robot._srv_collision_behavior(_collision_request(15.0, 5.0))  # lower > upper
    assert not answer.success and answer.error
    assert robot.sim.contact_thresholds is thresholds
    assert robot.rejected[0][0] == "set_force_torque_collision_behavior"


def test_lockstep_waits_only_for_a_connected_controller_that_has_not_answered(robot):
    connections = []
    robot.sub_cmd = SimpleNamespace(get_num_connections=lambda: len(connections))
    robot.controller_quiet = False
    assert not robot.waits_for_command()
    connections.append("controller")
    assert robot.waits_for_command()
    robot.commands_since_state = 1
    assert not robot.waits_for_command()
    robot.commands_since_state, robot.controller_quiet = 0, True
    assert not robot.waits_for_command()


def test_a_reflex_report_names_the_joints_out_of_their_limits(robot, monkeypatch):
    logged = []
    monkeypatch.setattr(ri.rospy, "logerr", lambda fmt, *args: logged.append(fmt % args))
    q, dq = NEUTRAL_Q_RAD.copy(), np.zeros(7)
    dq[1] = 10.0
    robot.sim.terms = SimpleNamespace(q_rad=q, dq_radps=dq)
    robot.robot.limits = SimpleNamespace(dq_max_radps=np.full(7, 2.0),
                                         q_min_rad=np.full(7, -3.0), q_max_rad=np.full(7, 3.0))
    robot.report(SimpleNamespace(estimator_error="", collision_errors=[],
                                 reflex_errors={"joint_velocity_violation"}))
    (text,) = logged
    assert "robot1/reflex at t=2.000 s: joint_velocity_violation" in text
    assert "panda_joint2 (q" in text and "dq 10.000 rad/s" in text
    assert "panda_joint1" not in text
