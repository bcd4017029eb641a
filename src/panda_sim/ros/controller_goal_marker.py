"""The controller node's interactive goal marker (appendix A.1): the server ``basic_control``
with its one marker at the EE, a goal taken on release (or while dragging, with
``~goal_on_drag``) through the node's goal frames and its core's ``request_goal``; a refused
or clamped goal puts the marker back where the goal is.
"""
import numpy as np
import rospy
from interactive_markers.interactive_marker_server import InteractiveMarkerServer
from visualization_msgs.msg import InteractiveMarkerFeedback

from panda_sim.model.pose_math import pose_from_transform
from panda_sim.ros import controller_markers as viz

#: Name of the interactive marker server (appendix A.1) and of its one marker.
MARKER_SERVER = "basic_control"
MARKER_NAME = "ee_goal"


class GoalMarker:
    """The marker of ``node`` (its lock, core, latest state, goal frames and report), made at
    the EE pose ``T_base_ee``."""

    def __init__(self, node, T_base_ee):
        self.node = node
        cfg = node.config
        self.server = InteractiveMarkerServer(MARKER_SERVER)
        pose = pose_from_transform(T_base_ee)
        self.server.insert(viz.make_goal_marker(MARKER_NAME, cfg.base_frame, pose.position_m,
                                                pose.orientation_quat, cfg.marker_scale_m),
                           self._on_feedback)
        self.server.applyChanges()

    def _on_feedback(self, fb):
        node = self.node
        take = fb.event_type == InteractiveMarkerFeedback.MOUSE_UP or (
            node.config.goal_on_drag and fb.event_type == InteractiveMarkerFeedback.POSE_UPDATE)
        p, q = fb.pose.position, fb.pose.orientation
        if (fb.event_type == InteractiveMarkerFeedback.POSE_UPDATE
                and not np.all(np.isfinite([p.x, p.y, p.z, q.x, q.y, q.z, q.w]))):
            # the marker server has stored (and sent to RViz) the NaN/inf pose: put it back
            node.report("goal/not_finite_drag", "marker dragged to a non-finite pose; put "
                        "back on the goal")
            self._restore()
        if not take:
            return
        final = fb.event_type == InteractiveMarkerFeedback.MOUSE_UP
        try:
            try:
                position, orientation = node.goal_frames.to_base(fb.header, fb.pose)
            except ValueError as exc:
                node.report("goal/frame", f"goal refused, previous goal kept: {exc}")
                return
            with node.lock:
                if node.core is None:
                    node.report("goal/early", "goal refused: no robot state yet")
                    return
                here = None if node.latest is None else node.latest.position_m
                result = node.core.request_goal(position, orientation, here)
                goal_q = node.core.goal_orientation_quat
                goal_p = node.core.final_goal_position_m
        except Exception as exc:  # malformed feedback must not kill the server's thread
            node.report("goal/malformed", f"goal refused, previous goal kept: {exc}")
            return
        if not result.accepted:
            node.report("goal/refused", result.message)
        elif result.message and final:
            node.report("goal/changed", result.message, level=rospy.logwarn)
        elif final:
            rospy.loginfo("panda_controller: new goal [%.4f, %.4f, %.4f] m", *result.position_m)
        if final and (not result.accepted or result.clamped):
            self.move(goal_p, goal_q)

    def _restore(self):
        with self.node.lock:
            core = self.node.core
            if core is None:
                return
            position_m, quat = core.final_goal_position_m, core.goal_orientation_quat
        self.move(position_m, quat)

    def move(self, position_m, quat):
        self.server.setPose(MARKER_NAME, viz.pose_msg(position_m, quat))
        self.server.applyChanges()
