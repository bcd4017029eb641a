import numpy as np
import pytest

from panda_sim.joint_command import (POSITION_MODE, TORQUE_MODE, CommandRejection,
                                     ParsedCommand, parse_joint_command)
from panda_sim.panda_model import ARM_JOINT_NAMES

NAMES = list(ARM_JOINT_NAMES)


def test_names_in_any_order_are_reordered():
    names = NAMES[::-1]
    effort = [7.0, 6.0, 5.0, 4.0, 3.0, 2.0, 1.0]  # effort[i] belongs to names[i]
    out = parse_joint_command(TORQUE_MODE, names, effort=effort)
    assert isinstance(out, ParsedCommand)
    np.testing.assert_array_equal(out.effort, [1, 2, 3, 4, 5, 6, 7])


@pytest.mark.parametrize("mode,names,effort,kind", [
    (99, NAMES, [0.0] * 7, "unknown_mode"),
    (POSITION_MODE, NAMES, [0.0] * 7, "unsupported_mode"),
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
