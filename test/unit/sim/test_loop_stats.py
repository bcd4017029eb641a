"""LoopStats: the loop's period and duration statistics over a window."""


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
