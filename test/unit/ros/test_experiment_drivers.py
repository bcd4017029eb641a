"""reproduce's scenario drivers on a fake run context: what each pushes, marks and waits for
on the simulated clock (trials numbered and seeded, a push after its settling, a trapezoid as
stacked wrenches, a path lap from its "path started" event), every planned run's scenario a
driver that finds its params; the run context's marks, timeouts and interruption (its
publishers and subscribers are not made: no master)."""
import json
import threading
from types import SimpleNamespace

import pytest

from panda_sim.experiments.plan import experiments
from panda_sim.ros import experiment_drivers as ed
from panda_sim.ros.sim_services import ServiceRefused


class Ctx:
    """A run context that records every action; waiting jumps the clock to the time."""

    def __init__(self, restarted_at_s=10.0):
        self.now_s, self.restarted_at_s, self.log = 0.0, restarted_at_s, []
        self.restart_answer = SimpleNamespace(success=True, message="")
        self.controller = SimpleNamespace(restart_path=lambda: self.restart_answer)

    def paused_restart(self, controller):
        self.now_s = self.restarted_at_s
        self.log.append(("restart", controller))

    def push(self, force_n, start_s, duration_s):
        self.log.append(("push", force_n, start_s, duration_s))

    def mark(self, event, **fields):
        self.log.append(("mark", event, fields))

    def resume(self):
        self.log.append(("resume",))

    def wait_until_sim(self, t_s, label=""):
        self.now_s = t_s
        self.log.append(("wait", t_s))

    def clear_events(self):
        self.log.append(("clear",))

    def wait_for_event(self, needle, timeout_s=120.0):
        self.now_s += 3.0
        self.log.append(("event", needle))

    def kinds(self):
        return [entry[0] for entry in self.log]


TRIALS = dict(forces=[5.0, 10.0], trials=2, onset_s=0.5, duration_s=1.0, tail_s=2.0,
              settle_after_onset_s=0.3, first_trial=4, seed=7)


def test_force_trials_reset_push_mark_and_wait_per_force_and_trial():
    ctx = Ctx()
    ed.force_trials(ctx, TRIALS, "fig 4.9")
    assert ctx.kinds() == ["restart", "push", "mark", "resume", "wait"] * 4
    assert all(e[1] is False for e in ctx.log if e[0] == "restart")
    pushes = [e for e in ctx.log if e[0] == "push"]
    assert pushes[0] == ("push", 5.0, 10.5, 1.0) and pushes[3][1] == 10.0
    marks = [e[2] for e in ctx.log if e[0] == "mark"]
    assert [(m["force_n"], m["trial"]) for m in marks] == [(5.0, 4), (5.0, 5), (10.0, 4),
                                                           (10.0, 5)]
    assert all(m["t0"] == 10.0 and m["seed"] == 7 for m in marks)
    assert [e[1] for e in ctx.log if e[0] == "wait"] == [13.5] * 4


def test_a_push_settles_then_pushes_and_watches_its_tail():
    ctx = Ctx()
    ed.push(ctx, dict(force_n=[0.0, 0.0, -8.0], settle_s=1.0, duration_s=0.5, tail_s=3.0),
            "push")
    assert ctx.log[0] == ("restart", True)
    assert ctx.log[1] == ("push", [0.0, 0.0, -8.0], 11.0, 0.5)
    assert ctx.log[2][1] == "window" and ctx.log[2][2]["onset_s"] == 11.0
    assert ctx.log[3:] == [("resume",), ("wait", 14.5)]


def test_hold_watches_from_time_zero_without_a_reset():
    ctx = Ctx()
    ed.hold(ctx, dict(run_s=6.0), "hold")
    assert ctx.log == [("mark", "window", dict(t0=0.0, run_s=6.0)), ("wait", 6.0)]


def test_a_profile_is_a_trapezoid_of_stacked_pushes_summing_to_its_force():
    ctx = Ctx()
    profile = dict(name="firm", force_n=20.0, hold_s=1.0, rest_s=2.0)
    ed.push_profiles(ctx, dict(profiles=[profile], settle_s=1.0, ramp_s=0.5,
                               direction=[1.0, 0.0, 0.0]), "ex6")
    pushes = [e for e in ctx.log if e[0] == "push"]
    assert len(pushes) == 10   # a 0.5 s ramp: 10 layers of 50 ms
    assert sum(p[1][0] for p in pushes) == pytest.approx(20.0)
    assert pushes[0][2] == 11.0 and pushes[0][3] == pytest.approx(2.0)
    (mark,) = [e[2] for e in ctx.log if e[0] == "mark"]
    assert mark["release_s"] == pytest.approx(13.0) and mark["ramp_s"] == 0.5
    assert ctx.log[-1] == ("wait", pytest.approx(15.0))


def test_a_path_lap_starts_at_the_path_started_event_and_a_refused_restart_raises():
    ctx = Ctx()
    ctx.now_s = 20.0
    ed.path_lap(ctx, dict(watch_s=8.0), "lap")
    assert ctx.kinds() == ["clear", "event", "mark", "wait"]
    assert ctx.log[1] == ("event", "path started") and ctx.log[2][2]["t0"] == 23.0
    assert ctx.log[-1] == ("wait", 31.0)
    ctx.restart_answer = SimpleNamespace(success=False, message="no path")
    with pytest.raises(ServiceRefused, match="restart_path refused: no path"):
        ed.path_lap(ctx, dict(watch_s=8.0), "lap")


@pytest.mark.parametrize("short", [True, False])
def test_every_planned_run_has_a_driver_that_finds_its_params(short):
    runs = [run for e in experiments(short=short) for run in e.runs]
    assert runs
    for run in runs:
        assert run.scenario in ed.DRIVERS, run.label
        ctx = Ctx()
        ed.DRIVERS[run.scenario](ctx, dict(run.params), run.label)
        assert ctx.log[-1][0] == "wait"


@pytest.fixture
def run_context():
    """A RunContext's clock and marks only (object.__new__: no publishers, no subscribers)."""
    c = object.__new__(ed.RunContext)
    c._cond, c._now_s, c._goals, c.events = threading.Condition(), None, 0, []
    c.wall_timeout_s, c.progress = 600.0, lambda text: None
    c.sent = []
    c.marker = SimpleNamespace(publish=lambda msg: c.sent.append(json.loads(msg.data)))
    yield c
    ed.STOP.clear()


def test_a_mark_is_json_with_the_event_and_the_simulated_time(run_context):
    run_context._on_clock(SimpleNamespace(clock=SimpleNamespace(to_sec=lambda: 4.25)))
    run_context.mark("window", t0=1.0)
    assert run_context.sent == [{"event": "window", "t0": 1.0, "t_sim": 4.25}]


def test_waits_end_on_their_condition_a_timeout_or_an_interruption(run_context):
    run_context._on_event(SimpleNamespace(data="path started at 3.0"))
    run_context.wait_for_event("path started", timeout_s=0.0)
    with pytest.raises(RuntimeError, match="no controller event 'fault' within 0 s"):
        run_context.wait_for_event("fault", timeout_s=0.0)
    run_context.clear_events()
    assert run_context.events == []
    ed.STOP.set()
    with pytest.raises(ed.Interrupted):
        run_context.wait_until_sim(1.0)
