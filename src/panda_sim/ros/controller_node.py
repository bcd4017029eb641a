"""The controller node (``scripts/panda_controller``): the thesis's scripts A.1-A.4 as one node.

goal source (interactive marker ``basic_control``, a path, a fixed pose) -> workspace guard ->
law (PD, or compliance around the PD) -> ``JointCommand`` TORQUE_MODE, one command per robot
state (:class:`~panda_sim.ros.robot_state_listener.RobotStateListener`), fresh every
``1/~rate_hz`` of robot time and repeated in between, with the state's stamp echoed. It runs
the same in real time and in the simulator's lockstep. The composition is
:mod:`panda_sim.features.controller.controller_core`; parameters are declared in
:mod:`panda_sim.features.controller.controller_parameters` and turned into library objects by
:mod:`panda_sim.features.controller.controller_config`;
topics, services and parameters are listed in ``docs/nodes.md``.
"""
import copy
import threading
import time

import numpy as np
import rospy
from dynamic_reconfigure.server import Server as ReconfigureServer
from geometry_msgs.msg import PoseStamped, WrenchStamped
from interactive_markers.interactive_marker_server import InteractiveMarkerServer
from nav_msgs.msg import Path
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from std_srvs.srv import Trigger, TriggerResponse
from visualization_msgs.msg import InteractiveMarkerFeedback, MarkerArray

from panda_sim.cfg import ControllerConfig as ReconfigureType
from panda_sim.model import interface_names as names
from panda_sim.model.force_sign import force_env_on_robot_n
from panda_sim.model.interface_names import in_namespace
from panda_sim.features.controller.controller_parameters import CONTROLLER_PARAMETERS, TUNING_DEFAULTS
from panda_sim.msg import JointCommand
from panda_sim.model.panda_model import ARM_JOINT_NAMES
from panda_sim.features.paths import path_from_params, path_samples_m
from panda_sim.features.controller.robot_availability import (HOLD_HERE, RETURN, START_OVER,
                                                   RobotAvailability)
from panda_sim.model.pose_math import pose_from_transform
from panda_sim.ros import controller_markers as viz
from panda_sim.features.controller.control_period_checks import (check_path, damping_period_limits_s,
                                                     period_warning)
from panda_sim.features.controller.controller_core import FeatureController
from panda_sim.features.controller.controller_config import (config_from_params, resolve_tuning_values,
                                             tuning_description, tuning_from_values)
from panda_sim.features.tracking_law import tracking_law_type
from panda_sim.ros.franka_impedance_interface import FrankaImpedanceInterface, GoalFrames
from panda_sim.ros.params import read_private
from panda_sim.ros.robot_state_listener import RobotStateListener
from panda_sim.model.throttle import PeriodGate, ThrottledReporter
from panda_sim.features.workspace import resolve_region_params, region_from_params

#: Name of the interactive marker server (appendix A.1) and of its one marker.
MARKER_SERVER = "basic_control"
MARKER_NAME = "ee_goal"


