import xml.etree.ElementTree as ET

import pytest

from panda_sim.model.panda_model import MECHANICAL_STOP_MARGIN_RAD, PANDA_LIMITS
from panda_sim.model.urdf_model import build_urdf


def _joint(robot, name):
    return next(j for j in robot.findall("joint") if j.get("name") == name)


def test_rviz_urdf_has_identified_inertials_and_franka_limits():
    robot = ET.fromstring(build_urdf(for_simulator=False))
    link3 = next(l for l in robot.findall("link") if l.get("name") == "panda_link3")
    assert float(link3.find("inertial/mass").get("value")) == pytest.approx(3.228604)
    lim = _joint(robot, "panda_joint4").find("limit")
    assert float(lim.get("upper")) == pytest.approx(-0.0698)
    assert float(lim.get("lower")) == pytest.approx(-3.0718)
    meshes = [m.get("filename") for m in robot.iter("mesh")]
    assert meshes and all(m.startswith("file:///") for m in meshes)
    assert _joint(robot, "panda_finger_joint1").get("type") == "prismatic"


def test_simulator_urdf_has_mechanical_stops_and_fixed_fingers():
    robot = ET.fromstring(build_urdf(for_simulator=True, finger_opening_m=0.01))
    lim = _joint(robot, "panda_joint6").find("limit")
    assert float(lim.get("upper")) == pytest.approx(PANDA_LIMITS.q_max_rad[5] + MECHANICAL_STOP_MARGIN_RAD)
    f1 = _joint(robot, "panda_finger_joint1")
    assert f1.get("type") == "fixed"
    assert [float(v) for v in f1.find("origin").get("xyz").split()] == pytest.approx([0, 0.01, 0.0584])
    assert not any(m.get("filename").startswith("package://") for m in robot.iter("mesh"))


def test_prefix_renames_links_and_joints():
    robot = ET.fromstring(build_urdf(for_simulator=False, prefix="robot1/"))
    assert all(l.get("name").startswith("robot1/") for l in robot.findall("link"))
    assert all(j.find("parent").get("link").startswith("robot1/") for j in robot.findall("joint"))


@pytest.mark.parametrize("opening", [-0.001, 0.05])
def test_bad_finger_opening_is_refused(opening):
    with pytest.raises(ValueError, match="finger opening"):
        build_urdf(for_simulator=True, finger_opening_m=opening)
