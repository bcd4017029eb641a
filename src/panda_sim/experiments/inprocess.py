"""The reproduction plan's experiments in one process, without ROS: fast enough to sweep.

:func:`run_experiment` runs an experiment of :mod:`panda_sim.experiments.plan` on the simulated
world and a controller and returns its figures as a plain, JSON-able dict: the rows ``reproduce``
computes from its bag (the same :func:`panda_sim.experiments.analysis.analyze` on the same
:class:`~panda_sim.experiments.run_data.RunData`), plus the run's timing.

The world is the simulator node's: ``simulator_setup(SIMULATOR_PARAMETERS.validated(values))``
and ``build_world``, so the plant, its sensors, friction, observer, hold and reflex rules are
the node's own. :class:`LockstepSession` is the node's lockstep loop without topics: it
publishes a state (the command watchdog is told, as the node tells it), the controller answers
that state once, the arm takes the command as the node's command callback hands it over
(:meth:`~panda_sim.sim.world.SimulatedArm.take_command`, the state's stamp echoed), then the
world steps ``publish_every`` physics steps with the scheduled body wrenches. A controller that
answers nothing (``None``: the robot is stopped, or no controller) leaves the arm to the
simulator's own hold and command timeout, as over ROS.

A controller is either :class:`FeatureControllerAnswer` (the controller node's cycle: the
feature core, its availability rules, its events, its ~goal at ``status_rate_hz``) built from
controller parameter values, or any callable ``f(snapshot) -> 7 joint torques (Nm)`` (or
None: no command) of a :class:`StateSnapshot`: what the node's RobotState and EndPointState
carry, plus the measured joint positions and velocities.

The scenarios are :mod:`panda_sim.ros.experiment_drivers`'s on the session: a paused restart
resets the arm to the start pose and publishes that state (the controller answers it), then
the controller starts over there; pushes are Gazebo-style wrenches on ``panda::panda_link7``
(:mod:`panda_sim.sim.body_wrench`), scheduled on the simulated clock.
"""
import json
import time
from dataclasses import dataclass
from typing import Optional

import numpy as np
import yaml

from panda_sim.experiments import analysis, plan
from panda_sim.experiments import report as report_module
from panda_sim.experiments.run_data import RunData
from panda_sim.features.controller.control_period_checks import check_path
from panda_sim.features.controller.controller_config import (config_from_params,
                                                             resolve_tuning_values,
                                                             tuning_from_values)
from panda_sim.features.controller.controller_core import FeatureController
from panda_sim.features.controller.controller_parameters import CONTROLLER_PARAMETERS
from panda_sim.features.paths import path_from_params, path_samples_m
from panda_sim.features.controller.robot_availability import (HOLD_HERE, START_OVER,
                                                              RobotAvailability)
from panda_sim.features.tracking_law import tracking_law_type
from panda_sim.model.force_sign import force_env_on_robot_n
from panda_sim.model.panda_model import ARM_JOINT_NAMES, N_JOINTS
from panda_sim.model.throttle import PeriodGate
from panda_sim.model.validation import all_finite
from panda_sim.sim.body_wrench import WorldBodies, WrenchSchedule
from panda_sim.sim.joint_command import (TORQUE_MODE, CommandRejection, ParsedCommand,
                                        parse_joint_command)
from panda_sim.sim.parameters import SIMULATOR_PARAMETERS
from panda_sim.sim.simulator_setup import build_world, simulator_setup

#: rosgraph_msgs/Log levels of the texts a run logs (what the analysis reads of /rosout)
INFO, WARN, ERROR = 2, 4, 8
SIMULATOR_LOG = "/panda_simulator"
CONTROLLER_LOG = "/panda_controller"
#: the body the scenarios push (Gazebo's ``model::link``), as the drivers do
PUSH_BODY = "panda::panda_link7"
#: what the launch files set besides the controller parameters' defaults
LAUNCH_DEFAULTS = {
    "path.launch": dict(goal_source="path"),
    "compliance.launch": dict(law="compliance", compliance_profile="damped",
                              wall_stiffness_npm=10000.0),
    "workspace_limit.launch": dict(workspace_enabled=True),
}
#: launch args spelled differently from their parameter
ARG_TO_PARAMETER = dict(rate="publish_rate_hz")
#: simulated time the controller holds the start before a push scenario resets the arm (the
#: drivers wait for the nodes and the recorder first)
WARM_UP_S = 0.5
#: the longest a scenario waits for a controller event (simulated s)
EVENT_TIMEOUT_S = 60.0


