"""RealtimePacer: the steps due at a wall-clock time, caught up after a stall within a bound."""

from panda_sim.sim.realtime_pacer import RealtimePacer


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
