"""franka_ros's interface of one arm: franka_control's services registered under the robot's
root, each refused with libfranka's string while a controller runs (nothing changed), a bad
request refused with its reason, a good one applied; the TF messages of F_T_EE and EE_T_K
(rospy's publishers and services and tf2's broadcaster stubbed: no master)."""
import threading
from types import SimpleNamespace

import numpy as np
import pytest

from panda_sim.model import interface_names as names
from panda_sim.model import robot_modes
from panda_sim.ros import franka_ros_interface as fri
from panda_sim.sim import franka_state as fs
from panda_sim.srv import (SetCartesianImpedanceRequest, SetCartesianImpedanceResponse,
                           SetEEFrameRequest, SetEEFrameResponse)


@pytest.fixture
def franka():
    """The interface's service side (object.__new__: no publishers), robot mode ``IDLE``."""
    f = object.__new__(fri.FrankaRosInterface)
    f.rejected = []
    f.context = SimpleNamespace(lock=threading.Lock(),
                                reject=lambda kind, message: f.rejected.append((kind, message)))
    f.sim = SimpleNamespace(robot=SimpleNamespace(status=SimpleNamespace(
        robot_mode=robot_modes.IDLE)))
    f.prefix = "robot1/"
    f.frames = fs.FrankaFrames()
    return f


def _ee_request(T):
    return SetEEFrameRequest(F_T_EE=np.asarray(T).flatten(order="F").tolist())


def test_every_franka_control_service_is_served_under_the_robots_root(monkeypatch):
    served = {}
    monkeypatch.setattr(fri.rospy, "Publisher", lambda *args, **kwargs: None)
    monkeypatch.setattr(fri.rospy, "Service", lambda name, srv, cb: served.update({name: srv}))
    monkeypatch.setattr(fri.tf2_ros, "TransformBroadcaster", lambda: None)
    booked = []
    manager = SimpleNamespace(book=SimpleNamespace(add_exclusive=lambda *a: booked.append(a)))
    setup = SimpleNamespace(franka_controller=names.CARTESIAN_IMPEDANCE_CONTROLLER,
                            estimator=SimpleNamespace(force_sign=1.0),
                            franka_state_publish_rate_hz=30.0)
    sim_arm = SimpleNamespace(model=SimpleNamespace(ee_tcp=False))
    robot = names.RobotNames("robot1")
    f = fri.FrankaRosInterface(None, sim_arm, robot, "robot1/", manager, setup)
    assert set(served) == {robot.franka_control(n) for n in names.FRANKA_CONTROL_SERVICES}
    assert booked[0][:2] == (names.CARTESIAN_IMPEDANCE_CONTROLLER,
                             fri.CONTROLLER_TYPES[names.CARTESIAN_IMPEDANCE_CONTROLLER])
    assert f.frame["k_frame"] == "robot1/" + names.K_FRAME
    assert f.state.header.frame_id == "robot1/" + names.BASE_FRAME
    assert f.js.name[0] == "robot1/panda_joint1" and len(f.js_d.name) == 7


def test_a_service_is_refused_with_libfrankas_string_while_a_controller_runs(franka):
    franka.sim.robot.status.robot_mode = robot_modes.MOVE
    before = franka.frames.F_T_EE.copy()
    answer = franka._serve("set_EE_frame", SetEEFrameResponse, franka._set_ee_frame,
                           _ee_request(np.eye(4)))
    assert not answer.success and answer.error == fs.not_idle_error("set_EE_frame")
    assert answer.error.startswith("libfranka: Set NE to EE command rejected")
    assert np.array_equal(franka.frames.F_T_EE, before)
    assert franka.rejected == [("franka_control/set_EE_frame", "robot1/" + answer.error)]


def test_set_ee_frame_sets_the_transform_and_a_bad_one_changes_nothing(franka):
    T = np.eye(4)
    T[:3, 3] = [0.0, 0.0, 0.2]
    answer = franka._serve("set_EE_frame", SetEEFrameResponse, franka._set_ee_frame,
                           _ee_request(T))
    assert answer.success and answer.error == ""
    assert np.allclose(franka.frames.F_T_EE, T)
    bad = SetEEFrameRequest(F_T_EE=[1.0] * 16)
    answer = franka._serve("set_EE_frame", SetEEFrameResponse, franka._set_ee_frame, bad)
    assert not answer.success
    assert answer.error.startswith("set_EE_frame: F_T_EE must be a homogeneous transform")
    assert answer.error.endswith("; nothing changed")
    assert np.allclose(franka.frames.F_T_EE, T)


def test_cartesian_stiffness_is_stored_only_when_six_finite_values_at_least_zero(franka):
    k = [100.0, 200.0, 300.0, 10.0, 20.0, 30.0]
    for bad in ([1.0] * 5, k[:5] + [-1.0], k[:5] + [float("nan")]):
        answer = franka._serve("set_cartesian_impedance", SetCartesianImpedanceResponse,
                               franka._set_cartesian_impedance,
                               SetCartesianImpedanceRequest(cartesian_stiffness=bad))
        assert not answer.success and "cartesian_stiffness must be 6 finite" in answer.error
    assert not np.allclose(franka.frames.cartesian_stiffness, k)
    answer = franka._serve("set_cartesian_impedance", SetCartesianImpedanceResponse,
                           franka._set_cartesian_impedance,
                           SetCartesianImpedanceRequest(cartesian_stiffness=k))
    assert answer.success and np.allclose(franka.frames.cartesian_stiffness, k)


def test_a_transform_message_carries_the_translation_and_the_rotations_quaternion():
    T = np.eye(4)
    T[:3, :3] = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]   # 90 deg about z
    T[:3, 3] = [0.1, -0.2, 0.3]
    t = fri._transform_msg("robot1/panda_link8", "robot1/panda_EE", T, "stamp")
    assert (t.header.frame_id, t.child_frame_id) == ("robot1/panda_link8", "robot1/panda_EE")
    assert t.header.stamp == "stamp"
    tr, r = t.transform.translation, t.transform.rotation
    assert [tr.x, tr.y, tr.z] == pytest.approx([0.1, -0.2, 0.3])
    half = np.sqrt(0.5)
    assert r.z * r.w == pytest.approx(0.5)   # +90 deg (q and -q alike)
    assert [abs(r.x), abs(r.y), abs(r.z), abs(r.w)] == pytest.approx([0.0, 0.0, half, half])
