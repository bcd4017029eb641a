"""The sweep end to end: records that a rerun skips, a user's own controller swept on 4 arms,
the report (targets, worst arm, plots, the docs page), the replay's command, and the same
records from the local pool and from Ray (a local Ray of 2 CPUs, not local mode). (The spec's
draws: test_sweep_spec.py; a plant file's numbers: sim/test_plants.py.)"""
import io
import json
import os

import pytest

from unit.experiments.test_sweep_spec import small_spec

from panda_sim.experiments import sweep_cli, sweep_report, sweep_run, sweep_spec
from panda_sim.sim import plants

USER = "panda_sim.experiments.sweep_example_controller:damp_hand"


def test_a_user_s_controller_swept_on_4_arms_then_reported_and_a_rerun_skips(tmp_path):
    spec = small_spec(controllers=[USER, "tuned"])
    out = str(tmp_path / "sweep")
    console = io.StringIO()
    n = sweep_run.run_sweep(spec, out, "c0ffee", jobs=2, stream=console)
    records = sweep_run.read_records(out)
    assert n == len(records) == 8
    user = [r for r in records if r["controller"] == USER]
    assert sorted(r["arm"] for r in user) == [0, 1, 2, 3]
    assert all(r["error"] is None and r["figures"]["deviation_max_mm"] > 0.0 for r in user)
    assert all(r["commit"] == "c0ffee" and r["spec_digest"] == spec.digest for r in records)
    assert all(r["draws"] == sweep_spec.draw_arm(spec, r["arm"]) for r in records)
    assert "4/4 arms" in console.getvalue() and "min left" in console.getvalue()
    assert sweep_run.run_sweep(spec, out, "c0ffee", jobs=2) == 0
    assert sweep_run.tasks_to_run(small_spec(arms=5, controllers=[USER, "tuned"]), out,
                                  "c0ffee")[0]["arm"] == 4                # only the new arm
    doc = str(tmp_path / "docs" / "robustness.md")
    text = sweep_report.write_report(out, doc=doc)
    assert "stiffness (tuned): deviation_max_mm <= 2 on" in text and "c0ffee" in text
    assert os.path.exists(tmp_path / "docs" / "robustness" / "stiffness.deviation_max_mm.png")
    rows = sweep_report.summarize(records, spec.targets)
    tuned = next(r for r in rows if r["controller"] == "tuned"
                 and r["figure"] == "deviation_max_mm")
    assert tuned["meeting"] == 4 and tuned["worst"] == tuned["max"]
    cmd = sweep_cli.replay_command(out, 3, ["gui:=true"])
    assert cmd[:3] == ["roslaunch", "panda_sim", "sim.launch"] and cmd[-1] == "gui:=true"
    assert plants.load_plant_file(cmd[3].split(":=", 1)[1]).seed == \
        sweep_spec.draw_arm(spec, 3)["noise_seed"]


def test_the_local_pool_and_ray_give_the_same_records(tmp_path):
    import ray
    spec = small_spec()
    local, remote = str(tmp_path / "local"), str(tmp_path / "ray")
    sweep_run.run_sweep(spec, local, "c0ffee", jobs=2)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        sweep_run.run_sweep(spec, remote, "c0ffee", engine="ray")
    finally:
        ray.shutdown()
    a = sorted((sweep_run.comparable(r) for r in sweep_run.read_records(local)),
               key=sweep_run.record_key)
    b_records = sweep_run.read_records(remote)
    b = sorted((sweep_run.comparable(r) for r in b_records), key=sweep_run.record_key)
    assert len(a) == 4 and a == b
    assert len({r["pid"] for r in b_records}) >= 2
    assert os.getpid() not in {r["pid"] for r in b_records}


def test_the_records_keep_the_tree_s_stamp_and_refuse_another_tree_s(tmp_path):
    """The report's summary.json carries the stamp the records ran on (the committed run
    make check-fresh checks); a rerun from a changed tree into the same directory is refused,
    so one summary never mixes two versions of the code."""
    spec = small_spec(arms=1)
    out = str(tmp_path / "sweep")
    stamp = dict(commit="c0ffee", clean=True, paths=["src"], digest="d1", files={})
    sweep_run.run_sweep(spec, out, "c0ffee", jobs=1, stamp=stamp)
    sweep_report.write_report(out, doc=str(tmp_path / "docs" / "robustness.md"))
    for path in (os.path.join(out, sweep_report.SUMMARY),
                 tmp_path / "docs" / "robustness" / sweep_report.SUMMARY):
        with open(path) as f:
            assert json.load(f)["source"] == stamp
    with pytest.raises(ValueError, match="ran on another tree"):
        sweep_run.run_sweep(small_spec(arms=2), out, "beef", jobs=1,
                            stamp=dict(stamp, digest="d2"))
    assert len(sweep_run.read_records(out)) == 1
    stamp_now, commit = sweep_cli.source_stamp()
    assert "sweeps" in stamp_now["paths"] and commit.startswith(stamp_now["commit"] or "unknown")
