"""A sweep's report: per case and figure the median, the spread, the worst arm and the share
of arms meeting the figure's target; plots of each figure against the arms' draws (PNGs); the
Markdown of docs/robustness.md, stamped with the sweep's commit and spec.

No ROS.
"""
import os

import numpy as np

from panda_sim.experiments import source_digest, sweep_run, sweep_spec
from panda_sim.experiments.report import table_markdown

#: the report's figures as JSON (in the sweep's directory, and beside docs/robustness.md's
#: plots: the committed run that ``make check-fresh`` checks)
SUMMARY = "summary.json"
#: the spread: this inner share of the arms (10th to 90th percentile)
SPREAD_PERCENTILES = (10.0, 90.0)


def case_name(experiment, controller):
    return experiment if controller is None else f"{experiment} ({controller})"


def summarize(records, targets):
    """One dict per (experiment, controller, figure) of ``records``: n, the failed runs, median,
    p10, p90, min, max of the others, the worst arm (a failed one, else the one furthest
    outside the target, or the largest value without one) and, with a target, the arms meeting
    it (a failed run meets none)."""
    groups = {}
    for r in records:
        for fig, v in r["figures"].items():
            # a failed run's figure (a lap that never started ...) is no figure of the arm
            groups.setdefault((r["experiment"], r["controller"], fig), []).append(
                (r["arm"], None if r.get("error") else v))
    out = []
    for (exp, ctrl, fig), pairs in sorted(groups.items(), key=lambda kv: (kv[0][0], str(kv[0][1]),
                                                                            kv[0][2])):
        values = np.array([np.nan if v is None else v for _, v in pairs], float)
        arms = [a for a, _ in pairs]
        target = targets.get(f"{exp}.{fig}")
        finite = np.isfinite(values)
        row = dict(experiment=exp, controller=ctrl, figure=fig, n=len(values),
                   failed=int((~finite).sum()), target=target)
        if finite.any():
            v = values[finite]
            lo, hi = np.percentile(v, SPREAD_PERCENTILES)
            row.update(median=float(np.median(v)), p10=float(lo), p90=float(hi),
                       min=float(v.min()), max=float(v.max()))
            badness = np.where(finite, values, np.inf)
            if target and "max" not in target:
                badness = np.where(finite, -values, np.inf)
            elif target and "min" in target and "max" in target:
                mid = 0.5 * (target["min"] + target["max"])
                badness = np.where(finite, np.abs(values - mid), np.inf)
            row["worst_arm"] = int(arms[int(np.argmax(badness))])
            row["worst"] = (None if not np.isfinite(values[int(np.argmax(badness))])
                            else float(values[int(np.argmax(badness))]))
        if target:
            row["meeting"] = int(sum(sweep_spec.meets(target, None if np.isnan(x) else x)
                                     for x in values))
        out.append(row)
    return out


def _g(v):
    return "-" if v is None else f"{v:.3g}"


def _target_text(t):
    if not t:
        return "-"
    if "min" in t and "max" in t:
        return f"{t['min']:g} to {t['max']:g}"
    return f"<= {t['max']:g}" if "max" in t else f">= {t['min']:g}"


def _worst_text(row):
    if "worst_arm" not in row:
        return "-"
    value = "failed" if row.get("worst") is None else _g(row["worst"])
    return f"{row['worst_arm']} ({value})"


def summary_table(rows):
    head = ["case", "figure", "unit", "median", "spread (p10-p90)", "worst arm", "failed runs",
            "target", "arms meeting it"]
    lines = []
    for r in rows:
        unit = sweep_spec.FIGURES[r["experiment"]][r["figure"]][2]
        lines.append([case_name(r["experiment"], r["controller"]), r["figure"], unit,
                      _g(r.get("median")), f"{_g(r.get('p10'))} - {_g(r.get('p90'))}",
                      _worst_text(r),
                      str(r["failed"]), _target_text(r["target"]),
                      f"{r['meeting']} of {r['n']}" if "meeting" in r else "-"])
    return table_markdown(head, lines)


