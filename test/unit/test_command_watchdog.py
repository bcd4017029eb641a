"""Stale commands under the FCI rules (``fci_timing``): the simulated robot's stale hold, and
the command watchdog (no ROS). The default rules are tested in test_command_timing.py."""
import numpy as np
import pytest

from panda_sim.sim.command_watchdog import CommandWatchdog, WatchdogParams
from panda_sim.sim.joint_command import TORQUE_MODE, POSITION_MODE, ParsedCommand
from panda_sim.model.panda_model import NEUTRAL_Q_RAD
from panda_sim.model import robot_modes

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


def _run_late_controller(world, arm, robot, answer_every_s, steps=600):
    """A PD on joint 7 whose command is computed once per ``answer_every_s`` (a late or
    stalled controller, or the simulator's catch-up) and then left to the robot."""
    q_goal = NEUTRAL_Q_RAD[6] + 0.012   # 0.3 Nm at the start, as in the traced reflex
    every = int(round(answer_every_s / DT))
    peak = 0.0
    for k in range(steps):
        now = k * DT
        if k % every == 0:
            robot.set_command(ParsedCommand(TORQUE_MODE, effort=_pd_joint7(arm, q_goal)), now)
        robot.compute_torques(now)
        world.step()
        robot.check_limits()
        peak = max(peak, abs(arm.joint_state()[1][6]))
    return peak


def test_replaying_an_old_torque_is_the_velocity_reflex_and_the_stale_hold_prevents_it(sim):
    """The known bug: a command that is replayed for 50 ms (a simulator catch-up, a stalled
    controller) drives joint 7 past its 2.61 rad/s limit; with the stale hold it stays slow."""
    world, arm, robot = sim
    robot.params.command_stale_s = 0.0          # the old rule: replay until the timeout
    peak_replayed = _run_late_controller(world, arm, robot, 0.05)
    assert peak_replayed > 2.0, peak_replayed     # diverges (the reflex fires at 2.61)
    robot.reset(NEUTRAL_Q_RAD)
    robot.params.command_stale_s = 0.005         # the default: held after 5 cycles
    peak_held = _run_late_controller(world, arm, robot, 0.05)
    assert peak_held < 0.5 * peak_replayed, (peak_held, peak_replayed)
    assert robot.status.robot_mode != 4
    assert robot.status.stale_holds >= 5


def _run_stalling_controller(world, arm, robot, stall_s=0.05, every_s=0.06, steps=1000):
    """The PD on joint 7 at 1 kHz, whose commands stop for ``stall_s`` of every ``every_s`` (a
    simulator catch-up that publishes no state, a stalled controller)."""
    q_goal = NEUTRAL_Q_RAD[6] + 0.012
    peak = 0.0
    for k in range(steps):
        now = k * DT
        if (now % every_s) >= stall_s - 1e-9:
            robot.set_command(ParsedCommand(TORQUE_MODE, effort=_pd_joint7(arm, q_goal)), now)
        robot.compute_torques(now)
        world.step()
        robot.check_limits()
        peak = max(peak, abs(arm.joint_state()[1][6]))
    return peak


def test_without_fci_timing_a_stall_is_held_after_three_of_the_clients_periods(sim):
    """The same bug with the default rule: a 1 kHz client's torque holds 3 ms, so a 50 ms
    stall is not replayed either."""
    world, arm, robot = sim
    robot.params.command_stale_s = 0.0          # the FCI rule off: replay until the timeout
    peak_replayed = _run_stalling_controller(world, arm, robot)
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


def test_a_command_answering_an_old_state_is_stale_at_once(sim):
    world, arm, robot = sim
    effort = np.zeros(7)
    effort[6] = 0.3
    robot.set_command(ParsedCommand(TORQUE_MODE, effort=effort), 1.0, state_time_s=0.99)
    robot.compute_torques(1.0)
    assert robot.status.command_stale and robot.status.robot_mode == robot_modes.IDLE
    robot.set_command(ParsedCommand(TORQUE_MODE, effort=effort), 1.0, state_time_s=0.999)
    robot.compute_torques(1.0)
    assert not robot.status.command_stale and robot.status.robot_mode == robot_modes.MOVE


def test_position_commands_do_not_go_stale(sim):
    world, arm, robot = sim
    robot.set_command(ParsedCommand(POSITION_MODE, position=NEUTRAL_Q_RAD.copy()), 0.0)
    for k in range(50):
        robot.compute_torques(k * DT)
        world.step()
    assert not robot.status.command_stale and robot.status.robot_mode == robot_modes.MOVE


def _stream(wd, answered, t0=0.0, period=DT):
    """Publish one state per entry; answer it (a command with its stamp) where True."""
    reflex = None
    t = t0
    for i, a in enumerate(answered):
        stamp = int(round(t * 1e9)) + 1
        wd.state_published(stamp, t)
        if a:
            v = wd.command_received(stamp, t + 0.5 * period, None, 0.2)
            if v.reflex and reflex is None:
                reflex = i
        t += period
    return reflex, t


def test_watchdog_accepts_a_full_rate_stream_and_one_short_gap():
    wd = fci(window_states=500)
    answered = [True] * 1000 + [False] * 150 + [True] * 1000   # one 150 ms stall
    reflex, _ = _stream(wd, answered)
    assert reflex is None and wd.communication_reflexes == 0


@pytest.mark.parametrize("every", [3, 10])
def test_watchdog_low_rate_is_a_communication_reflex(every):
    wd = fci(window_states=500)
    reflex, _ = _stream(wd, [i % every == 0 for i in range(2000)])
    assert reflex is not None and 500 <= reflex <= 600, reflex
    assert wd.communication_reflexes >= 1


def test_watchdog_bursts_are_a_communication_reflex():
    wd = fci(window_states=500)
    pattern = ([True] * 20 + [False] * 80) * 20     # 20 ms answered, 80 ms silent
    reflex, _ = _stream(wd, pattern)
    assert reflex is not None


def test_watchdog_a_stopped_controller_is_no_fault_and_restarts_clean():
    wd = fci(window_states=500)
    _, t = _stream(wd, [True] * 600)
    _, t = _stream(wd, [False] * 400, t0=t)       # stops: no command, no verdict
    wd.end_stream()                                 # ... the robot timed out
    reflex, _ = _stream(wd, [True] * 600, t0=t)
    assert reflex is None and wd.communication_reflexes == 0


def test_watchdog_old_stamps_are_refused_and_state_time_is_the_answered_state():
    wd = fci()
    wd.state_published(111, 1.000)
    wd.state_published(222, 1.001)
    v = wd.command_received(111, 1.0015, None, 0.2)
    assert v.accept and v.state_time_s == pytest.approx(1.000)
    v = wd.command_received(0, 1.0015, None, 0.2)     # stamp 0: the newest state
    assert v.accept and v.state_time_s == pytest.approx(1.001)
    v = wd.command_received(111, 1.5, None, 0.2)      # a known state 0.5 s ago
    assert not v.accept and v.kind == "stale_stamp"
    v = wd.command_received(999, 1.5, 0.3, 0.2)       # unknown stamp, 0.3 s old on its clock
    assert not v.accept and v.kind == "stale_stamp"
    assert wd.refused_stale_stamps == 2
    with pytest.raises(ValueError):
        WatchdogParams(success_rate_min=1.5)
