"""The controller manager's bookkeeping: which motion controller runs given the arm's command
and the switches, as panda_simulator reports it (franka_interface_compat.md)."""
from panda_sim.sim.controller_manager import (BEST_EFFORT, GRAVITY_CONTROLLER,
                                              JOINT_STATE_CONTROLLER, RUNNING, STOPPED, STRICT,
                                              ControllerBook)
from panda_sim.sim.joint_command import IMPEDANCE_MODE, POSITION_MODE, TORQUE_MODE, VELOCITY_MODE

POS = "panda_simulator/position_joint_position_controller"
TOR = "panda_simulator/effort_joint_torque_controller"
VEL = "panda_simulator/velocity_joint_velocity_controller"
JOINTS = [f"panda_joint{i}" for i in range(1, 8)]


def states(book, running):
    return {c.name: c.state for c in book.controllers(running)}


def test_default_controller_runs_before_any_command():
    book = ControllerBook(joint_names=JOINTS)
    running = book.running_motion(None, -1.0, False)
    assert running == POS
    assert states(book, running) == {POS: RUNNING, TOR: STOPPED, VEL: STOPPED,
                                     JOINT_STATE_CONTROLLER: RUNNING, GRAVITY_CONTROLLER: STOPPED}


def test_exactly_one_motion_controller_follows_the_command_mode():
    book = ControllerBook(joint_names=JOINTS)
    for mode, name in ((POSITION_MODE, POS), (IMPEDANCE_MODE, POS), (TORQUE_MODE, TOR),
                       (VELOCITY_MODE, VEL)):
        running = book.running_motion(mode, 1.0, True)
        assert running == name
        motion = [n for n, s in states(book, running).items()
                  if s == RUNNING and n != JOINT_STATE_CONTROLLER]
        assert motion == [name]


def test_default_returns_after_the_command_timeout():
    book = ControllerBook(joint_names=JOINTS)
    assert book.running_motion(TORQUE_MODE, 1.0, False) == POS


def test_strict_stop_of_the_running_controller_holds_and_leaves_none_running():
    book = ControllerBook(joint_names=JOINTS)
    running = book.running_motion(TORQUE_MODE, 1.0, True)
    ok, hold = book.switch([], [running], STRICT, running, now_s=2.0)
    assert ok and hold
    # the caller dropped the command; the stop outlasts the command timeout
    assert book.running_motion(None, 1.0, False) is None
    assert book.running_motion(TORQUE_MODE, 1.0, False) is None


def test_starting_one_makes_it_current_until_the_next_command():
    book = ControllerBook(joint_names=JOINTS)
    book.switch([], [POS], STRICT, POS, now_s=1.0)
    ok, hold = book.switch([VEL], [], STRICT, None, now_s=2.0)
    assert ok and not hold
    assert book.running_motion(None, 0.0, False) == VEL
    assert book.running_motion(TORQUE_MODE, 3.0, True) == TOR   # a newer command rules
    assert book.running_motion(TORQUE_MODE, 3.0, False) == POS  # then times out: default


def test_strict_refuses_a_bad_name_and_changes_nothing():
    book = ControllerBook(joint_names=JOINTS)
    assert book.switch([], [TOR], STRICT, POS, now_s=1.0) == (False, False)  # not running
    assert book.switch(["nope"], [], STRICT, POS, now_s=1.0) == (False, False)
    assert book.switch([], [JOINT_STATE_CONTROLLER], STRICT, POS, 1.0) == (False, False)
    assert book.running_motion(None, 0.0, False) == POS
    assert book.switch(["nope"], [TOR], BEST_EFFORT, POS, now_s=1.0) == (True, False)
    assert book.running_motion(None, 0.0, False) == POS


def test_load_unload():
    book = ControllerBook(joint_names=JOINTS)
    assert book.load(POS) and not book.load("nope")
    assert not book.unload(POS, POS)          # running
    assert book.unload(VEL, POS)
    assert VEL not in states(book, POS)
    assert book.switch([VEL], [], STRICT, POS, 1.0) == (False, False)   # not loaded
    assert book.load(VEL) and VEL in states(book, POS)


def test_config_names_and_claimed_joints():
    book = ControllerBook({"position_controller": "a/pos", "default_controller": "a/pos"},
                          joint_names=JOINTS)
    assert book.running_motion(IMPEDANCE_MODE, 1.0, True) == "a/pos"
    info = {c.name: c for c in book.controllers("a/pos")}
    assert info["a/pos"].resources == tuple(JOINTS)
    types, bases = book.types
    assert len(types) == len(bases) and "position_controllers/JointPositionController" in types


def test_an_exclusive_controller_runs_only_while_started():
    name = "cartesian_impedance_example_controller"
    book = ControllerBook(joint_names=JOINTS)
    book.add_exclusive(name, "franka_example_controllers/CartesianImpedanceExampleController",
                       TORQUE_MODE)
    running = book.running_motion(TORQUE_MODE, 1.0, True)
    assert running == name and book.accepts(TORQUE_MODE)
    ok, hold = book.switch([], [name], STRICT, running, now_s=2.0)
    assert ok and hold
    assert not book.accepts(TORQUE_MODE)          # its torques are refused while stopped
    assert book.accepts(POSITION_MODE)            # other modes still drive the arm
    assert book.running_motion(TORQUE_MODE, 1.0, True) is None
    ok, _ = book.switch([name], [], STRICT, None, now_s=3.0)
    assert ok and book.accepts(TORQUE_MODE)
    assert book.running_motion(TORQUE_MODE, 4.0, True) == name


def test_panda_simulators_controllers_never_refuse_commands():
    book = ControllerBook(joint_names=JOINTS)
    book.switch([], [TOR], STRICT, TOR, now_s=2.0)
    assert book.accepts(TORQUE_MODE)