class StateSnapshot:
    """One published state, base frame ``panda_link0``, SI units: what a controller reads of
    RobotState and EndPointState (the fields of the ROS listener's snapshot) plus the joints of
    the JointState and the ground-truth wrench of applied_wrench. Not to be modified.

    ``time_s``; ``T_base_ee`` 4x4; ``jacobian`` 6x7; ``twist`` (6,) J dq; ``mass_matrix`` 7x7;
    ``gravity_nm``, ``coriolis_nm`` (7,); ``wrench_ext_o`` (6,) the estimate, as
    O_F_ext_hat_K; ``robot_mode``; ``q_rad``, ``dq_radps``, ``tau_measured_nm`` (7,) measured;
    ``applied_wrench_o`` (6,) ground truth (experiments only).
    """

    __slots__ = ("time_s", "T_base_ee", "jacobian", "twist", "mass_matrix", "gravity_nm",
                 "coriolis_nm", "wrench_ext_o", "robot_mode", "q_rad", "dq_radps",
                 "tau_measured_nm", "applied_wrench_o")

    def __init__(self, time_s, T_base_ee, jacobian, twist, mass_matrix, gravity_nm,
                 coriolis_nm, wrench_ext_o, robot_mode, q_rad, dq_radps, tau_measured_nm,
                 applied_wrench_o):
        self.time_s = time_s
        self.T_base_ee = T_base_ee
        self.jacobian = jacobian
        self.twist = twist
        self.mass_matrix = mass_matrix
        self.gravity_nm = gravity_nm
        self.coriolis_nm = coriolis_nm
        self.wrench_ext_o = wrench_ext_o
        self.robot_mode = robot_mode
        self.q_rad = q_rad
        self.dq_radps = dq_radps
        self.tau_measured_nm = tau_measured_nm
        self.applied_wrench_o = applied_wrench_o

    @property
    def position_m(self):
        return self.T_base_ee[:3, 3]


def node_world(sim_values=None):
    """The simulator node's set-up and world for these parameter values by name (the rest: the
    table's defaults, so the default plant): ``(setup, world)``; the arms are ``world.arms``."""
    setup = simulator_setup(SIMULATOR_PARAMETERS.validated(dict(sim_values or {})))
    return setup, build_world(setup)


def snapshot_of(sim_arm, time_s):
    """The :class:`StateSnapshot` of a :class:`~panda_sim.sim.world.SimulatedArm`'s observed
    state at ``time_s``."""
    t = sim_arm.terms
    status = sim_arm.robot.status
    return StateSnapshot(time_s, t.T_base_ee, t.jacobian_ee, t.jacobian_ee.dot(t.dq_radps),
                         t.mass_matrix, t.gravity_nm, t.coriolis_nm, sim_arm.estimate.wrench_o,
                         status.robot_mode, t.q_rad, t.dq_radps, status.tau_measured_nm,
                         sim_arm.applied_wrench_o)


def torque_command(tau_nm):
    """A TORQUE_MODE command as the simulator parses a JointCommand of the arm's joints in
    their order (a float64 array of 7 finite torques is taken as it is, as parsed)."""
    tau = np.asarray(tau_nm)
    if tau.dtype == np.float64 and tau.shape == (N_JOINTS,) and all_finite(tau):
        return ParsedCommand(TORQUE_MODE, effort=tau.copy())
    return parse_joint_command(TORQUE_MODE, ARM_JOINT_NAMES, (), (), tau_nm)


class RunLog:
    """What a run leaves for the analysis: the controller's events, /rosout-like texts, goals."""

    def __init__(self):
        self.events = []
        self.logs = []
        self.goals = []       # (t, x, y, z)
        self.path_m = None

    def log(self, time_s, node, level, text):
        self.logs.append((float(time_s), node, level, text))

    def event(self, time_s, text):
        text = f"[t={time_s:.3f} s] {text}"
        self.events.append(text)
        self.log(time_s, CONTROLLER_LOG, INFO, "panda_controller: " + text)


