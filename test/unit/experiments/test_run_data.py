"""One run's series: its markers by event and its log lines by text and node."""
from panda_sim.experiments.run_data import RunData


def test_markers_and_logs_are_found_by_event_and_text():
    run = RunData("circle", markers=[{"event": "trial", "n": 1}, {"event": "window"},
                                     {"event": "trial", "n": 2}],
                  logs=[(1.0, "/controller", 2, "safety stop: force"),
                        (2.0, "/simulator", 4, "reflex: safety stop"),
                        (3.0, "/controller", 2, "resumed")])
    assert [m["n"] for m in run.markers_of("trial")] == [1, 2]
    assert run.markers_of("profile") == []
    assert [m[0] for m in run.logs_containing("safety stop")] == [1.0, 2.0]
    assert [m[0] for m in run.logs_containing("safety stop", node="/simulator")] == [2.0]


def test_each_run_has_lists_of_its_own():
    a, b = RunData("a"), RunData("b")
    a.events.append("x")
    assert b.events == [] and b.tip_t is None
