"""A sweep's spec: which experiments, which controllers, how many arms, and how each arm is drawn.

A spec is a YAML mapping (``sweeps/default.yaml``)::

    arms: 100                    # how many arms
    root_seed: 2026              # arm i draws from numpy.random.SeedSequence(root_seed).spawn(arms)[i]
    experiments: [path, stiffness, force_detection]
    controllers: [tuned, thesis] # the project's profiles, or "package.module:function"
    distributions: {...}         # see DISTRIBUTIONS
    targets: {path.tracking_rms_mm: {max: 2.0}, ...}

A distribution is uniform: a number ``b`` draws from ``[-b, b]`` (per link or per joint where
the quantity is), a pair ``[lo, hi]`` from that range. An arm's draws are plain numbers (its
plant file, :func:`panda_sim.sim.plants.plant_from_draws`, plus the command latency), so a
record carries its arm and any arm replays without the spec or the seed.

A figure (:data:`FIGURES`) is one number of an experiment's rows (``run_experiment``'s output),
named ``experiment.figure``; a target bounds it (``min``, ``max``, inclusive).

No ROS, no PyBullet.
"""
import hashlib
import importlib
import json
from dataclasses import dataclass

import numpy as np
import yaml

from panda_sim.experiments import plan
from panda_sim.features.controller.controller_parameters import CONTROLLER_PARAMETERS
from panda_sim.model.panda_model import N_JOINTS
from panda_sim.sim import plants

#: name -> (kind, default, description): ``pm`` a bound b (uniform in [-b, b]) drawn per link
#: or joint; ``range`` a pair [lo, hi] drawn once per arm (a number: that value, no spread).
DISTRIBUTIONS = {
    "mass_fraction": ("pm", plants.REALISTIC_PERTURBATION.mass_fraction,
                      "link mass x (1 + u), u per link"),
    "com_offset_m": ("pm", plants.REALISTIC_PERTURBATION.com_offset_m,
                     "centre of mass + u per link and axis (m)"),
    "inertia_fraction": ("pm", plants.REALISTIC_PERTURBATION.inertia_fraction,
                         "inertia tensor x (1 + u), u per link"),
    "torque_bias_nm": ("pm", plants.REALISTIC_TORQUE_BIAS_NM,
                       "torque sensor offset per joint (Nm)"),
    "friction_scale": ("range", [1.0, 1.0], "the identified sliding friction x this"),
    "static_friction_scale": ("range", [1.0, 1.0],
                              "the static friction's breakaway torques x this"),
    "torque_noise_std_nm": ("range", [plants.REALISTIC_TORQUE_NOISE_NM] * 2,
                            "torque sensor noise, standard deviation (Nm)"),
    "velocity_noise_std_radps": ("range", [plants.REALISTIC_VELOCITY_NOISE_RADPS] * 2,
                                 "measured joint velocity noise, standard deviation (rad/s)"),
    "payload_kg": ("range", [0.0, 0.0], "a payload at the hand the model does not know (kg)"),
    "command_latency_states": ("range", [0, 0],
                               "the controller's torques reach the arm this many state periods "
                               "late (an integer; the client's delay, not the simulator's)"),
}

#: experiment -> figure -> (row selector: a row's field values, the row's field, unit text)
FIGURES = {
    "path": {"tracking_rms_mm": ({}, "rms_mm", "mm"),
             "tracking_max_mm": ({}, "max_mm", "mm"),
             "contour_max_mm": ({}, "contour_max_mm", "mm")},
    "stiffness": {"deviation_max_mm": ({}, "max_dev_mm", "mm"),
                  "deviation_end_mm": ({}, "end_dev_mm", "mm")},
    "force_detection": {"ratio_pct": ({"applied": [0.0, 0.0, -100.0]}, "ratio_pct", "%"),
                        "leak_pct": ({"applied": [0.0, 0.0, -100.0]}, "leak_pct", "%"),
                        "at_rest_residual_n": ({"applied": [0.0, 0.0, 0.0]},
                                               "residual_norm_n", "N")},
}

