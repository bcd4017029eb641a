"""PeriodGate and ThrottledReporter: a steady grid of instants, reports per kind with a count of
the suppressed ones."""
import pytest

from panda_sim.model.throttle import PeriodGate, ThrottledReporter

def test_period_gate_keeps_a_steady_grid_and_resyncs():
    gate = PeriodGate.from_rate_hz(100.0)
    due = [gate.due(k * 1e-3) for k in range(1000)]
    assert sum(due) == 100 and all(due[k] == (k % 10 == 0) for k in range(1000))
    assert gate.due(5.0)                    # after a gap: at once, then every 10 ms again
    assert not gate.due(5.005) and gate.due(5.010)
    assert gate.due(0.0)                    # time went back (a new run): start over
    assert not gate.due(0.004) and gate(0.0105)
    assert gate.due(0.02) and not gate.due(0.0295)   # the grid is 0.01, 0.02, 0.03 ...
    gate.reset()
    assert gate.due(0.0295)


def test_period_gate_zero_period_is_every_instant_or_none():
    assert all(PeriodGate(0.0).due(t) for t in (0.0, 0.0, 1e-3))
    assert not any(PeriodGate.from_rate_hz(0.0, zero_period_due=False).due(t)
                   for t in (0.0, 1.0, 2.0))
    with pytest.raises(ValueError, match="period_s must be"):
        PeriodGate(-1.0)


def test_throttled_reporter_reports_per_kind_with_suppressed_count():
    r = ThrottledReporter(period_s=1.0)
    assert r.report("a", 0.0) == 0
    assert r.report("a", 0.1) is None
    assert r.report("b", 0.2) == 0          # another kind is not throttled by "a"
    assert r.report("a", 0.5) is None
    assert r.report("a", 1.1) == 2           # two were suppressed since the last report
    assert r.counts == {"a": 4, "b": 1}
