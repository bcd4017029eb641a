"""plot_bag on a bag alone: the experiment's PNG, CSV, Markdown and JSON from a reproduction's
run, and exit code 2 naming the topic when the bag holds no tip_state (bags written here)."""
from std_msgs.msg import String

from unit.ros.test_experiment_bags import _marker, _tip, _write

from panda_sim.experiments.plan import TIP_STATE
from panda_sim.ros import plot_bag


def test_a_stiffness_run_gives_its_files_and_table(tmp_path, capsys):
    window = dict(event="window", t0=0.0, onset_s=1.0, duration_s=2.0, tail_s=1.5,
                  force_n=[0.0, 0.0, -5.0])
    tips = [(TIP_STATE, _tip(0.01 * i, 0.5 - (0.002 if 100 < i <= 300 else 0.0)))
            for i in range(451)]
    _write(tmp_path / "s.bag", [_marker(event="start", label="tuned"), _marker(**window),
                                *tips, _marker(event="end")])
    out = tmp_path / "out"
    assert plot_bag.main([str(tmp_path / "s.bag"), "--experiment", "stiffness",
                          "--out", str(out)]) == 0
    assert {p.name for p in out.iterdir()} >= {"stiffness.png", "stiffness.csv",
                                                "stiffness.md", "stiffness.json"}
    printed = capsys.readouterr().out
    assert "| tuned | 2" in printed and "plot_bag: wrote" in printed


def test_a_bag_without_tip_state_is_refused(tmp_path, capsys):
    _write(tmp_path / "e.bag", [("/rosout_agg", String("hello"))])
    assert plot_bag.main([str(tmp_path / "e.bag"), "--experiment", "path",
                          "--out", str(tmp_path / "o")]) == 2
    assert f"record {TIP_STATE}" in capsys.readouterr().err
