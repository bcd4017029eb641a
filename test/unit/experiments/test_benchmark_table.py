"""The benchmark's closing table: one row per figure with a cell per tree (n/a where a tree
lacks it), only the phases asked for, the columns named by commit, the README's stamp."""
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