class FeatureControllerAnswer:
    """The controller node's cycle on one state, without topics: the feature core built from
    controller parameter values (name -> value, the node's private parameters), its
    availability rules (no command while the robot is stopped; what it does when the robot
    is back) and what the analysis reads of it (events, ~goal, ~path, the start-up logs)."""

    def __init__(self, values, log=None):
        self.config = cfg = config_from_params(CONTROLLER_PARAMETERS.validated(values,
                                                                               live=False))
        self.path = path_from_params(cfg.path_dict) if cfg.goal_source == "path" else None
        live = CONTROLLER_PARAMETERS.validated(values, live=True)
        self.tuning = tuning_from_values(resolve_tuning_values(live, cfg.compliance_profile),
                                         cfg)
        self.law_type = tracking_law_type(cfg)
        self.log = log or RunLog()
        self.core = None
        self.availability = RobotAvailability()
        self._every_status = PeriodGate.from_rate_hz(cfg.status_rate_hz, zero_period_due=False)
        if self.path is not None:
            self.log.path_m = path_samples_m(self.path)

    def __call__(self, snap):
        latched = self.core is not None and self.core.mode in ("safety_stop", "fault")
        a = self.availability.observe(snap.time_s, snap.robot_mode, latched)
        if a.restarted:
            self.reset(snap)
        if a.back == HOLD_HERE:
            self.core.hold_here()
        elif a.back == START_OVER:
            self.reset(snap)
        if self.core is None:
            self._start(snap)
        if self.core.due(snap.time_s):
            result = self.core.step(snap, self._force(snap), snap.q_rad, snap.dq_radps)
            for e in result.events:
                self.log.event(snap.time_s, e)
            if self._every_status(snap.time_s):
                self.log.goals.append((snap.time_s, *result.goal_position_m))
        return self.core.held_tau_nm if a.takes_commands else None

    def _force(self, snap):
        if self.config.force_source == "applied_wrench":
            return np.array(snap.applied_wrench_o[:3])
        return force_env_on_robot_n(snap.wrench_ext_o[:3], self.config.force_sign)

    def _start(self, snap):
        self.core = FeatureController(self.config, self.tuning, snap.T_base_ee, self.path)
        if self.core.region is not None:
            self.log.log(snap.time_s, CONTROLLER_LOG, INFO,
                         f"panda_controller: workspace {self.core.region!r}, "
                         f"{self.config.workspace_mode}")
        if self.path is not None:
            result = check_path(self.path, snap, self.tuning,
                                self.config.path_max_contour_error_m,
                                tracking=self.law_type.checks_path_tracking)
            text = result.summary().replace("\n", " ")
            if not result.ok and self.config.path_check == "refuse":
                self.core.path_refused = True
            self.log.log(snap.time_s, CONTROLLER_LOG, INFO if result.ok else WARN,
                         f"panda_controller: path {self.config.path_type}: {text}")

    def reset(self, snap):
        """``~reset``: hold the pose of ``snap``; compliance and path start over."""
        if self.core is not None:
            self.core.reset(snap.T_base_ee, snap.q_rad)

    def restart_path(self):
        """``~restart_path``: approach the path's start again (an approach in progress goes
        on)."""
        if self.core is None or self.core.runner is None:
            raise RuntimeError("no path (goal_source is not 'path')")
        self.core.runner.approach_again()


class CallableAnswer:
    """A user's controller: ``f(snapshot) -> 7 torques (Nm)`` or None; ``f.reset(snapshot)``
    and ``f.restart_path()`` are called when it has them, and ``f.use_log(log)`` with the
    run's :class:`RunLog` (a wrapper of a :class:`FeatureControllerAnswer` logs there)."""

    def __init__(self, f, log=None):
        self.f = f
        self.log = log or RunLog()
        if hasattr(f, "use_log"):
            f.use_log(self.log)

    def __call__(self, snap):
        tau = self.f(snap)
        return None if tau is None else np.asarray(tau, dtype=float)

    def reset(self, snap):
        if hasattr(self.f, "reset"):
            self.f.reset(snap)

    def restart_path(self):
        if hasattr(self.f, "restart_path"):
            self.f.restart_path()


