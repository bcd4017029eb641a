"""An experiment's figures and their files: the :class:`Report` (with what its plot draws),
``NAME.csv``, ``NAME.md``, ``NAME.json``, and ``RESULTS.md``.

:mod:`panda_sim.experiments.analysis` fills a :class:`Report` from the runs;
``write(report, out_dir)`` writes its CSV, Markdown section and JSON summary (its plot,
``NAME.png``, is :func:`panda_sim.experiments.plots.write_png`); ``report_from_dict`` reads a
``NAME.json`` back; ``results_markdown(reports)`` is ``RESULTS.md``.
"""
import csv
import json
import math
import os
from dataclasses import dataclass, field

import numpy as np

from panda_sim.experiments import plan

NOT_AVAILABLE = "not available"


@dataclass
class Report:
    """One experiment's figures: the table (columns, rows), the notes, the thesis's claim,
    what ran, and ``plot``: what its plot draws (one of the ``*Plot`` classes below, or None
    when there is nothing to draw)."""

    name: str
    title: str
    columns: list                       # (key, header)
    rows: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    thesis: str = ""
    plot: object = None
    runs: list = field(default_factory=list)   # what ran: label, launch, args, params

    def row(self, label):
        """The first row whose ``run`` is ``label``."""
        return next((r for r in self.rows if r.get("run") == label), None)


def not_available_row(report, label, reason):
    report.rows.append(dict(run=label, status=f"{NOT_AVAILABLE}: {reason}"))


# -- what the plots draw -----------------------------------------------------------------------
@dataclass(frozen=True)
class Curve:
    """One line of a plot: its legend label and its samples."""

    label: str
    x: np.ndarray
    y: np.ndarray


@dataclass(frozen=True)
class ForceDetectionPlot:
    """Bars of the share detected along F per applied force (the thesis's and each
    configuration's, NaN where not measured), and one configuration's first trials: the
    estimate along F's axis over time."""

    forces_n: list                      # the applied forces of Fig. 4.9, in its order
    thesis_ratio_pct: list
    ratio_pct: dict                     # configuration -> [% per force]
    trace_label: str
    traces: list                        # [(force_n, t_s, (n, 3) estimate_n)]


@dataclass(frozen=True)
class TimePlot:
    """Curves over time on one axis; ``push_s``: the push's duration from t = 0 (a grey band),
    None without a push."""

    curves: list
    push_s: float = None


@dataclass(frozen=True)
class PathPanel:
    """One run's lap in the y-z plane: the desired curve and the EE, (n, 3) each."""

    label: str
    desired_m: np.ndarray
    actual_m: np.ndarray


@dataclass(frozen=True)
class PathPlot:
    """A panel per run, None where the run had no data in its lap window."""

    panels: list


@dataclass(frozen=True)
class ProfilesPlot:
    """A panel per push profile: each controller's displacement over time from the onset."""

    profiles: list                      # the profile names, in first-seen order
    curves: dict                        # profile name -> [Curve]


def number_text(v):
    """A figure as the docs' tables print it: 3 significant digits, whole from 1000 on."""
    return f"{v:.3g}" if abs(v) < 1000 else f"{v:.0f}"


def table_markdown(head, rows):
    """A Markdown table: the ``head`` cells, then a line per row; cells are text, as given."""
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _fmt(v):
    if v is None:
        return "-"
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    if isinstance(v, (float, np.floating)):
        if not math.isfinite(v):
            return "-"
        return number_text(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    return str(v)


def markdown_table(report):
    """The report's table in Markdown (a ``|`` in a cell escaped)."""
    return table_markdown([h for _, h in report.columns],
                          [[_fmt(r.get(k)).replace("|", "\\|") for k, _ in report.columns]
                           for r in report.rows])


def write(report, out_dir):
    """Write NAME.csv, NAME.md (linking NAME.png) and NAME.json into ``out_dir``; returns
    ``out_dir/NAME``."""
    os.makedirs(out_dir, exist_ok=True)
    base = os.path.join(out_dir, report.name)
    with open(base + ".csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow([h for _, h in report.columns])
        for r in report.rows:
            w.writerow([_fmt(r.get(k)) for k, _ in report.columns])
    with open(base + ".md", "w") as f:
        f.write(section_markdown(report, image=report.name + ".png"))
    with open(base + ".json", "w") as f:
        json.dump(report_dict(report), f, indent=1, default=_json_default)
    return base


def report_dict(report):
    """What NAME.json holds: everything ``RESULTS.md``'s section is made of."""
    return dict(name=report.name, title=report.title, thesis=report.thesis,
                columns=[list(c) for c in report.columns], rows=report.rows,
                notes=report.notes, runs=report.runs)


def report_from_dict(d):
    """The :class:`Report` (without its plot data) of a NAME.json."""
    return Report(d["name"], d["title"], [tuple(c) for c in d["columns"]], rows=d["rows"],
                  notes=d["notes"], thesis=d.get("thesis", ""), runs=d.get("runs", []))


def _json_default(v):
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    return str(v)


def section_markdown(report, image=None, heading="##"):
    parts = [f"{heading} {report.title}", ""]
    if report.thesis:
        parts += [f"Thesis: {report.thesis}", ""]
    if image:
        parts += [f"![{report.name}]({image})", ""]
    parts += [markdown_table(report), ""]
    parts += [f"* {n}" for n in report.notes]
    return "\n".join(parts) + "\n"


def results_markdown(reports, header="", image_prefix=""):
    """``RESULTS.md``: the header, then each report's section in the experiments' order; the
    plots linked as ``image_prefix + NAME.png``."""
    order = {name: i for i, name in enumerate(plan.NAMES)}
    out = ["# Reproduction of the thesis's results", ""]
    if header:
        out += [header, ""]
    for r in sorted(reports, key=lambda r: order.get(r.name, len(order))):
        out.append(section_markdown(r, image=image_prefix + r.name + ".png"))
    return "\n".join(out)
