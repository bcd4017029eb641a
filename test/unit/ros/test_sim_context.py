"""The simulator's shared clock and rejections: stamps are simulated time under /use_sim_time
and the pacer's due time in real time, a request's stamp converted to simulated seconds, the
ages of stamps, rejections counted and logged throttled per kind (ROS time stubbed: no
master)."""
from types import SimpleNamespace

import pytest
import rospy

from panda_sim.ros import sim_context
from panda_sim.ros.sim_context import Rejections, SimClock

NOW = rospy.Time(1000, 0)


@pytest.fixture(autouse=True)
def ros_now(monkeypatch):
    monkeypatch.setattr(sim_context.rospy.Time, "now", staticmethod(lambda: NOW))
    monkeypatch.setattr(sim_context.time, "monotonic", lambda: 50.0)


def test_under_sim_time_stamps_and_requests_are_simulated_time():
    clock = SimClock(SimpleNamespace(sim_time_s=12.5), use_sim_time=True)
    assert clock.stamp() == rospy.Time.from_sec(12.5)
    assert clock.to_sim_s(rospy.Time.from_sec(14.0)) == 14.0
    assert clock.to_sim_s(rospy.Time(0)) == 0.0          # zero: now
    assert clock.wall_age_s(rospy.Time(5)) is None
    assert clock.stamp_age_s(rospy.Time.from_sec(12.0), 12.5, None) == pytest.approx(0.5)


def test_in_real_time_a_request_is_an_offset_from_now_and_a_stamp_ages_on_the_wall():
    clock = SimClock(SimpleNamespace(sim_time_s=12.5), use_sim_time=False)
    assert clock.stamp() == NOW                        # not pacing yet: now
    assert clock.to_sim_s(NOW + rospy.Duration(2.0)) == pytest.approx(14.5)
    assert clock.wall_age_s(NOW - rospy.Duration(0.25)) == pytest.approx(0.25)
    assert clock.wall_age_s(rospy.Time(0)) is None
    assert clock.stamp_age_s(rospy.Time(999), 12.5, 0.3) == 0.3


def test_a_paced_clock_stamps_the_wall_time_its_step_was_due():
    clock = SimClock(SimpleNamespace(sim_time_s=1.0), use_sim_time=False)
    # ROS time 1000 s at monotonic 50 s: a step due at monotonic 49.9 s is stamped 999.9 s
    clock.follow(SimpleNamespace(wall_time_of_last_step=lambda: 49.9))
    assert clock.stamp().to_sec() == pytest.approx(999.9)
    clock.follow(None)
    assert clock.stamp() == NOW


def test_rejections_are_counted_and_logged_throttled_per_kind(monkeypatch):
    logged = []
    monkeypatch.setattr(sim_context.rospy, "logerr", lambda *args: logged.append(args))
    rejections = Rejections(period_s=2.0)
    for _ in range(3):
        rejections.reject("joint_command", "NaN in position")
    rejections.reject("apply_body_wrench", "no body")
    assert rejections.counts() == {"joint_command": 3, "apply_body_wrench": 1}
    assert [args[1] for args in logged] == ["joint_command", "apply_body_wrench"]
    assert logged[0][2] == "NaN in position" and logged[0][3] == ""
