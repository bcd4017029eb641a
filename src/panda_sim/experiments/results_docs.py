"""The docs' figures, generated from one ``reproduce`` run's committed JSON (no rospy).

``reproduce`` writes ``NAME.json`` per experiment and ``run.json`` (commit, command, machine,
dates); ``tools/render_results.py`` copies them into ``docs/results/`` and rewrites from them
alone: ``docs/RESULTS.md`` (whole), and every marked block of the docs::

    <!-- results-summary:begin -->   ...   <!-- results-summary:end -->

(README.md, docs/reproduce.md: the summary table; docs/tuned_profile.md: ``results-tuned``, the
tuned profile's targets; docs/plants.md: ``results-residual``, the at-rest residual). The
README's ``benchmark`` block comes from the committed ``make bench`` run
(:mod:`panda_sim.experiments.benchmark_table`).
Every block is stamped with its run (:func:`run_line`: command, commit, machine, dates, each
plant with its independent arms, the controller profiles) and, when the tree no longer gives
the run's figures, a line "stale since COMMIT: N files changed (...)"
(:mod:`panda_sim.experiments.source_digest`). :func:`stale_docs` says which files differ from
what the JSON and the tree give: a unit test fails on it. :func:`stale_runs` says which
committed runs the tree no longer gives (``make check-fresh``).
"""
import json
import math
import os
import re

from panda_sim.experiments import benchmark_table, plan, source_digest, sweep_report
from panda_sim.experiments import thesis_results as thesis
from panda_sim.experiments.report import (number_text, report_from_dict, results_markdown,
                                          table_markdown)
from panda_sim.features.controller.controller_parameters import PROFILES
from panda_sim.sim.plants import REAL_PANDA_AT_REST_RESIDUAL_N

#: Where the committed run lives (relative to the repository root).
RESULTS_DIR = os.path.join("docs", "results")
#: The plots, as the docs link them (``IMAGE_PREFIX + NAME.png`` under docs/).
IMAGE_DIR = os.path.join("docs", "img")
IMAGE_PREFIX = "img/reproduce_"
RESULTS_MD = os.path.join("docs", "RESULTS.md")
#: Marked block name -> the files that hold it.
BLOCKS = {
    "results-summary": (os.path.join("docs", "reproduce.md"),),
    "results-tuned": ("README.md", os.path.join("docs", "tuned_profile.md")),
    "results-residual": (os.path.join("docs", "plants.md"),),
}
#: The experiments whose figures each block shows (its stamp names their plants, arms and
#: profiles).
BLOCK_EXPERIMENTS = {
    "results-summary": plan.NAMES,
    "results-tuned": ("path", "stiffness", "force_detection"),
    "results-residual": ("force_detection",),
}
#: The files that hold the benchmark's block (from the committed ``make bench`` run).
BENCHMARK_BLOCK_FILES = ("README.md",)
#: The files that hold the robustness block (from the committed ``make sweep`` run).
ROBUSTNESS_BLOCK_FILES = ("README.md",)
#: The committed runs (their JSON, relative to the repository root), each stamped with what
#: its figures depend on (:mod:`panda_sim.experiments.source_digest`): ``make check-fresh``
#: fails while one of them is stale.
COMMITTED_RUNS = {"reproduce": os.path.join(RESULTS_DIR, "run.json"),
                  "benchmark": benchmark_table.BENCHMARK_JSON,
                  "sweep": os.path.join("docs", "robustness", "summary.json")}
#: The tuned profile's targets on the realistic plant.
CIRCLE_RMS_TARGET_MM = 2.0
STIFFNESS_TARGET_MM = 2.0
FORCE_ESTIMATE_TARGET_PCT = 5.0

#: The thesis compliance's sign the tuned profile's stiffness target is measured with.
TARGET_SIGN = "thesis text"
TUNED_STIFFNESS = plan.thesis_compliance_label("tuned, {compliance}", TARGET_SIGN)

I, R = plan.IDENTIFIED, plan.REALISTIC
MISSING = "not in this run"


