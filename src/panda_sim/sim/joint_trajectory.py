"""A joint trajectory goal (control_msgs/FollowJointTrajectory) as the controller box executes
it: validation, the reference it samples every physics step, and the result.

* Joints in any order; the goal must name the seven arm joints, each once (else
  INVALID_JOINTS). Points need one position per joint, velocities empty or one per joint,
  strictly increasing times, finite values, positions within the limits (else INVALID_GOAL).
* Times count from the start (``header.stamp``; 0: when the goal is received). Until a future
  start the arm holds where it is. Points already in the past when the goal is received are
  dropped (every point in the past: INVALID_GOAL); the reference starts from the measured
  state (position and velocity) at ``max(start, now)``.
* Between knots the reference is the cubic Hermite through the points' positions and
  velocities (zero where the goal gives none): continuous in position and velocity.
* Path tolerance (per joint, on ``|q_d - q|`` up to the last point's time): the goal's where
  it is positive, else :data:`DEFAULT_PATH_TOLERANCE_RAD` (panda_simulator's abort
  threshold); a negative one is no limit. Exceeded: PATH_TOLERANCE_VIOLATED.
* After the last point's time the reference holds that point. Goal tolerance (per joint, on
  ``|q_last - q|``): checked where positive. Within it: SUCCESSFUL; still outside
  ``goal_time_tolerance`` after the last point's time: GOAL_TOLERANCE_VIOLATED.
* After success the reference keeps holding the last point (as a trajectory controller holds
  its last command); after a failure or :meth:`TrajectoryExecution.abort` the caller holds the
  arm where it is.

No ROS here: times are simulated seconds; joints panda_joint1..7 internally.
"""
from dataclasses import dataclass

import numpy as np

from panda_sim.model.cubic import MIN_DURATION_S, PiecewiseCubic
from panda_sim.model.panda_model import ARM_JOINT_NAMES, N_JOINTS, PANDA_LIMITS

#: control_msgs/FollowJointTrajectoryResult error codes
SUCCESSFUL, INVALID_GOAL, INVALID_JOINTS = 0, -1, -2
PATH_TOLERANCE_VIOLATED, GOAL_TOLERANCE_VIOLATED = -4, -5
#: panda_simulator's action server aborts at this path error (rad)
DEFAULT_PATH_TOLERANCE_RAD = 0.2


@dataclass(frozen=True)
class Outcome:
    """How a goal ended: a result code and why."""

    code: int
    message: str

    @property
    def succeeded(self):
        return self.code == SUCCESSFUL


@dataclass(frozen=True)
class TrajectoryGoal:
    """A validated goal, reordered to panda_joint1..7: ``times_s`` (N,) from the start,
    ``positions_rad`` and ``velocities_radps`` (N, 7), tolerances (7,) in rad."""

    times_s: np.ndarray
    positions_rad: np.ndarray
    velocities_radps: np.ndarray
    path_tolerance_rad: np.ndarray
    goal_tolerance_rad: np.ndarray
    goal_time_tolerance_s: float


def _tolerances(joint_tolerances, order, what):
    """{name: position tolerance} -> (7,) array (0 where none), or an error message."""
    out = np.zeros(N_JOINTS)
    for name, position in joint_tolerances:
        if name not in order:
            return None, f"{what} names an unknown joint {name!r}"
        if not np.isfinite(position):
            return None, f"{what} of {name} must be finite, got {position}"
        out[order[name]] = position
    return out, None


