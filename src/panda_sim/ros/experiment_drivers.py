"""Scenario drivers of ``reproduce``: push the simulated arm and wait, on the robot's clock.

Each driver gets a :class:`RunContext` (the simulator's services, its ``/clock``, the run marker
publisher) and the run's params from :mod:`panda_sim.experiments.plan`. Drivers only act and
mark times (``/reproduce/run`` JSON events); every figure is computed later from the bag.
Wrenches are scheduled on the simulated clock while the simulator is paused, so the runs do not
depend on how fast this machine answers.
"""
import json
import threading
import time

import rospy
from geometry_msgs.msg import PoseStamped
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from panda_sim.experiments.plan import EVENTS, GOAL, RUN_MARKER, trapezoid_layers
from panda_sim.model.interface_names import CLOCK
from panda_sim.ros.sim_services import ControllerServices, SimulatorServices, checked

#: Set by reproduce's SIGINT/SIGTERM handler: every wait ends with :class:`Interrupted`.
STOP = threading.Event()


class Interrupted(Exception):
    """The user stopped reproduce (not a failed run: nothing further is run)."""


class RunContext:
    """The services and clock one run's driver uses; ``progress(text)`` reports."""

    def __init__(self, progress=lambda text: None, wall_timeout_s=600.0):
        self.progress = progress
        self.wall_timeout_s = wall_timeout_s
        self._cond = threading.Condition()
        self._now_s = None
        self._goals = 0
        self.marker = rospy.Publisher(RUN_MARKER, String, queue_size=20, latch=True)
        self._subs = [rospy.Subscriber(CLOCK, Clock, self._on_clock, queue_size=1),
                      rospy.Subscriber(GOAL, PoseStamped, self._on_goal, queue_size=1),
                      rospy.Subscriber(EVENTS, String, self._on_event, queue_size=50)]
        self.events = []
        self.sim = SimulatorServices()
        self.controller = ControllerServices()
        self.pause, self.resume = self.sim.pause, self.sim.resume

    def close(self):
        for s in self._subs:
            s.unregister()
        self.marker.unregister()

    def _on_clock(self, msg):
        with self._cond:
            self._now_s = msg.clock.to_sec()
            self._cond.notify_all()

    def _on_goal(self, _msg):
        with self._cond:
            self._goals += 1
            self._cond.notify_all()

    def _on_event(self, msg):
        with self._cond:
            self.events.append(msg.data)
            self._cond.notify_all()

    def clear_events(self):
        with self._cond:
            self.events.clear()

    @property
    def now_s(self):
        with self._cond:
            return self._now_s

    def wait_ready(self, controller, timeout_s=120.0):
        self.sim.wait(timeout_s)
        if controller:
            self.controller.wait(timeout_s)
        self._wait(lambda: self._now_s is not None and (not controller or self._goals > 2),
                   timeout_s, "the nodes did not come up")
        self._wait(lambda: self.marker.get_num_connections() > 0, timeout_s,
                   "the bag recorder did not connect to the run markers")

    def _wait(self, predicate, timeout_s, what):
        deadline = time.monotonic() + timeout_s
        with self._cond:
            while not predicate():
                if rospy.is_shutdown() or STOP.is_set():
                    raise Interrupted("stopped")
                if time.monotonic() > deadline:
                    raise RuntimeError(f"{what} within {timeout_s:.0f} s of wall time")
                self._cond.wait(0.2)

    def wait_until_sim(self, t_s, label=""):
        """Block until the simulated clock reaches ``t_s``, reporting progress."""
        last = 0.0
        deadline = time.monotonic() + self.wall_timeout_s
        with self._cond:
            while self._now_s is None or self._now_s < t_s:
                if rospy.is_shutdown() or STOP.is_set():
                    raise Interrupted("stopped")
                if time.monotonic() > deadline:
                    raise RuntimeError(f"simulated time stuck at {self._now_s} s "
                                       f"(waiting for {t_s:.2f} s)")
                self._cond.wait(0.2)
                if time.monotonic() - last > 2.0:
                    last = time.monotonic()
                    self.progress(f"{label} t = {self._now_s:.1f} / {t_s:.1f} s sim")

    def wait_for_event(self, needle, timeout_s=120.0):
        self._wait(lambda: any(needle in e for e in self.events), timeout_s,
                   f"no controller event {needle!r}")

    def mark(self, event, **fields):
        fields.update(event=event, t_sim=self.now_s)
        self.marker.publish(String(json.dumps(fields)))

    def push(self, force_n, start_s, duration_s):
        self.sim.push(force_n, duration_s, start_s=start_s)

    def paused_restart(self, controller):
        """Pause; arm back to the neutral pose; the controller holds it (if any)."""
        self.sim.paused_reset(self.controller if controller else None, settle_s=0.2)


