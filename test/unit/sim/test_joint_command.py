import numpy as np
import pytest

from panda_sim.sim.joint_command import (IMPEDANCE_MODE, POSITION_MODE, TORQUE_MODE, VELOCITY_MODE,
                                         CommandRejection, ParsedCommand, parse_joint_command)
from panda_sim.model.panda_model import ARM_JOINT_NAMES, NEUTRAL_Q_RAD, PANDA_LIMITS

NAMES = list(ARM_JOINT_NAMES)


def test_names_in_any_order_are_reordered():
    names = NAMES[::-1]
    effort = [7.0, 6.0, 5.0, 4.0, 3.0, 2.0, 1.0]  # effort[i] belongs to names[i]
    out = parse_joint_command(TORQUE_MODE, names, effort=effort)
    assert isinstance(out, ParsedCommand)
    np.testing.assert_array_equal(out.effort, [1, 2, 3, 4, 5, 6, 7])


@pytest.mark.parametrize("mode,names,effort,kind", [
    (99, NAMES, [0.0] * 7, "unknown_mode"),
    (TORQUE_MODE, NAMES[:6] + ["panda_joint9"], [0.0] * 7, "unknown_joint"),
    (TORQUE_MODE, NAMES[:6] + [NAMES[0]], [0.0] * 7, "duplicate_joint"),
    (TORQUE_MODE, NAMES[:6], [0.0] * 6, "missing_joint"),
    (TORQUE_MODE, NAMES, [0.0] * 6, "wrong_length"),
    (TORQUE_MODE, NAMES, [], "wrong_length"),
    (TORQUE_MODE, NAMES, [0.0] * 6 + [float("nan")], "not_finite"),
    (TORQUE_MODE, NAMES, [float("inf")] + [0.0] * 6, "not_finite"),
])
def test_bad_commands_are_rejected_with_their_kind(mode, names, effort, kind):
    out = parse_joint_command(mode, names, effort=effort)
    assert isinstance(out, CommandRejection)
    assert out.kind == kind
    assert out.message


def test_a_mode_left_out_of_supported_modes_is_rejected():
    out = parse_joint_command(POSITION_MODE, NAMES, position=NEUTRAL_Q_RAD,
                              supported_modes=(TORQUE_MODE,))
    assert isinstance(out, CommandRejection) and out.kind == "unsupported_mode"


Q = NEUTRAL_Q_RAD.tolist()
V = [0.1] * 7
E = [1.0] * 7


@pytest.mark.parametrize("mode,fields,expect", [
    (POSITION_MODE, dict(position=Q), dict(position=Q)),
    (POSITION_MODE, dict(position=Q, velocity=[float("nan")], effort=[1.0]), dict(position=Q)),
    (VELOCITY_MODE, dict(velocity=V), dict(velocity=V)),
    (IMPEDANCE_MODE, dict(position=Q, velocity=V), dict(position=Q, velocity=V)),
    (IMPEDANCE_MODE, dict(position=Q, velocity=V, effort=E),
     dict(position=Q, velocity=V, effort=E)),
    (TORQUE_MODE, dict(effort=E, position=[99.0] * 7), dict(effort=E)),
])
def test_every_mode_is_accepted_with_the_arrays_it_reads(mode, fields, expect):
    out = parse_joint_command(mode, NAMES, **fields)
    assert isinstance(out, ParsedCommand) and out.mode == mode
    for name in ("position", "velocity", "effort"):
        if name in expect:
            np.testing.assert_array_equal(getattr(out, name), expect[name])
        else:
            assert getattr(out, name) is None  # arrays a mode does not read are ignored


@pytest.mark.parametrize("mode,fields,kind", [
    (POSITION_MODE, dict(velocity=V), "wrong_length"),
    (VELOCITY_MODE, dict(position=Q), "wrong_length"),
    (IMPEDANCE_MODE, dict(position=Q), "wrong_length"),
    (IMPEDANCE_MODE, dict(position=Q, velocity=V, effort=[1.0] * 3), "wrong_length"),
    (IMPEDANCE_MODE, dict(position=Q, velocity=V, effort=[float("nan")] * 7), "not_finite"),
    (VELOCITY_MODE, dict(velocity=[float("inf")] * 7), "not_finite"),
])
def test_missing_or_bad_arrays_of_the_other_modes_are_rejected(mode, fields, kind):
    out = parse_joint_command(mode, NAMES, **fields)
    assert isinstance(out, CommandRejection) and out.kind == kind, out


@pytest.mark.parametrize("mode", [POSITION_MODE, IMPEDANCE_MODE])
def test_positions_beyond_the_joint_limits_are_rejected_not_clipped(mode):
    q = NEUTRAL_Q_RAD.copy()
    q[3] = PANDA_LIMITS.q_max_rad[3] + 0.01      # joint 4 above -0.0698
    q[5] = PANDA_LIMITS.q_min_rad[5] - 0.01      # joint 6 below -0.0175
    out = parse_joint_command(mode, NAMES, position=q, velocity=[0.0] * 7)
    assert isinstance(out, CommandRejection) and out.kind == "position_limits"
    assert "panda_joint4" in out.message and "panda_joint6" in out.message
    assert "panda_joint1" not in out.message
    # exactly on a limit is fine, and the check can be switched off
    q = NEUTRAL_Q_RAD.copy()
    q[3] = PANDA_LIMITS.q_max_rad[3]
    assert isinstance(parse_joint_command(mode, NAMES, position=q, velocity=[0.0] * 7),
                      ParsedCommand)
    q[3] += 1.0
    assert isinstance(parse_joint_command(mode, NAMES, position=q, velocity=[0.0] * 7,
                                          limits=None), ParsedCommand)
    # velocities beyond the velocity limits are the robot's to clip, not rejected
    assert isinstance(parse_joint_command(VELOCITY_MODE, NAMES, velocity=[10.0] * 7),
                      ParsedCommand)
