"""What each experiment of ``reproduce`` runs: launch files, args, scenarios (no rospy).

An :class:`Experiment` is a list of :class:`Run` s recorded into one bag; each run starts its
launch file with its args (headless, lockstep, so sim time), then the scenario driver
(:mod:`panda_sim.ros.experiment_drivers`) does ``scenario`` with ``params``. ``short=True`` gives
the few-seconds versions the tests run.
"""
from dataclasses import dataclass, field
from typing import Tuple

from panda_sim.model import interface_names as names

#: the recorded topics (:mod:`panda_sim.model.interface_names`), of the single robot
_ROBOT = names.RobotNames()
SIM = _ROBOT.ns
TIP_STATE = _ROBOT.tip_state
ROBOT_STATE = _ROBOT.robot_state
JOINT_STATES = _ROBOT.joint_states
APPLIED = _ROBOT.applied_wrench
CTRL = names.private(names.CONTROLLER_NODE, "")
GOAL = CTRL + names.GOAL
PATH = CTRL + names.PATH
EVENTS = CTRL + names.EVENTS
MODE = CTRL + names.law_mode("compliance")
ROSOUT = names.ROSOUT
RUN_MARKER = names.RUN_MARKER

#: Topics of a controller experiment (the run marker is published by the driver).
CONTROLLER_TOPICS = (TIP_STATE, APPLIED, GOAL, PATH, EVENTS, MODE, ROSOUT, RUN_MARKER)
#: Topics of the force detection experiment (no controller; the states at 100 Hz).
FORCE_TOPICS = (TIP_STATE, ROBOT_STATE, JOINT_STATES, APPLIED, ROSOUT, RUN_MARKER)

#: The default EE position at the neutral pose (panda_hand), m: the workspace sphere's centre.
DEFAULT_EE_M = (0.3106, 0.0057, 0.5865)
#: The thesis's sphere radius, and the one used: with the hand pointing down the arm reaches
#: about 0.40 m along +x from the default EE pose, so a 0.5 m sphere's +x boundary is out of
#: reach; 0.35 m is the largest radius whose +x point the arm reaches away from the
#: stretched-elbow singularity.
THESIS_SPHERE_RADIUS_M = 0.5
REACHABLE_SPHERE_RADIUS_M = 0.35

COMMON_ARGS = dict(lockstep="true", lockstep_timeout_s="1.0", rviz="false")
CONTROLLER_ARGS = dict(COMMON_ARGS, console_period_s="0.0", rate_hz="1000.0")
TUNED = dict(profile="tuned")
#: the thesis's Gazebo arm: no torque limits, no rate limit, no reflexes (UNPHYSICAL), and so
#: no need for the controller to scale its command into the limits either
LIFTED = dict(lift_limits_unphysical="true", torque_limit_scaling="false")
#: What a label says of a run with :data:`LIFTED`: exactly what was lifted.
LIFTED_LABEL = "torque limits, rate limit and reflexes lifted (unphysical)"

#: The thesis's compliance (the profile ``thesis_text``) with each sign of ``k_smoothen`` the
#: thesis gives: its text's F_tot = F + 0.1 f, and its appendix code's -0.1; (name, value).
THESIS_COMPLIANCE_SIGNS = (("thesis text", "0.1"), ("appendix code", "-0.1"))


def thesis_compliance_label(label, sign):
    """``label`` with ``{compliance}`` naming the thesis compliance with the ``k_smoothen`` of
    ``sign`` ('thesis text' or 'appendix code')."""
    k = float(dict(THESIS_COMPLIANCE_SIGNS)[sign])
    return label.format(compliance=f"thesis compliance ({sign}: k_smoothen {k:+g})")


def thesis_compliance(label, args):
    """[(label, args)]: the run ``label`` (see :func:`thesis_compliance_label`) once per
    :data:`THESIS_COMPLIANCE_SIGNS`."""
    return [(thesis_compliance_label(label, sign),
             dict(args, compliance_profile="thesis_text", k_smoothen=k))
            for sign, k in THESIS_COMPLIANCE_SIGNS]


#: The two plants every experiment is run on: model = plant (the ideal row), and a plant that
#: is not its model (the realistic row; ``src/panda_sim/sim/plants.py``).
IDENTIFIED = "identified"
REALISTIC = "realistic"
PLANT_LABEL = {IDENTIFIED: "identified plant (model = plant)",
               REALISTIC: "realistic plant"}
#: The realistic plant's seed of a single-run experiment (perturbation, sensor offsets, noise).
REALISTIC_SEED = 1
#: Force detection on the realistic plant: one simulator per trial, trial k with plant_seed and
#: torque-sensor noise seed ``REALISTIC_TRIAL_SEEDS[k]`` (each trial a different arm).
REALISTIC_TRIAL_SEEDS = (1, 2, 3, 4, 5)

