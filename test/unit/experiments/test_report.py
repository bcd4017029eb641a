"""The report: its CSV and Markdown from the rows (the PNG linked), and its dict round trip
(the plot data left out)."""
from unit.experiments.test_plots import _stiffness_report

from panda_sim.experiments import report


def test_the_files_come_from_the_rows_and_the_dict_round_trips(tmp_path):
    rep = _stiffness_report()
    report.write(rep, str(tmp_path))
    assert (tmp_path / "stiffness.csv").read_text().splitlines() == ["run,max (mm)", "a,1.23"]
    assert "![stiffness](stiffness.png)" in (tmp_path / "stiffness.md").read_text()
    back = report.report_from_dict(report.report_dict(rep))
    assert back.rows == rep.rows and back.plot is None