def load_run(results_dir):
    """(meta, {name: report dict}) of a run's JSON in ``results_dir``."""
    with open(os.path.join(results_dir, "run.json")) as f:
        meta = json.load(f)
    reports = {}
    for name in plan.NAMES:
        path = os.path.join(results_dir, name + ".json")
        if os.path.exists(path):
            with open(path) as f:
                reports[name] = json.load(f)
    return meta, reports


def _g(v, unit=""):
    """A figure as the tables print it (3 significant digits), with its unit."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, str):
        return v
    return number_text(v) + (f" {unit}" if unit else "")


def _row(reports, name, label, plant, **match):
    rep = reports.get(name)
    if rep is None:
        return None
    full = plan.on_plant(label, plant)
    for r in rep["rows"]:
        if r.get("run") == full and all(r.get(k) == v for k, v in match.items()):
            if str(r.get("status", "")).startswith("not available"):
                return None
            return r
    return None


def _cell(row, text):
    return MISSING if row is None else text(row)


def _per_plant(reports, name, label, **match):
    """``label``'s row of experiment ``name`` on each plant: (identified, realistic)."""
    return tuple(_row(reports, name, label, plant, **match) for plant in (I, R))


def _cells(reports, name, label, text, **match):
    """Those two rows as table cells: ``text(row)``, or MISSING."""
    return tuple(_cell(row, text) for row in _per_plant(reports, name, label, **match))


def _at_rest(reports):
    """The at-rest rows (no force, the Panda's limits) of force detection on each plant."""
    return _per_plant(reports, "force_detection", "Panda limits", applied=[0.0, 0.0, 0.0])


def _z_rows(reports, config, plant):
    rows = [_row(reports, "force_detection", config, plant, applied=[0.0, 0.0, -f])
            for f in (100.0, 200.0, 300.0, 400.0)]
    return None if any(r is None for r in rows) else rows


def arm_counts(row):
    """(independent arms, their seeds, replays per arm) of a force-detection row. A run
    recorded before arms and replays had their columns counts ``trials`` ('40 (1, 2, 3, 4, 5)':
    every trial of every seed's arm)."""
    if "arms" in row:
        return row["arms"], list(row.get("seeds") or []), row["replays"]
    m = re.match(r"(\d+)(?: \((.*)\))?", str(row.get("trials", "")))
    if not m:
        raise ValueError(f"a row without arms or trials: {row.get('run')}")
    seeds = [int(x) for x in m.group(2).split(",")] if m.group(2) else []
    arms = len(seeds) or 1
    return arms, seeds, int(m.group(1)) // arms


def _seeds_text(seeds):
    """'1, 3' or '1-5' (consecutive)."""
    if len(seeds) > 2 and seeds == list(range(seeds[0], seeds[-1] + 1)):
        return f"{seeds[0]}-{seeds[-1]}"
    return ", ".join(str(x) for x in seeds)


def _arms_text(arms, seeds):
    """'1 arm' (the identified plant's), '1 arm, seed 1', '5 arms, seeds 1-5'."""
    text = f"{arms} arm{'s' if arms != 1 else ''}"
    return text + (f", seed{'s' if len(seeds) != 1 else ''} {_seeds_text(seeds)}" if seeds
                   else "")


def _trials(row):
    """'5 arms, seeds 1-5', with ', 8 replays each' when each arm ran more than once:
    replays of one arm are not independent samples."""
    arms, seeds, replays = arm_counts(row)
    each = " each" if arms > 1 else ""
    return _arms_text(arms, seeds) + (f", {replays} replays{each}" if replays > 1 else "")


def _along(rows):
    return " / ".join(_g(r["ratio_pct"]) for r in rows) + " %"


def _spread(rows):
    spreads = [r["spread_pct"] for r in rows if r.get("spread_pct") is not None]
    return (f" (trial spread up to {_g(max(spreads))} %, {_trials(rows[0])})" if spreads
            else f" ({_trials(rows[0])})")