#: Fig. 4.9's forces (N) in its order.
FORCE_ROWS = ((0.0, 0.0, -100.0), (0.0, 0.0, -200.0), (0.0, 0.0, -300.0), (0.0, 0.0, -400.0),
              (0.0, 100.0, 0.0), (0.0, 200.0, 0.0), (100.0, 0.0, 0.0), (200.0, 0.0, 0.0))


def plant_args(plant, seed=REALISTIC_SEED):
    """The launch args choosing ``plant`` (and the realistic plant's seeds)."""
    if plant == IDENTIFIED:
        return dict(plant=IDENTIFIED)
    return dict(plant=REALISTIC, plant_seed=str(seed), torque_sensor_noise_seed=str(seed))


def on_plant(label, plant):
    """A run label with its plant: 'tuned, 10 s lap; realistic plant'."""
    return f"{label}; {PLANT_LABEL[plant]}"


@dataclass(frozen=True)
class Run:
    label: str
    launch: str
    args: dict
    scenario: str
    params: dict = field(default_factory=dict)
    note: str = ""


@dataclass(frozen=True)
class Experiment:
    name: str
    number: int
    title: str
    topics: Tuple[str, ...]
    runs: Tuple[Run, ...]


def _on(plants, label, launch, args, scenario, params, **kw):
    """The run on each of ``plants`` (identified first)."""
    return [Run(on_plant(label, p), launch, dict(args, **plant_args(p)), scenario, dict(params),
                **kw) for p in plants]


BOTH = (IDENTIFIED, REALISTIC)


def _force_detection(short):
    lifted = f"{LIFTED_LABEL}"
    configs = [(lifted, "true"), ("Panda limits", "false")]
    params = dict(forces=[list(f) for f in FORCE_ROWS], trials=1, onset_s=1.0,
                  duration_s=1.0, tail_s=0.1, settle_after_onset_s=0.3)
    if short:  # the test: the realistic arm with the Panda's limits, -100 N (held)
        params.update(forces=[[0.0, 0.0, -100.0]], onset_s=0.5, duration_s=0.5,
                      settle_after_onset_s=0.25)
    runs = []
    for label, lift in configs:
        if short and lift == "true":
            continue
        args = dict(COMMON_ARGS, rate="100.0", lift_limits_unphysical=lift)
        note = "states at 100 Hz (the thesis's 100 samples per second)"
        if not short:  # model = plant, no noise, lockstep: every trial is the same: one
            runs.append(Run(on_plant(label, IDENTIFIED), "sim.launch",
                            dict(args, **plant_args(IDENTIFIED)), "force_trials",
                            dict(params, first_trial=0), note=note))
        seeds = REALISTIC_TRIAL_SEEDS[:1] if short else REALISTIC_TRIAL_SEEDS
        for k, seed in enumerate(seeds):
            runs.append(Run(on_plant(label, REALISTIC), "sim.launch",
                            dict(args, **plant_args(REALISTIC, seed)), "force_trials",
                            dict(params, first_trial=k, seed=seed), note=note))
    return Experiment("force_detection", 1, "Force detection (thesis 4.3.1, Fig. 4.9)",
                      FORCE_TOPICS, tuple(runs))


def _workspace(short):
    r = REACHABLE_SPHERE_RADIUS_M
    goal = [round(DEFAULT_EE_M[0] + 0.8, 4), DEFAULT_EE_M[1], DEFAULT_EE_M[2]]
    base = dict(CONTROLLER_ARGS, goal_source="fixed", fixed_goal_position_m=str(goal),
                workspace_enabled="true",
                workspace_region=f"{{type: sphere, center: start, radius: {r}}}")
    params = dict(run_s=4.0 if short else 8.0, radius_m=r, goal_m=goal)
    note = "UNPHYSICAL: with the Panda's limits the thesis gains trip a joint-velocity reflex"
    tuned = _on((REALISTIC,) if short else BOTH, "tuned, virtual wall, Panda limits",
                "workspace_limit.launch", dict(base, workspace_mode="enforce", **TUNED), "hold",
                params)
    if short:  # the test: the realistic arm with the Panda's limits ends inside the sphere
        return Experiment("workspace", 2, "Workspace limitation (thesis 5.1, Fig. 5.2)",
                          CONTROLLER_TOPICS, tuple(tuned))
    runs = (_on(BOTH, f"thesis gains, virtual wall (ours), {LIFTED_LABEL}",
                "workspace_limit.launch", dict(base, workspace_mode="enforce", **LIFTED), "hold",
                params, note=note)
            + _on((IDENTIFIED,), f"thesis gains, goals clamped only (A.2), {LIFTED_LABEL}",
                  "workspace_limit.launch", dict(base, workspace_mode="goal_only", **LIFTED),
                  "hold", params, note=note)
            + _on(BOTH, "thesis gains, virtual wall, Panda limits", "workspace_limit.launch",
                  dict(base, workspace_mode="enforce"), "hold", params)
            + tuned)
    return Experiment("workspace", 2, "Workspace limitation (thesis 5.1, Fig. 5.2)",
                      CONTROLLER_TOPICS, tuple(runs))