class Recorder:
    """The state-rate series of one run (what the bag holds of the state topics)."""

    def __init__(self):
        self.t, self.x, self.f, self.applied, self.mode, self.effort = [], [], [], [], [], []

    def add(self, time_s, sim_arm):
        self.t.append(time_s)
        self.x.append(sim_arm.terms.T_base_ee[:3, 3].copy())
        self.f.append(np.array(sim_arm.estimate.wrench_o[:3]))
        self.applied.append(sim_arm.applied_wrench_o[:3].copy())
        self.mode.append(sim_arm.robot.status.robot_mode)
        self.effort.append(np.array(sim_arm.robot.status.tau_measured_nm))

    def run_data(self, label, meta, markers, log):
        t = np.asarray(self.t, float)
        goals = np.asarray(log.goals, float).reshape(-1, 4)
        return RunData(label=label, meta=meta, markers=markers, tip_t=t,
                       tip_position_m=np.asarray(self.x, float).reshape(-1, 3),
                       tip_force_n=np.asarray(self.f, float).reshape(-1, 3), applied_t=t,
                       applied_force_n=np.asarray(self.applied, float).reshape(-1, 3),
                       goal_t=goals[:, 0], goal_position_m=goals[:, 1:4],
                       path_m=log.path_m if log.path_m is not None else np.zeros((0, 3)),
                       events=list(log.events), logs=list(log.logs), mode_t=t,
                       robot_mode=np.asarray(self.mode, int),
                       effort_t=t, effort_nm=np.asarray(self.effort, float).reshape(-1, 7))