def summary_lines(rows):
    """One sentence per targeted figure: 'path (tuned): tracking_rms_mm <= 2 on 97 of 100 arms'."""
    return [f"{case_name(r['experiment'], r['controller'])}: {r['figure']} "
            f"{_target_text(r['target'])} on {r['meeting']} of {r['n']} arms"
            for r in rows if "meeting" in r]


#: the plot the README shows beside the summary (``experiment.figure``)
README_PLOT = "path.tracking_rms_mm"


def readme_block(summary, stale=""):
    """The README's ``robustness`` block from a committed ``summary.json`` (docs/robustness/):
    where it ran, one line per targeted figure, its cost, and the plot of
    :data:`README_PLOT`; ``stale`` (source_digest.stale_note) is said first when not empty."""
    rows = summary["rows"]
    arms = max((r["n"] for r in rows), default=0)
    commits = ", ".join(c[:12] for c in summary.get("commits", []))
    lines = [f"From the committed sweep (`make sweep`, sweeps/default.yaml, spec "
             f"{summary['spec'].get('digest')}) of {arms} drawn realistic arms at commit "
             f"`{commits}`; generated from `docs/robustness/{SUMMARY}` "
             "([docs/robustness.md](docs/robustness.md)).", ""]
    if stale:
        lines += [f"**{stale}**", ""]
    lines += [f"- {s}" for s in summary_lines(rows)] + ["", f"Cost: {summary['cost']}.", "",
                                                        f"![](docs/robustness/{README_PLOT}.png)"]
    return "\n".join(lines)


def plot_figures(records, out_dir):
    """One PNG per figure (``experiment.figure``): the figure against each summary draw, one
    colour per controller. Returns the files written."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(out_dir, exist_ok=True)
    written = []
    by_fig = {}
    for r in records:
        for fig in r["figures"]:
            by_fig.setdefault((r["experiment"], fig), []).append(r)
    for (exp, fig), recs in sorted(by_fig.items()):
        draws = [sweep_spec.summary_draws(r["draws"]) for r in recs]
        names = list(draws[0])
        cols = 5
        rows_n = int(np.ceil(len(names) / cols))
        f, axes = plt.subplots(rows_n, cols, figsize=(3.2 * cols, 2.6 * rows_n), squeeze=False)
        controllers = sorted({str(r["controller"]) for r in recs})
        for ax, name in zip(axes.flat, names):
            for c in controllers:
                pts = [(d[name], r["figures"][fig]) for d, r in zip(draws, recs)
                       if str(r["controller"]) == c and r["figures"][fig] is not None]
                if pts:
                    x, y = zip(*pts)
                    ax.plot(x, y, "o", ms=3, label=c if c != "None" else None)
            ax.set_xlabel(name, fontsize=8)
            ax.tick_params(labelsize=7)
        for ax in list(axes.flat)[len(names):]:
            ax.axis("off")
        unit = sweep_spec.FIGURES[exp][fig][2]
        axes[0][0].set_ylabel(f"{fig} ({unit})", fontsize=8)
        if len(controllers) > 1 or controllers != ["None"]:
            axes[0][0].legend(fontsize=7)
        f.suptitle(f"{exp}.{fig} over {len({r['arm'] for r in recs})} arms", fontsize=10)
        f.tight_layout()
        path = os.path.join(out_dir, f"{exp}.{fig}.png")
        f.savefig(path, dpi=80)
        plt.close(f)
        written.append(path)
    return written


def cost_line(records):
    """What the arms cost: CPU s per arm (all its cases), the sweep's mean."""
    per_arm = {}
    for r in records:
        per_arm[r["arm"]] = per_arm.get(r["arm"], 0.0) + r["cpu_s"]
    wall = {}
    for r in records:
        wall[r["arm"]] = wall.get(r["arm"], 0.0) + r["wall_s"]
    if not per_arm:
        return "no arms"
    cpu = np.array(list(per_arm.values()))
    w = np.array(list(wall.values()))
    workers = len({(r["host"], r["pid"]) for r in records})
    return (f"{len(per_arm)} arms, {cpu.mean():.1f} CPU s per arm (all its cases; "
            f"{cpu.min():.1f}-{cpu.max():.1f}), {w.mean():.1f} wall s per arm in a worker, "
            f"{workers} worker processes")


