"""PathRunner: the approach segment to a path's start, the path on the robot's clock, hold, loop.

The path is a 2 s linear round trip (0.3 m up and back down to its start), so a lap ends where
the next approach begins.
"""
import numpy as np
import pytest

from panda_sim.features.controller.path_runner import SETTLED_S, ApproachLimits, PathRunner
from panda_sim.features.paths import path_from_params


def round_trip():
    return path_from_params({"type": "linear_round_trip", "leg_duration_s": 1.0, "repeats": 1})


def started(runner):
    """Run ``runner``'s approach with the arm on the start point; the start event."""
    event = runner.advance(0.0, runner.start_m)
    assert runner.phase == "running", event
    return event


def test_path_runner_holds_and_loops():
    path = round_trip()
    runner = PathRunner(path, approach_tolerance_m=0.005, loop=True)
    assert runner.advance(0.001, runner.start_m + 0.01) is None and runner.phase == "approach"
    assert runner.advance(0.001, runner.start_m) is None   # the approach segment goes on
    assert "started" in runner.advance(1.0, runner.start_m)
    runner.advance(0.5, runner.start_m)
    runner.advance(0.5, runner.start_m, hold=True)
    assert runner.t_s == pytest.approx(0.5)
    event = runner.advance(10.0, runner.start_m)
    assert "approaching its start again" in event and runner.phase == "approach"


def test_the_approach_is_a_rest_to_rest_segment_within_its_limits():
    path = round_trip()
    limits = ApproachLimits(max_speed_mps=0.1, max_acceleration_mps2=0.5)
    runner = PathRunner(path, approach_tolerance_m=0.005, loop=False, approach_limits=limits)
    origin = runner.start_m + np.array([0.0, 0.2, -0.1])
    runner.advance(0.0, origin)
    dt, points, speeds, accels = 0.001, [], [], []
    while runner.phase == "approach" and len(points) < 20000:
        p = runner.reference()
        ff = runner.feedforward()
        points.append(p)
        if ff is not None:
            speeds.append(np.linalg.norm(ff[0]))
            accels.append(np.linalg.norm(ff[1]))
        runner.advance(dt, p)        # an arm that follows exactly
    d = np.linalg.norm(runner.start_m - origin)
    assert np.allclose(points[0], origin) and np.allclose(points[-1], runner.start_m)
    assert len(points) * dt == pytest.approx(limits.duration_s(d), abs=0.01)
    assert max(speeds) <= limits.max_speed_mps + 1e-9
    assert max(accels) <= limits.max_acceleration_mps2 + 1e-9
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    assert steps.max() <= limits.max_speed_mps * dt + 1e-9   # no jump of the goal


def test_a_path_starts_once_the_arm_has_settled_short_of_its_start():
    path = round_trip()
    runner = PathRunner(path, approach_tolerance_m=0.005, loop=False)
    short = runner.start_m + np.array([0.0, 0.0, 0.03])   # a PD resting 3 cm short
    runner.advance(0.0, short)
    events, t = [], 0.0
    while runner.phase == "approach" and t < 5.0:
        e = runner.advance(0.001, short)
        t += 0.001
        if e:
            events.append(e)
    assert runner.phase == "running"
    assert events and "settled 30.0 mm from its start" in events[0]
    segment = runner.approach_limits.duration_s(0.03)
    assert t == pytest.approx(segment + SETTLED_S, abs=0.01)


# ----------------------------------------------------------------------------- the approach

@pytest.mark.parametrize("distance_m, limited_by", [(1.0, "speed"), (0.01, "acceleration"),
                                                    (-0.5, "speed")])
