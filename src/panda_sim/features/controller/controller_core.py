"""The controller node's core: goal source -> workspace guard -> law -> joint torques (no rospy).

One :class:`FeatureController` per run, made from the first robot state (the thesis starts
with the goal at the start pose). Each robot cycle the node calls :meth:`FeatureController.step`
with that cycle's state and the external force (environment on robot, base frame); it returns
the joint torques of ``tau = J^T F`` and what to publish.

* Goal sources: the interactive marker (:meth:`FeatureController.request_goal`), a path
  (:class:`~panda_sim.features.controller.path_runner.PathRunner`: approach its start along a
  time-scaled segment, then run it on the robot's clock; the clock stops while the robot
  reports IDLE or a stop, i.e. does not follow the commands), or a fixed pose.
  With a path the marker sets the goal orientation (as in appendix A.3, whose marker still
  changes ``goal_ori`` while the thread overwrites the position).
* Workspace: :class:`panda_sim.features.workspace.WorkspaceGuard` from params (a sphere centred on the
  start position by default, as in thesis 5.1): goals are clamped onto the region (or refused),
  and in ``enforce`` mode its virtual wall corrects the commanded wrench during motion.
  Legal waypoints are followed when a straight move would leave a (concave) union region.
* Laws: ``pd``, the library's :class:`~panda_sim.features.task_space_control.TaskSpaceController`;
  ``compliance``, :class:`~panda_sim.features.compliance.ComplianceController` composed with the
  library's PD wrench towards its reference, then the guard's wall, then ``J^T``.
* Profiles: the tracking law is one :class:`~panda_sim.features.tracking_law.TrackingLaw`,
  chosen once from the configuration: ``thesis`` is the PD above; ``tuned`` replaces it by
  :class:`~panda_sim.features.operational_space_control.OperationalSpaceController` (inertia shaping,
  Coriolis compensation, the path's velocity and acceleration as feed-forward, step goals
  shaped, a dynamically consistent null space), for every law; ``admittance``
  (:class:`~panda_sim.features.admittance.AdmittanceController`) always tracks its reference with it.
* Path with compliance (thesis 4.2.3): while the state machine is in ``STIFFNESS`` the PD
  tracks the path; when the operator's push switches it out of ``STIFFNESS`` the path's
  clock stops and the point where it stopped becomes the compliance reference, so after the
  release the arm returns there (``RETURNING``) and the path resumes from it.
* Conditional compliance (thesis chapter 6): compliance with the workspace guard in
  ``enforce`` mode: in force mode the operator guides the arm, the wall keeps it in the region.
* Safety stop: the compliance's ``SAFETY_STOP`` (stop law ``HOLD_POSE``) and the admittance's
  stop hold the pose where the arm stopped, position and orientation, with one
  :class:`~panda_sim.features.stop_hold.PoseHold` (latched on the stop's first cycle, released
  when the stop is cleared or the run starts over), whatever the profile's tracking law; a
  ``FAULT`` brakes.

:class:`~panda_sim.model.throttle.PeriodGate` decides which cycles compute a new command (``~rate_hz``); the others repeat
the held command, so the node answers every state (what the simulator's lockstep needs) and a
100 Hz controller on a 1 kHz robot behaves as a 100 Hz zero-order hold.
"""
import math
from dataclasses import dataclass, field
from typing import List, Optional

import numpy as np

from panda_sim.features.admittance import AdmittanceController, brake_wrench
from panda_sim.features.compliance import ComplianceController, ComplianceMode
from panda_sim.features.controller.null_space_posture import null_space_torques
from panda_sim.features.controller.path_runner import ApproachLimits, PathRunner
from panda_sim.features.stop_hold import PoseHold
from panda_sim.features.task_space_control import joint_torques
from panda_sim.features.tracking_law import tracking_law_type
from panda_sim.features.workspace import WorkspaceGuard, region_from_params, resolve_region_params
from panda_sim.model import robot_modes
from panda_sim.model.panda_model import PANDA_LIMITS
from panda_sim.model.pose_math import (as_unit_quaternion, pose_from_transform, quat_from_xyzw)
from panda_sim.model.throttle import PeriodGate
from panda_sim.model.torque_shaping import scale_into_limits
from panda_sim.model.validation import all_finite


