"""The command decision of a simulated arm (SimulatedArm.take_command, state_published): the
watchdog's verdict and the controller box's command in one call into sim/ (no ROS)."""
import numpy as np
import pytest

from panda_sim.model import robot_modes
from panda_sim.model.panda_model import NEUTRAL_Q_RAD
from panda_sim.sim.command_watchdog import ERROR_COMMUNICATION, WatchdogParams
from panda_sim.sim.contact_monitor import ContactThresholds
from panda_sim.sim.external_force_estimator import EstimatorParams
from panda_sim.sim.joint_command import TORQUE_MODE, ParsedCommand
from panda_sim.sim.simulated_robot import RobotParams
from panda_sim.sim.world import SimWorld

DT_S = 1e-3
ZERO_TORQUE = ParsedCommand(TORQUE_MODE, effort=np.zeros(7))


@pytest.fixture
def fci_arm():
    """One arm under the FCI rules, with a 10-state success-rate window."""
    world = SimWorld(DT_S)
    arm = world.add_arm(RobotParams(fci_timing=True), EstimatorParams(),
                        ContactThresholds().validated(),
                        watchdog_params=WatchdogParams(fci_timing=True))
    arm.reset(NEUTRAL_Q_RAD)
    yield world, arm
    world.close()


def stamp_ns(i):
    return (1000 + i) * 1_000_000


def run(world, arm, states, answer_every, answered=None):
    """Publish ``states`` states, answering every ``answer_every``-th (of the first
    ``answered``, all if None) with a command that echoes its stamp; returns the verdicts and
    the communication reflexes the published states set off."""
    verdicts, reflexes = [], []
    for i in range(states):
        now = world.sim_time_s
        reflex = arm.state_published(stamp_ns(i), now)
        if reflex:
            reflexes.append(reflex)
        if i % answer_every == 0 and (answered is None or i < answered):
            verdict, command_reflex = arm.take_command(ZERO_TORQUE, now, stamp_ns(i))
            assert command_reflex == ""
            verdicts.append(verdict)
        world.step()
    return verdicts, reflexes


def test_a_full_rate_stream_is_taken_answering_its_states(fci_arm):
    world, arm = fci_arm
    verdicts, reflexes = run(world, arm, 30, 1)
    assert all(v.accept for v in verdicts) and not reflexes
    assert verdicts[-1].state_time_s == pytest.approx(29 * DT_S)
    assert arm.robot.command_info(world.sim_time_s)[0] == TORQUE_MODE
    assert arm.robot.status.robot_mode == robot_modes.MOVE


def test_a_third_rate_stream_moves_on_the_reused_torque(fci_arm):
    world, arm = fci_arm
    verdicts, reflexes = run(world, arm, 40, 3)
    assert all(v.accept for v in verdicts) and not reflexes
    assert arm.robot.status.robot_mode == robot_modes.MOVE


def test_a_stream_that_misses_its_cycles_in_a_row_is_a_communication_reflex(fci_arm):
    world, arm = fci_arm
    _, reflexes = run(world, arm, 5 + arm.watchdog.params.missed_cycles_max + 5, 1, answered=5)
    assert len(reflexes) == 1
    assert arm.robot.status.robot_mode == robot_modes.REFLEX
    assert ERROR_COMMUNICATION in arm.robot.status.errors
    assert arm.watchdog.communication_reflexes == 1


def test_an_old_stamp_is_refused_and_changes_nothing(fci_arm):
    world, arm = fci_arm
    arm.state_published(stamp_ns(0), 0.0)
    for _ in range(300):
        world.step()
    verdict, reflex = arm.take_command(ZERO_TORQUE, world.sim_time_s, stamp_ns(0))
    assert not verdict.accept and not reflex and verdict.kind == "stale_stamp"
    assert arm.robot.command_info(world.sim_time_s)[0] is None
    assert arm.watchdog.refused_stale_stamps == 1


def test_a_stopped_arm_asks_no_watchdog(fci_arm):
    world, arm = fci_arm
    arm.robot.set_user_stop(True)
    verdict, reflex = arm.take_command(ZERO_TORQUE, world.sim_time_s, stamp_ns(0),
                                       stamp_age_s=10.0)
    assert verdict.accept and not reflex and not arm.watchdog.streaming
    assert arm.robot.command_info(world.sim_time_s)[0] is None   # the user stop ignores it


def test_a_timed_out_command_ends_the_stream(fci_arm):
    world, arm = fci_arm
    run(world, arm, 5, 1)
    assert arm.watchdog.streaming
    for _ in range(int(arm.robot.params.command_timeout_s / DT_S) + 2):
        world.step()
    arm.state_published(stamp_ns(99), world.sim_time_s)
    assert not arm.watchdog.streaming