def _leak(rows):
    return f"{_g(rows[1]['leak_pct'])} % at 200 N, {_g(rows[3]['leak_pct'])} % at 400 N"


def _residual(row):
    if row.get("residual_norm_min_n") is None:
        return f"{row['detected']} N"
    lo, hi = row["residual_norm_min_n"], row["residual_norm_max_n"]
    span = _g(lo) if abs(hi - lo) < 5e-3 else f"{_g(lo)}-{_g(hi)}"
    return f"\\|F\\| {span} N (mean {_g(row['residual_norm_n'])} N; {_trials(row)})"


def _held(reports, plant):
    """The Panda-limits force rows: which were held, which ended in a reflex."""
    rep = reports.get("force_detection")
    label = plan.on_plant("Panda limits", plant)
    rows = [r for r in (rep or {}).get("rows", []) if r.get("run") == label
            and r.get("ratio_pct") is not None]
    if not rows:
        return MISSING
    held = [r for r in rows if r["reflex"].startswith("0/")]
    refl = [r for r in rows if not r["reflex"].startswith("0/")]
    text = "held: " + ", ".join(f"{_force(r)} ({_g(r['ratio_pct'])} %)" for r in held)
    if refl:
        text += "; reflex: " + ", ".join(f"{_force(r)} (trials {r['reflex']})" for r in refl)
    return text


def _force(r):
    axis = max(range(3), key=lambda k: abs(r["applied"][k]))
    return f"{_g(r['applied'][axis])} N on {'xyz'[axis]}"