def _path(short):
    def run(plants, label, lap_s, extra):
        args = dict(CONTROLLER_ARGS, path_type="cubic_circle", path_loop="false",
                    path_params=f"{{lap_duration_s: {lap_s}, laps: 1}}", **extra)
        return _on(plants, label, "path.launch", args, "path_lap",
                   dict(lap_duration_s=lap_s, watch_s=lap_s + (0.5 if short else 1.5)))
    if short:  # the test: the tuned profile's target on the realistic arm, the whole lap
        return Experiment("path", 3, "Path planning: the circle of A.3 (thesis 5.2, Fig. 5.3)",
                          CONTROLLER_TOPICS,
                          tuple(run((REALISTIC,), "tuned, 10 s lap", 10.0, TUNED)))
    runs = (run(BOTH, "thesis gains, 10 s lap", 10.0, {})
            + run((IDENTIFIED,), "thesis gains, 2 s lap (the thesis's 'rhomboid' case)", 2.0, {})
            + run(BOTH, "tuned, 10 s lap", 10.0, TUNED)
            + run(BOTH, "tuned, 2 s lap", 2.0, TUNED))
    return Experiment("path", 3, "Path planning: the circle of A.3 (thesis 5.2, Fig. 5.3)",
                      CONTROLLER_TOPICS, tuple(runs))


def _stiffness(short):
    base = dict(CONTROLLER_ARGS, law="compliance")
    params = dict(force_n=[0.0, 0.0, -5.0], settle_s=0.3 if short else 0.5,
                  duration_s=2.0, tail_s=0.1 if short else 1.5)
    if short:  # the test: the tuned profile's target, the text's sign
        label, args = thesis_compliance("tuned, {compliance}", dict(base, **TUNED))[0]
        return Experiment("stiffness", 4,
                          "Stiffness control: 5 N down for 2 s (thesis 5.3, Fig. 5.4)",
                          CONTROLLER_TOPICS,
                          tuple(_on((REALISTIC,), label, "compliance.launch", args, "push",
                                    params)))
    runs = []
    for gains, extra in (("thesis gains", {}), ("tuned", TUNED)):
        for label, args in thesis_compliance(gains + ", {compliance}", dict(base, **extra)):
            runs += _on(BOTH, label, "compliance.launch", args, "push", params)
    return Experiment("stiffness", 4, "Stiffness control: 5 N down for 2 s (thesis 5.3, Fig. 5.4)",
                      CONTROLLER_TOPICS, tuple(runs))


def _force_control(short):
    params = dict(force_n=[0.0, 0.0, -25.0], settle_s=0.3 if short else 0.5, duration_s=0.5,
                  tail_s=0.7 if short else 2.0)
    comp = dict(CONTROLLER_ARGS, law="compliance")
    relaxed = "UNPHYSICAL: a real Panda would stop in a joint-velocity reflex"
    tuned = _on((REALISTIC,) if short else BOTH, "tuned, damped compliance", "compliance.launch",
                dict(comp, compliance_profile="damped", **TUNED), "push", params)
    if short:
        return Experiment("force_control", 5,
                          "Force control: 25 N on z for 0.5 s (thesis 5.3, Fig. 5.5)",
                          CONTROLLER_TOPICS, tuple(tuned))
    runs = (_on((IDENTIFIED,), f"thesis gains, without compliance (PD), {LIFTED_LABEL}",
                "compliance.launch", dict(CONTROLLER_ARGS, law="pd", **LIFTED), "push", params,
                note=relaxed)
            + [run for label, args in thesis_compliance(
                "thesis gains, {compliance}, " + LIFTED_LABEL, dict(comp, **LIFTED))
               for run in _on((IDENTIFIED,), label, "compliance.launch", args, "push", params,
                              note=relaxed)]
            + _on(BOTH, "thesis gains, damped compliance (our default), Panda limits",
                  "compliance.launch", dict(comp, compliance_profile="damped"), "push", params)
            + _on(BOTH, "tuned, without compliance", "compliance.launch",
                  dict(CONTROLLER_ARGS, law="pd", **TUNED), "push", params)
            + tuned)
    return Experiment("force_control", 5,
                      "Force control: 25 N on z for 0.5 s (thesis 5.3, Fig. 5.5)",
                      CONTROLLER_TOPICS, tuple(runs))


