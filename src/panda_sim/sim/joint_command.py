"""Validation of franka_core_msgs JointCommand contents, independent of the message class.

A command names its joints in any order; arrays that a mode needs must have one value per
name; every value must be finite. :func:`parse_joint_command` returns a
:class:`ParsedCommand` or a :class:`CommandRejection` whose ``kind`` is stable (for throttled
logging per kind) and whose ``message`` says what was wrong.

What each mode reads (:data:`REQUIRED_FIELDS`, :data:`OPTIONAL_FIELDS`; other arrays are
ignored, whatever they hold):

* POSITION_MODE: ``position`` (rad), the joint target;
* VELOCITY_MODE: ``velocity`` (rad/s); values beyond the Panda's velocity limits are clipped to
  them by the robot;
* TORQUE_MODE: ``effort`` (Nm), added to the robot's own gravity compensation;
* IMPEDANCE_MODE: ``position`` and ``velocity``, the spring-damper's reference, and
  optionally ``effort`` (Nm), a feed-forward torque added to the spring-damper's output. An
  empty ``effort`` means none; a non-empty one must be complete and finite like any array.

Commanded positions (POSITION and IMPEDANCE) outside the joint limits are rejected (kind
``position_limits``), not clipped: the real Panda refuses a motion-generator command beyond
its limits with an error (``joint_motion_generator_position_limits_violation``) instead of
moving somewhere else than asked. Here the command is dropped and the arm keeps doing what it
did; the rejection's message names the joints.
"""
import numbers
from dataclasses import dataclass

import numpy as np

from panda_sim.model.panda_model import ARM_JOINT_NAMES, PANDA_LIMITS

POSITION_MODE, VELOCITY_MODE, TORQUE_MODE, IMPEDANCE_MODE = 1, 2, 3, 4
MODE_NAMES = {POSITION_MODE: "POSITION_MODE", VELOCITY_MODE: "VELOCITY_MODE",
              TORQUE_MODE: "TORQUE_MODE", IMPEDANCE_MODE: "IMPEDANCE_MODE"}
ALL_MODES = (POSITION_MODE, VELOCITY_MODE, TORQUE_MODE, IMPEDANCE_MODE)
#: Which arrays each mode needs.
REQUIRED_FIELDS = {POSITION_MODE: ("position",), VELOCITY_MODE: ("velocity",),
                   TORQUE_MODE: ("effort",), IMPEDANCE_MODE: ("position", "velocity")}
#: Which arrays a mode reads when they are given (not empty).
OPTIONAL_FIELDS = {POSITION_MODE: (), VELOCITY_MODE: (), TORQUE_MODE: (),
                   IMPEDANCE_MODE: ("effort",)}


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


def _is_given(values):
    """An optional array counts when it is not empty (None counts as empty)."""
    try:
        return len(values) > 0
    except TypeError:
        return values is not None


def parse_joint_command(mode, names, position=(), velocity=(), effort=(),
                        supported_modes=ALL_MODES, joint_names=ARM_JOINT_NAMES,
                        limits=PANDA_LIMITS):
    """Check a JointCommand's fields and reorder them to ``joint_names``.

    Parameters
    ----------
    mode : int
        JointCommand mode constant.
    names : sequence of str
        Joint names, in the order of the arrays.
    position, velocity, effort : sequence of float
        The message's arrays (rad, rad/s, Nm); only those the mode reads are checked.
    supported_modes : tuple of int
        Modes to accept; others are rejected as ``unsupported_mode``.
    joint_names : tuple of str
        The arm's joints, in the order of the returned arrays.
    limits : JointLimits or None
        Commanded positions outside ``[q_min_rad, q_max_rad]`` are rejected as
        ``position_limits``; None skips the check.

    Returns
    -------
    ParsedCommand or CommandRejection
    """
    if not isinstance(mode, numbers.Integral) or mode not in MODE_NAMES:
        return CommandRejection("unknown_mode", f"unknown mode {mode!r}; expected one of "
                                f"{sorted(MODE_NAMES)} ({', '.join(MODE_NAMES.values())})")
    if mode not in supported_modes:
        return CommandRejection(
            "unsupported_mode", f"{MODE_NAMES[mode]} is not supported by this simulator; "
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
    fields = REQUIRED_FIELDS[mode] + tuple(f for f in OPTIONAL_FIELDS[mode]
                                           if _is_given(arrays[f]))
    for field in fields:
        try:  # a ROS message holds floats; a Python caller may pass anything
            values = np.asarray(arrays[field], dtype=float).ravel()
        except (TypeError, ValueError, OverflowError) as exc:
            return CommandRejection("not_a_number", f"'{field}' is not an array of numbers: "
                                    f"{exc}")
        if values.shape[0] != len(names):
            return CommandRejection("wrong_length", f"{MODE_NAMES[mode]} needs {len(names)} "
                                    f"'{field}' values, got {values.shape[0]}")
        if not np.all(np.isfinite(values)):
            return CommandRejection("not_finite", f"'{field}' holds NaN or inf: "
                                    f"{values.tolist()}")
        out[field] = values[order]
    if limits is not None and "position" in out:
        q = out["position"]
        bad = np.nonzero((q < limits.q_min_rad) | (q > limits.q_max_rad))[0]
        if bad.size:
            return CommandRejection(
                "position_limits", f"{MODE_NAMES[mode]} position outside the joint limits at "
                + ", ".join(f"{joint_names[i]}={q[i]:.4f} not in [{limits.q_min_rad[i]}, "
                            f"{limits.q_max_rad[i]}]" for i in bad))
    return ParsedCommand(mode=mode, **out)
