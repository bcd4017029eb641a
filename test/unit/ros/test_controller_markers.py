"""The controller node's RViz and bag messages: one translucent shape per region piece (a
polytope as its vertices), the path as a line and as nav_msgs/Path, an arrow deleted when its
vector vanishes, and the 6-DoF goal marker of appendix A.1."""
import numpy as np
import pytest
import quaternion  # noqa: F401 - registers np.quaternion
import rospy
from visualization_msgs.msg import InteractiveMarkerControl, Marker

from panda_sim.features.workspace_regions import (BoxRegion, CylinderRegion, PolytopeRegion,
                                                  SphereRegion, UnionRegion)
from panda_sim.ros import controller_markers as cm

STAMP = rospy.Time(3, 0)


def test_each_region_piece_is_its_shape_in_the_base_frame():
    union = UnionRegion([SphereRegion([0.3, 0.0, 0.5], 0.2),
                         BoxRegion([0.0, -0.1, 0.0], [0.4, 0.1, 0.2]),
                         CylinderRegion([0.3, 0.0, 0.4], 0.1, 0.3, axis=[1.0, 0.0, 0.0])])
    sphere, box, cylinder = cm.region_markers(union, "panda_link0", STAMP, first_id=5)
    assert [m.id for m in (sphere, box, cylinder)] == [5, 6, 7]
    assert (sphere.type, sphere.scale.x, sphere.pose.position.z) == (Marker.SPHERE, 0.4, 0.5)
    assert box.type == Marker.CUBE
    assert (box.pose.position.x, box.scale.x, box.scale.y) == (0.2, 0.4, pytest.approx(0.2))
    assert (cylinder.type, cylinder.scale.z) == (Marker.CYLINDER, 0.3)
    # the cylinder's +z turned onto the x axis
    q = cylinder.pose.orientation
    rotated = np.quaternion(q.w, q.x, q.y, q.z) * np.quaternion(0, 0, 0, 1) * \
        np.quaternion(q.w, -q.x, -q.y, -q.z)
    np.testing.assert_allclose([rotated.x, rotated.y, rotated.z], [1.0, 0.0, 0.0], atol=1e-12)
    assert all(m.header.frame_id == "panda_link0" and m.header.stamp == STAMP
               for m in (sphere, box, cylinder))


def test_a_polytope_is_drawn_as_its_vertices():
    cube = PolytopeRegion([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]],
                          [1, 1, 1, 1, 1, 1])
    (m,) = cm.region_markers(cube, "base", STAMP)
    assert m.type == Marker.SPHERE_LIST and len(m.points) == 8
    assert {(p.x, p.y, p.z) for p in m.points} == {(x, y, z) for x in (-1.0, 1.0)
                                                   for y in (-1.0, 1.0) for z in (-1.0, 1.0)}


def test_the_path_as_a_line_and_as_a_nav_path():
    points = [[0.3, 0.0, 0.5], [0.3, 0.1, 0.5], [0.3, 0.1, 0.6]]
    line = cm.path_line_marker(points, "base", STAMP)
    assert line.type == Marker.LINE_STRIP and [p.y for p in line.points] == [0.0, 0.1, 0.1]
    path = cm.path_message(points, "base", STAMP)
    assert [ps.pose.position.z for ps in path.poses] == [0.5, 0.5, 0.6]
    assert all(ps.header.frame_id == "base" and ps.pose.orientation.w == 1.0
               for ps in path.poses)


def test_an_arrow_along_its_vector_and_deleted_when_it_vanishes():
    color = cm.COLORS["detected"]
    arrow = cm.arrow_marker([0.3, 0.0, 0.5], [0.0, 0.0, -0.1], "base", STAMP, "force", 1, color)
    assert arrow.action == Marker.ADD
    assert [(p.x, p.y, p.z) for p in arrow.points] == [(0.3, 0.0, 0.5), (0.3, 0.0, 0.4)]
    for vector in ([0.0, 0.0, 0.0], [np.nan, 0.0, 1.0]):
        gone = cm.arrow_marker([0.3, 0.0, 0.5], vector, "base", STAMP, "force", 1, color)
        assert gone.action == Marker.DELETE and gone.points == []


def test_text_point_and_pose_messages():
    text = cm.text_marker([0.0, 0.0, 1.0], "TRACKING", "base", STAMP)
    assert (text.type, text.text, text.scale.z) == (Marker.TEXT_VIEW_FACING, "TRACKING", 0.05)
    point = cm.point_marker([0.1, 0.2, 0.3], "base", STAMP, "goal", 2, cm.COLORS["goal"])
    assert (point.pose.position.y, point.scale.x) == (0.2, 0.025)
    stamped = cm.pose_stamped("base", STAMP, [1, 2, 3], np.quaternion(0.0, 1.0, 0.0, 0.0))
    assert (stamped.pose.position.z, stamped.pose.orientation.x) == (3.0, 1.0)


def test_the_goal_marker_has_the_box_and_six_axis_controls():
    im = cm.make_goal_marker("goal", "panda_link0", [0.3, 0.0, 0.5], None, scale_m=0.2)
    body, *axes = im.controls
    assert body.interaction_mode == InteractiveMarkerControl.MOVE_ROTATE_3D and body.always_visible
    assert body.markers[0].scale.x == pytest.approx(0.09)
    assert sorted(c.name for c in axes) == ["move_x", "move_y", "move_z", "rotate_x", "rotate_y",
                                            "rotate_z"]
    assert (im.pose.position.x, im.pose.orientation.w, im.scale) == (0.3, 1.0, 0.2)
