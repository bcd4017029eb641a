#!/usr/bin/env python3
"""The short franka_ros_interface (FRI) script tools/check_fri runs against sim.launch, written
against FRI's public API as its users write it: ArmInterface(), move_to_neutral(),
endpoint_pose(), a 100 Hz set_joint_torques loop for 1 s, move_to_joint_positions(),
RobotEnable().enable() after a reflex, and GripperInterface().open() / grasp() where a gripper
is served. Each step prints ``PASS <step>`` or ``FAIL <step>: <why>``; the exit code is the
number of failed steps.

Before FRI is imported, :func:`install_stubs` puts stand-ins in ``sys.modules`` for what FRI
imports and panda_sim's layout does not provide, each only when the real module cannot be
found, and prints ``STUB <module>: <why>``:

* ``franka_moveit`` (imports moveit_commander): its ``PandaMoveGroupInterface`` raises, which
  ArmInterface catches, so moves go through the trajectory action instead of MoveIt; its
  ``utils`` pose helpers (used only on MoveIt's paths) raise;
* ``rospy_message_converter.message_converter``: ``convert_ros_message_to_dictionary`` only
  (ArmInterface turns the error flags into a dict with it);
* ``future`` (the Python 2/3 compatibility package, PyPI ``future``): ``future.utils.iteritems``
  only (``iter(d.items())``), what ArmInterface uses of it;
* ``tf``: its ``TransformListener`` raises (only FRI's frame-changing calls use it, and those
  cannot work in this layout);
* ``franka_msgs.srv`` and ``franka_control.srv``: service types the vendored franka_msgs does
  not define raise when instantiated (a ``rospy.ServiceProxy`` of one can be built, as FRI
  builds them); the vendored ``franka_msgs`` types (franka_msgs 0.7.1's seven services) are
  used under both names, and a vendored ``franka_msgs.srv`` is kept and only given the
  missing names. Under ``/franka_ros_interface/franka_control/`` panda_sim serves only
  ``set_force_torque_collision_behavior`` (franka_ros's ``/franka_control/`` names serve them
  all: docs/franka_ros.md).
"""
import importlib.util
import sys
import time
import types

#: why each stand-in is needed, by module name
STUB_REASONS = {
    "franka_moveit": "MoveIt (moveit_commander) is not installed; ArmInterface uses the "
                     "trajectory action",
    "rospy_message_converter": "not installed; a stand-in converts the error flags",
    "future": "not installed (PyPI future); a stand-in gives future.utils.iteritems",
    "tf": "ROS tf (Python) is not installed; only FRI's frame-changing calls need it",
    "franka_msgs.srv": "service types the vendored franka_msgs does not define",
    "franka_control.srv": "FRI's old package name of franka_msgs' services",
}


def _missing(name):
    try:
        return importlib.util.find_spec(name) is None
    except (ImportError, ValueError):   # a parent package is missing, or has no spec
        return True


def _unavailable(what):
    def fail(*_args, **_kwargs):
        raise RuntimeError(f"{what} is not available against panda_sim (tools/check_fri stub)")
    return fail


try:   # a placeholder is a message class to rospy, so that a ServiceProxy of it can be built
    from genpy import Message as _MessageBase
except ImportError:
    _MessageBase = object


class _UnavailableType(_MessageBase):
    """A placeholder message or service type: importable, a ``rospy.ServiceProxy`` of it can
    be built (it has the class attributes one reads), never instantiated."""

    def __init__(self, *args, **kwargs):
        raise RuntimeError(f"{type(self).__name__} is not served by panda_sim "
                           "(tools/check_fri stub)")


def _placeholder(module_name, attr):
    cls = type(attr, (_UnavailableType,), {"_type": f"{module_name}/{attr}",
                                           "_md5sum": "tools-check-fri-stub"})
    cls._request_class = cls._response_class = cls
    return cls


def _served_type(attr):
    """The vendored franka_msgs service type of that name, if there is one."""
    try:
        return getattr(importlib.import_module("franka_msgs.srv"), attr)
    except (ImportError, AttributeError):
        return None


def _add_placeholders(module):
    """Give ``module`` a PEP 562 ``__getattr__``: a name it lacks is the vendored franka_msgs
    type of that name where there is one, else a placeholder type."""
    def __getattr__(attr):
        if attr.startswith("__"):
            raise AttributeError(attr)
        cls = _served_type(attr) if module.__name__ != "franka_msgs.srv" else None
        cls = cls or _placeholder(module.__name__.split(".")[0], attr)
        setattr(module, attr, cls)
        return cls

    module.__getattr__ = __getattr__
    return module


def _type_module(name):
    """A module whose every attribute is a served or a placeholder type."""
    return _add_placeholders(types.ModuleType(name))


def message_to_dict(msg):
    """A ROS message as a dict of its fields (nested messages and lists of them too)."""
    if hasattr(msg, "__slots__"):
        return {f: message_to_dict(getattr(msg, f)) for f in msg.__slots__}
    if isinstance(msg, (list, tuple)):
        return [message_to_dict(v) for v in msg]
    return msg