def force_trials(ctx, p, label):
    """Fig. 4.9: per force, ``trials`` times: reset, the force at ``onset_s`` for ``duration_s``.
    Trials are numbered from ``first_trial`` (a run per trial: the trial's own seeded plant)."""
    n = len(p["forces"]) * p["trials"]
    k = 0
    for force in p["forces"]:
        for trial in range(p["trials"]):
            k += 1
            ctx.paused_restart(controller=False)
            t0 = ctx.now_s
            ctx.push(force, t0 + p["onset_s"], p["duration_s"])
            ctx.mark("trial", force_n=force, trial=p.get("first_trial", 0) + trial, t0=t0,
                     seed=p.get("seed"), onset_s=p["onset_s"],
                     duration_s=p["duration_s"], settle_after_onset_s=p["settle_after_onset_s"])
            ctx.resume()
            ctx.wait_until_sim(t0 + p["onset_s"] + p["duration_s"] + p["tail_s"],
                               f"{label}: trial {k}/{n} {force} N")


def hold(ctx, p, label):
    """The controller drives to its fixed goal from the start (a reset would make it hold the
    current pose instead): watch the first ``run_s`` of sim time."""
    ctx.mark("window", t0=0.0, **p)
    ctx.wait_until_sim(p["run_s"], label)


def path_lap(ctx, p, label):
    """Approach the path's start again (``~restart_path``); its clock starts there (the
    controller's "path started" event); watch ``watch_s`` from then."""
    ctx.clear_events()
    checked("restart_path", ctx.controller.restart_path())
    ctx.wait_for_event("path started", timeout_s=300.0)
    t0 = ctx.now_s
    ctx.mark("window", t0=t0, **p)
    ctx.wait_until_sim(t0 + p["watch_s"], label)


def push(ctx, p, label):
    """Settle ``settle_s``, push with ``force_n`` for ``duration_s``, watch ``tail_s`` more."""
    ctx.paused_restart(controller=True)
    t0 = ctx.now_s
    ctx.push(p["force_n"], t0 + p["settle_s"], p["duration_s"])
    ctx.mark("window", t0=t0, onset_s=t0 + p["settle_s"], **p)
    ctx.resume()
    ctx.wait_until_sim(t0 + p["settle_s"] + p["duration_s"] + p["tail_s"], label)


def push_profiles(ctx, p, label):
    """Experiment 6: each human-like profile from rest (a trapezoid, stacked wrenches)."""
    for i, prof in enumerate(p["profiles"]):
        ctx.paused_restart(controller=True)
        t0 = ctx.now_s
        onset = t0 + p["settle_s"]
        ramp_s = prof.get("ramp_s", p["ramp_s"])
        layers = max(10, int(round(ramp_s / 0.05)))  # steps of at most 50 ms
        for start, duration, share in trapezoid_layers(prof["force_n"], onset, prof["hold_s"],
                                                       ramp_s, layers=layers):
            ctx.push([share * d for d in p["direction"]], start, duration)
        release = onset + 2 * ramp_s + prof["hold_s"]  # the force is back to zero
        ctx.mark("profile", t0=t0, onset_s=onset, release_s=release,
                 **dict(prof, ramp_s=ramp_s))
        ctx.resume()
        ctx.wait_until_sim(release + prof["rest_s"],
                           f"{label}: {prof['name']} ({i + 1}/{len(p['profiles'])})")


DRIVERS = dict(force_trials=force_trials, hold=hold, path_lap=path_lap, push=push,
               push_profiles=push_profiles)
