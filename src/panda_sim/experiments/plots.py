"""An experiment's plot: the matplotlib figure drawn from the ``plot`` data of a
:class:`~panda_sim.experiments.report.Report`, and ``NAME.png``.

``figure(report)`` is the figure (None when the report has nothing to draw);
``write_png(report, out_dir)`` saves it as ``NAME.png``. Nothing is computed here: the
numbers are :mod:`panda_sim.experiments.analysis`'s.
"""
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PNG_DPI = 100


def _fig(n, title, ncols=None, size=(11.0, 4.0)):
    ncols = ncols or n
    nrows = int(math.ceil(n / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(size[0], size[1] * nrows), squeeze=False)
    fig.suptitle(title, fontsize=11)
    return fig, axes.ravel()


def plot_force_detection(report):
    data = report.plot
    fig, axes = _fig(2, report.title)
    labels = list(data.ratio_pct)
    width = 0.8 / (len(labels) + 1)
    xs = np.arange(len(data.forces_n))
    axes[0].bar(xs, data.thesis_ratio_pct, width, label="thesis (Gazebo)", color="0.6")
    for i, lab in enumerate(labels):
        axes[0].bar(xs + (i + 1) * width, data.ratio_pct[lab], width, label=lab)
    axes[0].set_xticks(xs + width * len(labels) / 2)
    axes[0].set_xticklabels([f"{[int(v) for v in f]}" for f in data.forces_n], rotation=30,
                            fontsize=7)
    axes[0].set_ylabel("detected along F (% of |F|)")
    axes[0].set_ylim(0, 140)
    axes[0].legend(fontsize=6, loc="upper center", ncol=2)
    for force, ts, fs in data.traces:
        axis = int(np.argmax(np.abs(force)))
        axes[1].plot(ts, fs[:, axis], label=f"{[int(v) for v in force]} N")
    axes[1].set_title(f"trial 1, {data.trace_label}", fontsize=8)
    axes[1].set_xlabel("t (s)")
    axes[1].set_ylabel("estimate along F's axis (N)")
    axes[1].legend(fontsize=6)
    return fig


def _time_plot(report, xlabel, ylabel, legend_size=7):
    """One axis of curves over time (and the push as a grey band from t = 0)."""
    fig, axes = _fig(1, report.title, size=(9.0, 4.0))
    ax = axes[0]
    for c in report.plot.curves:
        ax.plot(c.x, c.y, label=c.label)
    if report.plot.push_s is not None:
        ax.axvspan(0.0, report.plot.push_s, color="0.9")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=legend_size)
    return fig, ax


def plot_workspace(report):
    fig, ax = _time_plot(report, "t (s)", "EE distance to the boundary (mm, > 0 beyond)")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_ylim(-60, 40)
    return fig


def plot_path(report):
    panels = report.plot.panels
    n = max(1, len(panels))
    fig, axes = _fig(n, report.title, ncols=min(n, 4), size=(max(6.4, 3.2 * min(n, 4)), 3.6))
    for ax, panel in zip(axes, panels):
        if panel is None:
            continue
        ax.plot(panel.desired_m[:, 1], panel.desired_m[:, 2], "k--", lw=1, label="desired path")
        ax.plot(panel.actual_m[:, 1], panel.actual_m[:, 2], lw=1.2, label="actual EE")
        ax.set_title(panel.label, fontsize=8)
        ax.set_xlabel("y (m)")
        ax.set_ylabel("z (m)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(fontsize=6)
    for ax in axes[len(panels):]:
        ax.axis("off")
    return fig


def plot_stiffness(report):
    return _time_plot(report, "t from the push onset (s)", "EE position error (mm)")[0]


def plot_force_control(report):
    return _time_plot(report, "t from the push onset (s)", "EE velocity v_z (m/s)")[0]


def plot_hand_guiding(report):
    profiles = report.plot.profiles
    fig, axes = _fig(max(1, len(profiles)), report.title, ncols=min(3, max(1, len(profiles))),
                     size=(12.0, 3.4))
    for ax, name in zip(axes, profiles):
        curves = report.plot.curves[name]
        for c in curves:
            ax.plot(c.x, c.y, label=c.label)
        if curves:
            ax.set_title(name, fontsize=8)
        ax.set_xlabel("t from onset (s)")
        ax.set_ylabel("displacement (mm)")
        ax.legend(fontsize=6)
    return fig


PLOTTERS = dict(force_detection=plot_force_detection, workspace=plot_workspace, path=plot_path,
                stiffness=plot_stiffness, force_control=plot_force_control,
                hand_guiding=plot_hand_guiding)


def figure(report):
    """The report's matplotlib figure, or None when it has nothing to draw."""
    if report.plot is None:
        return None
    fig = PLOTTERS[report.name](report)
    fig.tight_layout()
    return fig


def write_png(report, out_dir):
    """``out_dir/NAME.png`` of the report's figure; the path, or None with nothing to draw."""
    fig = figure(report)
    if fig is None:
        return None
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, report.name + ".png")
    fig.savefig(path, dpi=PNG_DPI)
    plt.close(fig)
    return path