def report_markdown(records, spec_text, plots_rel=None):
    """docs/robustness.md's text of a sweep's records, stamped with their commit(s) and spec."""
    rows = summarize(records, spec_text.get("targets", {}))
    commits = sorted({r["commit"] for r in records})
    digests = sorted({r["spec_digest"] for r in records})
    arms = len({r["arm"] for r in records})
    lines = ["# Robustness over drawn arms", "",
             "<!-- generated by `rosrun panda_sim sweep report DIR --doc docs/robustness.md`; "
             "do not edit -->", "",
             f"Sweep of {arms} arms at commit {', '.join(c[:12] for c in commits)}, spec "
             f"{', '.join(digests)} (root seed {spec_text.get('root_seed')}, controllers "
             f"{', '.join(map(str, spec_text.get('controllers', [])))}). Each arm is the "
             "realistic plant with its own drawn inertials, friction, sensors and payload "
             "(docs/sweep.md); the robot's model is the nominal arm.", ""]
    lines += [f"- {s}" for s in summary_lines(rows)] + [""]
    lines += [summary_table(rows), "", f"Cost: {cost_line(records)}.", ""]
    failed = [r for r in records if r.get("error")]
    if failed:
        lines += [f"{len(failed)} records have a failed run (no figure; the worst arm when "
                  "there is one; meets no target):", ""]
        lines += [f"- arm {r['arm']}, {case_name(r['experiment'], r['controller'])}: "
                  f"{r['error']}" for r in failed[:10]] + [""]
    if plots_rel:
        lines += ["## Plots", ""] + [f"![{os.path.basename(p)}]({p})" for p in plots_rel] + [""]
    lines += ["Distributions:", ""]
    lines += [f"- {k}: {v!r} ({sweep_spec.DISTRIBUTIONS[k][2]})"
              for k, v in spec_text.get("distributions", {}).items()] + [""]
    return "\n".join(lines)


def write_report(sweep_dir, doc=None):
    """``report.md``, ``summary.json`` (with the records' source stamp) and ``plots/`` into
    ``sweep_dir``; with ``doc``, the same Markdown there too (plots and ``summary.json`` copied
    beside it under ``robustness/``). Returns the Markdown."""
    import json
    import shutil
    records = sweep_run.read_records(sweep_dir)
    if not records:
        raise ValueError(f"no records in {sweep_dir}")
    with open(os.path.join(sweep_dir, sweep_run.SPEC)) as f:
        spec_text = json.load(f)
    plots = plot_figures(records, os.path.join(sweep_dir, "plots"))
    rows = summarize(records, spec_text.get("targets", {}))
    summary = dict(rows=rows, cost=cost_line(records), spec=spec_text,
                   commits=sorted({r["commit"] for r in records}))
    stamp = sweep_run.read_source(sweep_dir)
    if stamp is not None:
        summary[source_digest.STAMP_KEY] = stamp
    with open(os.path.join(sweep_dir, SUMMARY), "w") as f:
        json.dump(summary, f, indent=1, sort_keys=True)
    text = report_markdown(records, spec_text, [os.path.join("plots", os.path.basename(p))
                                                for p in plots])
    with open(os.path.join(sweep_dir, "report.md"), "w") as f:
        f.write(text)
    if doc:
        doc_dir = os.path.dirname(os.path.abspath(doc))
        plot_dir = os.path.join(doc_dir, "robustness")
        os.makedirs(plot_dir, exist_ok=True)
        rel = []
        for p in plots:
            shutil.copy(p, plot_dir)
            rel.append(os.path.join("robustness", os.path.basename(p)))
        shutil.copy(os.path.join(sweep_dir, SUMMARY), plot_dir)   # the committed run's JSON
        text = report_markdown(records, spec_text, rel)
        with open(doc, "w") as f:
            f.write(text)
    return text
