"""The Franka Hand as the simulator drives it: homing, move, grasp and stop on the fingers'
width, with a speed, a force limit and the grasp tolerances of franka_gripper's actions.

No ROS, no PyBullet. :class:`Gripper` holds the command being executed; the simulator calls
:meth:`Gripper.update` every physics step with the measured width (both fingers together,
``panda_finger_joint1 + panda_finger_joint2``) and sends the returned :class:`FingerDrive` to
the plant, which moves both fingers (mirrored) towards half the reference width each, pushing
with at most ``force_n`` each. A command's end is a :class:`GripperOutcome`, which the action
servers (:mod:`panda_sim.ros.gripper_actions`) turn into franka_gripper's results.

What the commands do (franka_gripper 0.7.1's actions, libfranka's ``franka::Gripper``):

* **move** (width, speed): the reference width moves to the target at the speed; the fingers
  push with :attr:`GripperParams.move_force_n`. Succeeds once the fingers have settled within
  :attr:`GripperParams.width_tolerance_m` of the target; fails (the fingers stay where they
  are) once they have settled more than :attr:`GripperParams.blocked_lag_m` short of the
  reference: something blocks them.
* **grasp** (width, speed, force, epsilon inner/outer): the fingers close (or open, when the
  width asked for is wider than the current one) at the speed until they are blocked or reach
  the end of their travel, then squeeze with ``force`` (N per finger) and keep squeezing. It
  succeeds when the settled width d satisfies ``width - inner < d < width + outer`` (libfranka's
  rule), else fails (still squeezing: a stop lets go).
* **homing**: a move to the full opening (:attr:`GripperParams.max_width_m`) at the largest
  speed. The real hand's calibration sweep is not simulated.
* **stop**: ends the running command (which fails, "stopped"); the fingers hold where they are.

A width beyond the hand's travel is clamped to it, as are a speed above
:attr:`GripperParams.max_speed_mps` and a force above :attr:`GripperParams.max_force_n`, and the
outcome is judged against the clamped values; a non-finite or negative value (a speed of 0 too)
is refused with a message and changes nothing. A new command replaces a running one, which
fails ("replaced"). A command that has not finished after its travel time plus
:attr:`GripperParams.timeout_margin_s` fails.
"""
import math
from dataclasses import dataclass

from panda_sim.model.interface_names import (GRIPPER_GRASP, GRIPPER_HOMING, GRIPPER_MOVE,
                                             GRIPPER_STOP)
from panda_sim.model.validation import non_negative

#: command kinds, named as franka_gripper's actions
HOMING, MOVE, GRASP, STOP = GRIPPER_HOMING, GRIPPER_MOVE, GRIPPER_GRASP, GRIPPER_STOP


@dataclass(frozen=True)
class GripperParams:
    """The simulated hand. Widths in m (both fingers together), speeds in m/s of the width,
    forces in N per finger.

    Attributes
    ----------
    max_width_m : float
        Full opening (the Franka Hand's 0.08 m; each finger travels half of it).
    max_speed_mps : float
        Largest width rate (the hand's 0.05 m/s per finger); faster requests are clamped.
    max_force_n : float
        Largest grasp force (the hand's 70 N continuous; its 140 N peak is not simulated).
    move_force_n : float
        What the fingers push with in a move or homing, and when they hold after a move or a
        stop.
    width_tolerance_m : float
        A move has arrived when the settled width is this close to its target.
    blocked_lag_m : float
        Fingers that settle this far behind the reference width are blocked.
    settle_speed_mps : float
        Fingers slower than this (width rate) count as still ...
    settle_time_s : float
        ... once they have been for this long.
    timeout_margin_s : float
        A command fails when it has not finished this long after its travel time.
    """

    max_width_m: float = 0.08
    max_speed_mps: float = 0.1
    max_force_n: float = 70.0
    move_force_n: float = 20.0
    width_tolerance_m: float = 0.002
    blocked_lag_m: float = 0.003
    settle_speed_mps: float = 0.002
    settle_time_s: float = 0.03
    timeout_margin_s: float = 2.0


@dataclass(frozen=True)
class FingerDrive:
    """What the plant does with the fingers until the next drive: reference width (m) and
    its rate (m/s, both fingers together), and the largest force each finger may push with
    (N)."""

    width_m: float
    width_rate_mps: float
    force_n: float


@dataclass(frozen=True)
class GripperOutcome:
    """How a command ended.

    ``completed``: it ran to its end (franka_gripper then reports the goal as succeeded, with
    ``success`` telling whether it did what was asked: a grasp that closed on nothing is a
    completed command that failed); False: it was refused, blocked, stopped, replaced or timed
    out (franka_gripper: aborted, with the error). ``width_m``: the width when it ended.
    """

    success: bool
    error: str
    completed: bool
    width_m: float