def validate_goal(joint_names, times_s, positions, velocities, path_tolerance=(),
                  goal_tolerance=(), goal_time_tolerance_s=0.0, prefix="", limits=PANDA_LIMITS):
    """A :class:`TrajectoryGoal`, or an :class:`Outcome` (INVALID_JOINTS, INVALID_GOAL).

    :param positions, velocities: one sequence per point (velocities' may be empty).
    :param path_tolerance, goal_tolerance: (joint name, position tolerance) pairs.
    :param prefix: the robot's joint-name prefix ("robot1/"); bare names are accepted too.
    """
    names = [n[len(prefix):] if prefix and n.startswith(prefix) else n for n in joint_names]
    if sorted(names) != sorted(ARM_JOINT_NAMES):
        return Outcome(INVALID_JOINTS, f"the goal must name {list(ARM_JOINT_NAMES)} once each "
                       f"(any order), got {list(joint_names)}")
    order = {n: ARM_JOINT_NAMES.index(n) for n in names}
    index = [order[n] for n in names]
    tolerances = {}
    for what, pairs in (("path_tolerance", path_tolerance), ("goal_tolerance", goal_tolerance)):
        pairs = [(n[len(prefix):] if prefix and n.startswith(prefix) else n, p)
                 for n, p in pairs]
        tol, err = _tolerances(pairs, order, what)
        if err:
            return Outcome(INVALID_GOAL, err)
        tolerances[what] = tol
    if not (np.isfinite(goal_time_tolerance_s) and goal_time_tolerance_s >= 0.0):
        return Outcome(INVALID_GOAL, "goal_time_tolerance must be finite and >= 0, got "
                       f"{goal_time_tolerance_s}")
    if len(times_s) == 0:
        return Outcome(INVALID_GOAL, "the trajectory has no points")
    times = np.asarray(times_s, dtype=float)
    q = np.zeros((len(times), N_JOINTS))
    v = np.zeros((len(times), N_JOINTS))
    for k, (pos, vel) in enumerate(zip(positions, velocities)):
        if len(pos) != N_JOINTS or len(vel) not in (0, N_JOINTS):
            return Outcome(INVALID_GOAL, f"point {k}: {len(pos)} positions and {len(vel)} "
                           f"velocities for {N_JOINTS} joints")
        q[k, index] = pos
        if len(vel):
            v[k, index] = vel
    if not (np.all(np.isfinite(times)) and np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
        return Outcome(INVALID_GOAL, "times, positions and velocities must be finite")
    if times[0] < 0.0 or np.any(np.diff(times) < MIN_DURATION_S):
        return Outcome(INVALID_GOAL, f"point times must be >= 0 and strictly increasing, got "
                       f"{times.tolist()}")
    outside = (q < limits.q_min_rad) | (q > limits.q_max_rad)
    if outside.any():
        k, j = np.argwhere(outside)[0]
        return Outcome(INVALID_GOAL, f"point {k}: {ARM_JOINT_NAMES[j]}={q[k, j]:.4f} rad is "
                       f"outside [{limits.q_min_rad[j]}, {limits.q_max_rad[j]}]")
    return TrajectoryGoal(times, q, v, tolerances["path_tolerance"],
                          tolerances["goal_tolerance"], float(goal_time_tolerance_s))


class TrajectoryExecution:
    """One goal being executed: :meth:`reference` each physics step, :attr:`outcome` once it
    ended. Build with :func:`start_execution`."""

    def __init__(self, splines, hold_q, t_start_s, t_end_s, q_last, goal):
        self._splines = splines
        self._hold_q = hold_q          # before a future start
        self.t_start_s, self.t_end_s = t_start_s, t_end_s
        self.q_last = q_last
        path = goal.path_tolerance_rad
        self._path_tol = np.where(path > 0.0, path, np.where(path < 0.0, np.inf,
                                                             DEFAULT_PATH_TOLERANCE_RAD))
        self._goal_tol = np.where(goal.goal_tolerance_rad > 0.0, goal.goal_tolerance_rad, np.inf)
        self._goal_time_tol_s = goal.goal_time_tolerance_s
        self.outcome = None
        #: the last sample: (t, q_d, dq_d, q) for feedback
        self.last_sample = None

    def abort(self, message):
        """End the goal from outside (a reflex, a user stop, a stopped controller, another
        command); no effect once it ended."""
        if self.outcome is None:
            self.outcome = Outcome(PATH_TOLERANCE_VIOLATED, message)

    def reference(self, now_s, q, dq):
        """(q_d, dq_d, ddq_d) at ``now_s`` given the measured state; updates :attr:`outcome`."""
        zeros = np.zeros(N_JOINTS)
        if now_s < self.t_start_s:
            q_d, dq_d, ddq_d = self._hold_q, zeros, zeros
        elif now_s >= self.t_end_s:
            q_d, dq_d, ddq_d = self.q_last, zeros, zeros
        else:
            q_d = np.array([s.position(now_s) for s in self._splines])
            dq_d = np.array([s.velocity(now_s) for s in self._splines])
            ddq_d = np.array([s.acceleration(now_s) for s in self._splines])
        self.last_sample = (now_s, q_d, dq_d, np.asarray(q, float).copy(),
                            np.asarray(dq, float).copy())
        if self.outcome is None:
            error = np.abs(q_d - q)
            if now_s < self.t_end_s:
                bad = np.nonzero(error > self._path_tol)[0]
                if bad.size:
                    j = bad[0]
                    self.outcome = Outcome(PATH_TOLERANCE_VIOLATED, (
                        f"{ARM_JOINT_NAMES[j]} is {error[j]:.4f} rad off the path (tolerance "
                        f"{self._path_tol[j]:.4f} rad) at t={now_s - self.t_start_s:.3f} s"))
            elif np.all(error <= self._goal_tol):
                self.outcome = Outcome(SUCCESSFUL, "reached the last point")
            elif now_s > self.t_end_s + self._goal_time_tol_s:
                j = int(np.argmax(error - self._goal_tol))
                self.outcome = Outcome(GOAL_TOLERANCE_VIOLATED, (
                    f"{ARM_JOINT_NAMES[j]} is {error[j]:.4f} rad from the last point (tolerance "
                    f"{self._goal_tol[j]:.4f} rad) {self._goal_time_tol_s:.3f} s after its time"))
        return q_d, dq_d, ddq_d


def start_execution(goal, start_s, now_s, q, dq):
    """A :class:`TrajectoryExecution` of ``goal`` starting at simulated ``start_s`` (None: now),
    received at ``now_s`` with the arm at ``q, dq``; or an INVALID_GOAL :class:`Outcome` when
    every point is already in the past."""
    q = np.asarray(q, float).copy()
    start_s = now_s if start_s is None else float(start_s)
    t0 = max(start_s, now_s)
    v0 = np.asarray(dq, float).copy() if start_s <= now_s else np.zeros(N_JOINTS)
    times = start_s + goal.times_s
    keep = times > t0 + MIN_DURATION_S
    if not keep.any():
        return Outcome(INVALID_GOAL, f"every point is in the past (the last {t0 - times[-1]:.3f}"
                       " s ago)")
    knot_t = np.r_[t0, times[keep]]
    knot_q = np.vstack([q, goal.positions_rad[keep]])
    knot_v = np.vstack([v0, goal.velocities_radps[keep]])
    splines = [PiecewiseCubic.from_knots(knot_t, knot_q[:, j], knot_v[:, j])
               for j in range(N_JOINTS)]
    return TrajectoryExecution(splines, q, t0, float(knot_t[-1]), knot_q[-1].copy(), goal)
