import numpy as np
import pytest

from panda_sim.sim.body_wrench import BodyNames, WrenchSchedule

LUMPED = {"panda_link6": "panda_link6", "panda_link7": "panda_link7", "panda_link8": "panda_link7",
          "panda_hand": "panda_link7"}
DT = 1e-3


def rot_z(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


@pytest.fixture
def schedule():
    return WrenchSchedule(BodyNames(LUMPED, "panda"))


def apply(schedule, body="panda::panda_link7", frame="", point=(0, 0, 0), force=(0, 0, -100.0),
          torque=(0, 0, 0), start=0.0, duration=1.0, now=0.0, rotation=None):
    return schedule.apply(body, frame, point, force, torque, start, duration, now,
                          rotation or (lambda b: np.eye(3)))


def steps_applied(schedule, t0, t1):
    n = 0
    for k in range(int(round((t1 - t0) / DT))):
        if "panda_link7" in schedule.active(t0 + k * DT, DT):
            n += 1
    return n


def test_gazebo_and_urdf_names_resolve_to_the_lumped_body():
    names = BodyNames(LUMPED, "panda")
    assert names.resolve("panda::panda_link7") == "panda_link7"
    assert names.resolve("panda_hand") == "panda_link7"
    assert names.resolve("panda::panda_hand") == "panda_link7"
    assert names.resolve("other::panda_link7") is None
    assert names.resolve("panda::elbow") is None


def test_wrench_acts_from_start_for_its_duration(schedule):
    res = apply(schedule, start=1.0, duration=1.0, now=0.5)
    assert res.success
    assert steps_applied(schedule, 0.5, 1.0) == 0
    assert steps_applied(schedule, 1.0, 3.0) == 1000
    assert len(schedule) == 0


def test_start_in_the_past_means_now_and_negative_duration_means_until_cleared(schedule):
    assert apply(schedule, start=0.0, duration=-1.0, now=5.0).success
    assert steps_applied(schedule, 5.0, 7.0) == 2000
    assert schedule.clear("panda::panda_link7") == 1
    assert steps_applied(schedule, 7.0, 7.1) == 0


def test_zero_duration_does_nothing_and_a_short_one_acts_for_one_step(schedule):
    assert apply(schedule, duration=0.0).success
    assert len(schedule) == 0
    assert apply(schedule, duration=1e-4).success
    assert steps_applied(schedule, 0.0, 0.01) == 1


def test_wrenches_on_one_body_add_up(schedule):
    apply(schedule, force=(10, 0, 0))
    apply(schedule, body="panda_hand", force=(0, 5, 0))
    f, t = schedule.active(0.0, DT)["panda_link7"]
    np.testing.assert_allclose(f, [10, 5, 0])


def test_reference_frame_rotates_and_reference_point_adds_its_moment(schedule):
    res = apply(schedule, frame="panda::panda_link6", force=(10, 0, 0), point=(0, 0, 0.1),
                rotation=lambda body: rot_z(np.pi / 2))
    assert res.success
    np.testing.assert_allclose(res.wrench.force_n, [0, 10, 0], atol=1e-12)
    # offset (0, 0, 0.1) x force (0, 10, 0) = (-1, 0, 0) Nm
    np.testing.assert_allclose(res.wrench.torque_nm, [-1.0, 0, 0], atol=1e-12)


@pytest.mark.parametrize("kwargs,needle", [
    (dict(body="panda::elbow"), "does not exist"),
    (dict(force=(0, float("nan"), 0)), "finite"),
    (dict(duration=float("inf")), "finite"),
    (dict(frame="kitchen"), "reference_frame"),
])
def test_bad_requests_are_refused_and_change_nothing(schedule, kwargs, needle):
    res = apply(schedule, **kwargs)
    assert not res.success and needle in res.status_message
    assert len(schedule) == 0


def test_clear_unknown_body(schedule):
    assert schedule.clear("panda::elbow") is None
