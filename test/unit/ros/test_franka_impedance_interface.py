"""The impedance interface's pieces without a master: the dynamic_reconfigure set it serves is
the compliance law's declaration, and its goals in any frame tf2 knows come out in the base
frame (a known transform set by hand; an unknown frame refused with tf2's reason)."""
import numpy as np
import pytest
import rospy
from geometry_msgs.msg import Pose, TransformStamped
from std_msgs.msg import Header

from panda_sim.features import cartesian_impedance as ci
from panda_sim.ros import franka_impedance_interface as fii


@pytest.fixture
def frames(monkeypatch):
    monkeypatch.setattr(fii.tf2_ros, "TransformListener", lambda buffer: None)
    buffer = fii.tf2_ros.Buffer
    monkeypatch.setattr(fii.tf2_ros, "Buffer", lambda: buffer(debug=False))   # no service
    monkeypatch.setattr(rospy.rostime, "_rostime_initialized", True)   # wall time, no node
    return fii.GoalFrames("panda_link0")


def _pose(x, y, z):
    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = x, y, z
    pose.orientation.w = 1.0
    return pose


def test_a_goal_in_the_base_frame_or_none_is_taken_as_it_is(frames):
    for frame in ("", "panda_link0", "/panda_link0"):
        position, q = frames.to_base(Header(frame_id=frame), _pose(0.3, 0.0, 0.5))
        assert position == [0.3, 0.0, 0.5] and q == np.quaternion(1, 0, 0, 0)


def test_a_goal_in_another_frame_goes_through_tf2(frames):
    t = TransformStamped()
    t.header.frame_id, t.child_frame_id = "panda_link0", "table"
    t.header.stamp = rospy.Time(10)
    t.transform.translation.z = 0.2
    t.transform.rotation.z, t.transform.rotation.w = 1.0, 0.0   # 180 degrees about z
    frames.buffer.set_transform(t, "test")
    position, q = frames.to_base(Header(frame_id="table", stamp=rospy.Time(10)),
                                 _pose(0.1, 0.0, 0.0))
    np.testing.assert_allclose(position, [-0.1, 0.0, 0.2], atol=1e-12)
    np.testing.assert_allclose([q.w, q.z], [0.0, 1.0], atol=1e-12)
    with pytest.raises(ValueError, match="no transform from 'nowhere' to 'panda_link0'"):
        frames.to_base(Header(frame_id="nowhere", stamp=rospy.Time(10)), _pose(0, 0, 0))


def test_the_dynamic_reconfigure_set_is_the_laws_declaration():
    from panda_sim.cfg import compliance_paramConfig as cfg
    for name, (default, low, high, _unit) in ci.COMPLIANCE_PARAMETERS.items():
        assert (cfg.defaults[name], cfg.min[name], cfg.max[name]) == (default, low, high)
    assert set(cfg.defaults) == set(ci.COMPLIANCE_PARAMETERS)
