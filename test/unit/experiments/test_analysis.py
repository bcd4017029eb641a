"""The analysis: figures and plot data from runs as arrays (the stiffness push's deviation),
without matplotlib."""
import subprocess
import sys

import numpy as np
import pytest

from panda_sim.experiments import analysis
from panda_sim.experiments.run_data import RunData


def test_analysis_and_report_do_not_load_matplotlib():
    code = ("import sys; import panda_sim.experiments.analysis, panda_sim.experiments.report; "
            "print('matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], check=True, stdout=subprocess.PIPE,
                         text=True).stdout.strip()
    assert out == "False"


def _pushed_run(depth_m=0.002):
    t = np.linspace(0.0, 4.5, 4501)
    x = np.tile([0.3, 0.0, 0.5], (len(t), 1))
    x[(t > 1.0) & (t <= 3.0), 2] -= depth_m
    window = dict(event="window", t0=0.0, onset_s=1.0, duration_s=2.0, tail_s=1.5,
                  force_n=[0.0, 0.0, -5.0])
    return RunData("tuned", markers=[window], tip_t=t, tip_position_m=x)


def test_the_stiffness_figures_are_the_deviation_from_the_pose_before_the_push():
    pushed = _pushed_run()
    empty = RunData("empty", markers=pushed.markers, tip_t=np.zeros(0),
                    tip_position_m=np.zeros((0, 3)))
    rep = analysis.analyze("stiffness", [pushed, empty])
    row, empty = rep.rows
    assert row["run"] == "tuned" and row["status"] == ""
    assert row["max_dev_mm"] == pytest.approx(2.0) and row["after_mm"] == pytest.approx(0.0, abs=1e-9)
    assert empty == dict(run="empty", status="no data")
    (curve,) = rep.plot.curves
    assert curve.label == "tuned: z error" and min(curve.y) == pytest.approx(-2.0)
    assert any("a push of -5 N on z for 2 s" in n for n in rep.notes)


def test_an_unknown_experiment_is_named():
    with pytest.raises(ValueError, match="unknown experiment 'circle'"):
        analysis.analyze("circle", [])
