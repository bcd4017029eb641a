"""The benchmark's closing table: one row per figure with a cell per tree (n/a where a tree
lacks it), only the phases asked for, the columns named by commit, the README's stamp; a window
whose arm was not moving under its client is marked and compared with nothing; the realistic
plant has rows."""
from panda_sim.experiments import benchmark_table as bt

RESULTS = {
    "this": {"step": {"step": {"p50_us": 120.4, "p99_us": 240.6},
                      "stall": {"max_ms": 3.2, "total_ms": 10.0}},
             "realtime": {"rtf": 0.99912, "clients": [{"states_per_s": 998.7,
                                                       "lag_p99_ms": 1.26}]},
             "robots2": {"rtf": 0.9876, "clients": [{"states_per_s": 990.0},
                                                    {"states_per_s": 950.2}]},
             "inprocess": {"available": False}},
    "base": {"step": {"step": {"p50_us": 200.0, "p99_us": 400.0}}},
}


def _row(rows, name):
    return next(r for r in rows if r[1] == name)


def test_each_figure_has_a_cell_per_tree_and_n_a_where_missing():
    rows = bt.table_rows(RESULTS, ["this", "base"])
    assert [r[0] for r in rows] == sorted((r[0] for r in rows), key=bt.PHASES.index)
    assert _row(rows, "physics step, CPU p50 / p99 (us)")[2] == ["120 / 241", "200 / 400"]
    assert _row(rows, "stall probe in the step phase, max / total (ms)")[2] == ["3 / 10", "n/a"]
    assert _row(rows, "1 kHz client, no RViz: states/s received")[2] == ["999", "n/a"]
    assert _row(rows, "  lag p99, stamp to client (ms)")[2][0] == "1.3"
    assert _row(rows, "2 robot(s), 1 kHz: lowest states/s per client (RTF)")[2] == [
        "950 (0.988)", "n/a"]
    assert _row(rows, "circle, in-process without ROS (simulated s / wall s)")[2] == [
        "n/a", "n/a"]


def test_the_markdown_table_holds_only_the_phases_asked_for():
    lines = bt.table_lines(RESULTS, ["this", "base"], ["this tree", "baseline"], ["step"])
    assert lines[0] == "| figure | this tree | baseline | target |"
    assert lines[1] == "|---|---|---|---|"
    assert len(lines) == 2 + 3
    assert bt.table_lines(RESULTS, ["this"], ["this tree"], []) == []


def test_the_columns_and_the_stamp_name_the_commits():
    run = {"results": RESULTS, "commits": {"this": "abc1234 (dirty)", "base": "def5678"}}
    assert bt.heads_of(run) == ["this tree (abc1234)", "baseline def5678"]
    assert bt.heads_of({"results": {"this": {}}}) == ["this tree"]
    stamp = bt.run_stamp(dict(run, plant="realistic"))
    assert stamp.startswith("this tree at commit `abc1234`, baseline at commit `def5678`")
    assert "the realistic plant, 1 arm" in stamp
    assert "plant not recorded" in bt.run_stamp(run)
    assert bt.fmt(None) == "n/a" and bt.fmt(1.25, ".1f", " ms") == "1.2 ms"


def window(states_per_s, modes):
    return {"clients": [{"states_per_s": states_per_s, "lag_p99_ms": 1.0}], "rtf": 1.0,
            "modes": modes, "stall": {"max_ms": 1.0, "total_ms": 2.0}}


def cells(results, labels, phase_prefix):
    return {name: cells for phase, name, cells, _ in bt.table_rows(results, labels)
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
    rows = {name: c for _, name, c, _ in bt.table_rows(results, ["this"])}
    assert rows["2 robot(s), 1 kHz: lowest states/s per client (RTF)"] == [
        "600 (1.000) [IDLE: not compared]"]
    assert rows["circle, lockstep at 1 kHz (simulated s / wall s)"] == [
        "0.300 [REFLEX: not compared]"]


def test_the_stamp_names_the_realistic_rows_when_the_run_has_them():
    run = {"plant": "identified", "commits": {"this": "abc"},
           "results": {"this": {"realistic": window(998.0, [2])}}}
    assert "realistic-plant rows: this tree's default plant, seed 0" in bt.run_stamp(run)
    run["results"]["this"] = {}
    assert "realistic-plant rows" not in bt.run_stamp(run)
