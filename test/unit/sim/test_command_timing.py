"""How long a TORQUE command is applied without ``fci_timing``: a few of its client's own
command periods, at most the timeout (no ROS). The FCI rules: test_command_watchdog.py."""
import numpy as np
import pytest

from panda_sim.sim.command_timing import CommandPeriodEstimator, torque_hold_s
from panda_sim.sim.command_watchdog import CommandWatchdog, WatchdogParams
from panda_sim.sim.joint_command import TORQUE_MODE, ParsedCommand
from panda_sim.model import robot_modes
from panda_sim.sim.simulated_robot import RobotParams

DT = 1e-3
TIMEOUT = 0.2


def _estimator():
    return CommandPeriodEstimator(min_period_s=DT)


def _feed(est, times):
    for t in times:
        est.command_received(t)
    return est.period_s


def _hold(est):
    return torque_hold_s(est.period_s, 3.0, TIMEOUT, est.late_interval_s)


def test_no_period_before_the_first_interval_allows_the_timeout():
    est = _estimator()
    assert est.period_s is None and _hold(est) == TIMEOUT
    est.command_received(1.0)                      # the first command
    assert est.period_s is None and _hold(est) == TIMEOUT
    est.command_received(1.01)
    assert _hold(est) == pytest.approx(0.03)


@pytest.mark.parametrize("rate_hz,hold_s", [(100.0, 0.030), (1000.0, 0.003), (250.0, 0.012)])
def test_a_steady_stream_holds_three_of_its_periods(rate_hz, hold_s):
    est = _estimator()
    _feed(est, np.arange(50) / rate_hz)
    assert _hold(est) == pytest.approx(hold_s)


def test_the_timeout_caps_a_slow_client():
    est = _estimator()
    _feed(est, np.arange(20) * 0.1)               # 10 Hz: 3 periods would be 0.3 s
    assert est.period_s == pytest.approx(0.1)
    assert _hold(est) == TIMEOUT


def test_the_period_never_goes_below_one_step():
    est = _estimator()
    _feed(est, [0.0, 0.0, 0.0, 0.001, 0.001, 0.001, 0.002])   # several commands per step
    assert est.period_s == pytest.approx(DT)


def test_commands_taken_together_in_one_step_count_once():
    """A simulator busy with a catch-up batch receives a 100 Hz client's queued commands at
    once: those are not 0 ms periods."""
    est = _estimator()
    t = []
    for k in range(40):
        t += [k * 0.01] if k % 3 else [k * 0.01, k * 0.01]   # every third one doubled
    _feed(est, t)
    assert _hold(est) == pytest.approx(0.03)


@pytest.mark.parametrize("bunch", [2, 3])
def test_commands_reaching_a_busy_simulator_in_bunches_keep_their_period(bunch):
    """A 100 Hz client's commands delivered in bunches in consecutive steps (1 ms apart, then
    a long gap: a simulator starved of the GIL) are still a 10 ms stream; the median of single
    intervals would say 1 ms (a 3 ms hold in every 10 * bunch ms)."""
    t = [k * 0.01 * bunch + j * DT for k in range(30) for j in range(bunch)]
    est = _estimator()
    _feed(est, t)
    assert est.period_s == pytest.approx(0.01, rel=0.05)
    # three periods, or 1.5 gaps between the bunches where those are more than one in ten
    gap = 0.01 * bunch - (bunch - 1) * DT
    assert _hold(est) == pytest.approx(max(0.03, 1.5 * gap), rel=0.05)
    # the gaps between the bunches (up to 28 ms) are shorter than the hold
    assert np.max(np.diff(t)) < _hold(est)
    single = CommandPeriodEstimator(min_period_s=DT, span=1)
    _feed(single, t)
    assert single.period_s < 0.002


def test_a_jittered_stream_gets_its_typical_period():
    rng = np.random.default_rng(3)
    intervals = rng.uniform(0.004, 0.016, 400)    # 100 Hz +- 6 ms
    est = _estimator()
    t, holds = 0.0, []
    for dt in intervals:
        t += dt
        est.command_received(t)
        holds.append(_hold(est))
    holds = np.array(holds[15:])
    assert np.all((holds > 0.015) & (holds < 0.045)), (holds.min(), holds.max())
    # every interval of the stream is shorter than the window before it: never held
    assert np.all(intervals[16:] < holds[:-1])


