"""Messages the controller node publishes for RViz and bags (message classes only, no rospy).

* :func:`make_goal_marker`: the 6-DoF interactive marker of appendix A.1 (a box you drag with
  MOVE_ROTATE_3D, plus the three move-axis arrows and three rotate-axis rings of the
  interactive_markers tutorial's ``make6DofMarker``, which the thesis's ``RvizMarkers`` helper
  follows);
* :func:`region_markers`, :func:`path_line_marker`, :func:`arrow_marker`, :func:`text_marker`,
  :func:`point_marker`: the ``visualization_msgs/Marker`` pieces of ``/panda_sim/markers``;
* :func:`path_message`: the path as ``nav_msgs/Path``.

Frames: everything is in the robot's base frame (``frame_id`` argument).
"""
import math

import numpy as np
from geometry_msgs.msg import Point, Pose, PoseStamped, Quaternion, Vector3
from nav_msgs.msg import Path
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import InteractiveMarker, InteractiveMarkerControl, Marker

from panda_sim.features.workspace_regions import (BoxRegion, CylinderRegion, PolytopeRegion,
                                                  SphereRegion, UnionRegion)

COLORS = {
    "region": ColorRGBA(0.2, 0.6, 1.0, 0.15),
    "path": ColorRGBA(1.0, 0.8, 0.1, 0.9),
    "goal": ColorRGBA(0.1, 1.0, 0.3, 0.9),
    "detected": ColorRGBA(1.0, 0.2, 0.2, 0.9),
    "filtered": ColorRGBA(1.0, 0.6, 0.0, 0.9),
    "text": ColorRGBA(1.0, 1.0, 1.0, 0.95),
    "marker": ColorRGBA(0.5, 0.5, 0.5, 0.8),
}


def pose_msg(position_m, quat=None):
    """``geometry_msgs/Pose`` from a position and a ``numpy.quaternion`` (None: identity)."""
    p = Pose()
    p.position = Point(*[float(v) for v in position_m])
    if quat is None:
        p.orientation = Quaternion(0.0, 0.0, 0.0, 1.0)
    else:
        p.orientation = Quaternion(float(quat.x), float(quat.y), float(quat.z), float(quat.w))
    return p


def pose_stamped(frame_id, stamp, position_m, quat):
    msg = PoseStamped()
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp
    msg.pose = pose_msg(position_m, quat)
    return msg


def _marker(frame_id, stamp, ns, marker_id, kind, color):
    m = Marker()
    m.header.frame_id = frame_id
    m.header.stamp = stamp
    m.ns = ns
    m.id = marker_id
    m.type = kind
    m.action = Marker.ADD
    m.pose.orientation.w = 1.0
    m.color = color
    m.frame_locked = False
    return m


