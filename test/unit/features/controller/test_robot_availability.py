"""When the controller sends commands, and what it does when the robot is back (no ROS)."""
from panda_sim.features.controller.robot_availability import (HOLD_HERE, RETURN, START_OVER,
                                                   RobotAvailability)
from panda_sim.model import robot_modes

MOVE, REFLEX, USER_STOPPED = robot_modes.MOVE, robot_modes.REFLEX, robot_modes.USER_STOPPED


def _run(avail, modes, latched=False, t0=0.0):
    return [avail.observe(t0 + 1e-3 * k, m, latched) for k, m in enumerate(modes)]


def test_a_robot_in_move_takes_every_command():
    out = _run(RobotAvailability(), [MOVE] * 5)
    assert all(a.takes_commands and a.back is None and not a.restarted for a in out)


def test_a_stop_is_said_once_and_nothing_is_sent_until_the_robot_is_back():
    out = _run(RobotAvailability(), [MOVE, REFLEX, REFLEX, USER_STOPPED, MOVE, MOVE])
    assert [a.takes_commands for a in out] == [True, False, False, False, True, True]
    assert [a.just_stopped for a in out] == [False, True, False, False, False, False]
    assert [a.back for a in out] == [None, None, None, None, START_OVER, None]


def test_a_latched_stop_holds_the_current_pose_when_the_robot_is_back():
    out = _run(RobotAvailability(), [REFLEX, MOVE], latched=True)
    assert out[-1].back == HOLD_HERE


def test_a_stop_cleared_while_the_robot_was_stopped_returns_to_the_reference():
    """The clear may reach the controller before the state that shows the robot back."""
    avail = RobotAvailability()
    _run(avail, [MOVE, REFLEX])
    avail.stop_cleared()
    out = _run(avail, [MOVE, REFLEX, MOVE], t0=1.0)
    assert out[0].back == RETURN
    assert out[2].back == START_OVER          # used once: the next stop starts over


def test_a_clear_while_the_robot_moves_changes_nothing_at_the_next_return():
    avail = RobotAvailability()
    _run(avail, [MOVE])
    avail.stop_cleared()
    out = _run(avail, [REFLEX, MOVE], t0=1.0)
    assert out[-1].back == START_OVER


def test_robot_time_going_back_is_a_restart():
    avail = RobotAvailability()
    _run(avail, [MOVE] * 3, t0=5.0)
    a = avail.observe(0.0, MOVE, False)
    assert a.restarted and a.takes_commands
    assert not avail.observe(0.0, MOVE, False).restarted   # the same time again: no restart