def _late_arrivals(rate_hz=100.0, n=400, stall_share=0.15, stall_s=(0.020, 0.045), seed=1):
    """A steady client's commands as a loaded machine delivers them: now and then (in
    ``stall_share`` of its periods) the receiving side stalls for ``stall_s`` (the client's timer
    fires late, the simulator's receiving thread waits); what was sent meanwhile arrives at the
    stall's end, and of those only the newest is kept (the subscriber's queue of one)."""
    rng = np.random.default_rng(seed)
    arrival = np.arange(n) / rate_hz + rng.uniform(0, DT, n)
    end = -np.inf
    for start in arrival[rng.random(n) < stall_share]:
        if start < end + 0.05:    # the stalls are separate
            continue
        end = start + rng.uniform(*stall_s)
        arrival[(arrival >= start) & (arrival < end)] = end
    arrival = np.round(arrival / DT) * DT                   # taken at a physics step
    return np.unique(arrival)


def test_late_commands_widen_the_window_to_cover_them():
    """A 100 Hz client whose commands now and then wait 20-45 ms to be received: three periods
    do not cover its late intervals (the arm would be held again and again), the window does."""
    t = _late_arrivals()
    intervals = np.diff(t)
    assert np.sum(intervals > 0.03) > 10                    # three periods are not enough
    est = _estimator()
    holds = []
    for x in t:
        est.command_received(x)
        holds.append(_hold(est))
    assert est.period_s == pytest.approx(0.01, abs=0.002)
    holds = np.array(holds)
    # the first late interval is held (one is not a late client); from the second on, every
    # interval is shorter than the window before it ...
    second = np.nonzero(intervals > 0.02)[0][1]
    assert np.all(intervals[second + 1:] < holds[second + 1:-1])
    # ... which is 1.5 late intervals, far short of the timeout
    assert np.all(holds[1:] <= 1.5 * np.max(intervals)) and np.max(holds[1:]) < 0.1