class LockstepSession:
    """One simulator (its parameter values) and one controller, in the node's lockstep.

    :param sim_values: simulator parameter values by name (the rest: the table's defaults).
    :param controller: a callable of a :class:`StateSnapshot` (:class:`FeatureControllerAnswer`,
        :class:`CallableAnswer`), or None (no controller: the simulator steps alone).
    :param record: keep the state-rate series (:class:`Recorder`).
    :param timing: add up the time (``time.perf_counter``) of the world's steps and of the
        controller's answers (``world_s``, ``controller_s``; the snapshot, the controller and
        the command's hand-over).
    """

    def __init__(self, sim_values=None, controller=None, record=True, timing=False):
        self.setup, self.world = node_world(sim_values)
        self.arm = self.world.arms[0]
        self.every = self.setup.pacing.publish_every
        self.controller = controller
        self.log = getattr(controller, "log", None) or RunLog()
        bodies = WorldBodies([("panda", self.arm)])
        self._bodies = bodies
        self.schedule = WrenchSchedule(bodies.names())
        self.recorder = Recorder() if record else None
        self.timing = timing
        self.world_s = 0.0
        self.controller_s = 0.0
        self.states = 0
        self.markers = []
        self.publish_state()

    def attach(self, controller):
        """Hand the arm to ``controller`` from now on; it answers the current state at once."""
        self.controller = controller
        self.log = getattr(controller, "log", None) or self.log
        if controller is not None:
            self._answer(self.world.sim_time_s, int(round(self.world.sim_time_s * 1e9)))

    @property
    def now_s(self):
        return self.world.sim_time_s

    def close(self):
        self.world.close()

    # -- the node's loop ---------------------------------------------------------------------
    def publish_state(self):
        """Publish the state now and take the controller's answer to it."""
        now = self.world.sim_time_s
        arm = self.arm
        stamp_ns = int(round(now * 1e9))
        reflex = arm.state_published(stamp_ns, now)
        if reflex:
            self.log.log(now, SIMULATOR_LOG, ERROR,
                         f"panda_sim: communication reflex at t={now:.3f} s: {reflex}")
        self.states += 1
        if self.recorder is not None:
            self.recorder.add(now, arm)
        if self.controller is not None:
            self._answer(now, stamp_ns)

    def _answer(self, now, stamp_ns):
        arm = self.arm
        c0 = time.perf_counter() if self.timing else 0.0
        tau = self.controller(snapshot_of(arm, now))
        command = None if tau is None else torque_command(tau)
        if isinstance(command, CommandRejection):
            self.log.log(now, SIMULATOR_LOG, ERROR, "panda_sim: rejected joint_command/"
                         f"{command.kind}: {command.message}; the arm keeps doing what it did")
        elif command is not None:
            _, reflex = arm.take_command(command, now, stamp_ns, 0.0)
            if reflex:
                self.log.log(now, SIMULATOR_LOG, ERROR,
                             f"panda_sim: reflex at t={now:.3f} s: {reflex}")
        if self.timing:
            self.controller_s += time.perf_counter() - c0

    def step_state(self):
        """The physics steps of one state period, then the state they leave."""
        world = self.world
        for _ in range(self.every):
            c0 = time.perf_counter() if self.timing else 0.0
            wrenches = self._bodies.per_arm(self.schedule.active(world.sim_time_s,
                                                                 world.dt_s))
            events = world.step(wrenches)[0]
            if self.timing:
                self.world_s += time.perf_counter() - c0
            if events.estimator_error or events.collision_errors or events.reflex_errors:
                self._report(events)
        self.publish_state()

    def run_until(self, t_s, until=None):
        """Step until simulated time ``t_s`` (or ``until()`` is true); True if ``until`` ended
        it."""
        while self.world.sim_time_s < t_s - 0.5 * self.world.dt_s:
            if until is not None and until():
                return True
            self.step_state()
        return until is not None and until()

    def _report(self, events):
        now = self.world.sim_time_s
        if events.collision_errors:
            self.log.log(now, SIMULATOR_LOG, ERROR,
                         f"panda_sim: collision reflex at t={now:.3f} s")
        if events.reflex_errors:
            t = self.arm.terms
            lim = self.arm.robot.limits
            bad = [f"panda_joint{i + 1} (q {t.q_rad[i]:.3f} rad, dq {t.dq_radps[i]:.3f} rad/s)"
                   for i in range(7) if abs(t.dq_radps[i]) > lim.dq_max_radps[i]
                   or not lim.q_min_rad[i] <= t.q_rad[i] <= lim.q_max_rad[i]]
            self.log.log(now, SIMULATOR_LOG, ERROR,
                         f"panda_sim: reflex at t={now:.3f} s: "
                         f"{', '.join(sorted(events.reflex_errors))} at {', '.join(bad)}")

    # -- what the drivers call -----------------------------------------------------------------
    def push(self, force_n, start_s, duration_s):
        res = self.schedule.apply(PUSH_BODY, "world", (0.0, 0.0, 0.0), force_n, (0.0, 0.0, 0.0),
                                  start_s, duration_s, self.world.sim_time_s,
                                  self._bodies.rotation)
        if not res.success:
            raise ValueError(res.status_message)

    def paused_restart(self, controller):
        """Clear the wrenches, the arm back to the start pose (that state published and
        answered), then the controller holds it (``controller``)."""
        self.schedule.clear(PUSH_BODY)
        self.arm.reset(self.setup.initial_q_rad)
        self.publish_state()
        if controller and self.controller is not None:
            self.controller.reset(snapshot_of(self.arm, self.world.sim_time_s))

    def mark(self, event, **fields):
        fields.update(event=event, t_sim=self.world.sim_time_s)
        self.markers.append(fields)

    def wait_for_event(self, needle, timeout_s=EVENT_TIMEOUT_S):
        n = len(self.log.events)
        found = self.run_until(self.now_s + timeout_s,
                               lambda: any(needle in e for e in self.log.events[n:]))
        if not found:
            raise RuntimeError(f"no controller event {needle!r} within {timeout_s:.0f} s")

    def run_data(self, label, meta):
        return self.recorder.run_data(label, meta, list(self.markers), self.log)


# -- the scenarios (ros/experiment_drivers.py's, on a session) --------------------------------
def force_trials(s, p):
    for force in p["forces"]:
        for trial in range(p["trials"]):
            s.paused_restart(controller=False)
            t0 = s.now_s
            s.push(force, t0 + p["onset_s"], p["duration_s"])
            s.mark("trial", force_n=force, trial=p.get("first_trial", 0) + trial, t0=t0,
                   seed=p.get("seed"), onset_s=p["onset_s"], duration_s=p["duration_s"],
                   settle_after_onset_s=p["settle_after_onset_s"])
            s.run_until(t0 + p["onset_s"] + p["duration_s"] + p["tail_s"])


