"""The reproduction's pieces that need no master: its progress lines, the run's header (the
command, the source stamp, the machine), an experiment computed from its bag alone with a
failed run noted, and children logging into the run's folder."""
import io
import re
import sys
from types import SimpleNamespace

from unit.ros.test_experiment_bags import _marker, _tip, _write

from panda_sim.experiments import source_digest
from panda_sim.experiments.plan import TIP_STATE
from panda_sim.ros import reproduce


def test_progress_lines_carry_the_elapsed_time_and_prefix():
    stream = io.StringIO()
    progress = reproduce.Progress(stream)
    progress.prefix = "stiffness: "
    progress("run 1 of 2")
    assert re.fullmatch(r"\[reproduce +\d+ s\] stiffness: run 1 of 2\n", stream.getvalue())


def test_the_runs_header_names_the_command_source_and_machine():
    meta = reproduce.run_meta(["--short", "--only", "path"], 0.0)
    assert meta["command"] == "reproduce --short --only path"
    assert meta["started_utc"] == "1970-01-01 00:00 UTC" and meta["experiments"] == []
    assert meta[source_digest.STAMP_KEY]["commit"] == meta["commit"]
    assert meta["cpus"] >= 1 and meta["cpu_model"]


def test_an_experiment_is_computed_from_its_bag_alone(tmp_path):
    window = dict(event="window", t0=0.0, onset_s=1.0, duration_s=2.0, tail_s=1.5,
                  force_n=[0.0, 0.0, -5.0])
    tips = [(TIP_STATE, _tip(0.01 * i, 0.5 - (0.003 if 100 < i <= 300 else 0.0)))
            for i in range(451)]
    bag = tmp_path / "stiffness.bag"
    _write(bag, [_marker(event="start", label="tuned"), _marker(**window), *tips,
                 _marker(event="end")])
    failed = [(SimpleNamespace(label="thesis"), "the simulator died")]
    rep = reproduce.analyze_bag("stiffness", str(bag), str(tmp_path), failed=failed)
    assert rep.rows[0]["run"] == "tuned" and abs(rep.rows[0]["max_dev_mm"] - 3.0) < 1e-9
    assert "run 'thesis' failed: the simulator died" in rep.notes
    assert (tmp_path / "stiffness.csv").exists() and (tmp_path / "stiffness.png").exists()


def test_children_log_into_the_runs_folder(tmp_path):
    procs = reproduce.Processes(None, str(tmp_path / "logs"))
    child = procs.start([sys.executable, "-c", "print('hello from a child')"], "child.log")
    try:
        child.wait(30.0)
    finally:
        procs.stop(child)
    assert (tmp_path / "logs" / "child.log").read_text() == "hello from a child\n"
