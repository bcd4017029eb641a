"""The FCI's documented rules (``fci_timing``): the last torque reused, the consecutive-miss
stop, the success rate over 100 cycles, the torque-rate check; the replay bug the default rule's
stale hold prevents (no ROS). The default window is tested in test_command_timing.py."""
import numpy as np
import pytest

from panda_sim.sim.command_watchdog import (SUCCESS_WINDOW_CYCLES, CommandWatchdog,
                                            WatchdogParams)
from panda_sim.sim.joint_command import TORQUE_MODE, POSITION_MODE, ParsedCommand
from panda_sim.model.panda_model import NEUTRAL_Q_RAD
from panda_sim.model import robot_modes
from panda_sim.sim.simulated_robot import ERROR_TORQUE_DISCONTINUITY

DT = 1e-3


@pytest.fixture
def sim(sim):
    """The shared simulated robot, with the FCI rules."""
    sim[2].params.fci_timing = True
    return sim


def fci(**kwargs):
    return CommandWatchdog(WatchdogParams(fci_timing=True, **kwargs))


def _pd_joint7(arm, q_goal, k=25.0, d=1.0):
    """A joint-7 PD torque as a controller computes it from one state (thesis-like gains on
    joint 7's 0.0067 kg m^2)."""
    q, dq = arm.joint_state()
    tau = np.zeros(7)
    tau[6] = k * (q_goal - q[6]) - d * dq[6]
    return tau


def _run_pd_joint7(world, arm, robot, answers, steps):
    """The PD on joint 7 at 1 kHz, commanding only in the steps where ``answers(k, now)`` is
    true (the rest is left to the robot); the peak joint-7 speed."""
    q_goal = NEUTRAL_Q_RAD[6] + 0.012   # 0.3 Nm at the start, as in the traced reflex
    peak = 0.0
    for k in range(steps):
        now = k * DT
        if answers(k, now):
            robot.set_command(ParsedCommand(TORQUE_MODE, effort=_pd_joint7(arm, q_goal)), now)
        robot.compute_torques(now)
        world.step()
        robot.check_limits()
        peak = max(peak, abs(arm.joint_state()[1][6]))
    return peak


def _run_late_controller(world, arm, robot, answer_every_s, steps=600):
    """A PD on joint 7 whose command is computed once per ``answer_every_s`` (a late or
    stalled controller, or the simulator's catch-up) and then left to the robot."""
    every = int(round(answer_every_s / DT))
    return _run_pd_joint7(world, arm, robot, lambda k, now: k % every == 0, steps)


def test_reusing_a_1khz_torque_for_50_ms_is_the_velocity_reflex(sim):
    """The known bug: a command computed for a 1 ms update and replayed for 50 ms (a simulator
    catch-up, a stalled controller) drives joint 7 past its 2.61 rad/s limit. The FCI's rules
    reuse it, as the robot does, until the 20th missed cycle stops the stream (the watchdog,
    below); the default rule holds a 1 kHz client 3 ms after its last command (next test)."""
    world, arm, robot = sim
    peak_replayed = _run_late_controller(world, arm, robot, 0.05)
    assert peak_replayed > 2.0, peak_replayed     # diverges (the reflex fires at 2.61)


def _run_stalling_controller(world, arm, robot, stall_s=0.05, every_s=0.06, steps=1000):
    """The PD on joint 7 at 1 kHz, whose commands stop for ``stall_s`` of every ``every_s`` (a
    simulator catch-up that publishes no state, a stalled controller)."""
    return _run_pd_joint7(world, arm, robot,
                          lambda k, now: (now % every_s) >= stall_s - 1e-9, steps)


def test_without_fci_timing_a_stall_is_held_after_three_of_the_clients_periods(sim):
    """The same bug with the default rule: a 1 kHz client's torque holds 3 ms, so a 50 ms
    stall is not replayed either."""
    world, arm, robot = sim
    peak_replayed = _run_stalling_controller(world, arm, robot)   # the FCI's: reused
    robot.reset(NEUTRAL_Q_RAD)
    robot.params.fci_timing = False              # the default
    holds = robot.status.stale_holds
    peak_held = _run_stalling_controller(world, arm, robot)
    assert robot.torque_hold_s == pytest.approx(0.003)
    assert peak_replayed > 2.0, peak_replayed     # diverges (the reflex fires at 2.61)
    assert peak_held < 0.5, peak_held
    assert robot.status.robot_mode != 4
    assert robot.status.stale_holds - holds >= 10


def test_fresh_commands_are_not_stale_and_move_the_arm(sim):
    world, arm, robot = sim
    peak = _run_late_controller(world, arm, robot, DT, steps=300)
    assert robot.status.stale_holds == 0 and robot.status.robot_mode == robot_modes.MOVE
    assert peak > 0.05   # the PD really moves joint 7
    assert abs(arm.joint_state()[0][6] - (NEUTRAL_Q_RAD[6] + 0.012)) < 0.002


def test_the_last_torque_is_reused_for_missed_cycles(sim):
    """With the FCI's rules a torque is reused until the next one: not held as stale, even
    answering an older state."""
    world, arm, robot = sim
    effort = np.zeros(7)
    effort[6] = 0.3
    robot.set_command(ParsedCommand(TORQUE_MODE, effort=effort), 1.0, state_time_s=0.95)
    for k in range(100):
        robot.compute_torques(1.0 + k * DT)
        world.step()
    assert not robot.status.command_stale and robot.status.robot_mode == robot_modes.MOVE
    assert robot.status.tau_commanded_nm[6] == pytest.approx(0.3)
    assert arm.joint_state()[1][6] > 1.0         # 0.3 Nm for 0.1 s on 0.0067 kg m^2