@dataclass(frozen=True)
class GoalResult:
    """What became of a requested goal."""

    accepted: bool
    position_m: Optional[np.ndarray]   # the goal used (clamped), None if refused
    message: Optional[str] = None      # why it was refused or how it was changed
    clamped: bool = False


def opposing_force_n(force_n, push_n):
    """``force_n`` (3,) without its share along ``push_n`` (3,), if that share pushes along:
    what of a force mode's commanded force opposes the push (its yield along the push and its
    damping against the motion that a stop hands over to the hold; a share along the push, a
    force mode just entered with ``k_force f`` still ahead of its damping, is not)."""
    force = np.array(force_n, dtype=float)
    push = np.asarray(push_n, dtype=float)
    n = math.sqrt(float(push.dot(push)))
    if n > 0.0 and math.isfinite(n):
        along = float(force.dot(push)) / n
        if along > 0.0:
            force -= along * push / n
    return force


@dataclass
class CycleResult:
    """One computed cycle: the command and what to publish (base frame, SI units)."""

    tau_nm: np.ndarray
    wrench_6: np.ndarray
    goal_position_m: np.ndarray
    goal_orientation_quat: np.quaternion
    detected_force_n: np.ndarray
    filtered_force_n: np.ndarray
    mode: Optional[str] = None
    events: List[str] = field(default_factory=list)
    #: the share of the command sent (< 1: scaled so that no drive clips it)
    torque_scale: float = 1.0


