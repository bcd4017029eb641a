"""What the controller node publishes of its steps (:mod:`panda_sim.ros.controller_node`):
``~events`` (each also logged, stamped with the robot's time), ``~goal``, ``~force/detected``
and ``~force/filtered`` at ``~status_rate_hz``, the law's latched ``~<law>/mode``, the
MarkerArray at ``~marker_rate_hz``, the console line every ``~console_period_s``, and the
latched ``~path`` and compliance ``~profile``. Every period is robot time; 0 turns an output off.
"""
import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped, WrenchStamped
from nav_msgs.msg import Path
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from panda_sim.features.controller.controller_config import tuning_description
from panda_sim.model import interface_names as names
from panda_sim.model.throttle import PeriodGate
from panda_sim.ros import controller_markers as viz


class ControllerOutputs:
    """The node's publishers and what it publishes of a step's result."""

    def __init__(self, cfg, law_type, path_points):
        self.config = cfg
        self.law_type = law_type  # the tracking law's class: its name in the mode text
        self.path_points = path_points
        self.path_check_text = ""   # said again when the path starts (a late recorder)
        self._last_mode = None
        self._every_status = PeriodGate.from_rate_hz(cfg.status_rate_hz, zero_period_due=False)
        self._every_markers = PeriodGate.from_rate_hz(cfg.marker_rate_hz, zero_period_due=False)
        self._every_console = PeriodGate(cfg.console_period_s, zero_period_due=False)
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

    def event(self, time_s, text, level=rospy.loginfo):
        """An event, stamped with the robot's time: ``[t=12.345 s] path started ...``."""
        text = f"[t={time_s:.3f} s] {text}"
        level("panda_controller: %s", text)
        self.pub_events.publish(String(text))

    def forget_mode(self):
        """The next step's mode is published again (the controller started over)."""
        self._last_mode = None

    def path(self, stamp):
        self.pub_path.publish(viz.path_message(self.path_points, self.config.base_frame, stamp))

    def profile(self, tuning):
        """The compliance profile's description, with ``tuning``'s gains (compliance only)."""
        if self.config.law == "compliance":
            self.pub_profile.publish(String(tuning_description(tuning,
                                                               self.config.compliance_profile)))

    def after_step(self, snap, r, core):
        """Publish what is due of the step ``r`` of ``core`` at the state ``snap``."""
        for e in r.events:
            warn = "SAFETY_STOP" in e or "FAULT" in e or "settled" in e
            self.event(snap.time_s, e, rospy.logwarn if warn else rospy.loginfo)
            if e.startswith("path started (lap 1,") and self.path_check_text:
                rospy.loginfo(self.path_check_text)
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
            self.pub_markers.publish(self.markers(snap, r, core))
        if self._every_console(t):
            self.console(snap, r, core)

    def markers(self, snap, r, core):
        frame, stamp = self.config.base_frame, snap.stamp
        x = snap.position_m
        out = MarkerArray()
        if core.region is not None:
            out.markers.extend(viz.region_markers(core.region, frame, stamp))
        if self.path_points is not None:
            out.markers.append(viz.path_line_marker(self.path_points, frame, stamp))
        out.markers.append(viz.point_marker(r.goal_position_m, frame, stamp, "goal", 0,
                                            viz.COLORS["goal"]))
        k = self.config.force_arrow_mpn
        out.markers.append(viz.arrow_marker(x, k * r.detected_force_n, frame, stamp,
                                            "force_detected", 0, viz.COLORS["detected"]))
        out.markers.append(viz.arrow_marker(x, k * r.filtered_force_n, frame, stamp,
                                            "force_filtered", 0, viz.COLORS["filtered"]))
        out.markers.append(viz.text_marker(x + np.array([0.0, 0.0, 0.12]),
                                           self.mode_text(r, core), frame, stamp))
        return out

    def mode_text(self, r, core):
        if r.mode is None:
            text = self.law_type.name
        else:
            text = r.mode.upper() + ("" if self.config.law == "admittance"
                                     else f" ({self.config.compliance_profile})")
        runner = core.runner
        if runner is not None:
            text += f"  path {runner.phase} {runner.t_s:.1f}/{runner.path.duration_s:g} s"
        return text

    def console(self, snap, r, core):
        x = snap.position_m
        err_mm = 1e3 * float(np.linalg.norm(r.goal_position_m - x))
        f = float(np.linalg.norm(r.detected_force_n))
        rospy.loginfo("panda_controller: t=%8.3f s  EE [%.4f %.4f %.4f] m  goal [%.4f %.4f %.4f] m"
                      "  |e| %.1f mm  |f| %.1f N  %s", snap.time_s, *x, *r.goal_position_m,
                      err_mm, f, self.mode_text(r, core))