def summary_rows(reports):
    """[(experiment, thesis with its source, identified plant, realistic plant)]."""
    out = []
    lifted = plan.LIFTED_LABEL
    fig49 = [100 * thesis.FIG_4_9_DETECTED_N[(0.0, 0.0, -f)][2] / -f
             for f in (100.0, 200.0, 300.0, 400.0)]
    z_rows = [_z_rows(reports, lifted, plant) for plant in (I, R)]
    out.append((f"1 force detection, -100/-200/-300/-400 N on z, detected along F ({lifted})",
                "text (4.3.1): " + " / ".join(f"{100 * thesis.TEXT_RATIOS[-f]:.0f}"
                                              for f in (100.0, 200.0, 300.0, 400.0))
                + " %; Fig. 4.9 table: " + " / ".join(f"{v:.1f}" for v in fig49) + " %",
                *(_cell(rows, lambda z: _along(z) + _spread(z)) for rows in z_rows)))
    th_leak = [100 * v for v in (thesis_leak(200.0), thesis_leak(400.0))]
    out.append((f"1 cross-axis leakage on z ({lifted})",
                f"text (4.3.1): {100 * thesis.TEXT_LEAKAGE[200.0]:.0f} % at 200 N, "
                f"{100 * thesis.TEXT_LEAKAGE[400.0]:.0f} % at 400 N; Fig. 4.9 table: "
                f"{th_leak[0]:.1f} %, {th_leak[1]:.1f} %",
                *(_cell(rows, _leak) for rows in z_rows)))
    out.append(("1 force detection with the Panda's limits (Fig. 4.9's forces)", "-",
                _held(reports, I), _held(reports, R)))
    lo, hi = REAL_PANDA_AT_REST_RESIDUAL_N
    out.append((f"1 at-rest residual, Panda limits (real Panda: {lo}-{hi} N)",
                f"text (4.3.1): {list(thesis.AT_REST_RESIDUAL_N)} N",
                *(_cell(row, _residual) for row in _at_rest(reports))))

    def ws(r):
        text = (f"rests {_g(r['steady_mm'], 'mm')} (negative: inside), max excursion "
                f"{_g(r['excursion_mm'], 'mm')}")
        return text + (f"; {r['status']}" if r.get("status") else "")
    for label in (f"thesis gains, virtual wall (ours), {lifted}",
                  "thesis gains, virtual wall, Panda limits", "tuned, virtual wall, Panda limits"):
        out.append((f"2 workspace, sphere r = {plan.REACHABLE_SPHERE_RADIUS_M} m: {label}",
                    "Fig. 5.2 (no numbers): 'stays below the border'",
                    *_cells(reports, "workspace", label, ws)))

    def path(r):
        return (f"RMS {_g(r['rms_mm'], 'mm')} (max {_g(r['max_mm'])}), contour "
                f"{_g(r['contour_rms_mm'], 'mm')}; check: {r['feasibility']}")
    for label, target in (("thesis gains, 10 s lap", ""),
                          ("tuned, 10 s lap", f" (target RMS < {CIRCLE_RMS_TARGET_MM:g} mm)"),
                          ("tuned, 2 s lap", "")):
        out.append((f"3 circle of A.3, {label}, whole lap{target}",
                    "Fig. 5.3 (no numbers): followed; too short a lap: 'rhomboidal'",
                    *_cells(reports, "path", label, path)))

    def stiff(r):
        return (f"max {_g(r['max_dev_mm'], 'mm')}, at the end of the push "
                f"{_g(r['end_dev_mm'], 'mm')}")
    for gains, target in (("thesis gains", ""),
                          ("tuned", f" (target < {STIFFNESS_TARGET_MM:g} mm)")):
        for sign, _ in plan.THESIS_COMPLIANCE_SIGNS:
            label = plan.thesis_compliance_label(gains + ", {compliance}", sign)
            out.append((f"4 stiffness, 5 N down for 2 s: {label}"
                        f"{target if sign == TARGET_SIGN else ''}",
                        "Fig. 5.4 (no numbers): 'the error is really low'",
                        *_cells(reports, "stiffness", label, stiff)))

    def fc(r):
        text = (f"peak {_g(r['peak_speed_mps'], 'm/s')}, moved {_g(r['max_disp_mm'], 'mm')}, "
                f"{'reflex' if r['reflex'] else 'no reflex'}")
        return text
    for label in ("thesis gains, damped compliance (our default), Panda limits",
                  "tuned, without compliance", "tuned, damped compliance"):
        out.append((f"5 force control, 25 N on z for 0.5 s: {label}",
                    "Fig. 5.5 (no numbers): faster along the force with the feature",
                    *_cells(reports, "force_control", label, fc)))

    def hg(r):
        text = (f"{_g(r['work_j'], 'J')}, moved {_g(r['max_disp_mm'], 'mm')}, overshoot "
                f"{_g(r['overshoot_mm'], 'mm')}, peak {_g(r['peak_speed_mps'], 'm/s')}")
        return text + (f"; {r['status']}" if r.get("status") else "")
    for label in ("damped compliance (our default)", "admittance hand guiding"):
        out.append((f"6 hand guiding, short push 50 N: {label} (operator work, ...)",
                    "not run (proposed, chapter 6)",
                    *_cells(reports, "hand_guiding", label, hg, profile="short push 50 N")))
    return out


def thesis_leak(force_n):
    """Fig. 4.9 table's largest cross-axis share for ``force_n`` on -z."""
    key = (0.0, 0.0, -float(force_n))
    d = thesis.FIG_4_9_DETECTED_N[key]
    return max(abs(d[0]), abs(d[1])) / float(force_n)


def results_header(meta):
    """RESULTS.md's header from a run's ``run.json``: command, commit, machine, dates."""
    commit = meta.get("commit") or "unknown"
    state = "" if meta.get("clean") else " plus uncommitted changes"
    done = ", ".join(f"{e['name']} ({e['wall_s'] / 60:.0f} min)" for e in meta["experiments"])
    return (f"`{meta['command']}` at commit `{commit}`{state}, on {meta['machine']} "
            f"({meta['cpus']} cores, {meta['cpu_model']}), {meta['started_utc']} to "
            f"{meta['finished_utc']}, one run; experiments (wall time): {done}. Every figure is computed from the experiment's bag "
            f"(bags/NAME.bag) alone; each run's launch args and scenario parameters are in "
            f"NAME.json (`runs`).")


