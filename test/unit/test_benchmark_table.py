"""The benchmark's table (panda_sim.experiments.benchmark_table): a window whose arm was not
moving under its client is marked and compared with nothing; the realistic plant has rows."""
from panda_sim.experiments import benchmark_table as table


def window(states_per_s, modes):
    return {"clients": [{"states_per_s": states_per_s, "lag_p99_ms": 1.0}], "rtf": 1.0,
            "modes": modes, "stall": {"max_ms": 1.0, "total_ms": 2.0}}


def cells(results, labels, phase_prefix):
    return {name: cells for phase, name, cells, _ in table.table_rows(results, labels)
            if phase == phase_prefix}


def test_a_window_that_saw_a_reflex_or_idle_is_marked_not_compared():
    results = {"this": {"realtime": window(999.0, [2])},
               "base": {"realtime": window(995.0, [2, 4])}}
    rows = cells(results, ["this", "base"], "realtime")
    received = rows["1 kHz client, no RViz: states/s received"]
    assert received == ["999", "995 [REFLEX: not compared]"]
    assert rows["  real-time factor over the window"][1].endswith("[REFLEX: not compared]")
    results["base"]["realtime"]["modes"] = [1, 2]
    assert cells(results, ["this", "base"], "realtime")[
        "1 kHz client, no RViz: states/s received"][1] == "995 [IDLE: not compared]"


def test_a_missing_window_stays_n_a_and_a_moving_one_unmarked():
    rows = cells({"this": {"realistic": window(998.0, [2])}, "base": {}}, ["this", "base"],
                 "realistic")
    assert rows["1 kHz client, realistic plant, no RViz: states/s received"] == ["998", "n/a"]


def test_robots_and_circle_carry_the_mark_too():
    results = {"this": {"robots2": window(600.0, [1, 2]),
                        "circle": {"sim_s_per_wall_s": 0.3, "modes": [4]}}}
    rows = {name: c for _, name, c, _ in table.table_rows(results, ["this"])}
    assert rows["2 robot(s), 1 kHz: lowest states/s per client (RTF)"] == [
        "600 (1.000) [IDLE: not compared]"]
    assert rows["circle, lockstep at 1 kHz (simulated s / wall s)"] == [
        "0.300 [REFLEX: not compared]"]


def test_the_stamp_names_the_realistic_rows_when_the_run_has_them():
    run = {"plant": "identified", "commits": {"this": "abc"},
           "results": {"this": {"realistic": window(998.0, [2])}}}
    assert "realistic-plant rows: this tree's default plant, seed 0" in table.run_stamp(run)
    run["results"]["this"] = {}
    assert "realistic-plant rows" not in table.run_stamp(run)
