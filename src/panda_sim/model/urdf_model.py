"""The Panda URDF used by the simulator and by RViz, built from pybullet_data's panda.urdf.

pybullet_data ships the Panda's kinematics and meshes, but placeholder inertials and the older,
wider joint limits. This module rewrites that file:

* the identified inertials of Gaz et al. 2019 (:data:`panda_model.IDENTIFIED_INERTIALS`), and
  no inertia at all for the body-less frames (panda_link8, panda_grasptarget);
* Franka's joint limits as URDF limits (what RViz and JointLimits show); for the simulator the
  hard limits sit :data:`panda_model.MECHANICAL_STOP_MARGIN_RAD` further out, as mechanical end
  stops behind the software limits, so that the reflex fires before the stop is hit;
* for the robot's model the fingers become fixed joints at the requested opening (rigid parts
  of the hand, so the model keeps 7 DoF); for the PyBullet plant (``movable_fingers``) and for
  RViz they stay prismatic, 0 to :data:`MAX_FINGER_OPENING_M` each, without the mimic tag
  (the gripper drives both fingers: :mod:`panda_sim.sim.gripper`);
* mesh references (``package://meshes/...``, which resolve nowhere) become absolute paths for
  PyBullet or ``file://`` URIs for RViz. The meshes are never copied into this repository.
* an optional name prefix (``robot1/``) for several robots in one world.
"""
import os
import xml.etree.ElementTree as ET

from panda_sim.model.panda_model import (ARM_JOINT_NAMES, FINGER_JOINT_NAMES, IDENTIFIED_INERTIALS,
                                         MECHANICAL_STOP_MARGIN_RAD, PANDA_LIMITS, LinkInertial)

MAX_FINGER_OPENING_M = 0.04


def pybullet_panda_dir():
    """Folder of pybullet_data's franka_panda model."""
    import pybullet_data  # imported here so the rest of the module needs no PyBullet
    return os.path.join(pybullet_data.getDataPath(), "franka_panda")


def _set_inertial(link, inertial):
    el = link.find("inertial")
    if el is None:
        el = ET.SubElement(link, "inertial")
    for child in list(el):
        el.remove(child)
    ET.SubElement(el, "origin", xyz=" ".join(repr(v) for v in inertial.com_m), rpy="0 0 0")
    ET.SubElement(el, "mass", value=repr(inertial.mass_kg))
    ixx, iyy, izz, ixy, ixz, iyz = inertial.inertia
    ET.SubElement(el, "inertia", ixx=repr(ixx), iyy=repr(iyy), izz=repr(izz),
                  ixy=repr(ixy), ixz=repr(ixz), iyz=repr(iyz))


def build_urdf(for_simulator, finger_opening_m=0.04, prefix="", source_dir=None,
               inertials=None, movable_fingers=False):
    """Return the rewritten URDF as a string.

    :param for_simulator: True for the simulator (mechanical stops, plain mesh paths), False
        for RViz / robot_state_publisher (``file://`` meshes).
    :param finger_opening_m: distance of each finger from the hand's centre, [0, 0.04] m,
        where the simulator's fixed fingers sit.
    :param movable_fingers: with ``for_simulator``: the fingers stay prismatic joints (the
        PyBullet plant) instead of fixed ones (the 7-DoF model).
    :param prefix: prepended to every link and joint name (e.g. ``"robot1/"``), for several
        robots in one world.
    :param inertials: ``{link name: LinkInertial}`` (default: the identified ones); links not
        in it get no mass and no inertia.
    """
    inertials = IDENTIFIED_INERTIALS if inertials is None else inertials
    if not 0.0 <= finger_opening_m <= MAX_FINGER_OPENING_M:
        raise ValueError(f"finger opening must be within [0, {MAX_FINGER_OPENING_M}] m, "
                         f"got {finger_opening_m}")
    source_dir = source_dir or pybullet_panda_dir()
    tree = ET.parse(os.path.join(source_dir, "panda.urdf"))
    robot = tree.getroot()
    robot.set("name", "panda")

    for link in robot.findall("link"):
        name = link.get("name")
        if name == "panda_link0" and not for_simulator:
            # KDL (robot_state_publisher) rejects a root link with an inertia; it is fixed anyway
            for el in link.findall("inertial"):
                link.remove(el)
        elif name in inertials:
            _set_inertial(link, inertials[name])
        else:
            # frames without a body (panda_link8, panda_grasptarget): pybullet_data gives
            # them mass 0 but an inertia of 0.1 kg m^2, which PyBullet keeps and which adds
            # about 0.2 kg m^2 to every joint (31x joint 7's own). No mass, no inertia.
            _set_inertial(link, LinkInertial(0.0, (0.0, 0.0, 0.0), (0.0,) * 6))
        for mesh in link.iter("mesh"):
            rel = mesh.get("filename").replace("package://", "")
            path = os.path.join(source_dir, rel)
            mesh.set("filename", path if for_simulator else "file://" + path)

    margin = MECHANICAL_STOP_MARGIN_RAD if for_simulator else 0.0
    for joint in robot.findall("joint"):
        name = joint.get("name")
        if name in ARM_JOINT_NAMES:
            i = ARM_JOINT_NAMES.index(name)
            lim = joint.find("limit")
            lim.set("lower", repr(float(PANDA_LIMITS.q_min_rad[i]) - margin))
            lim.set("upper", repr(float(PANDA_LIMITS.q_max_rad[i]) + margin))
            lim.set("velocity", repr(float(PANDA_LIMITS.dq_max_radps[i])))
            lim.set("effort", repr(float(PANDA_LIMITS.tau_max_nm[i])))
            for dyn in joint.findall("dynamics"):
                joint.remove(dyn)
        elif name in FINGER_JOINT_NAMES and for_simulator and movable_fingers:
            lim = joint.find("limit")
            lim.set("lower", "0.0")
            lim.set("upper", repr(MAX_FINGER_OPENING_M))
            for el in joint.findall("mimic"):   # PyBullet ignores it; the gripper drives both
                joint.remove(el)
        elif name in FINGER_JOINT_NAMES and for_simulator:
            # held at the requested opening: a fixed joint shifted along the finger's axis
            axis = [float(v) for v in joint.find("axis").get("xyz").split()]
            origin = joint.find("origin")
            xyz = [float(v) for v in origin.get("xyz").split()]
            xyz = [x + finger_opening_m * a for x, a in zip(xyz, axis)]
            origin.set("xyz", " ".join(repr(v) for v in xyz))
            joint.set("type", "fixed")
            for tag in ("limit", "mimic", "axis"):
                for el in joint.findall(tag):
                    joint.remove(el)

    if prefix:
        for el in robot.iter():
            if el.tag in ("link", "joint") and el.get("name"):
                el.set("name", prefix + el.get("name"))
            if el.tag in ("parent", "child") and el.get("link"):
                el.set("link", prefix + el.get("link"))
            if el.tag == "mimic" and el.get("joint"):
                el.set("joint", prefix + el.get("joint"))
    return ET.tostring(robot, encoding="unicode")