def _title(name):
    return name.replace("_", " ")


def _plant_arms(reports, names, plant):
    """'1 arm (model = plant)' or '5 arms (seeds 1, 2, 3, 4, 5) in force detection, 1 arm
    (seed 1) in path, stiffness': the independent arms ``plant`` had in each experiment."""
    by_seeds = {}
    for name in names:
        args = [r.get("args", {}) for r in reports.get(name, {}).get("runs", [])]
        args = [a for a in args if a.get("plant") == plant]
        if args:
            seeds = tuple(sorted({int(a["plant_seed"]) for a in args if "plant_seed" in a}))
            by_seeds.setdefault(seeds, []).append(_title(name))
    if not by_seeds:
        return None
    if len(by_seeds) == 1:
        seeds = next(iter(by_seeds))
        return _arms_text(len(seeds) or 1, list(seeds))
    return " and ".join(f"{_arms_text(len(seeds) or 1, list(seeds))} ({', '.join(exps)})"
                        for seeds, exps in sorted(by_seeds.items(), key=lambda kv: -len(kv[0])))


def _compliance_text(args):
    """A compliance run's name as its row gives it: the profile, and for the thesis's
    compliance which of its signs of k_smoothen (:data:`plan.THESIS_COMPLIANCE_SIGNS`)."""
    profile = args.get("compliance_profile", "damped")
    if profile == "damped":
        return profile
    k = float(args.get("k_smoothen", PROFILES[profile]().k_smoothen))
    if profile == "thesis_text":
        sign = next((name for name, value in plan.THESIS_COMPLIANCE_SIGNS
                     if float(value) == k), None)
        if sign is not None:
            return f"thesis compliance ({sign}: k_smoothen {k:+g})"
    return f"{profile} (k_smoothen {k:+g})"


def _profiles(reports, names):
    """'thesis gains, tuned; compliance: damped, thesis compliance (thesis text: k_smoothen
    +0.1)': the controller profiles the experiments ran, or that no controller ran."""
    args = [r.get("args", {}) for name in names
            for r in reports.get(name, {}).get("runs", []) if r.get("launch") != "sim.launch"]
    if not args:
        return "no controller (the simulator alone)"
    gains = sorted({"tuned" if a.get("profile") == "tuned" else "thesis gains" for a in args})
    comp = sorted({_compliance_text(a) for a in args if a.get("law") == "compliance"})
    return ("profiles: " + ", ".join(gains) + (f"; compliance: {', '.join(comp)}" if comp else "")
            + " (each row names its own)")


def run_scope(reports, names):
    """What the figures of experiments ``names`` ran on: each plant with its independent arms,
    and the controller profiles."""
    plants = [f"{p} plant: {arms}" for p in (I, R)
              for arms in [_plant_arms(reports, names, p)] if arms]
    return "; ".join(plants + [_profiles(reports, names)])


def run_line(meta, reports, names, stale=""):
    """A block's stamp: the run (command, commit, machine, dates), what its figures ran on
    (:func:`run_scope`), and, when the tree no longer gives them, why (``stale``: a
    :func:`panda_sim.experiments.source_digest.stale_note`)."""
    commit = (meta.get("commit") or "unknown")[:12]
    text = (f"From one run, `{meta['command']}` at commit `{commit}`"
            f"{'' if meta.get('clean') else ' (plus uncommitted changes)'} on {meta['machine']}"
            f" ({meta['cpus']} cores), {meta['started_utc']} to {meta['finished_utc']}: "
            f"{run_scope(reports, names)}; generated by `tools/render_results.py` from "
            f"`docs/results/*.json`.")
    return text + (f"\n\n**{stale}**" if stale else "")