class FeatureController:
    """Goal source, workspace guard and law, composed; see the module docstring.

    :param config: :class:`~panda_sim.features.controller.controller_config.ControllerConfig`.
    :param tuning: :class:`~panda_sim.features.controller.controller_config.Tuning`.
    :param start_T_base_ee: the EE pose of the first robot state (4x4).
    :param path: the path (``goal_source`` path), or None.
    :raises ValueError: a bad region or path (at construction, never during a step).
    """

    def __init__(self, config, tuning, start_T_base_ee, path=None):
        self.config = config
        self.tuning = tuning
        start = pose_from_transform(start_T_base_ee)
        self.start_position_m = start.position_m.copy()
        self.guard = None
        self.region = None
        if config.workspace_enabled:
            region_params = resolve_region_params(config.workspace_region, start.position_m)
            self.guard = WorkspaceGuard(region_from_params(region_params),
                                        mode=config.workspace_mode, wall=tuning.wall)
            self.region = self.guard.region
        if config.goal_source == "path" and path is None:
            raise ValueError("goal_source 'path' needs a path")
        self.runner = PathRunner(
            path, config.path_approach_tolerance_m, config.path_loop,
            ApproachLimits(config.osc_max_speed_mps, config.osc_max_acceleration_mps2)) \
            if config.goal_source == "path" else None
        self._following = True
        self.path_refused = False
        self._t_prev_s = None
        self._held = None
        self.pacer = PeriodGate.from_rate_hz(config.rate_hz)
        self.q_rest_rad = None
        self.law = tracking_law_type(config)(config, tuning, self.guard)
        self._reset_goal(start.position_m, start.orientation_quat, fixed=True)

    # -- goals -------------------------------------------------------------------------------
    def _reset_goal(self, position_m, orientation_quat, fixed):
        cfg = self.config
        position = np.asarray(position_m, dtype=float).copy()
        orientation = orientation_quat
        if fixed and cfg.goal_source == "fixed":
            if cfg.fixed_goal_position_m is not None:
                position = cfg.fixed_goal_position_m.copy()
            if cfg.fixed_goal_orientation_xyzw is not None:
                orientation = quat_from_xyzw(cfg.fixed_goal_orientation_xyzw)
        if self.guard is not None:
            position = self.guard.filter_goal(position)
        self.goal_orientation_quat = as_unit_quaternion(orientation)
        self._waypoints = [position]
        self.law.restart(position, self.goal_orientation_quat)
        # holding where the arm is: the first update's position is the home reference (a goal
        # given here, a fixed one, is ramped to from there)
        moved = fixed and cfg.goal_source == "fixed" and cfg.fixed_goal_position_m is not None
        self.compliance = ComplianceController(
            self.tuning.compliance, reference_position_m=position if moved else None) \
            if cfg.law == "compliance" else None
        self.admittance = AdmittanceController(self.tuning.admittance) \
            if cfg.law == "admittance" else None
        self.stop_hold = PoseHold()
        self._force_mode_opposing_n = None
        if self.runner is not None:
            self.runner.restart()
        self.pacer.reset()
        self._held = None

    def reset(self, T_base_ee, q_rad=None):
        """Hold the pose ``T_base_ee`` (goal, compliance state and path start over); ``q_rad``
        is the new rest posture of the null-space spring (None: the next state's)."""
        pose = pose_from_transform(T_base_ee)
        self._t_prev_s = None
        self.q_rest_rad = None if q_rad is None else np.asarray(q_rad, dtype=float).copy()
        self._reset_goal(pose.position_m, pose.orientation_quat, fixed=False)

    @property
    def target_position_m(self):
        """The position the goal source asks for now (a path's point, the next waypoint)."""
        if self.runner is not None:
            p = self.runner.reference()
            return self.guard.filter_goal(p) if self.guard is not None else p
        return self._waypoints[0].copy()

    @property
    def final_goal_position_m(self):
        """The goal the marker/fixed source set (after clamping), or the path's target."""
        if self.runner is not None:
            return self.target_position_m
        return self._waypoints[-1].copy()

    def request_goal(self, position_m, orientation_quat, current_position_m=None):
        """A goal from the marker. Position first through the workspace policy; with a path
        only the orientation is used. Never raises: a bad goal is refused with a message and
        the previous goal kept.

        :param current_position_m: the EE position now, to plan waypoints in a union region.
        """
        try:
            p = np.asarray(position_m, dtype=float).reshape(-1)
            if p.shape != (3,) or not np.all(np.isfinite(p)):
                raise ValueError("position must be 3 finite numbers, got "
                                 f"{np.asarray(position_m).tolist()}")
            q = as_unit_quaternion(orientation_quat, "goal orientation")
        except (ValueError, TypeError) as exc:
            return GoalResult(False, None, f"goal refused, previous goal kept: {exc}")
        if self.runner is not None or self.admittance is not None:
            self.goal_orientation_quat = q
            self.law.set_goal(self.law.goal_position_m, q)
            who = "the path" if self.runner is not None else "the operator's force (admittance)"
            return GoalResult(True, self.target_position_m,
                              f"{who} sets the position; the marker's orientation is used")
        message, clamped = None, False
        goal = p
        if self.guard is not None and not self.guard.region.contains(p):
            if self.config.workspace_goal_policy == "reject":
                return GoalResult(False, None,
                                  f"goal {np.round(p, 4).tolist()} is outside the workspace "
                                  f"({self.guard.region.distance_to_boundary(p) * 1e3:.1f} mm "
                                  "beyond its boundary); refused, previous goal kept")
            goal = self.guard.filter_goal(p)
            clamped = True
            message = (f"goal {np.round(p, 4).tolist()} is outside the workspace; clamped "
                       f"onto its boundary at {np.round(goal, 4).tolist()}")
        waypoints = [goal]
        if self.guard is not None and current_position_m is not None:
            try:
                here = self.guard.filter_goal(current_position_m)
                waypoints = [np.asarray(w, dtype=float) for w in self.guard.waypoints(here, goal)]
                if len(waypoints) > 1:
                    extra = f"via {len(waypoints) - 1} waypoint(s) inside the workspace"
                    message = f"{message}; {extra}" if message else f"goal reached {extra}"
            except ValueError:
                waypoints = [goal]
        previous = (self.goal_orientation_quat, self._waypoints)
        self.goal_orientation_quat = q
        try:
            self._set_target(waypoints[0])
        except ValueError as exc:  # e.g. beyond the arm's reach (TaskSpaceController)
            self.goal_orientation_quat = previous[0]
            return GoalResult(False, None, str(exc))
        self._waypoints = waypoints
        return GoalResult(True, goal.copy(), message, clamped)

    def _set_target(self, position_m):
        self.law.set_goal(position_m, self.goal_orientation_quat)
        if self.compliance is not None:
            self.compliance.set_reference_position(self.law.goal_position_m)

    # -- tuning and commands -------------------------------------------------------------------
    def apply_tuning(self, tuning):
        """Use a new validated :class:`Tuning`; returns None, or why it was refused."""
        comp = self.compliance
        rebuild = comp is not None and tuning.differs_in_force_filter(self.tuning)
        if rebuild and comp.mode is not ComplianceMode.STIFFNESS:
            return (f"the force thresholds and delays can change in stiffness mode only "
                    f"(now {comp.mode.value}); nothing changed")
        self.law.set_tuning(tuning)
        if self.admittance is not None:
            self.admittance.set_params(tuning.admittance)
        if self.guard is not None:
            self.guard = WorkspaceGuard(self.guard.region, self.guard.mode, tuning.wall)
            self.law.set_workspace(self.guard)
        if comp is not None:
            if rebuild:
                home = self.target_position_m if self.runner is not None else comp.home_position_m
                self.compliance = ComplianceController(tuning.compliance,
                                                       reference_position_m=home)
            else:
                comp.params = tuning.compliance
        self.tuning = tuning
        return None

    def hold_here(self):
        """A latched safety stop holds the pose of the next cycle from now on (the robot was
        stopped meanwhile, e.g. a reflex moved the arm: it is not pulled back)."""
        self.stop_hold.release()

    def clear_stop(self):
        """Leave a latched SAFETY_STOP / FAULT; True if there was one."""
        if self.admittance is not None:
            return self.admittance.clear()
        return self.compliance is not None and self.compliance.clear()

    @property
    def mode(self):
        if self.admittance is not None:
            return self.admittance.mode
        return None if self.compliance is None else self.compliance.mode.value

    # -- the cycle -------------------------------------------------------------------------------
    def due(self, time_s):
        """Does the cycle at ``time_s`` compute (else repeat :attr:`held_tau_nm`)?"""
        due = self.pacer.due(time_s)
        return due or self._held is None

    @property
    def held_tau_nm(self):
        return None if self._held is None else self._held.tau_nm

    def step(self, snapshot, force_env_on_robot_n, q_rad=None, dq_radps=None):
        """Compute one cycle.

        :param snapshot: ``time_s``, ``T_base_ee`` (4x4), ``twist`` (6,), ``jacobian`` (6x7).
        :param force_env_on_robot_n: (3,) external force on the EE, base frame.
        :param q_rad, dq_radps: the arm's joint positions and velocities (7,), for the
            null-space posture term; None leaves it out.
        :raises ValueError: a malformed or non-finite state (nothing changed).
        """
        force = np.asarray(force_env_on_robot_n, dtype=float).reshape(-1)
        if force.shape != (3,):
            raise ValueError(f"force must have 3 entries, got {force.shape}")
        t = float(snapshot.time_s)
        if not math.isfinite(t):
            raise ValueError(f"time_s must be finite, got {t!r}")
        # the library validates the pose, twist and Jacobian (ValueError, nothing changed)
        events = []
        # IDLE: the robot holds the arm itself (no command taken for the command timeout,
        # e.g. a stall of a loaded machine); the path's clock stops and the law's reference follows the arm, so
        # that nothing has run away from the arm when the commands are taken again
        mode = getattr(snapshot, "robot_mode", robot_modes.MOVE)
        self._following = mode != robot_modes.IDLE and mode not in robot_modes.STOPPED
        if self.admittance is not None:
            result = self._step_admittance(snapshot, t, force, events)
        elif self.compliance is None:
            result = self._step_pd(snapshot, t, force, events)
        else:
            result = self._step_compliance(snapshot, t, force, events)
        if q_rad is not None and dq_radps is not None:
            self._add_null_space(t, snapshot.jacobian, q_rad, dq_radps, result)
        gravity = getattr(snapshot, "gravity_nm", None)
        if self.config.torque_limit_scaling and gravity is not None:
            result.tau_nm, result.torque_scale = scale_into_limits(
                result.tau_nm, gravity, PANDA_LIMITS.tau_max_nm)
        self._t_prev_s = t
        self._advance_waypoints(np.asarray(snapshot.T_base_ee, dtype=float)[:3, 3])
        result.events = events
        self._held = result
        return result

    def _add_null_space(self, t, jacobian, q, dq, result):
        k, d = self.tuning.null_space_stiffness_nmprad, self.tuning.null_space_damping_nmsprad
        if self.q_rest_rad is None:
            self.q_rest_rad = np.asarray(q, dtype=float).copy()
        if k == 0.0 and d == 0.0:
            return
        projector = self.law.null_space_projector(t, jacobian)
        if projector is not None:
            result.tau_nm = result.tau_nm + null_space_torques(jacobian, q, dq, self.q_rest_rad,
                                                               k, d, projector)

    def _dt(self, t):
        return 0.0 if self._t_prev_s is None else max(t - self._t_prev_s, 0.0)

    def _advance_waypoints(self, position_m):
        if len(self._waypoints) > 1 and np.linalg.norm(
                position_m - self._waypoints[0]) <= self.config.waypoint_tolerance_m:
            self._waypoints.pop(0)
            self._set_target(self._waypoints[0])

    def _path_event(self, dt, position_m, hold, events, ready=True):
        if self.runner is None or self.path_refused:
            return
        event = self.runner.advance(dt, position_m, hold=hold or not self._following,
                                    ready=ready)
        if event:
            events.append(event)

    def _law_ready(self):
        """A path's approach is over once the law's own reference rests on the start."""
        return self.law.settled_on(self.target_position_m)

    def _step_pd(self, snapshot, t, force, events):
        T = snapshot.T_base_ee
        ff = None
        if self.runner is not None and not self.path_refused:
            self._path_event(self._dt(t), np.asarray(T, dtype=float)[:3, 3], False, events,
                             ready=self._law_ready())
            self.law.set_goal(self.runner.reference(), self.goal_orientation_quat)
            ff = self.runner.feedforward(hold=not self._following)
        if not self._following:
            self.law.hold_arm_state(snapshot, t)
        tau = self.law.torques(snapshot, t, ff)
        return CycleResult(tau, self.law.last_wrench_6, self.law.goal_position_m,
                           self.goal_orientation_quat, force, np.zeros(3))

    def _step_compliance(self, snapshot, t, force, events):
        comp = self.compliance
        pose = pose_from_transform(snapshot.T_base_ee)
        twist = np.asarray(snapshot.twist, dtype=float).reshape(-1)
        x, v = pose.position_m, twist[:3]
        follow_path = self.runner is not None and not self.path_refused
        stiff = comp.mode is ComplianceMode.STIFFNESS
        if follow_path:
            self._path_event(self._dt(t), x, not stiff, events, ready=self._law_ready())
        ff = None
        if follow_path and stiff:
            reference = self.target_position_m
            ff = self.runner.feedforward(hold=not self._following)
        else:
            reference = comp.reference_position_m
            if reference is None:  # the first update: hold where the arm is
                reference = x
        J = np.asarray(snapshot.jacobian, dtype=float)
        pd = self.law.wrench(snapshot, t, reference, ff)
        bias = self.law.bias_torques(snapshot)
        if J.shape != (6, 7) or not all_finite(J):  # before the state machine moves on
            raise ValueError(f"jacobian must be a finite 6x7 array, got shape {J.shape}")
        # from force mode the hold starts with the force that mode opposed the push with
        # (bumpless: the push it was yielding to is not handed to the arm); from the other
        # modes at zero
        carried = self._force_mode_opposing_n if comp.mode is ComplianceMode.FORCE else None
        out = comp.update(t, force, x, v, pd,
                          hold_wrench=lambda: self._hold_wrench(snapshot, t, carried))
        self._force_mode_opposing_n = (
            opposing_force_n(out.wrench_6[:3], out.filtered_force_n)
            if out.mode is ComplianceMode.FORCE else None)
        if out.mode is not ComplianceMode.SAFETY_STOP:
            self.stop_hold.release()
        if out.mode not in (ComplianceMode.STIFFNESS, ComplianceMode.RETURNING):
            self.law.hold_arm_state(snapshot, t)  # a bumpless return
        if out.event:
            events.append(out.event)
        if follow_path and stiff and out.mode is not ComplianceMode.STIFFNESS:
            comp.set_reference_position(self.target_position_m)
            events.append("path paused at t = %.2f s; it resumes from there after the release"
                          % self.runner.t_s)
        wrench = np.array(out.wrench_6, dtype=float)
        if self.guard is not None:
            wrench = self.guard.correct_wrench(x, v, wrench)
        tau = joint_torques(J, wrench)
        if bias is not None:
            tau = tau + bias
        if out.mode is ComplianceMode.SAFETY_STOP and self.stop_hold.latched:
            reference = self.stop_hold.position_m   # where the hold holds (~goal)
        return CycleResult(tau, wrench, np.asarray(reference, dtype=float).copy(),
                           self.goal_orientation_quat, np.asarray(out.detected_force_n),
                           np.asarray(out.filtered_force_n), out.mode.value)

    def _hold_wrench(self, snapshot, t, initial_force_n=None):
        """The stop hold's wrench (it latches the pose on its first call after a stop, its
        integral starting at ``initial_force_n``: see
        :meth:`panda_sim.features.stop_hold.PoseHold.latch`)."""
        return self.stop_hold.wrench(t, snapshot.T_base_ee, snapshot.twist, snapshot.jacobian,
                                     snapshot.mass_matrix, initial_force_n)

    def _step_admittance(self, snapshot, t, force, events):
        """The virtual mass-damper moves the reference, the law (the operational-space one)
        tracks it; a safety stop holds the pose of the stop as the compliance's does, a fault
        brakes."""
        adm = self.admittance
        pose = pose_from_transform(snapshot.T_base_ee)
        twist = np.asarray(snapshot.twist, dtype=float).reshape(-1)
        x, v = pose.position_m, twist[:3]
        clamp = self.guard.filter_goal if self.guard is not None else None
        out = adm.update(t, force, x, v, clamp=clamp)
        if out.event:
            events.append(out.event)
        J = np.asarray(snapshot.jacobian, dtype=float)
        bias = self.law.bias_torques(snapshot)
        if out.stopped:
            self.law.wrench(snapshot, t)  # validates the state, keeps the law's J, M current
            self.law.hold_arm_state(snapshot, t)
            if out.mode == ComplianceMode.SAFETY_STOP.value:
                wrench = self._hold_wrench(snapshot, t)
                goal = self.stop_hold.position_m
            else:
                self.stop_hold.release()
                wrench = brake_wrench(v, adm.params.brake_damping_nspm)
                goal = x
        else:
            self.stop_hold.release()
            wrench = self.law.wrench(snapshot, t, out.reference_position_m,
                                     (out.reference_velocity_mps,
                                      out.reference_acceleration_mps2))
            goal = out.reference_position_m
        if self.guard is not None:
            wrench = self.guard.correct_wrench(x, v, wrench)
        tau = joint_torques(J, wrench)
        if bias is not None:
            tau = tau + bias
        detected = np.nan_to_num(out.detected_force_n)
        return CycleResult(tau, np.asarray(wrench, dtype=float), np.asarray(goal).copy(),
                           self.goal_orientation_quat, detected, out.driving_force_n, out.mode)

