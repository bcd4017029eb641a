"""The plots: the PNG drawn from a report's plot data, one plotter per experiment, nothing
drawn when there is no data. (The analysis: test_analysis.py; the report's files:
test_report.py.)"""
import numpy as np

from panda_sim.experiments import analysis, plots, report


def test_every_experiment_has_a_plot():
    assert set(plots.PLOTTERS) == set(analysis.ANALYZERS)


def _stiffness_report():
    rep = report.Report("stiffness", "a push", [("run", "run"), ("max_dev_mm", "max (mm)")])
    rep.rows.append(dict(run="a", max_dev_mm=1.234))
    t = np.linspace(-0.2, 3.0, 50)
    rep.plot = report.TimePlot([report.Curve("a: z error", t, np.sin(t))], push_s=2.0)
    return rep


def test_the_png_is_drawn_from_the_plot_data(tmp_path):
    rep = _stiffness_report()
    png = plots.write_png(rep, str(tmp_path))
    assert png == str(tmp_path / "stiffness.png")
    assert (tmp_path / "stiffness.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_nothing_to_draw_writes_no_png(tmp_path):
    rep = _stiffness_report()
    rep.plot = None
    assert plots.figure(rep) is None
    assert plots.write_png(rep, str(tmp_path)) is None
    assert not (tmp_path / "stiffness.png").exists()
