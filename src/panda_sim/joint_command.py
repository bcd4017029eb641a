"""Validation of franka_core_msgs JointCommand contents, independent of the message class.

A command names its joints in any order; arrays that a mode needs must have one value per
name; every value must be finite. :func:`parse_joint_command` returns a
:class:`ParsedCommand` or a :class:`CommandRejection` whose ``kind`` is stable (for throttled
logging per kind) and whose ``message`` says what was wrong.
"""
from dataclasses import dataclass

import numpy as np

from panda_sim.panda_model import ARM_JOINT_NAMES

POSITION_MODE, VELOCITY_MODE, TORQUE_MODE, IMPEDANCE_MODE = 1, 2, 3, 4
MODE_NAMES = {POSITION_MODE: "POSITION_MODE", VELOCITY_MODE: "VELOCITY_MODE",
              TORQUE_MODE: "TORQUE_MODE", IMPEDANCE_MODE: "IMPEDANCE_MODE"}
#: Which arrays each mode reads.
REQUIRED_FIELDS = {POSITION_MODE: ("position",), VELOCITY_MODE: ("velocity",),
                   TORQUE_MODE: ("effort",), IMPEDANCE_MODE: ("position", "velocity")}


@dataclass(frozen=True)
class ParsedCommand:
    """A valid command, its arrays reordered to panda_joint1..7 (None where not given)."""

    mode: int
    position: np.ndarray = None
    velocity: np.ndarray = None
    effort: np.ndarray = None


@dataclass(frozen=True)
class CommandRejection:
    kind: str
    message: str


def parse_joint_command(mode, names, position=(), velocity=(), effort=(),
                        supported_modes=(TORQUE_MODE,), joint_names=ARM_JOINT_NAMES):
    """Check a JointCommand's fields and reorder them to ``joint_names``."""
    if mode not in MODE_NAMES:
        return CommandRejection("unknown_mode", f"unknown mode {mode!r}; expected one of "
                                f"{sorted(MODE_NAMES)} ({', '.join(MODE_NAMES.values())})")
    if mode not in supported_modes:
        return CommandRejection(
            "unsupported_mode", f"{MODE_NAMES[mode]} is not supported by this simulator yet; "
            f"supported: {', '.join(MODE_NAMES[m] for m in supported_modes)}")
    names = list(names)
    unknown = [n for n in names if n not in joint_names]
    if unknown:
        return CommandRejection("unknown_joint", f"unknown joint names {unknown}; expected "
                                f"{list(joint_names)}")
    if len(set(names)) != len(names):
        return CommandRejection("duplicate_joint", f"joint names repeat: {names}")
    if len(names) != len(joint_names):
        missing = [n for n in joint_names if n not in names]
        return CommandRejection("missing_joint", f"command names {len(names)} joints; "
                                f"missing {missing}")
    order = [names.index(n) for n in joint_names]
    arrays = {"position": position, "velocity": velocity, "effort": effort}
    out = {}
    for field in REQUIRED_FIELDS[mode]:
        values = np.asarray(arrays[field], dtype=float).ravel()
        if values.shape[0] != len(names):
            return CommandRejection("wrong_length", f"{MODE_NAMES[mode]} needs {len(names)} "
                                    f"'{field}' values, got {values.shape[0]}")
        if not np.all(np.isfinite(values)):
            return CommandRejection("not_finite", f"'{field}' holds NaN or inf: "
                                    f"{values.tolist()}")
        out[field] = values[order]
    return ParsedCommand(mode=mode, **out)