def test_the_approach_duration_meets_the_binding_limit_exactly(distance_m, limited_by):
    limits = ApproachLimits(max_speed_mps=0.15, max_acceleration_mps2=1.0)
    T = limits.duration_s(distance_m)
    d = abs(distance_m)
    peak_speed, peak_acceleration = 1.5 * d / T, 6.0 * d / T ** 2
    assert peak_speed <= limits.max_speed_mps + 1e-12
    assert peak_acceleration <= limits.max_acceleration_mps2 + 1e-12
    binding = peak_speed if limited_by == "speed" else peak_acceleration
    bound = limits.max_speed_mps if limited_by == "speed" else limits.max_acceleration_mps2
    assert binding == pytest.approx(bound)
    assert limits.duration_s(0.0) == 0.0


def test_an_arm_on_the_start_starts_the_path_at_once():
    runner = PathRunner(round_trip(), approach_tolerance_m=0.005, loop=False)
    assert runner.phase == "approach"
    np.testing.assert_allclose(runner.reference(), runner.start_m)
    assert runner.feedforward() is None                 # no segment yet: the goal is still
    assert started(runner) == "path started (lap 1, 2 s)"
    assert runner.t_s == 0.0


def test_the_path_waits_for_ready_even_within_the_tolerance():
    runner = PathRunner(round_trip(), approach_tolerance_m=0.005, loop=False)
    near = runner.start_m + np.array([0.001, 0.0, 0.0])
    for _ in range(2000):                               # far beyond the settling time
        assert runner.advance(0.001, near, ready=False) is None
    assert runner.phase == "approach"
    assert runner.advance(0.001, near, ready=True).startswith("path started (lap 1")


def test_the_approach_stands_still_while_held():
    runner = PathRunner(round_trip(), approach_tolerance_m=0.005, loop=False)
    origin = runner.start_m + np.array([0.1, 0.0, 0.0])
    runner.advance(0.0, origin)
    runner.advance(0.2, origin)
    held_at = runner.reference()
    assert np.linalg.norm(held_at - origin) > 1e-3     # under way
    for _ in range(100):
        assert runner.advance(0.01, origin, hold=True) is None
    np.testing.assert_allclose(runner.reference(), held_at)
    assert runner.feedforward(hold=True) is None
    assert runner.feedforward() is not None             # the segment is not over


def test_a_far_arm_short_of_the_tolerance_before_the_segment_ends_does_not_start():
    runner = PathRunner(round_trip(), approach_tolerance_m=0.005, loop=False)
    origin = runner.start_m + np.array([0.0, 0.3, 0.0])
    runner.advance(0.0, origin)
    # the arm jumps onto the start: the segment still runs its course first
    assert runner.advance(0.01, runner.start_m) is None and runner.phase == "approach"


# ----------------------------------------------------------------------------- running

def test_the_goal_follows_the_path_on_the_robot_clock():
    path = round_trip()
    runner = PathRunner(path, loop=False)
    started(runner)
    for _ in range(5):
        runner.advance(0.1, runner.reference())
    assert runner.t_s == pytest.approx(0.5)
    np.testing.assert_allclose(runner.reference(), path.position(0.5))
    v, a = runner.feedforward()
    np.testing.assert_allclose(v, path.velocity(0.5))
    np.testing.assert_allclose(a, path.acceleration(0.5))
    assert runner.feedforward(hold=True) is None
    runner.advance(-1.0, runner.reference())            # time never runs backwards
    assert runner.t_s == pytest.approx(0.5)


def test_the_clock_stops_on_hold_and_resumes_where_it_stopped():
    path = round_trip()
    runner = PathRunner(path, loop=False)
    started(runner)
    runner.advance(0.7, runner.start_m)
    goal = runner.reference()
    for _ in range(50):
        assert runner.advance(0.1, runner.start_m, hold=True) is None
    assert runner.t_s == pytest.approx(0.7)
    np.testing.assert_allclose(runner.reference(), goal)
    runner.advance(0.1, runner.start_m)
    assert runner.t_s == pytest.approx(0.8)