def summary_block(stamp, reports):
    head = ("experiment", "thesis (its source)", "ours, " + plan.PLANT_LABEL[I],
            "ours, " + plan.PLANT_LABEL[R])
    return (stamp + "\n\n" + table_markdown(head, summary_rows(reports)) + "\n\n"
            + targets_table(reports) + "\n\n"
            + "`test/experiments/test_reproduce_short.py` (part of `make test`) runs a "
              "few-seconds version of each experiment on the realistic plant and asserts these "
              "targets, so a regression fails CI.")


def target_rows(reports):
    """[(target, identified, realistic, met on the realistic plant)]."""
    out = []

    def met(row, ok):
        return "-" if row is None else ("met" if ok(row) else "**missed**")
    ci, cr = _per_plant(reports, "path", "tuned, 10 s lap")
    ok = lambda r: r["rms_mm"] < CIRCLE_RMS_TARGET_MM  # noqa: E731
    out.append((f"tuned circle, whole 10 s lap: RMS tracking < {CIRCLE_RMS_TARGET_MM:g} mm",
                _cell(ci, lambda r: _g(r["rms_mm"], "mm")),
                _cell(cr, lambda r: _g(r["rms_mm"], "mm")), met(cr, ok)))
    si, sr = _per_plant(reports, "stiffness", TUNED_STIFFNESS)
    ok = lambda r: r["max_dev_mm"] < STIFFNESS_TARGET_MM  # noqa: E731
    out.append((f"tuned, 5 N down for 2 s: max deviation < {STIFFNESS_TARGET_MM:g} mm",
                _cell(si, lambda r: _g(r["max_dev_mm"], "mm")),
                _cell(sr, lambda r: _g(r["max_dev_mm"], "mm")), met(sr, ok)))
    fi, fr = _per_plant(reports, "force_detection", "Panda limits", applied=[0.0, 0.0, -100.0])
    ok = lambda r: abs(r["ratio_pct"] - 100.0) < FORCE_ESTIMATE_TARGET_PCT  # noqa: E731
    out.append((f"force estimate of -100 N (Panda limits) within {FORCE_ESTIMATE_TARGET_PCT:g} %",
                _cell(fi, lambda r: _g(r["ratio_pct"], "%")),
                _cell(fr, lambda r: _g(r["ratio_pct"], "%") + f" ({_trials(r)})"),
                met(fr, ok)))
    lo, hi = REAL_PANDA_AT_REST_RESIDUAL_N
    ri, rr = _at_rest(reports)
    out.append((f"at-rest residual, against the real Panda's {lo}-{hi} N (reported)",
                _cell(ri, _residual), _cell(rr, _residual),
                "-" if rr is None else ("within" if lo <= rr["residual_norm_n"] <= hi
                                        else "mean outside")))
    return out


def targets_table(reports):
    """The tuned profile's targets (:func:`target_rows`) and what a reader needs of them."""
    head = ("target (tuned profile, realistic plant)", plan.PLANT_LABEL[I], plan.PLANT_LABEL[R],
            "on the realistic plant")
    rows = target_rows(reports)
    text = table_markdown(head, rows)
    if any(r[3] == "**missed**" for r in rows):
        text += ("\n\nA missed target is shown as measured: the plant is not tuned to meet it.")
    if rows[3][3] == "mean outside":
        text += ("\n\nThe at-rest residual is measured on each seed's arm (each seed a "
                 "different arm: its inertials and sensor offsets) at the neutral pose, once "
                 "before every push (replays of the same arm, not independent samples); the "
                 "realistic plant's "
                 "perturbation is calibrated on the median over seeds and poses "
                 "(`test/unit/sim/test_plants.py`, docs/plants.md), not on this pose, so "
                 "the range over these seeds, not its mean, is what compares with the real "
                 "Panda's pose-dependent offset.")
    return text


def targets_block(stamp, reports):
    return stamp + "\n\n" + targets_table(reports)


def residual_block(stamp, reports):
    lo, hi = REAL_PANDA_AT_REST_RESIDUAL_N
    rows = [(plan.PLANT_LABEL[plant], _cell(row, _residual))
            for plant, row in zip((I, R), _at_rest(reports))]
    return (stamp + f"\n\nThe observer's at-rest estimate in the force-detection "
            f"experiment (the real Panda: {lo}-{hi} N):\n\n"
            + table_markdown(("plant", "at-rest residual"), rows))


