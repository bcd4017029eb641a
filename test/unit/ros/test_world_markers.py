"""The world as RViz and tf see it: one latched cube per obstacle in the given frame, the
objects' markers again at their current poses while a dynamic box is in the world, and a
static transform from ``world`` to each robot's base (publishers stubbed: no master)."""
from threading import Lock
from types import SimpleNamespace

import pytest
import rospy
from visualization_msgs.msg import Marker

from panda_sim.ros import world_markers
from panda_sim.ros.world_markers import OBJECT_MARKER_RATE_HZ, ObstacleMarkers, broadcast_bases


class Recorder:
    def __init__(self, *args, **kwargs):
        self.args, self.kwargs, self.sent = args, kwargs, []

    def publish(self, msg):
        self.sent.append(msg)

    def sendTransform(self, transforms):
        self.sent.append(transforms)


@pytest.fixture
def ros(monkeypatch):
    timers = []
    monkeypatch.setattr(world_markers.rospy, "Publisher", Recorder)
    monkeypatch.setattr(world_markers.rospy, "Timer",
                        lambda period, callback: timers.append((period, callback)))
    monkeypatch.setattr(world_markers, "StaticTransformBroadcaster", Recorder)
    return timers


def _box(name, dynamic=False):
    return SimpleNamespace(name=name, position_m=(0.5, 0.0, 0.1), orientation_xyzw=(0, 0, 0, 1),
                           size_m=(0.2, 0.3, 0.02), dynamic=dynamic)


def _context():
    return SimpleNamespace(lock=Lock(), clock=SimpleNamespace(stamp=lambda: rospy.Time(7, 0)))


def test_static_obstacles_are_latched_cubes_published_once(ros):
    world = SimpleNamespace(obstacles=[(_box("table"), 1), (_box("wall"), 2)])
    markers = ObstacleMarkers(_context(), world, "panda_link0")
    assert markers.pub.kwargs["latch"] and markers.pub.args[1].__name__ == "MarkerArray"
    (sent,) = markers.pub.sent
    assert [(m.id, m.text, m.type, m.header.frame_id) for m in sent.markers] == [
        (0, "table", Marker.CUBE, "panda_link0"), (1, "wall", Marker.CUBE, "panda_link0")]
    m = sent.markers[0]
    assert (m.scale.x, m.scale.y, m.scale.z) == (0.2, 0.3, 0.02)
    assert (m.pose.position.x, m.pose.orientation.w) == (0.5, 1)
    assert ros == []


def test_a_dynamic_box_is_published_again_at_its_pose(ros):
    poses = [None, ((0.4, 0.1, 0.3), (0.0, 0.0, 1.0, 0.0))]
    world = SimpleNamespace(obstacles=[(_box("table"), 1), (_box("cube", dynamic=True), 2)],
                            obstacle_poses=lambda: poses)
    markers = ObstacleMarkers(_context(), world, "world")
    ((period, callback),) = ros
    assert period.to_sec() == pytest.approx(1.0 / OBJECT_MARKER_RATE_HZ)
    callback(None)
    table, cube = markers.pub.sent[-1].markers
    assert len(markers.pub.sent) == 2 and cube.header.stamp == rospy.Time(7, 0)
    assert (cube.pose.position.x, cube.pose.position.y, cube.pose.orientation.z) == (0.4, 0.1, 1.0)
    assert table.pose.position.x == 0.5   # a static body keeps its pose


def test_each_robots_base_is_a_static_transform_from_world(ros):
    robots = [SimpleNamespace(prefix="", arm=SimpleNamespace(base_position_m=(0.0, 0.0, 0.0))),
              SimpleNamespace(prefix="right/",
                              arm=SimpleNamespace(base_position_m=(0.0, 1.0, 0.0)))]
    (transforms,) = broadcast_bases(robots).sent
    assert [(t.header.frame_id, t.child_frame_id) for t in transforms] == [
        ("world", "panda_link0"), ("world", "right/panda_link0")]
    assert transforms[1].transform.translation.y == 1.0
    assert transforms[1].transform.rotation.w == 1.0