def _quat_z_to(axis):
    """Quaternion (x, y, z, w) rotating +z onto the unit vector ``axis``."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    z = np.array([0.0, 0.0, 1.0])
    c = float(np.dot(z, a))
    if c < -1.0 + 1e-12:
        return Quaternion(1.0, 0.0, 0.0, 0.0)
    v = np.cross(z, a)
    w = 1.0 + c
    n = math.sqrt(w * w + float(v @ v))
    return Quaternion(v[0] / n, v[1] / n, v[2] / n, w / n)


def region_markers(region, frame_id, stamp, ns="region", first_id=0):
    """Translucent shapes for a workspace region (a union: one per piece; a polytope: its
    vertices as points, RViz has no polytope shape)."""
    out = []
    pieces = region.pieces if isinstance(region, UnionRegion) else (region,)
    for i, piece in enumerate(pieces):
        mid = first_id + i
        if isinstance(piece, SphereRegion):
            m = _marker(frame_id, stamp, ns, mid, Marker.SPHERE, COLORS["region"])
            m.pose.position = Point(*piece.center_m.tolist())
            d = 2.0 * piece.radius_m
            m.scale = Vector3(d, d, d)
        elif isinstance(piece, BoxRegion):
            m = _marker(frame_id, stamp, ns, mid, Marker.CUBE, COLORS["region"])
            m.pose.position = Point(*(0.5 * (piece.min_m + piece.max_m)).tolist())
            m.scale = Vector3(*(piece.max_m - piece.min_m).tolist())
        elif isinstance(piece, CylinderRegion):
            m = _marker(frame_id, stamp, ns, mid, Marker.CYLINDER, COLORS["region"])
            m.pose.position = Point(*piece.center_m.tolist())
            m.pose.orientation = _quat_z_to(piece.axis)
            d = 2.0 * piece.radius_m
            m.scale = Vector3(d, d, piece.height_m)
        elif isinstance(piece, PolytopeRegion):
            m = _marker(frame_id, stamp, ns, mid, Marker.SPHERE_LIST, COLORS["region"])
            m.points = [Point(*v) for v in piece.vertices_m.tolist()]
            m.scale = Vector3(0.02, 0.02, 0.02)
        else:
            continue
        out.append(m)
    return out


def path_line_marker(points_m, frame_id, stamp, ns="path", marker_id=0):
    m = _marker(frame_id, stamp, ns, marker_id, Marker.LINE_STRIP, COLORS["path"])
    m.scale.x = 0.004
    m.points = [Point(*p) for p in np.asarray(points_m).tolist()]
    return m


def path_message(points_m, frame_id, stamp):
    """``nav_msgs/Path`` through ``points_m`` (orientation left at identity: a path holds the
    goal orientation fixed)."""
    msg = Path()
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp
    for p in np.asarray(points_m).tolist():
        ps = PoseStamped()
        ps.header = msg.header
        ps.pose = pose_msg(p)
        msg.poses.append(ps)
    return msg


def arrow_marker(start_m, vector_m, frame_id, stamp, ns, marker_id, color):
    """An arrow from ``start_m`` along ``vector_m``; a zero vector deletes it."""
    m = _marker(frame_id, stamp, ns, marker_id, Marker.ARROW, color)
    if float(np.linalg.norm(vector_m)) < 1e-6 or not np.all(np.isfinite(vector_m)):
        m.action = Marker.DELETE
        return m
    start = np.asarray(start_m, dtype=float)
    m.points = [Point(*start.tolist()), Point(*(start + np.asarray(vector_m)).tolist())]
    m.scale = Vector3(0.01, 0.02, 0.03)  # shaft diameter, head diameter, head length
    return m


def point_marker(position_m, frame_id, stamp, ns, marker_id, color, diameter_m=0.025):
    m = _marker(frame_id, stamp, ns, marker_id, Marker.SPHERE, color)
    m.pose.position = Point(*[float(v) for v in position_m])
    m.scale = Vector3(diameter_m, diameter_m, diameter_m)
    return m


def text_marker(position_m, text, frame_id, stamp, ns="mode", marker_id=0, height_m=0.05):
    m = _marker(frame_id, stamp, ns, marker_id, Marker.TEXT_VIEW_FACING, COLORS["text"])
    m.pose.position = Point(*[float(v) for v in position_m])
    m.scale.z = height_m
    m.text = text
    return m


def make_goal_marker(name, frame_id, position_m, quat, scale_m=0.2, description="EE goal"):
    """The 6-DoF MOVE_ROTATE_3D interactive marker of appendix A.1 at a pose."""
    im = InteractiveMarker()
    im.header.frame_id = frame_id
    im.name = name
    im.description = description
    im.scale = float(scale_m)
    im.pose = pose_msg(position_m, quat)

    box = Marker()
    box.type = Marker.CUBE
    box.scale = Vector3(0.45 * scale_m, 0.45 * scale_m, 0.45 * scale_m)
    box.color = COLORS["marker"]
    body = InteractiveMarkerControl()
    body.always_visible = True
    body.interaction_mode = InteractiveMarkerControl.MOVE_ROTATE_3D
    body.markers.append(box)
    im.controls.append(body)

    for axis, (x, y, z) in (("x", (1.0, 0.0, 0.0)), ("y", (0.0, 0.0, 1.0)),
                            ("z", (0.0, 1.0, 0.0))):
        n = math.sqrt(0.5)
        for mode, kind in (("rotate", InteractiveMarkerControl.ROTATE_AXIS),
                           ("move", InteractiveMarkerControl.MOVE_AXIS)):
            c = InteractiveMarkerControl()
            c.orientation = Quaternion(x * n, y * n, z * n, n)
            c.name = f"{mode}_{axis}"
            c.interaction_mode = kind
            c.orientation_mode = InteractiveMarkerControl.FIXED
            im.controls.append(c)
    return im