def hold(s, p):
    s.mark("window", t0=0.0, **p)
    s.run_until(p["run_s"])


def path_lap(s, p):
    """``~restart_path`` at ``restart_s`` (default 0: the driver calls it as soon as the nodes
    are up, in lockstep during the first approach: the lap is the first one)."""
    s.run_until(p.get("restart_s", 0.0))
    s.controller.restart_path()
    s.wait_for_event("path started")
    t0 = s.now_s
    s.mark("window", t0=t0, **p)
    s.run_until(t0 + p["watch_s"])


def push(s, p):
    s.run_until(WARM_UP_S)
    s.paused_restart(controller=True)
    t0 = s.now_s
    s.push(p["force_n"], t0 + p["settle_s"], p["duration_s"])
    s.mark("window", t0=t0, onset_s=t0 + p["settle_s"], **p)
    s.run_until(t0 + p["settle_s"] + p["duration_s"] + p["tail_s"])


def push_profiles(s, p):
    s.run_until(WARM_UP_S)
    for prof in p["profiles"]:
        s.paused_restart(controller=True)
        t0 = s.now_s
        onset = t0 + p["settle_s"]
        ramp_s = prof.get("ramp_s", p["ramp_s"])
        layers = max(10, int(round(ramp_s / 0.05)))
        for start, duration, share in plan.trapezoid_layers(prof["force_n"], onset,
                                                            prof["hold_s"], ramp_s,
                                                            layers=layers):
            s.push([share * d for d in p["direction"]], start, duration)
        release = onset + 2 * ramp_s + prof["hold_s"]
        s.mark("profile", t0=t0, onset_s=onset, release_s=release, **dict(prof, ramp_s=ramp_s))
        s.run_until(release + prof["rest_s"])


SCENARIOS = dict(force_trials=force_trials, hold=hold, path_lap=path_lap, push=push,
                 push_profiles=push_profiles)


# -- a plan run's values -----------------------------------------------------------------------
def _arg_value(table, name, text):
    """A launch arg's string as the parameter server holds it (YAML, as roslaunch reads a
    ``<param value=...>``; a ``str`` parameter keeps its text)."""
    if not isinstance(text, str) or table[name].kind == "str":
        return text
    return yaml.safe_load(text)


def run_values(run):
    """``(simulator values, controller values)`` of a plan :class:`~panda_sim.experiments.plan.Run`:
    its launch file's defaults and its args, split by the table that declares them."""
    sim, ctrl = {}, dict(LAUNCH_DEFAULTS.get(run.launch, {}))
    for arg, text in run.args.items():
        name = ARG_TO_PARAMETER.get(arg, arg)
        if name in SIMULATOR_PARAMETERS:
            sim[name] = _arg_value(SIMULATOR_PARAMETERS, name, text)
        if name in CONTROLLER_PARAMETERS:
            ctrl[name] = _arg_value(CONTROLLER_PARAMETERS, name, text)
    return sim, ctrl


def controller_of(controller, plan_values, log):
    """The answer of a ``controller`` argument of :func:`run_experiment`."""
    if callable(controller):
        return CallableAnswer(controller, log)
    values = dict(plan_values)
    if isinstance(controller, str):
        values["profile"] = controller
    elif controller is not None:
        values.update(controller)
    return FeatureControllerAnswer(values, log)


@dataclass
class RunOutcome:
    """One run: its data for the analysis, an error if it failed, its figures of cost."""

    data: RunData
    error: Optional[str]
    sim_s: float
    wall_s: float
    cpu_s: float
    world_s: float
    controller_s: float
    states: int