def install_stubs(modules=None, report=print):
    """Stand-ins for the modules of :data:`STUB_REASONS` that cannot be found; returns the
    names stubbed."""
    stubbed = []
    for name in STUB_REASONS:
        if modules is not None and name not in modules:
            continue
        if name == "franka_msgs.srv" and name not in sys.modules and not _missing(name):
            # the vendored module: its types stay, the ones panda_sim does not define are added
            _add_placeholders(importlib.import_module(name))
            stubbed.append(name)
            report(f"STUB {name}: {STUB_REASONS[name]} (its vendored types kept)")
            continue
        if name in sys.modules or not _missing(name):
            continue
        if name == "franka_moveit":
            m = types.ModuleType(name)
            m.__path__ = []   # a package: ArmInterface also imports franka_moveit.utils
            m.PandaMoveGroupInterface = type("PandaMoveGroupInterface", (), {
                "__init__": _unavailable("MoveIt's PandaMoveGroupInterface")})
            utils = types.ModuleType(name + ".utils")
            for helper in ("create_pose_msg", "create_pose_stamped_msg"):
                setattr(utils, helper, _unavailable(f"franka_moveit.utils.{helper} (MoveIt)"))
            m.utils = utils
            sys.modules[name], sys.modules[utils.__name__] = m, utils
        elif name == "rospy_message_converter":
            pkg = types.ModuleType(name)
            conv = types.ModuleType(name + ".message_converter")
            conv.convert_ros_message_to_dictionary = message_to_dict
            pkg.message_converter = conv
            sys.modules[name], sys.modules[conv.__name__] = pkg, conv
        elif name == "future":
            pkg = types.ModuleType(name)
            utils = types.ModuleType(name + ".utils")
            utils.iteritems = lambda d, **kw: iter(d.items(**kw))
            pkg.utils = utils
            sys.modules[name], sys.modules[utils.__name__] = pkg, utils
        elif name == "tf":
            m = types.ModuleType(name)
            m.TransformListener = _unavailable("tf.TransformListener")
            for exc in ("LookupException", "ConnectivityException", "ExtrapolationException"):
                setattr(m, exc, type(exc, (Exception,), {}))
            sys.modules[name] = m
        else:   # a service module inside a (maybe missing) message package
            parent_name = name.rsplit(".", 1)[0]
            if parent_name not in sys.modules:
                if _missing(parent_name):
                    sys.modules[parent_name] = types.ModuleType(parent_name)
                else:
                    importlib.import_module(parent_name)
            module = _type_module(name)
            sys.modules[name] = module
            setattr(sys.modules[parent_name], "srv", module)
        stubbed.append(name)
        report(f"STUB {name}: {STUB_REASONS[name]}")
    return stubbed


def main():
    install_stubs()
    import rospy
    from franka_interface import ArmInterface, RobotEnable   # noqa: the checkout's

    failures = 0

    def step(name, fn):
        nonlocal failures
        try:
            fn()
            print(f"PASS {name}", flush=True)
            return True
        except Exception as e:   # noqa: BLE001 - every failure is reported, none stops the run
            failures += 1
            print(f"FAIL {name}: {type(e).__name__}: {e}", flush=True)
            return False

    rospy.init_node("check_fri")
    arm = None

    def construct():
        nonlocal arm
        arm = ArmInterface()
        if not arm.joint_names():
            raise RuntimeError("ArmInterface found no joint names")

    if not step("ArmInterface()", construct):
        return failures
    names = arm.joint_names()
    neutral = rospy.get_param("/robot_config/neutral_pose")

    def within(target, tolerance_rad=1e-3):
        q = arm.joint_angles()
        err = max(abs(q[n] - target[n]) for n in names)
        if err >= tolerance_rad:
            raise RuntimeError(f"{err:.2e} rad from the target")

    step("move_to_neutral()", lambda: (arm.move_to_neutral(), within(neutral)))

    def pose():
        p = arm.endpoint_pose()
        if len(p["position"]) != 3:
            raise RuntimeError(f"endpoint_pose() = {p!r}")
    step("endpoint_pose()", pose)

    def torque_loop():
        rate = rospy.Rate(100)
        end = time.monotonic() + 1.0
        modes = set()
        while time.monotonic() < end:
            arm.set_joint_torques({n: 0.0 for n in names})
            modes.add(arm.get_robot_status()["robot_mode"].name)
            rate.sleep()
        if arm.error_in_current_state():
            raise RuntimeError(f"errors: {arm.what_errors()}")
        if "ROBOT_MODE_REFLEX" in modes:
            raise RuntimeError(f"modes seen: {sorted(modes)}")
    step("set_joint_torques at 100 Hz for 1 s", torque_loop)

    target = {n: neutral[n] + d for n, d in zip(names, (0.2, 0.1, -0.2, 0.2, 0.2, -0.1, -0.3))}
    step("move_to_joint_positions()", lambda: (arm.move_to_joint_positions(target),
                                               within(target)))

    def reflex_and_enable():
        spin = {n: 0.0 for n in names}
        spin[names[-1]] = 10.0
        deadline = time.monotonic() + 30.0
        while arm.in_safe_state() and time.monotonic() < deadline:
            arm.set_joint_torques(spin)
            time.sleep(0.01)
        if arm.in_safe_state():
            raise RuntimeError("no reflex provoked")
        time.sleep(0.5)
        RobotEnable().enable()
        time.sleep(0.5)
        if not arm.in_safe_state():
            raise RuntimeError(f"still not safe: {arm.get_robot_status()}")
    step("RobotEnable().enable() after a reflex", reflex_and_enable)

    if rospy.has_param("/franka_gripper/robot_ip"):
        from franka_interface import GripperInterface

        def gripper():
            g = GripperInterface()
            if not g.open():
                raise RuntimeError("open() failed")
            g.grasp(0.0, 10.0)
        step("GripperInterface().open(), grasp()", gripper)
    else:
        print("SKIP GripperInterface: no /franka_gripper/robot_ip (no gripper served)")
    return failures


if __name__ == "__main__":
    sys.exit(main())