def results_md(meta, reports, stale=""):
    """docs/RESULTS.md: the run's header and stamp, the targets, then every experiment's
    section."""
    header = (results_header(meta) + " Ran on: " + run_scope(reports, plan.NAMES) + "."
              + (f"\n\n**{stale}**" if stale else "")
              + "\n\n## Targets of the tuned profile\n\n" + targets_table(reports)
              + "\n\nIdentified plant: the robot's model is the simulated arm (an upper bound)."
              " Realistic plant: perturbed inertials, joint friction, sensor noise and "
              "offsets, quantised encoders; the model is the nominal arm (docs/plants.md).")
    return results_markdown([report_from_dict(d) for d in reports.values()], header,
                            image_prefix=IMAGE_PREFIX)


BLOCK_RENDERERS = {"results-summary": summary_block, "results-tuned": targets_block,
                   "results-residual": residual_block}


def replace_block(text, name, body):
    """``text`` with the block between ``<!-- name:begin -->`` and ``<!-- name:end -->``
    replaced by ``body``; ValueError when the markers are missing."""
    pattern = re.compile(rf"(<!-- {re.escape(name)}:begin -->\n).*?(<!-- "
                         rf"{re.escape(name)}:end -->)", re.S)
    if not pattern.search(text):
        raise ValueError(f"no <!-- {name}:begin --> ... <!-- {name}:end --> block")
    return pattern.sub(lambda m: m.group(1) + body.rstrip("\n") + "\n" + m.group(2), text,
                       count=1)


def _load_json(path):
    with open(path) as f:
        return json.load(f)


def rendered(root, results_dir=None, benchmark_json=None):
    """{path relative to root: the text it must have} from the committed JSON (the reproduce
    run's, the benchmark's for the README's ``benchmark`` block, the sweep's for its
    ``robustness`` block), every block stamped with
    its run and, when the tree at ``root`` no longer gives its figures, why."""
    meta, reports = load_run(results_dir or os.path.join(root, RESULTS_DIR))
    stale = source_digest.stale_note(root, meta)
    out = {RESULTS_MD: results_md(meta, reports, stale)}
    bodies = {name: BLOCK_RENDERERS[name](run_line(meta, reports, BLOCK_EXPERIMENTS[name], stale),
                                          reports)
              for name in BLOCKS}
    bench = _load_json(benchmark_json or os.path.join(root, benchmark_table.BENCHMARK_JSON))
    bodies["benchmark"] = benchmark_table.summary_block(
        bench, stale=source_digest.stale_note(root, bench))
    sweep = _load_json(os.path.join(root, COMMITTED_RUNS["sweep"]))
    bodies["robustness"] = sweep_report.readme_block(
        sweep, stale=source_digest.stale_note(root, sweep))
    for name, files in {**BLOCKS, "benchmark": BENCHMARK_BLOCK_FILES,
                        "robustness": ROBUSTNESS_BLOCK_FILES}.items():
        for rel in files:
            with open(os.path.join(root, rel)) as f:
                text = out.get(rel, f.read())
            out[rel] = replace_block(text, name, bodies[name])
    return out


def stale_docs(root):
    """The docs (relative paths) whose figures or stamps differ from the committed JSON and
    the tree."""
    stale = []
    for rel, text in rendered(root).items():
        with open(os.path.join(root, rel)) as f:
            if f.read() != text:
                stale.append(rel)
    return stale


def stale_runs(root):
    """{run: why it is stale} of the :data:`COMMITTED_RUNS` the tree at ``root`` no longer
    gives (empty: every committed figure is the code's)."""
    out = {}
    for name, rel in COMMITTED_RUNS.items():
        note = source_digest.stale_note(root, _load_json(os.path.join(root, rel)))
        if note:
            out[name] = f"{rel}: {note}"
    return out