def run_plan_run(run, controller=None, sim_values=None, timing=False):
    """One :class:`~panda_sim.experiments.plan.Run` in-process: its simulator values updated
    with ``sim_values``, the plan's controller (``controller`` None), a profile name, controller
    values over the plan's, or a callable (see :func:`run_experiment`). Returns a
    :class:`RunOutcome`."""
    sim, ctrl = run_values(run)
    sim.update(sim_values or {})
    log = RunLog()
    answer = None if run.launch == "sim.launch" else controller_of(controller, ctrl, log)
    wall0, cpu0 = time.monotonic(), time.process_time()
    session = LockstepSession(sim, answer, timing=timing)
    if answer is None:
        session.log = log
    meta = dict(label=run.label, launch=run.launch, args=dict(run.args), scenario=run.scenario,
                note=run.note, event="start")
    error = None
    try:
        SCENARIOS[run.scenario](session, run.params)
    except (RuntimeError, ValueError) as e:
        error = str(e)
    finally:
        session.close()
    return RunOutcome(session.run_data(run.label, meta), error, session.now_s,
                      time.monotonic() - wall0, time.process_time() - cpu0,
                      session.world_s, session.controller_s, session.states)


def _jsonable(d):
    return json.loads(json.dumps(d, default=report_module._json_default))


def run_experiment(name, controller=None, sim_values=None, short=True, runs=None):
    """Run the plan's experiment ``name`` in-process and return its figures (a JSON-able dict).

    :param name: one of :data:`panda_sim.experiments.plan.NAMES`.
    :param controller: None: each run's controller as the plan has it; ``"thesis"`` or
        ``"tuned"``: that profile in the plan's runs; a dict: controller parameter values over
        the plan's (:data:`~panda_sim.features.controller.controller_parameters.CONTROLLER_PARAMETERS`);
        a callable ``f(snapshot) -> 7 torques (Nm) or None`` of a :class:`StateSnapshot`
        (optional ``f.reset(snapshot)``, ``f.restart_path()``). Force detection has no
        controller and ignores it.
    :param sim_values: simulator parameter values over the plan's
        (:data:`~panda_sim.sim.parameters.SIMULATOR_PARAMETERS`: ``plant``, ``plant_seed``,
        ``plant_payload_kg``, ``torque_sensor_noise_seed``, ...).
    :param short: the plan's few-seconds version (one run, on the realistic plant) or the full.
    :param runs: indexes of the experiment's runs to run (None: all).
    :returns: ``name``, ``title``, ``rows`` (the figures, as ``reproduce``'s NAME.json),
        ``notes``, ``runs`` (label, scenario, params, simulator and controller values, and
        ``error`` if it failed) and ``cost`` (simulated s, wall s, CPU s, the time in the
        world's steps and in the controller's answers).
    """
    exp = next(e for e in plan.experiments(short=short, only=[name]))
    chosen = [r for i, r in enumerate(exp.runs) if runs is None or i in runs]
    outcomes = [run_plan_run(r, controller, sim_values, timing=True) for r in chosen]
    rep = analysis.analyze(name, [o.data for o in outcomes])
    out = report_module.report_dict(rep)
    described = []
    for r, o in zip(chosen, outcomes):
        sim, ctrl = run_values(r)
        sim.update(sim_values or {})
        d = dict(label=r.label, scenario=r.scenario, params=r.params, sim_values=sim,
                 controller=("callable" if callable(controller) else
                             dict(ctrl, **({"profile": controller} if isinstance(controller, str)
                                           else controller or {}))))
        if o.error:
            d["error"] = o.error
            out["notes"] = list(out["notes"]) + [f"run '{r.label}' failed: {o.error}"]
        described.append(d)
    out["runs"] = described
    out["cost"] = dict(sim_s=sum(o.sim_s for o in outcomes),
                       wall_s=sum(o.wall_s for o in outcomes),
                       cpu_s=sum(o.cpu_s for o in outcomes),
                       world_s=sum(o.world_s for o in outcomes),
                       controller_s=sum(o.controller_s for o in outcomes),
                       states=sum(o.states for o in outcomes))
    return _jsonable(out)


__all__ = ["CallableAnswer", "FeatureControllerAnswer", "LockstepSession", "RunLog",
           "RunOutcome", "SCENARIOS", "StateSnapshot", "controller_of", "run_experiment",
           "run_plan_run", "run_values", "snapshot_of", "torque_command"]