class GripperTask:
    """One command being executed; :attr:`outcome` is None until it ends.

    :attr:`width_m` is the latest measured width (for feedback).
    """

    def __init__(self, kind, target_width_m, speed_mps, force_n, start_width_m, now_s,
                 params, epsilon_inner_m=0.0, epsilon_outer_m=0.0):
        self.kind = kind
        self.target_width_m = target_width_m
        self.speed_mps = speed_mps
        self.force_n = force_n
        self.epsilon_inner_m = epsilon_inner_m
        self.epsilon_outer_m = epsilon_outer_m
        self.start_width_m = start_width_m
        self.start_s = now_s
        self.width_m = start_width_m
        self.outcome = None
        p = params
        if kind == GRASP:
            # towards the width asked for and on, to the end of the travel, until blocked
            self.end_width_m = p.max_width_m if target_width_m > start_width_m else 0.0
        else:
            self.end_width_m = target_width_m
        self.direction = math.copysign(1.0, self.end_width_m - start_width_m)
        self.travel_s = abs(self.end_width_m - start_width_m) / speed_mps
        self.deadline_s = now_s + self.travel_s + p.timeout_margin_s
        self.still_since_s = None

    @property
    def done(self):
        return self.outcome is not None

    def reference_m(self, now_s):
        """The reference width at ``now_s``: from the start width towards the end at the
        speed."""
        t = min(max(now_s - self.start_s, 0.0), self.travel_s)
        return self.start_width_m + self.direction * self.speed_mps * t

    def end(self, success, error, completed):
        if self.outcome is None:
            self.outcome = GripperOutcome(bool(success), error, bool(completed), self.width_m)
        return self.outcome


def _number(value, what):
    """``value`` as a float; a message if it is not a finite number >= 0."""
    try:
        return non_negative(what, value), None
    except ValueError as error:
        return None, str(error)


