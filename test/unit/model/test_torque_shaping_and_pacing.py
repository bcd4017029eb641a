import numpy as np
import pytest

from panda_sim.sim.realtime_pacer import RealtimePacer
from panda_sim.model.throttle import PeriodGate, ThrottledReporter
from panda_sim.model.torque_shaping import shape_torque

TAU_MAX = np.array([87.0] * 4 + [12.0] * 3)


def test_torque_is_clipped_and_rate_limited():
    prev = np.zeros(7)
    tau, sat = shape_torque(np.full(7, 500.0), prev, TAU_MAX, np.full(7, 1000.0), 1e-3)
    np.testing.assert_allclose(tau, np.ones(7))  # 1000 Nm/s for 1 ms
    assert sat.all()
    prev = np.array([86.5, 0, 0, 0, 11.8, 0, 0])
    tau, sat = shape_torque(np.array([100.0, 0.5, 0, 0, 50.0, 0, 0]), prev, TAU_MAX,
                            np.full(7, 1000.0), 1e-3)
    np.testing.assert_allclose(tau, [87.0, 0.5, 0, 0, 12.0, 0, 0])
    np.testing.assert_array_equal(sat, [True, False, False, False, True, False, False])


def test_pacer_catches_up_after_a_stall():
    pacer = RealtimePacer(1e-3)
    pacer.start(100.0)
    assert pacer.due_steps(100.0005) == 0
    assert pacer.due_steps(100.0101) == 10
    pacer.stepped(10)
    # a 150 ms stall: all 150 steps are due at once, none lost
    assert pacer.due_steps(100.1602) == 150
    pacer.stepped(150)
    assert pacer.due_steps(100.1602) == 0
    assert pacer.dropped_steps == 0


def test_pacer_drops_only_beyond_the_catch_up_bound():
    pacer = RealtimePacer(1e-3, max_catch_up_s=0.1)
    pacer.start(0.0)
    assert pacer.due_steps(2.0) == 100
    assert pacer.dropped_steps == 1900
    pacer.stepped(100)
    assert pacer.due_steps(2.0) == 0


def test_pacer_real_time_factor():
    pacer = RealtimePacer(1e-3, real_time_factor=2.0)
    pacer.start(0.0)
    assert pacer.due_steps(0.1) == 200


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


def test_loop_stats_window():
    from panda_sim.sim.loop_stats import LoopStats
    s = LoopStats(late_threshold_s=1e-3)
    s.start(10.0, 0.0)
    for _ in range(500):
        s.state_published()
    for lat in [0.2e-3] * 98 + [2e-3, 5e-3]:
        s.command_latency(lat)
    out = s.take(11.0, 0.9)
    assert out["state_rate_hz"] == 500.0
    assert abs(out["real_time_factor"] - 0.9) < 1e-12
    assert out["late_commands"] == 2
    assert abs(out["latency_p50_ms"] - 0.2) < 1e-9 and out["latency_max_ms"] == 5.0
    assert s.take(12.0, 1.9)["commands_timed"] == 0  # a fresh window
