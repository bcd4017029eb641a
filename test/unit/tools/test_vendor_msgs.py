"""The vendors' message packages that the set-up generates (tools/vendor_msgs.py) import under
their own names, with the md5sums of the reference sheet, and equal panda_sim's own types (which
the simulator publishes: rospy connects on md5 only). Reads the built workspace (devel space)."""
import importlib
import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
#: full name -> md5sum, from the reference sheets (franka_core_msgs.md, franka_interface_compat.md)
REFERENCE_MD5 = {
    "franka_core_msgs/RobotState": "5b1c24f59317c607d71ccadfc0800957",
    "franka_core_msgs/EndPointState": "157e46b2d97e94a67549f0fd8090f80c",
    "franka_core_msgs/JointCommand": "766f72e801d6180a86db23dbf2c2a56f",
    "franka_core_msgs/JointLimits": "c4c445eb2c9324525a704c84ca1e7598",
    # franka_ros_interface's generated franka_core_msgs (its controller_manager_interface imports
    # it): the md5 of its definition with control_msgs 1.5's JointControllerState
    "franka_core_msgs/JointControllerStates": "edf5e0c6d3f96d827825a101e071c998",
    "franka_msgs/Errors": "420c43ed3349b66b110f24531e7b53e5",
    "franka_msgs/ErrorRecoveryActionGoal": "4b30be6cd12b9e72826df56b481f40e0",
    # franka_interface_compat.md, "Optional, beyond PS": franka_msgs 0.7.1
    "franka_msgs/SetForceTorqueCollisionBehavior": "b1e592d1b6960bc05e6e3cba1eb02349",
    # simulator_facts.md, "franka_ros 0.7.1 names": franka_msgs 0.7.1
    "franka_msgs/FrankaState": "0aaac7d75db94290acd763669ea762b8",
    "franka_msgs/ErrorRecoveryAction": "d5a016b49f278075666fbc901debbd08",
    "franka_msgs/SetLoad": "c9a8ec436164dd9cbc1e5e137d358e0b",
    "franka_msgs/SetEEFrame": "1e4ea5c444c20450d45357b4d238129b",
    "franka_msgs/SetKFrame": "11b22d30e6a11a7b51828be575a77359",
    "franka_msgs/SetFullCollisionBehavior": "c6fef9a8ad446db9a39cca3b7bc200d8",
    "franka_msgs/SetJointImpedance": "f11c4defa2a13040512214f9d77dc982",
    "franka_msgs/SetCartesianImpedance": "c648a0b1340a53eac0c535568e9b5c60",
    "gazebo_msgs/ApplyBodyWrench": "585b9f9618aa0581b207e2f2d90866bc",
    "gazebo_msgs/BodyRequest": "5eade9afe7f232d78005bd0cafeab755",
    "controller_manager_msgs/ListControllers": "1341feb2e63fa791f855565d0da950d8",
    "controller_manager_msgs/SwitchController": "b29a7abc673b2c54c14b54e50f8d06a5",
    "controller_manager_msgs/LoadController": "647e5c54b8d6468952d8d31f1efe96c0",
    "controller_manager_msgs/UnloadController": "647e5c54b8d6468952d8d31f1efe96c0",
    "controller_manager_msgs/ListControllerTypes": "c1d4cd11aefa9f97ba4aeb5b33987f4e",
    "controller_manager_msgs/ReloadControllerLibraries": "40e8c411fd1797d2e2c486018f846040",
    "controller_manager_msgs/ControllerState": "aeb6b261d97793ab74099a3740245272",
    "controller_manager_msgs/HardwareInterfaceResources": "f25b55cbf1d1f76e82e5ec9e83f76258",
    # control_msgs 1.5; franka_core_msgs/JointControllerStates' md5 above hashes it in
    "control_msgs/JointControllerState": "987ad85e4756f3aef7f1e5e7fe0595d1",
    "control_msgs/FollowJointTrajectoryAction": "bc4f9b743838566551c0390c65f1a248",
    "control_msgs/FollowJointTrajectoryActionGoal": "cff5c1d533bf2f82dd0138d57f4304bb",
    "control_msgs/FollowJointTrajectoryActionResult": "c4fb3b000dc9da4fd99699380efcc5d9",
    "control_msgs/FollowJointTrajectoryActionFeedback": "d8920dc4eae9fc107e00999cce4be641",
    # control_msgs 1.5's GripperCommand action (franka_gripper 0.7.1's gripper_action)
    "control_msgs/GripperCommand": "680acaff79486f017132a7f198d40f08",
    "control_msgs/GripperCommandAction": "950b2a6ebe831f5d4f4ceaba3d8be01e",
    "control_msgs/GripperCommandActionGoal": "aa581f648a35ed681db2ec0bf7a82bea",
    # franka_interface_compat.md, "Gripper": franka_gripper 0.7.1
    "franka_gripper/GraspEpsilon": "95b2c5464a6f679bd1dacaf86414f095",
    "franka_gripper/GraspActionGoal": "7bd1a6e7f94ef15bb6dd05cb170e7909",
    "franka_gripper/MoveActionGoal": "f8907a1e7bb902f2e4c7db8e1cf3d24f",
    "franka_gripper/StopActionGoal": "4b30be6cd12b9e72826df56b481f40e0",
    "franka_gripper/HomingActionGoal": "4b30be6cd12b9e72826df56b481f40e0",
    **{f"franka_gripper/{a}ActionResult": "89dbc4e75593b525bbbea3a150532ed6"
       for a in ("Grasp", "Move", "Stop", "Homing")},
    **{f"franka_gripper/{a}ActionFeedback": "aae20e09065c3809e8a8e87c4c8953fd"
       for a in ("Grasp", "Move", "Stop", "Homing")},
}
SERVICES = {"ApplyBodyWrench", "BodyRequest", "ListControllers", "SwitchController",
            "LoadController", "UnloadController", "ListControllerTypes",
            "ReloadControllerLibraries", "SetForceTorqueCollisionBehavior", "SetLoad",
            "SetEEFrame", "SetKFrame", "SetFullCollisionBehavior", "SetJointImpedance",
            "SetCartesianImpedance"}