#: the project's controllers by name (controller profiles)
PROFILES = tuple(CONTROLLER_PARAMETERS["profile"].choices)


@dataclass(frozen=True)
class SweepSpec:
    arms: int
    root_seed: int
    experiments: tuple
    controllers: tuple
    distributions: dict
    targets: dict
    digest: str
    text: dict

    def controllerless(self, experiment):
        """True when ``experiment``'s runs have no controller (the simulator alone)."""
        return all(r.launch == "sim.launch" for r in
                   plan.experiments(short=True, only=[experiment])[0].runs)

    def cases(self):
        """``(experiment, controller)`` pairs each arm runs (a controllerless experiment once,
        controller None)."""
        out = []
        for e in self.experiments:
            if self.controllerless(e):
                out.append((e, None))
            else:
                out.extend((e, c) for c in self.controllers)
        return out


def _fail(text):
    raise ValueError(f"sweep spec: {text}")


def _distribution(name, value):
    kind = DISTRIBUTIONS[name][0]
    if kind == "pm":
        if not isinstance(value, (int, float)) or isinstance(value, bool) or value < 0:
            _fail(f"{name} must be a bound >= 0, got {value!r}")
        return float(value)
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = [value, value]
    if (not isinstance(value, (list, tuple)) or len(value) != 2
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
            or value[0] > value[1] or value[0] < 0):
        _fail(f"{name} must be [lo, hi] with 0 <= lo <= hi, got {value!r}")
    return [float(value[0]), float(value[1])]


def check_controller(name):
    """A profile name, or ``module:function`` that imports to a callable (ValueError if not)."""
    if name in PROFILES:
        return name
    if not isinstance(name, str) or ":" not in name:
        _fail(f"controller {name!r} is neither a profile {list(PROFILES)} nor module:function")
    resolve_controller(name)
    return name


def resolve_controller(name):
    """The callable of ``module:function`` (``f(snapshot) -> 7 torques (Nm) or None``)."""
    module, _, attr = name.partition(":")
    try:
        f = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as e:
        _fail(f"controller {name!r}: {e}")
    if not callable(f):
        _fail(f"controller {name!r} is not callable")
    return f


def spec_from_dict(d, arms=None):
    """A :class:`SweepSpec` of a spec mapping (``arms`` overrides its count); ValueError names
    what is wrong."""
    if not isinstance(d, dict):
        _fail("must be a mapping")
    known = {"arms", "root_seed", "experiments", "controllers", "distributions", "targets"}
    if set(d) - known:
        _fail(f"unknown keys {sorted(set(d) - known)}; known: {sorted(known)}")
    n = int(arms if arms is not None else d.get("arms", 4))
    if n < 1:
        _fail(f"arms must be >= 1, got {n}")
    experiments = tuple(d.get("experiments", ("path", "stiffness", "force_detection")))
    for e in experiments:
        if e not in FIGURES:
            _fail(f"experiment {e!r}: the sweep knows {sorted(FIGURES)}")
    controllers = tuple(check_controller(c) for c in d.get("controllers", ("tuned",)))
    dists = dict(d.get("distributions") or {})
    if set(dists) - set(DISTRIBUTIONS):
        _fail(f"unknown distributions {sorted(set(dists) - set(DISTRIBUTIONS))}; known: "
              f"{sorted(DISTRIBUTIONS)}")
    dists = {k: _distribution(k, dists.get(k, DISTRIBUTIONS[k][1])) for k in DISTRIBUTIONS}
    targets = dict(d.get("targets") or {})
    for name, t in targets.items():
        exp, _, fig = name.partition(".")
        if fig not in FIGURES.get(exp, {}):
            _fail(f"target {name!r}: no such figure (experiment.figure of {figure_names()})")
        if not isinstance(t, dict) or not t or set(t) - {"min", "max"}:
            _fail(f"target {name!r} must be {{min: x}}, {{max: y}} or both")
    root = int(d.get("root_seed", 0))
    text = dict(arms=n, root_seed=root, experiments=list(experiments),
                controllers=list(controllers), distributions=dists, targets=targets)
    # the arm count is not in the digest: arm i is the same arm in a sweep of any count, so a
    # larger --arms adds arms to the records a smaller one left
    digest = hashlib.sha256(json.dumps({k: v for k, v in text.items() if k != "arms"},
                                       sort_keys=True).encode()).hexdigest()[:16]
    return SweepSpec(n, root, experiments, controllers, dists, targets, digest, text)


