"""The reproduction's three layers: analysis (figures and plot data, no matplotlib), plots (the
PNG from that data) and report (CSV, Markdown, JSON)."""
import subprocess
import sys

import numpy as np

from panda_sim.experiments import analysis, plots, report


def test_analysis_and_report_do_not_load_matplotlib():
    code = ("import sys; import panda_sim.experiments.analysis, panda_sim.experiments.report; "
            "print('matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], check=True, stdout=subprocess.PIPE,
                         text=True).stdout.strip()
    assert out == "False"


def test_every_experiment_has_a_plot():
    assert set(plots.PLOTTERS) == set(analysis.ANALYZERS)


def _stiffness_report():
    rep = report.Report("stiffness", "a push", [("run", "run"), ("max_dev_mm", "max (mm)")])
    rep.rows.append(dict(run="a", max_dev_mm=1.234))
    t = np.linspace(-0.2, 3.0, 50)
    rep.plot = report.TimePlot([report.Curve("a: z error", t, np.sin(t))], push_s=2.0)
    return rep


def test_the_png_is_drawn_from_the_plot_data_and_the_files_from_the_rows(tmp_path):
    rep = _stiffness_report()
    png = plots.write_png(rep, str(tmp_path))
    assert png == str(tmp_path / "stiffness.png")
    assert (tmp_path / "stiffness.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report.write(rep, str(tmp_path))
    assert (tmp_path / "stiffness.csv").read_text().splitlines() == ["run,max (mm)", "a,1.23"]
    assert "![stiffness](stiffness.png)" in (tmp_path / "stiffness.md").read_text()
    back = report.report_from_dict(report.report_dict(rep))
    assert back.rows == rep.rows and back.plot is None


def test_nothing_to_draw_writes_no_png(tmp_path):
    rep = _stiffness_report()
    rep.plot = None
    assert plots.figure(rep) is None
    assert plots.write_png(rep, str(tmp_path)) is None
    assert not (tmp_path / "stiffness.png").exists()