def load(full_name, package_override=None):
    """The built Python class of ``pkg/Type`` (a message, or a service)."""
    package, name = full_name.split("/")
    kind = "srv" if name in SERVICES else "msg"
    module = importlib.import_module(f"{package_override or package}.{kind}")
    return getattr(module, name)


def load_generator():
    spec = importlib.util.spec_from_file_location("vendor_msgs", ROOT / "tools" / "vendor_msgs.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("full_name", sorted(REFERENCE_MD5))
def test_vendor_type_imports_with_its_name_and_reference_md5(full_name):
    cls = load(full_name)   # an ImportError fails the test: the set-up must have built it
    assert cls._type == full_name
    assert cls._md5sum == REFERENCE_MD5[full_name]


@pytest.mark.parametrize("full_name", sorted(REFERENCE_MD5))
def test_vendor_type_equals_panda_sims_own(full_name):
    vendor, ours = load(full_name), load(full_name, package_override="panda_sim")
    assert ours._md5sum == vendor._md5sum
    if full_name.split("/")[1] not in SERVICES:
        assert ours.__slots__ == vendor.__slots__


def test_robot_state_nests_franka_msgs_errors():
    cls = load("franka_core_msgs/RobotState")
    slot_types = dict(zip(cls.__slots__, cls._slot_types))
    assert slot_types["current_errors"] == "franka_msgs/Errors"
    assert slot_types["last_motion_errors"] == "franka_msgs/Errors"


def test_panda_simulator_style_imports():
    from franka_core_msgs.msg import JointCommand, RobotState  # noqa: F401
    from franka_msgs.msg import ErrorRecoveryAction, ErrorRecoveryGoal  # noqa: F401
    from gazebo_msgs.srv import ApplyBodyWrench, ApplyBodyWrenchRequest, BodyRequest  # noqa: F401
    assert JointCommand.TORQUE_MODE == 3
    assert RobotState.ROBOT_MODE_MOVE == 2


def test_generator_rewrites_field_types_only():
    gen = load_generator()
    text, packages = gen.rewrite_definition(
        "# Errors in a comment\nuint8 MODE=1\nHeader header\nErrors[] errs # Errors\n"
        "geometry_msgs/Point p\n", {"Errors": "franka_msgs/Errors"}, set(), "test")
    assert text == ("# Errors in a comment\nuint8 MODE=1\nHeader header\n"
                    "franka_msgs/Errors[] errs # Errors\ngeometry_msgs/Point p\n")
    assert packages == {"std_msgs", "franka_msgs", "geometry_msgs"}


def test_generator_refuses_an_unresolved_bare_type():
    gen = load_generator()
    with pytest.raises(SystemExit, match="Errors"):
        gen.rewrite_definition("Errors current_errors\n", {}, set(), "test")
    text, packages = gen.rewrite_definition("Errors current_errors\n", {}, {"Errors"}, "test")
    assert text == "Errors current_errors\n" and packages == set()


def test_generator_writes_only_what_changed(tmp_path):
    gen = load_generator()
    files = gen.package_files("gazebo_msgs", gen.VENDOR_PACKAGES["gazebo_msgs"], "0.0.0")
    assert gen.sync(tmp_path, files) == len(files)
    assert gen.sync(tmp_path, files) == 0
    (tmp_path / "srv" / "Stale.srv").write_text("---\n")
    assert gen.sync(tmp_path, files) == 1
    assert not (tmp_path / "srv" / "Stale.srv").exists()


def test_controller_manager_msgs_has_the_python_utils_franka_ros_interface_imports():
    utils = importlib.import_module("controller_manager_msgs.utils")
    assert callable(utils.get_rosparam_controller_names) and callable(utils.ControllerLister)
    # the vendored copy is panda_sim's file, not another implementation
    assert (ROOT / "tools/vendored/controller_manager_lister.py").read_text() in \
        Path(utils.__file__).read_text()