#: Human-like push profiles (N along +y, trapezoids with 0.1 s ramps unless ``ramp_s`` says
#: otherwise): short pushes, steady pulls, a slow ramp.
PUSH_PROFILES = (
    dict(name="short push 20 N", force_n=20.0, hold_s=0.3, rest_s=2.0),
    dict(name="short push 50 N", force_n=50.0, hold_s=0.3, rest_s=2.0),
    dict(name="short push 100 N", force_n=100.0, hold_s=0.3, rest_s=2.0),
    dict(name="short push 150 N", force_n=150.0, hold_s=0.3, rest_s=2.0),
    dict(name="steady pull 20 N", force_n=20.0, hold_s=2.0, rest_s=2.0),
    dict(name="steady pull 40 N", force_n=40.0, hold_s=2.0, rest_s=2.0),
    # a force growing slowly until the tool has moved: what it takes to move it 10 cm
    dict(name="slow ramp to 60 N", force_n=60.0, hold_s=0.0, rest_s=1.0, ramp_s=3.0),
)
PUSH_DIRECTION = (0.0, 1.0, 0.0)
PUSH_RAMP_S = 0.1
#: The hand-guiding comparison pushes with up to 150 N on purpose (what it takes to move the
#: tool, not a stop): the thesis's 200 N security threshold, above every profile, for every
#: controller (the damped profile's default, 80 N, would stop the 100 N and 150 N pushes).
PUSH_PROFILE_THRESHOLD = dict(security_threshold_n="200.0")


def _hand_guiding(short):
    profiles = [dict(p) for p in PUSH_PROFILES]
    if short:
        profiles = [dict(name="short push 50 N", force_n=50.0, hold_s=0.3, rest_s=0.8)]
    params = dict(profiles=profiles, direction=list(PUSH_DIRECTION), ramp_s=PUSH_RAMP_S,
                  settle_s=0.2)
    comp = dict(CONTROLLER_ARGS, law="compliance", **PUSH_PROFILE_THRESHOLD)
    admittance = _on((REALISTIC,) if short else BOTH, "admittance hand guiding",
                     "compliance.launch", dict(CONTROLLER_ARGS, law="admittance", **TUNED,
                                               **PUSH_PROFILE_THRESHOLD),
                     "push_profiles", params)
    runs = admittance
    if not short:
        runs = ([run for label, args in thesis_compliance(
                    "{compliance}, threshold-based, " + LIFTED_LABEL, dict(comp, **LIFTED))
                 for run in _on((IDENTIFIED,), label, "compliance.launch", args,
                                "push_profiles", params,
                                note="UNPHYSICAL: its undamped force mode trips the "
                                     "joint-velocity reflex on a real Panda")]
                + _on(BOTH, "damped compliance (our default)", "compliance.launch",
                      dict(comp, compliance_profile="damped"), "push_profiles", params)
                + admittance)
    return Experiment("hand_guiding", 6,
                      "Hand guiding: thesis compliance vs admittance (proposed, chapter 6)",
                      CONTROLLER_TOPICS, tuple(runs))


_BUILDERS = (_force_detection, _workspace, _path, _stiffness, _force_control, _hand_guiding)
NAMES = ("force_detection", "workspace", "path", "stiffness", "force_control", "hand_guiding")


#: The order ``reproduce`` runs them in: the tuned profile's targets first, the longest last
#: (an interrupted run keeps the experiments it finished; RESULTS.md orders them by number).
RUN_ORDER = ("path", "stiffness", "force_detection", "force_control", "workspace",
             "hand_guiding")


def experiments(short=False, only=None, run_order=False):
    """The experiments by number, or in :data:`RUN_ORDER` (``only``: a collection of names to
    keep)."""
    out = [b(short) for b in _BUILDERS]
    if run_order:
        out.sort(key=lambda e: RUN_ORDER.index(e.name))
    if only:
        unknown = set(only) - set(NAMES)
        if unknown:
            raise ValueError(f"unknown experiment(s) {sorted(unknown)}; known: {list(NAMES)}")
        out = [e for e in out if e.name in only]
    return out


def trapezoid_layers(force_n, start_s, hold_s, ramp_s, layers=10):
    """A trapezoidal push as stacked constant wrenches (start, duration, force share): layer k
    starts ``k ramp/layers`` after ``start_s`` and ends as much before the end, so their sum
    rises over ``ramp_s``, holds ``force_n`` for ``hold_s`` and falls over ``ramp_s``."""
    if layers < 1 or ramp_s < 0 or hold_s < 0:
        raise ValueError("layers >= 1, ramp_s >= 0 and hold_s >= 0 required")
    total = 2.0 * ramp_s + hold_s
    step = ramp_s / layers
    share = float(force_n) / layers
    return [(start_s + k * step, total - 2.0 * k * step, share) for k in range(layers)]
