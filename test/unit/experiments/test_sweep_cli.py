"""The sweep's command line: the replay's roslaunch command from an arm's plant file (a
missing arm named), the tree's source stamp and commit (``unknown`` outside a checkout)."""
import os

import pytest

from panda_sim.experiments import sweep_cli, sweep_run


def test_the_replay_launches_the_simulator_on_the_arms_plant_file(tmp_path):
    path = sweep_run.plant_path(str(tmp_path), 3)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    open(path, "w").close()
    assert sweep_cli.replay_command(str(tmp_path), 3, ["gui:=true"]) == [
        "roslaunch", "panda_sim", "sim.launch", f"plant_file:={os.path.abspath(path)}",
        "gui:=true"]
    with pytest.raises(ValueError, match="no plant file for arm 4"):
        sweep_cli.replay_command(str(tmp_path), 4)


def test_the_commit_is_unknown_outside_a_checkout_and_the_stamp_covers_the_specs(tmp_path):
    (tmp_path / "sweeps").mkdir()
    (tmp_path / "sweeps" / "a.yaml").write_text("arms: 1\n")
    stamp, commit = sweep_cli.source_stamp(str(tmp_path))
    assert commit == "unknown" and stamp["commit"] is None
    assert list(stamp["files"]) == ["sweeps/a.yaml"] and "sweeps" in stamp["paths"]
    stamp, commit = sweep_cli.source_stamp()
    assert len(commit.split("+")[0]) == 40 and commit.startswith(stamp["commit"])