def test_a_late_1khz_client_is_covered_but_not_through_a_stall():
    """1 kHz commands now and then 4-8 ms apart are late (covered once seen twice); a 50 ms
    gap is a stall: a 1 kHz torque replayed through it is the velocity reflex."""
    t = list(np.arange(300) * DT)
    for k in (100, 150, 200, 250):
        del t[k:k + 5]                                      # 6 ms intervals
    est = _estimator()
    _feed(est, t)
    assert _hold(est) == pytest.approx(1.5 * 0.006, rel=0.05)
    est = _estimator()
    t = [x + (k // 10) * 0.05 for k, x in enumerate(np.arange(300) * DT)]  # 51 ms gaps
    _feed(est, t)
    assert _hold(est) == pytest.approx(0.003, rel=0.05)


def test_one_late_command_does_not_widen_the_window_and_lateness_is_forgotten():
    """One late interval is not a late client; two are, for a second."""
    t = list(np.arange(150) * 0.01)
    del t[30:33]                                            # one 40 ms interval
    est = _estimator()
    _feed(est, t[:60])
    assert _hold(est) == pytest.approx(0.03, rel=0.05)
    del t[70:73]                                            # and another
    _feed(est, t[60:80])
    assert _hold(est) == pytest.approx(0.06, rel=0.05)
    _feed(est, t[80:])                                      # on time for more than 1 s
    assert _hold(est) == pytest.approx(0.03, rel=0.05)


@pytest.mark.parametrize("n_before", [1, 3, 30])
def test_one_long_gap_does_not_make_the_next_window_huge(n_before):
    """A 100 Hz stream stalls for 190 ms (short of the timeout) once, early or late."""
    est = _estimator()
    t = list(np.arange(n_before + 1) * 0.01)
    _feed(est, t)
    est.command_received(t[-1] + 0.19)
    assert _hold(est) <= 0.06, _hold(est)
    _feed(est, t[-1] + 0.19 + np.arange(1, 4) * 0.01)
    assert _hold(est) <= 0.06, _hold(est)


def test_a_new_stream_starts_from_the_last_estimate_and_follows_the_new_rate():
    est = _estimator()
    _feed(est, np.arange(30) * 0.01)              # 100 Hz, then it timed out
    est.new_stream()
    est.command_received(5.0)                     # the first command after the gap
    assert _hold(est) == pytest.approx(0.03)      # not the whole timeout
    _feed(est, 5.0 + np.arange(1, 4) * 0.001)    # a faster client: followed at once
    assert _hold(est) == pytest.approx(0.003)
    est.new_stream()
    _feed(est, 10.0 + np.arange(30) * 0.01)      # a slower client: within a few windows
    assert _hold(est) == pytest.approx(0.03)


def test_a_client_that_slows_down_is_followed():
    est = _estimator()
    t = list(np.arange(100) * 0.001)               # 1 kHz ...
    t += list(t[-1] + np.arange(1, 20) * 0.01)     # ... then 100 Hz in the same stream
    _feed(est, t)
    assert _hold(est) == pytest.approx(0.03)


def test_command_hold_periods_is_checked():
    assert RobotParams().command_hold_periods == 3.0 and RobotParams().fci_timing is False
    for bad in (0.5, 101.0, float("nan")):
        with pytest.raises(ValueError):
            RobotParams(command_hold_periods=bad)


# -- the simulated robot -------------------------------------------------------------------
def _stream_then_stop(sim, period_s, n_commands, stamp_lag_s=None, extra_s=0.3):
    """Zero-effort TORQUE commands every ``period_s`` (answering a state ``stamp_lag_s`` old;
    None: no known state, as for a stamp 0 or ``now()``), then none. Returns per step (time,
    robot_mode, command_stale) and the last command's time."""
    world, _arm, robot = sim
    every = int(round(period_s / DT))
    steps = every * (n_commands - 1) + 1 + int(round(extra_s / DT))
    log, last = [], None
    for k in range(steps):
        now = k * DT
        if k % every == 0 and k // every < n_commands:
            robot.set_command(ParsedCommand(TORQUE_MODE, effort=np.zeros(7)), now,
                              state_time_s=None if stamp_lag_s is None else now - stamp_lag_s)
            last = now
        robot.compute_torques(now)
        world.step()
        robot.check_limits()
        log.append((now, robot.status.robot_mode, robot.status.command_stale))
    return log, last


@pytest.mark.parametrize("period_s,hold_s", [(0.01, 0.03), (0.001, 0.003), (0.004, 0.012)])
def test_a_client_is_applied_at_its_rate_and_held_three_periods_after_it_stops(sim, period_s,
                                                                               hold_s):
    robot = sim[2]
    log, last = _stream_then_stop(sim, period_s, n_commands=int(0.5 / period_s))
    streaming = [m for t, m, _ in log if t <= last]
    assert all(m == robot_modes.MOVE for m in streaming)
    assert robot.status.stale_holds == 1              # only once it stopped
    applied_after = [t - last for t, m, s in log if t > last and m == robot_modes.MOVE
                     and not s]
    assert max(applied_after) == pytest.approx(hold_s, abs=1.5 * DT)
    held = [(t - last, m, s) for t, m, s in log if t > last and (s or m != robot_modes.MOVE)]
    assert held[0][0] == pytest.approx(hold_s + DT, abs=1.5 * DT)
    # the stale hold, in MOVE (the stream still runs), then the timeout's, IDLE
    assert all(s and m == robot_modes.MOVE for dt, m, s in held if dt <= TIMEOUT)
    assert all(m == robot_modes.IDLE and not s for dt, m, s in held if dt > TIMEOUT + DT)


def test_a_torque_answering_a_state_older_than_its_window_is_not_applied(sim):
    """An echoed stamp names the state a torque was computed from: 1 kHz commands answering
    states 10 ms old (beyond their 3 ms window) are held, not applied; 1 ms old ones apply."""
    log, last = _stream_then_stop(sim, 0.001, n_commands=300, stamp_lag_s=0.010)
    streaming = [(m, s) for t, m, s in log if 0.05 < t <= last]
    assert all(s and m == robot_modes.MOVE for m, s in streaming)
    log, last = _stream_then_stop(sim, 0.001, n_commands=300, stamp_lag_s=0.001)
    streaming = [(m, s) for t, m, s in log if 0.05 < t <= last]
    assert all(m == robot_modes.MOVE and not s for m, s in streaming)


def test_a_late_client_keeps_moving_and_is_held_within_its_window_once_it_stops(sim):
    """The loaded machine's 100 Hz client on the simulated robot: MOVE while it streams (three
    periods alone held it again and again), and held once the window (reported as
    ``torque_hold_s``) has passed after its last command, before the timeout."""
    world, _arm, robot = sim
    arrivals = set(np.round(_late_arrivals(n=200) / DT).astype(int))
    last_k = max(arrivals)
    log = []
    for k in range(last_k + int(0.3 / DT)):
        now = k * DT
        if k in arrivals:
            robot.set_command(ParsedCommand(TORQUE_MODE, effort=np.zeros(7)), now)
            window_s = robot.torque_hold_s
        robot.compute_torques(now)
        world.step()
        log.append((now, robot.status.robot_mode, robot.status.command_stale))
        if k == last_k:
            held_streaming = robot.status.stale_holds
    last = last_k * DT
    first = min(arrivals) * DT
    streaming = [(m, s) for t, m, s in log if first <= t <= last]
    intervals = np.diff(sorted(arrivals)) * DT
    applied = np.mean([m == robot_modes.MOVE and not s for m, s in streaming])
    print(f"its torque applied in {applied:.1%} of the steps; "
          f"{np.sum(intervals > 0.03)} intervals beyond three periods")
    assert np.sum(intervals > 0.03) >= 10                   # each a hold under three periods
    assert all(m == robot_modes.MOVE for m, _ in streaming)
    assert applied > 0.97
    assert held_streaming <= 2                              # until it was seen to be late
    assert window_s > 0.03                                  # wider than three periods
    first_held = min(t for t, m, s in log if t > last and s)
    assert first_held - last == pytest.approx(window_s + DT, abs=1.5 * DT)
    assert first_held - last < TIMEOUT
    assert robot.status.stale_holds == held_streaming + 1   # the stale hold, before the timeout
    first_idle = min(t for t, m, s in log if t > last and m == robot_modes.IDLE)
    assert first_idle - last == pytest.approx(TIMEOUT + DT, abs=1.5 * DT)


def test_the_first_command_of_a_fresh_robot_lasts_until_the_timeout(sim):
    robot = sim[2]
    log, last = _stream_then_stop(sim, 0.01, n_commands=1)
    assert robot.command_period_s is None
    moving = [t for t, m, _ in log if m == robot_modes.MOVE]
    assert max(moving) == pytest.approx(TIMEOUT, abs=1.5 * DT)
    assert robot.status.stale_holds == 0


def test_fci_timing_reuses_a_100hz_clients_torque_between_its_commands(sim):
    """The FCI's rules, for contrast: a missed cycle reuses the last torque, no stale hold."""
    robot = sim[2]
    robot.params.fci_timing = True
    log, last = _stream_then_stop(sim, 0.01, n_commands=20)
    assert robot.status.stale_holds == 0
    assert all(m == robot_modes.MOVE for t, m, _ in log if t <= last + 0.19)


def test_without_fci_timing_the_watchdog_accepts_any_stamp_and_any_rate():
    wd = CommandWatchdog(WatchdogParams())
    t = 0.0
    for i in range(3000):                       # one answer per 10 states, old stamps
        assert wd.state_published(i + 1, t) is None
        if i % 10 == 0:
            v = wd.command_received(i + 1, t + 0.5, 0.5, 0.2)
            assert v.accept
            v = wd.command_received(12345, t, 7.0, 0.2)   # unknown stamp, 7 s old
            assert v.accept
        t += DT
    assert wd.communication_reflexes == 0 and wd.refused_stale_stamps == 0
    assert wd.success_rate == pytest.approx(0.1, abs=0.011)   # still measured (diagnostics)
