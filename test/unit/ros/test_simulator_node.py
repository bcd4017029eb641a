"""The simulator node's world services and stepping: pause, resume and step (refused unless
paused; N steps then one state), a step reporting only the arms whose step went wrong and
publishing /clock, the diagnostics' figures with the rejection counts, /sim_estop on every arm.
The node is built with object.__new__ around stubs of the world and the arms (no master)."""
import threading
from types import SimpleNamespace

import pytest
from std_msgs.msg import Bool

from panda_sim.model import interface_names as names
from panda_sim.ros import simulator_node as sn
from panda_sim.srv import StepSimulationRequest

QUIET = SimpleNamespace(estimator_error="", collision_errors=[], reflex_errors=set())


class World:
    def __init__(self):
        self.sim_time_s, self.dt_s, self.step_count = 1.5, 1e-3, 0
        self.events = [QUIET, QUIET]

    def step(self, wrenches):
        self.sim_time_s += self.dt_s
        self.step_count += 1
        return self.events


class Robot:
    def __init__(self):
        self.reports, self.states, self.stops = [], [], []

    def report(self, events):
        self.reports.append(events)

    def publish_state(self, stamp):
        self.states.append(stamp)

    def set_user_stop(self, active, source):
        self.stops.append((active, source))


class Sink:
    def __init__(self):
        self.sent = []

    def publish(self, msg):
        self.sent.append(msg)


@pytest.fixture
def node():
    n = object.__new__(sn.SimulatorNode)
    n.lock = threading.Condition(threading.RLock())
    n.world = World()
    n.follows = []
    n.clock = SimpleNamespace(follow=n.follows.append, stamp=lambda: "stamp")
    n.paused, n.pacer_restart = False, False
    n.robots = [Robot(), Robot()]
    n.wrenches = SimpleNamespace(active=lambda t, dt: [])
    n.pub_clock = None
    n.pacing = SimpleNamespace(diagnostics_period_s=1.0)
    n._next_diagnostics_s = float("inf")
    n.stats = SimpleNamespace(published=0)
    n.stats.state_published = lambda: setattr(n.stats, "published", n.stats.published + 1)
    return n


def test_pause_stamps_states_now_and_resume_restarts_the_pacer(node):
    answer = node._srv_pause(None)
    assert answer.success and answer.message == "paused at t=1.500 s"
    assert node.paused and node.follows == [None]
    answer = node._srv_resume(None)
    assert answer.success and not node.paused and node.pacer_restart


def test_a_step_is_refused_unless_paused(node):
    answer = node._srv_step(StepSimulationRequest(steps=5))
    assert not answer.success and "pause the simulation" in answer.message
    assert node.world.step_count == 0 and node.robots[0].states == []


def test_a_step_while_paused_runs_n_steps_then_publishes_one_state(node):
    node.paused = True
    answer = node._srv_step(StepSimulationRequest(steps=5))
    assert answer.success and answer.message == "stepped 5"
    assert node.world.step_count == 5
    assert answer.sim_time == pytest.approx(1.505)
    assert [r.states for r in node.robots] == [["stamp"], ["stamp"]]
    assert node.stats.published == 1


def test_a_step_reports_only_the_arm_whose_step_went_wrong_and_publishes_the_clock(node):
    bad = SimpleNamespace(estimator_error="", collision_errors=["cartesian_reflex"],
                          reflex_errors=set())
    node.world.events = [QUIET, bad]
    node.pub_clock, node.clock_msg = Sink(), sn.Clock()
    node._step_once(publish=False)
    assert node.robots[0].reports == [] and node.robots[1].reports == [bad]
    assert node.pub_clock.sent[-1].clock.to_sec() == pytest.approx(1.501)
    assert node.robots[0].states == []


def test_the_diagnostics_carry_the_loop_figures_and_the_rejection_counts(node, monkeypatch):
    sent = []
    monkeypatch.setattr(sn, "diagnostic_array", lambda figures, robots, stamp: (figures, stamp))
    node.stats.take = lambda wall, sim: {"steps_per_s": 1000.0}
    node.context = SimpleNamespace(rejections=SimpleNamespace(
        counts=lambda: {"joint_command/stale": 3}))
    node._dropped_steps = 7
    node.pub_diag = SimpleNamespace(publish=sent.append)
    node._publish_diagnostics(10.0)
    figures, stamp = sent[0]
    assert figures == {"steps_per_s": 1000.0, "sim_time_s": 1.5, "dropped_steps_total": 7,
                       "rejected/joint_command/stale": 3}
    assert stamp == "stamp"


def test_sim_estop_brakes_and_releases_every_arm(node):
    node._on_estop(Bool(True))
    node._on_estop(Bool(False))
    for r in node.robots:
        assert r.stops == [(True, names.SIM_ESTOP), (False, names.SIM_ESTOP)]