class ControllerNode:
    """Reads parameters, wires topics, and calls the core once per robot state."""

    def __init__(self):
        cfg = config_from_params(read_private(CONTROLLER_PARAMETERS, live=False))
        # fail early on a malformed region or path (a 'start' centre is resolved later)
        if cfg.workspace_enabled:
            region_from_params(resolve_region_params(cfg.workspace_region, np.zeros(3)))
        self.path = path_from_params(cfg.path_dict) if cfg.goal_source == "path" else None
        values = resolve_tuning_values(read_private(CONTROLLER_PARAMETERS, live=True),
                                       cfg.compliance_profile)
        self.tuning = tuning_from_values(values, cfg)
        for name, value in values.items():  # what dynamic_reconfigure starts from
            rospy.set_param("~" + name, value)
        self.config = cfg
        self.law_type = tracking_law_type(cfg)  # the tracking law's class: name, checks
        self.lock = threading.RLock()
        self.core = None
        self.reporter = ThrottledReporter(period_s=2.0)
        self.latest = None
        self._period_limits = {}
        self._last_computed_s = None
        self._last_mode = None
        self._path_check_text = ""   # the path check's log line (see _check_path)
        self._applied_wrench = np.zeros(3)
        # robot time; 0 turns an output off
        self._every_status = PeriodGate.from_rate_hz(cfg.status_rate_hz, zero_period_due=False)
        self._every_markers = PeriodGate.from_rate_hz(cfg.marker_rate_hz, zero_period_due=False)
        self._every_console = PeriodGate(cfg.console_period_s, zero_period_due=False)
        self._path_points = None if self.path is None else path_samples_m(self.path)

        ns = cfg.robot_namespace
        self.pub_cmd = rospy.Publisher(in_namespace(ns, names.JOINT_COMMANDS), JointCommand,
                                       queue_size=10, tcp_nodelay=True)  # 10: a recorder keeps up
                                       # through a stall (the simulator reads only the newest)
        self.cmd = JointCommand(mode=JointCommand.TORQUE_MODE, names=list(ARM_JOINT_NAMES))
        self.pub_goal = rospy.Publisher("~" + names.GOAL, PoseStamped, queue_size=10)
        self.pub_detected = rospy.Publisher("~" + names.FORCE_DETECTED, WrenchStamped,
                                            queue_size=10)
        self.pub_filtered = rospy.Publisher("~" + names.FORCE_FILTERED, WrenchStamped,
                                            queue_size=10)
        self.pub_markers = rospy.Publisher(cfg.markers_topic, MarkerArray, queue_size=1)
        self.pub_events = rospy.Publisher("~" + names.EVENTS, String, queue_size=20)
        self.pub_path = rospy.Publisher("~" + names.PATH, Path, queue_size=1, latch=True)
        if cfg.law in ("compliance", "admittance"):  # ~compliance/mode, ~admittance/mode
            self.pub_mode = rospy.Publisher("~" + names.law_mode(cfg.law), String, queue_size=5,
                                            latch=True)
        if cfg.law == "compliance":
            self.pub_profile = rospy.Publisher("~" + names.COMPLIANCE_PROFILE, String,
                                               queue_size=1, latch=True)
        self.marker_server = None
        self._last_dr_config = None
        self.reconfigure = ReconfigureServer(ReconfigureType, self._on_reconfigure)
        rospy.Service("~" + names.RESET_CONTROLLER, Trigger, self._srv_reset)
        rospy.Service("~" + names.CLEAR_STOP, Trigger, self._srv_clear_stop)
        rospy.Service("~" + names.RESTART_PATH, Trigger, self._srv_restart_path)
        self._joints = None  # (q, dq): <ns>/custom_franka_state_controller/joint_states
        self._joint_index = None
        self._joint_count = 0
        rospy.Subscriber(in_namespace(ns, names.STATE_JOINT_STATES), JointState,
                         self._on_joints, queue_size=1, tcp_nodelay=True)
        if cfg.force_source == "applied_wrench":
            rospy.Subscriber(in_namespace(ns, names.APPLIED_WRENCH), WrenchStamped,
                             self._on_applied_wrench,
                             queue_size=1, tcp_nodelay=True)
        self.availability = RobotAvailability()
        self.impedance = FrankaImpedanceInterface(self) \
            if cfg.law == "cartesian_impedance" else None
        self.goal_frames = self.impedance.frames if self.impedance else GoalFrames(
            cfg.base_frame)
        self._last_state_wall_s = None
        self.listener = RobotStateListener(self._on_state, cfg.robot_namespace, latest_only=True)
        threading.Thread(target=self._watch_states, name="state_watch", daemon=True).start()
        rospy.loginfo(
            "panda_controller: law %s, profile %s, goal from %s%s%s, %s Hz; waiting for "
            "%s", cfg.law,
            self.law_type.description, cfg.goal_source,
            f" ({cfg.path_type})" if self.path is not None else "",
            f", workspace {cfg.workspace_region.get('type')} ({cfg.workspace_mode})"
            if cfg.workspace_enabled else "",
            f"{cfg.rate_hz:g}" if cfg.rate_hz > 0 else "state rate",
            in_namespace(ns, names.ROBOT_STATE))

    # -- reporting -------------------------------------------------------------------------
    def report(self, kind, message, level=rospy.logerr):
        """One message per kind per 2 s (wall clock), with the count of the suppressed."""
        suppressed = self.reporter.report(kind, time.monotonic())
        if suppressed is not None:
            more = f" ({suppressed} more since the last report)" if suppressed else ""
            level("panda_controller: %s%s", message, more)

    def _event(self, time_s, text, level=rospy.loginfo):
        """An event, stamped with the robot's time: ``[t=12.345 s] path started ...``."""
        text = f"[t={time_s:.3f} s] {text}"
        level("panda_controller: %s", text)
        self.pub_events.publish(String(text))

    # -- the cycle -------------------------------------------------------------------------
    #: wall seconds without a robot state before the node says it stopped commanding
    STATE_SILENCE_S = 1.0

    def _watch_states(self):
        """Say so when the robot's states stop (the simulator died or paused) and come back."""
        silent = False
        while not rospy.is_shutdown():
            time.sleep(0.25)
            last = self._last_state_wall_s
            quiet = last is not None and time.monotonic() - last > self.STATE_SILENCE_S
            if quiet and not silent:
                rospy.logwarn("panda_controller: no robot state for %.1f s: not commanding "
                              "(waiting for the robot)", self.STATE_SILENCE_S)
            elif silent and not quiet:
                rospy.loginfo("panda_controller: robot states are back")
            silent = quiet

    def _robot_takes_commands(self, snap):
        """False while the robot takes no command (reflex, user stop); when it is back, or
        robot time went back, what :mod:`panda_sim.features.controller.robot_availability` says."""
        latched = self.core is not None and self.core.mode in ("safety_stop", "fault")
        a = self.availability.observe(snap.time_s, snap.robot_mode, latched)
        if a.restarted:
            rospy.logwarn("panda_controller: robot time went back to %.3f s (the simulator "
                          "restarted): starting over from the current pose", snap.time_s)
            self._start_over(snap)
        if a.just_stopped:
            rospy.logwarn("panda_controller: the robot stopped (robot_mode %d): not "
                          "commanding until it is back", snap.robot_mode)
        if a.back == HOLD_HERE:
            self.core.hold_here()  # a reflex moved the arm: no pull back to the old pose
            rospy.loginfo("panda_controller: the robot takes commands again; the %s stays "
                          "latched (~clear_stop), holding the current pose", self.core.mode)
        elif a.back == RETURN:
            rospy.loginfo("panda_controller: the robot takes commands again; the stop "
                          "cleared while it was stopped returns to the reference")
        elif a.back == START_OVER:
            rospy.loginfo("panda_controller: the robot takes commands again: starting "
                          "over from the current pose")
            self._start_over(snap)
        return a.takes_commands

    def _start_over(self, snap):
        if self.impedance is not None:
            self.impedance.restart()
        if self.core is not None:  # the posture spring's rest: the next state's joints
            self._joints = None        # (not the old robot's: they arrive on another topic)
            self.core.reset(snap.T_base_ee, None)
            self._last_computed_s = None
            self._last_mode = None

    def _on_state(self, snap):
        tau = None
        self._last_state_wall_s = time.monotonic()
        try:
            with self.lock:
                send = self._robot_takes_commands(snap)
                self.latest = snap
                if self.impedance is not None:   # franka's law instead of the features
                    tau = self.impedance.step(snap, self._joints)
                else:
                    tau = self._step_features(snap)
        except ValueError as exc:
            self.report("bad_state", f"robot state refused, no command sent: {exc}")
            return
        except Exception as exc:  # never let the loop die; the simulator holds on timeout
            self.report("internal",
                         f"internal error, no command sent: {type(exc).__name__}: {exc}")
            return
        if tau is not None and send:
            self.cmd.header.stamp = snap.stamp
            self.cmd.effort = tau.tolist()
            self.pub_cmd.publish(self.cmd)

    def _step_features(self, snap):
        """The feature composition's torques for this state (None before it started)."""
        if self.core is None:
            self._start(snap)
            if self.core is None:
                return None
        if self.core.due(snap.time_s):
            self._check_period(snap.time_s)
            q, dq = self._joints if self._joints is not None else (None, None)
            result = self.core.step(snap, self._force(snap), q, dq)
            self._after_step(snap, result)
        return self.core.held_tau_nm

    def _force(self, snap):
        if self.config.force_source == "applied_wrench":
            return self._applied_wrench.copy()
        return force_env_on_robot_n(snap.wrench_ext_o[:3], self.config.force_sign)

    def _on_joints(self, msg):
        """The arm's joints, in ARM_JOINT_NAMES order (RobotState has no q, dq)."""
        try:
            if self._joint_index is None or len(msg.name) != self._joint_count:
                self._joint_count = len(msg.name)
                names = list(msg.name)
                self._joint_index = [next(i for i, m in enumerate(names)
                                          if m == n or m.endswith("/" + n))
                                     for n in ARM_JOINT_NAMES]
            idx = self._joint_index
            self._joints = (np.array([msg.position[i] for i in idx]),
                            np.array([msg.velocity[i] for i in idx]))
        except (StopIteration, IndexError):
            self._joint_index = None
            self.report("joint_states", "joint_states without the arm's joints "
                         f"{ARM_JOINT_NAMES}: {list(msg.name)}; no null-space posture term")

    def _on_applied_wrench(self, msg):
        f = msg.wrench.force
        self._applied_wrench = np.array([f.x, f.y, f.z])

    def _start(self, snap):
        cfg = self.config
        try:
            self.core = FeatureController(cfg, self.tuning, snap.T_base_ee, self.path)
        except ValueError as exc:
            rospy.logfatal("panda_controller: cannot start: %s", exc)
            rospy.signal_shutdown(str(exc))
            return
        self._period_limits = damping_period_limits_s(cfg, self.tuning, snap)
        if cfg.rate_hz > 0.0:
            warning = period_warning(self._period_limits, 1.0 / cfg.rate_hz)
            if warning:
                rospy.logwarn("panda_controller: at ~rate_hz %g: %s", cfg.rate_hz, warning)
        warning = self.law_type.rate_warning(cfg.rate_hz)
        if warning:
            rospy.logwarn("panda_controller: %s", warning)
        # the simulator's plant, when a panda_sim simulator runs (None on another robot)
        note = self.law_type.plant_note(rospy.get_param(
            names.private(names.SIMULATOR_NODE, names.SIMULATOR_PLANT), None))
        if note:
            rospy.logwarn("panda_controller: profile %s: %s", cfg.profile, note)
        start = self.core.start_position_m
        rospy.loginfo("panda_controller: started at EE [%.4f, %.4f, %.4f] m (t = %.3f s)",
                      *start, snap.time_s)
        if self.core.region is not None:
            rospy.loginfo("panda_controller: workspace %r, %s", self.core.region,
                          cfg.workspace_mode)
        if self.path is not None:
            self._check_path(snap)
            self.pub_path.publish(viz.path_message(self._path_points, cfg.base_frame, snap.stamp))
        if cfg.law == "compliance":
            self.pub_profile.publish(String(tuning_description(self.tuning,
                                                               cfg.compliance_profile)))
        if cfg.uses_marker:
            self.marker_server = InteractiveMarkerServer(MARKER_SERVER)
            pose = pose_from_transform(snap.T_base_ee)
            self.marker_server.insert(
                viz.make_goal_marker(MARKER_NAME, cfg.base_frame, pose.position_m,
                                     pose.orientation_quat, cfg.marker_scale_m),
                self._on_feedback)
            self.marker_server.applyChanges()

    def _check_path(self, snap):
        result = check_path(self.path, snap, self.tuning, self.config.path_max_contour_error_m,
                            tracking=self.law_type.checks_path_tracking)
        text = result.summary().replace("\n", " ")
        # said again when the path starts, for a recorder that connected after start-up
        self._path_check_text = f"panda_controller: path {self.config.path_type}: {text}"
        if result.ok:
            rospy.loginfo("panda_controller: path %s: %s", self.config.path_type, text)
        elif self.config.path_check == "refuse":
            self.core.path_refused = True
            rospy.logerr("panda_controller: path %s refused (~path_check refuse), holding the "
                         "start pose: %s", self.config.path_type, text)
        else:
            rospy.logwarn("panda_controller: path %s: %s", self.config.path_type, text)

    def _check_period(self, t):
        """Warn (throttled) when the states come too slowly for the damping in use."""
        last, self._last_computed_s = self._last_computed_s, t
        if last is None or t <= last:
            return
        warning = period_warning(self._period_limits, t - last)
        if warning:
            self.report("period", warning, level=rospy.logwarn)

    def _after_step(self, snap, r):
        for e in r.events:
            warn = "SAFETY_STOP" in e or "FAULT" in e or "settled" in e
            self._event(snap.time_s, e, rospy.logwarn if warn else rospy.loginfo)
            if e.startswith("path started (lap 1,") and self._path_check_text:
                rospy.loginfo(self._path_check_text)
        if r.mode is not None and r.mode != self._last_mode:
            self._last_mode = r.mode
            self.pub_mode.publish(String(r.mode))
        t, frame, stamp = snap.time_s, self.config.base_frame, snap.stamp
        if self._every_status(t):
            self.pub_goal.publish(viz.pose_stamped(frame, stamp, r.goal_position_m,
                                                   r.goal_orientation_quat))
            for pub, f in ((self.pub_detected, r.detected_force_n),
                           (self.pub_filtered, r.filtered_force_n)):
                msg = WrenchStamped()
                msg.header.frame_id, msg.header.stamp = frame, stamp
                msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = (float(v) for v in f)
                pub.publish(msg)
        if self._every_markers(t):
            self.pub_markers.publish(self._markers(snap, r))
        if self._every_console(t):
            self._console(snap, r)

    def _markers(self, snap, r):
        frame, stamp = self.config.base_frame, snap.stamp
        x = snap.position_m
        out = MarkerArray()
        if self.core.region is not None:
            out.markers.extend(viz.region_markers(self.core.region, frame, stamp))
        if self._path_points is not None:
            out.markers.append(viz.path_line_marker(self._path_points, frame, stamp))
        out.markers.append(viz.point_marker(r.goal_position_m, frame, stamp, "goal", 0,
                                            viz.COLORS["goal"]))
        k = self.config.force_arrow_mpn
        out.markers.append(viz.arrow_marker(x, k * r.detected_force_n, frame, stamp,
                                            "force_detected", 0, viz.COLORS["detected"]))
        out.markers.append(viz.arrow_marker(x, k * r.filtered_force_n, frame, stamp,
                                            "force_filtered", 0, viz.COLORS["filtered"]))
        out.markers.append(viz.text_marker(x + np.array([0.0, 0.0, 0.12]), self._mode_text(r),
                                           frame, stamp))
        return out

    def _mode_text(self, r):
        if r.mode is None:
            text = self.law_type.name
        else:
            text = r.mode.upper() + ("" if self.config.law == "admittance"
                                     else f" ({self.config.compliance_profile})")
        runner = self.core.runner
        if runner is not None:
            text += f"  path {runner.phase} {runner.t_s:.1f}/{runner.path.duration_s:g} s"
        return text

    def _console(self, snap, r):
        x = snap.position_m
        err_mm = 1e3 * float(np.linalg.norm(r.goal_position_m - x))
        f = float(np.linalg.norm(r.detected_force_n))
        rospy.loginfo("panda_controller: t=%8.3f s  EE [%.4f %.4f %.4f] m  goal [%.4f %.4f %.4f] m"
                      "  |e| %.1f mm  |f| %.1f N  %s", snap.time_s, *x, *r.goal_position_m,
                      err_mm, f, self._mode_text(r))

    # -- the marker ----------------------------------------------------------------------------
    def _on_feedback(self, fb):
        take = fb.event_type == InteractiveMarkerFeedback.MOUSE_UP or (
            self.config.goal_on_drag and fb.event_type == InteractiveMarkerFeedback.POSE_UPDATE)
        p, q = fb.pose.position, fb.pose.orientation
        if (fb.event_type == InteractiveMarkerFeedback.POSE_UPDATE
                and not np.all(np.isfinite([p.x, p.y, p.z, q.x, q.y, q.z, q.w]))):
            # the marker server has stored (and sent to RViz) the NaN/inf pose: put it back
            self.report("goal/not_finite_drag", "marker dragged to a non-finite pose; put "
                         "back on the goal")
            self._restore_marker()
        if not take:
            return
        final = fb.event_type == InteractiveMarkerFeedback.MOUSE_UP
        try:
            try:
                position, orientation = self.goal_frames.to_base(fb.header, fb.pose)
            except ValueError as exc:
                self.report("goal/frame", f"goal refused, previous goal kept: {exc}")
                return
            with self.lock:
                if self.core is None:
                    self.report("goal/early", "goal refused: no robot state yet")
                    return
                here = None if self.latest is None else self.latest.position_m
                result = self.core.request_goal(position, orientation, here)
                goal_q = self.core.goal_orientation_quat
                goal_p = self.core.final_goal_position_m
        except Exception as exc:  # malformed feedback must not kill the server's thread
            self.report("goal/malformed", f"goal refused, previous goal kept: {exc}")
            return
        if not result.accepted:
            self.report("goal/refused", result.message)
        elif result.message and final:
            self.report("goal/changed", result.message, level=rospy.logwarn)
        elif final:
            rospy.loginfo("panda_controller: new goal [%.4f, %.4f, %.4f] m", *result.position_m)
        if final and (not result.accepted or result.clamped):
            self._move_marker(goal_p, goal_q)

    def _restore_marker(self):
        with self.lock:
            if self.core is None:
                return
            position_m, quat = self.core.final_goal_position_m, self.core.goal_orientation_quat
        self._move_marker(position_m, quat)

    def _move_marker(self, position_m, quat):
        if self.marker_server is not None:
            self.marker_server.setPose(MARKER_NAME, viz.pose_msg(position_m, quat))
            self.marker_server.applyChanges()

    # -- services and reconfigure ---------------------------------------------------------------
    def _srv_reset(self, _req):
        with self.lock:
            if self.core is None or self.latest is None:
                return TriggerResponse(False, "no robot state yet")
            q = None if self._joints is None else self._joints[0]
            self.core.reset(self.latest.T_base_ee, q)
            pose = pose_from_transform(self.latest.T_base_ee)
            self._last_mode = None
        self._move_marker(pose.position_m, pose.orientation_quat)
        return TriggerResponse(True, "holding [%.4f, %.4f, %.4f] m; compliance and path start "
                               "over" % tuple(pose.position_m))

    def _srv_clear_stop(self, _req):
        with self.lock:
            cleared = self.core is not None and self.core.clear_stop()
            if cleared:
                self.availability.stop_cleared()
        return TriggerResponse(cleared, "cleared; returning to the reference" if cleared
                               else "nothing to clear (not in safety_stop or fault)")

    def _srv_restart_path(self, _req):
        with self.lock:
            if self.core is None or self.core.runner is None:
                return TriggerResponse(False, "no path (~goal_source is not 'path')")
            self.core.runner.restart()
        return TriggerResponse(True, "path restarts: approaching its start")

    def _on_reconfigure(self, config, _level):
        values = {name: config[name] for name in TUNING_DEFAULTS}
        refusal = None
        try:
            tuning = tuning_from_values(values, self.config)
        except ValueError as exc:
            refusal = str(exc)
        if refusal is None:
            with self.lock:
                if self.core is not None:
                    refusal = self.core.apply_tuning(tuning)
                if refusal is None:
                    old, self.tuning = self.tuning, tuning
                    if self.latest is not None and self.core is not None:
                        self._period_limits = damping_period_limits_s(self.config, tuning,
                                                                      self.latest)
        if refusal is not None:
            # throttled per set of parameters changed: a flood of bad updates is not a flood
            # of log lines, and a different bad parameter is still reported at once
            changed = sorted(n for n in values if not values[n] == self.tuning.values.get(n))
            self.report("reconfigure/" + ",".join(changed),
                         f"reconfigure refused, previous values kept: {refusal}")
            return copy.deepcopy(self._last_dr_config) if self._last_dr_config else config
        if self._last_dr_config is not None:
            changed = {k: v for k, v in tuning.values.items() if old.values[k] != v}
            if changed:
                rospy.loginfo("panda_controller: reconfigured %s", changed)
        self._last_dr_config = copy.deepcopy(config)
        if self.config.law == "compliance":
            self.pub_profile.publish(String(tuning_description(tuning,
                                                               self.config.compliance_profile)))
        return config


def main():
    rospy.init_node(names.CONTROLLER_NODE)
    try:
        ControllerNode()
    except ValueError as exc:
        rospy.logfatal("panda_controller: bad parameter: %s", exc)
        raise SystemExit(1)
    rospy.spin()