def load_spec(path, arms=None):
    with open(path) as f:
        return spec_from_dict(yaml.safe_load(f), arms=arms)


def figure_names():
    return [f"{e}.{f}" for e, figs in FIGURES.items() for f in figs]


def arm_seed(root_seed, arm):
    """Arm ``arm``'s SeedSequence: ``SeedSequence(root_seed).spawn(arm + 1)[arm]``."""
    return np.random.SeedSequence(root_seed).spawn(arm + 1)[arm]


def draw_arm(spec, arm):
    """Arm ``arm``'s draws: its plant file's numbers (:data:`panda_sim.sim.plants.PLANT_FILE_KEYS`)
    and ``command_latency_states``, plain JSON numbers, drawn in one fixed order."""
    ss = arm_seed(spec.root_seed, arm)
    rng = np.random.default_rng(ss)
    d = spec.distributions

    def pm(name, size=None):
        return rng.uniform(-d[name], d[name], size)

    def rng_range(name):
        lo, hi = d[name]
        return float(rng.uniform(lo, hi))

    links = plants.PERTURBED_LINKS
    draws = dict(mass_factor={k: float(1.0 + pm("mass_fraction")) for k in links},
                 com_offset_m={k: [float(v) for v in pm("com_offset_m", 3)] for k in links},
                 inertia_factor={k: float(1.0 + pm("inertia_fraction")) for k in links},
                 torque_bias_nm=[float(v) for v in pm("torque_bias_nm", N_JOINTS)])
    for name in ("friction_scale", "static_friction_scale", "torque_noise_std_nm",
                 "velocity_noise_std_radps", "payload_kg"):
        draws[name] = rng_range(name)
    lo, hi = d["command_latency_states"]
    draws["command_latency_states"] = int(rng.integers(int(lo), int(hi) + 1))
    draws["noise_seed"] = int(ss.generate_state(1)[0])
    return draws


def plant_file_of(draws):
    """The plant file's dict of an arm's draws (without what is not the plant's)."""
    return {k: draws[k] for k in plants.PLANT_FILE_KEYS}


def summary_draws(draws):
    """The scalar numbers of an arm's draws that a plot can put on its axis: each range draw,
    the arm's mass change, mean |COM offset|, mean inertia factor, mean |torque offset|."""
    out = {k: draws[k] for k in ("friction_scale", "static_friction_scale",
                                 "torque_noise_std_nm", "velocity_noise_std_radps",
                                 "payload_kg", "command_latency_states")}
    base = plants.IDENTIFIED_INERTIALS
    out["mass_change_kg"] = float(sum(base[k].mass_kg * (f - 1.0)
                                      for k, f in draws["mass_factor"].items()))
    out["com_offset_mean_mm"] = float(np.mean([np.linalg.norm(v) for v in
                                               draws["com_offset_m"].values()]) * 1e3)
    out["inertia_factor_mean"] = float(np.mean(list(draws["inertia_factor"].values())))
    out["torque_bias_mean_nm"] = float(np.mean(np.abs(draws["torque_bias_nm"])))
    return out


def figures_of(experiment, out):
    """``{figure: number or None}`` of ``run_experiment``'s output ``out``."""
    figs = {}
    for fig, (select, field, _) in FIGURES[experiment].items():
        row = next((r for r in out.get("rows", [])
                    if all(r.get(k) == v for k, v in select.items())), None)
        v = None if row is None else row.get(field)
        figs[fig] = float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None
    return figs


def meets(target, value):
    """True if ``value`` is within ``target`` ({min, max}); a missing value does not."""
    if value is None or not np.isfinite(value):
        return False
    return value >= target.get("min", -np.inf) and value <= target.get("max", np.inf)