@pytest.mark.parametrize("step_nm,reflex", [(0.9, False), (1.5, True)])
def test_a_torque_step_faster_than_1000_nmps_is_a_discontinuity_without_rate_limiting(
        sim, step_nm, reflex):
    world, arm, robot = sim
    robot.params.fci_rate_limiting = False
    effort = np.zeros(7)
    robot.set_command(ParsedCommand(TORQUE_MODE, effort=effort.copy()), 0.0)
    robot.compute_torques(0.0)
    effort[3] = step_nm                            # in one 1 ms step: 900 or 1500 Nm/s
    taken = robot.set_command(ParsedCommand(TORQUE_MODE, effort=effort), DT)
    assert taken is not reflex
    assert (ERROR_TORQUE_DISCONTINUITY in robot.status.errors) is reflex
    assert (robot.status.robot_mode == robot_modes.REFLEX) is reflex
    robot.clear_reflex()
    robot.params.fci_rate_limiting = True        # the default: taken, the drive clips it
    robot.set_command(ParsedCommand(TORQUE_MODE, effort=np.zeros(7)), 2 * DT)
    robot.compute_torques(2 * DT)
    effort[3] = 5.0
    assert robot.set_command(ParsedCommand(TORQUE_MODE, effort=effort), 3 * DT)
    robot.compute_torques(3 * DT)
    assert not robot.status.errors
    assert abs(robot.status.dtau_nmps[3]) <= 1000.0 + 1e-6


def test_position_commands_do_not_go_stale(sim):
    world, arm, robot = sim
    robot.set_command(ParsedCommand(POSITION_MODE, position=NEUTRAL_Q_RAD.copy()), 0.0)
    for k in range(50):
        robot.compute_torques(k * DT)
        world.step()
    assert not robot.status.command_stale and robot.status.robot_mode == robot_modes.MOVE


def _stream(wd, answered, t0=0.0, period=DT, late=False):
    """Publish one state per entry; answer it where True (a command with its stamp), else
    (``late``) answer the state before it. Returns the index of the first reflex and the end
    time."""
    reflex = None
    t = t0
    previous = None
    for i, a in enumerate(answered):
        stamp = int(round(t * 1e9)) + 1
        if wd.state_published(stamp, t) and reflex is None:
            reflex = i
        if a:
            assert wd.command_received(stamp, t + 0.5 * period, None, 0.2).accept
        elif late and previous is not None:
            v = wd.command_received(previous, t + 0.5 * period, None, 0.2)
            assert not v.accept and v.kind == "late_answer"
        previous = stamp
        t += period
    return reflex, t


def test_watchdog_stops_a_stream_at_the_20th_missed_cycle_in_a_row():
    wd = fci()
    reflex, _ = _stream(wd, [True] * 50 + [False] * 19 + [True] * 50)   # 19: reused
    assert reflex is None
    reflex, _ = _stream(wd, [True] * 50 + [False] * 30, t0=1.0)
    assert reflex == 50 + 20                       # the state after the 20th miss
    assert wd.communication_reflexes == 1 and not wd.streaming


def test_watchdog_late_answers_are_missed_cycles():
    wd = fci(missed_cycles_max=5)
    reflex, _ = _stream(wd, [True] * 10 + [False] * 4 + [True] * 10, late=True)
    assert reflex is None and wd.late_answers == 4
    reflex, _ = _stream(wd, [True] * 10 + [False] * 8, t0=1.0, late=True)
    assert reflex == 15


@pytest.mark.parametrize("every", [1, 4, 10])
def test_watchdog_success_rate_is_the_share_of_the_last_100_cycles(every):
    wd = fci()
    _stream(wd, [i % every == 0 for i in range(SUCCESS_WINDOW_CYCLES + 7)])
    assert wd.success_rate == pytest.approx(1.0 / every, abs=0.011)
    assert wd.communication_reflexes == 0         # at most 9 misses in a row


def test_watchdog_a_stopped_controller_is_a_communication_reflex():
    wd = fci()
    _, t = _stream(wd, [True] * 600)
    reflex, _ = _stream(wd, [False] * 400, t0=t)
    assert reflex == 20


def test_watchdog_old_stamps_are_refused_and_state_time_is_the_answered_state():
    wd = fci()
    wd.state_published(111, 1.000)
    v = wd.command_received(111, 1.0005, None, 0.2)
    assert v.accept and v.state_time_s == pytest.approx(1.000)
    wd.state_published(222, 1.001)
    v = wd.command_received(0, 1.0015, None, 0.2)     # stamp 0: the newest state
    assert v.accept and v.state_time_s == pytest.approx(1.001)
    v = wd.command_received(111, 1.5, None, 0.2)      # a known state 0.5 s ago
    assert not v.accept and v.kind == "stale_stamp"
    v = wd.command_received(999, 1.5, 0.3, 0.2)       # unknown stamp, 0.3 s old on its clock
    assert not v.accept and v.kind == "stale_stamp"
    assert wd.refused_stale_stamps == 2
    with pytest.raises(ValueError):
        WatchdogParams(missed_cycles_max=0)