class Gripper:
    """The hand's command execution; see the module docstring.

    :param params: :class:`GripperParams`.
    :param width_m: the fingers' width at the start; they hold it.
    """

    def __init__(self, params=None, width_m=0.08):
        self.params = params or GripperParams()
        self.task = None
        width = min(max(float(width_m), 0.0), self.params.max_width_m)
        self._drive = FingerDrive(width, 0.0, self.params.move_force_n)
        self._drive_changed = True
        self._width_m = width
        #: whether :meth:`update` has anything to do (a running command or a new drive): the
        #: simulator skips the call while the hand is idle
        self.needs_update = True

    # -- commands --------------------------------------------------------------------------
    # Each command takes the simulated time and the fingers' measured width (m) at its start.
    def move(self, width_m, speed_mps, now_s, measured_width_m):
        """Start a move; returns its :class:`GripperTask`, or a refused
        :class:`GripperOutcome` (nothing changes)."""
        self._width_m = measured_width_m
        width, speed, err = self._width_speed(width_m, speed_mps)
        if err:
            return self._refused(MOVE, err)
        return self._start(GripperTask(MOVE, width, speed, self.params.move_force_n,
                                       self._width_m, now_s, self.params))

    def grasp(self, width_m, speed_mps, force_n, epsilon_inner_m, epsilon_outer_m, now_s,
              measured_width_m):
        """Start a grasp; returns its :class:`GripperTask`, or a refused
        :class:`GripperOutcome` (nothing changes)."""
        self._width_m = measured_width_m
        width, speed, err = self._width_speed(width_m, speed_mps)
        force, err_f = _number(force_n, "force (N)")
        inner, err_i = _number(epsilon_inner_m, "epsilon.inner (m)")
        outer, err_o = _number(epsilon_outer_m, "epsilon.outer (m)")
        err = err or err_f or err_i or err_o
        if err:
            return self._refused(GRASP, err)
        force = min(force, self.params.max_force_n)
        return self._start(GripperTask(GRASP, width, speed, force, self._width_m, now_s,
                                       self.params, inner, outer))

    def homing(self, now_s, measured_width_m):
        """Start a homing (a move to the full opening at the largest speed)."""
        self._width_m = measured_width_m
        p = self.params
        return self._start(GripperTask(HOMING, p.max_width_m, p.max_speed_mps, p.move_force_n,
                                       self._width_m, now_s, p))

    def stop(self, measured_width_m):
        """End the running command (it fails: stopped) and hold the fingers where they are;
        returns the stop's own (successful) :class:`GripperOutcome`."""
        self._width_m = measured_width_m
        if self.task is not None and not self.task.done:
            self.task.end(False, "stopped by a stop command", completed=False)
        self.task = None
        self._hold_here()
        return GripperOutcome(True, "", True, self._width_m)

    def _width_speed(self, width_m, speed_mps):
        width, err = _number(width_m, "width (m)")
        speed, err_s = _number(speed_mps, "speed (m/s)")
        err = err or err_s
        if not err and speed == 0.0:
            err = "speed (m/s) must be > 0, got 0.0"
        if err:
            return None, None, err
        return min(width, self.params.max_width_m), min(speed, self.params.max_speed_mps), None

    def _refused(self, kind, message):
        return GripperOutcome(False, f"{kind} refused: {message}; the fingers keep doing what "
                              "they did", False, self._width_m)

    def _start(self, task):
        if self.task is not None and not self.task.done:
            self.task.end(False, f"replaced by a new {task.kind} command", completed=False)
        self.task = task
        self.needs_update = True
        return task

    def _hold_here(self):
        self._set_drive(FingerDrive(self._width_m, 0.0, self.params.move_force_n))

    def _set_drive(self, drive):
        if drive != self._drive:
            self._drive = drive
            self._drive_changed = True
            self.needs_update = True

    # -- per physics step ------------------------------------------------------------------
    @property
    def busy(self):
        """Whether a command is running (the plant's drive changes every step)."""
        return self.task is not None and not self.task.done

    def update(self, now_s, width_m, width_rate_mps):
        """Advance the running command with the measured width (m) and width rate (m/s);
        returns the :class:`FingerDrive` to send to the plant, or None when it is unchanged."""
        self._width_m = width_m
        task = self.task
        if task is not None and not task.done:
            self._advance(task, now_s, width_m, width_rate_mps)
        self.needs_update = self.busy
        if not self._drive_changed:
            return None
        self._drive_changed = False
        return self._drive

    def _advance(self, task, now_s, width, rate):
        p = self.params
        task.width_m = width
        reference = task.reference_m(now_s)
        moving = now_s - task.start_s < task.travel_s
        self._set_drive(FingerDrive(reference, task.direction * task.speed_mps if moving else 0.0,
                                    task.force_n))
        if abs(rate) > p.settle_speed_mps or now_s <= task.start_s:
            task.still_since_s = None
            if now_s > task.deadline_s:
                self._fail(task, f"{task.kind}: not finished after {now_s - task.start_s:.2f} s "
                           f"(width {width:.4f} m)")
            return
        if task.still_since_s is None:
            task.still_since_s = now_s
        settled = now_s - task.still_since_s >= p.settle_time_s
        lag = (reference - width) * task.direction   # > 0: the fingers trail the reference
        blocked = lag > p.blocked_lag_m
        if task.kind == GRASP:
            if settled and (blocked or not moving):
                inner, outer = task.epsilon_inner_m, task.epsilon_outer_m
                lo, hi = task.target_width_m - inner, task.target_width_m + outer
                ok = lo < width < hi
                task.end(ok, "" if ok else
                         f"grasp: the fingers stopped at {width:.4f} m, not within "
                         f"({lo:.4f}, {hi:.4f}) m (width {task.target_width_m:.4f} m, epsilon "
                         f"inner {inner:.4f}, outer {outer:.4f})", completed=True)
                # keep squeezing: the drive stays at the end of the travel with the force
                self._set_drive(FingerDrive(task.end_width_m, 0.0, task.force_n))
            elif now_s > task.deadline_s:
                self._fail(task, f"grasp: not finished after {now_s - task.start_s:.2f} s")
            return
        if settled and not moving and abs(width - task.target_width_m) <= p.width_tolerance_m:
            task.end(True, "", completed=True)
        elif settled and blocked:
            self._fail(task, f"{task.kind}: the fingers are blocked at {width:.4f} m "
                       f"(target {task.target_width_m:.4f} m)")
        elif now_s > task.deadline_s:
            self._fail(task, f"{task.kind}: not at {task.target_width_m:.4f} m after "
                       f"{now_s - task.start_s:.2f} s (width {width:.4f} m)")

    def _fail(self, task, message):
        task.end(False, message, completed=False)
        self._hold_here()


#: franka_gripper 0.7.1's gripper_action: its default speed (m/s), grasp epsilons (m) and the
#: width change below which a command is already done (m)
GRIPPER_ACTION_SPEED_MPS = 0.1
GRIPPER_ACTION_EPSILON_M = 0.005
GRIPPER_ACTION_SAME_WIDTH_M = 1e-4


def gripper_command_plan(position_m, width_m, max_width_m):
    """What franka_gripper's ``gripper_action`` (control_msgs/GripperCommand) does with a goal:
    the target width is twice ``position_m`` (MoveIt sends one finger's); returns
    ``(kind, target_width_m)`` with kind ``"refused"`` (out of [0, max width]: aborted),
    ``"done"`` (already there), ``MOVE`` (opening) or ``GRASP`` (closing)."""
    target = 2.0 * float(position_m)
    if not math.isfinite(target) or target > max_width_m or target < 0.0:
        return "refused", target
    if abs(target - width_m) < GRIPPER_ACTION_SAME_WIDTH_M:
        return "done", target
    return (MOVE if target >= width_m else GRASP), target