def test_without_loop_the_end_point_is_held():
    path = round_trip()
    runner = PathRunner(path, loop=False)
    started(runner)
    assert runner.advance(1.0, runner.start_m) is None
    assert runner.advance(5.0, runner.start_m) == "path done (1 lap(s)); holding its end point"
    assert runner.phase == "done" and runner.laps == 1
    assert runner.t_s == pytest.approx(path.duration_s)
    np.testing.assert_allclose(runner.reference(), runner.end_m)
    assert runner.feedforward() is None
    assert runner.advance(1.0, runner.start_m + 0.1) is None and runner.phase == "done"


def test_a_loop_restarts_with_a_new_approach_and_counts_its_laps():
    runner = PathRunner(round_trip(), loop=True)
    for lap in (1, 2, 3):
        assert started(runner) == f"path started (lap {lap}, 2 s)"
        event = runner.advance(2.0, runner.end_m)
        assert event == f"path lap {lap} done; approaching its start again"
        assert runner.phase == "approach" and runner.laps == lap
    # the new approach starts from where the arm is, not from the old segment's end
    away = runner.start_m + np.array([0.0, 0.1, 0.0])
    runner.advance(0.0, away)
    np.testing.assert_allclose(runner.reference(), away)


def test_restart_begins_again_from_the_approach():
    runner = PathRunner(round_trip(), loop=False)
    started(runner)
    runner.advance(3.0, runner.start_m)
    assert runner.phase == "done"
    runner.restart()
    assert (runner.phase, runner.t_s, runner.laps) == ("approach", 0.0, 0)
    assert started(runner) == "path started (lap 1, 2 s)"


def test_approach_again_keeps_an_approach_in_progress_and_restarts_a_running_path():
    # during an approach a restart request changes nothing: the path starts when it would
    # have (begun again from where the arm is, the start would shift by when it came)
    runner, twin = PathRunner(round_trip(), loop=False), PathRunner(round_trip(), loop=False)
    away = runner.start_m + np.array([0.0, 0.05, 0.0])
    for r in (runner, twin):
        r.advance(0.1, away)
    assert runner.approach_again() is False
    for _ in range(3):
        np.testing.assert_array_equal(runner.reference(), twin.reference())
        for r in (runner, twin):
            r.advance(0.1, away)
    # a running path, and a finished one, approach their start again
    runner = PathRunner(round_trip(), loop=False)
    started(runner)
    runner.advance(0.5, runner.start_m)
    assert runner.phase == "running"
    assert runner.approach_again() is True
    assert (runner.phase, runner.t_s, runner.laps) == ("approach", 0.0, 0)
    started(runner)
    runner.advance(3.0, runner.start_m)
    assert runner.phase == "done"
    assert runner.approach_again() is True
    assert (runner.phase, runner.t_s, runner.laps) == ("approach", 0.0, 0)
    # during a looping path's approach between laps, the laps count from 1 again
    runner = PathRunner(round_trip(), loop=True)
    started(runner)
    runner.advance(2.0, runner.end_m)
    assert (runner.phase, runner.laps) == ("approach", 1)
    assert runner.approach_again() is False
    assert started(runner) == "path started (lap 1, 2 s)"


def test_the_goal_is_evaluated_afresh_after_each_advance_and_handed_out_as_copies():
    path = round_trip()
    runner = PathRunner(path, approach_tolerance_m=0.005, loop=True)
    started(runner)
    runner.advance(0.3, runner.start_m)
    first = runner.reference()
    first += 1.0                                   # a caller's change stays the caller's
    np.testing.assert_array_equal(runner.reference(), path.position(0.3))
    v, a = runner.feedforward()
    np.testing.assert_array_equal(v, path.velocity(0.3))
    np.testing.assert_array_equal(a, path.acceleration(0.3))
    runner.advance(0.2, runner.start_m)            # a new state: evaluated again
    np.testing.assert_array_equal(runner.reference(), path.position(0.5))
    runner.restart()                               # the approach again, from no origin
    np.testing.assert_array_equal(runner.reference(), runner.start_m)
