"""The simulator's /diagnostics: one status per robot with the loop's figures, its level from
late commands, a stale command or a reflex, the array stamped."""
from types import SimpleNamespace

import rospy
from diagnostic_msgs.msg import DiagnosticStatus

from panda_sim.model import robot_modes
from panda_sim.ros.sim_diagnostics import diagnostic_array, robot_status


def _robot(name="", mode=robot_modes.MOVE, stale=False, errors=()):
    status = SimpleNamespace(robot_mode=mode, stale_holds=1, stale_steps=20,
                             command_stale=stale, errors=set(errors))
    watchdog = SimpleNamespace(success_rate=0.99, refused_stale_stamps=0, late_answers=2,
                               communication_reflexes=0)
    return SimpleNamespace(name=name, ns="/" + name if name else "/", controller_quiet=False,
                           robot=SimpleNamespace(status=status, command_period_s=None,
                                                 torque_hold_s=0.05),
                           sim=SimpleNamespace(watchdog=watchdog))


def values(status):
    return {kv.key: kv.value for kv in status.values}


def test_a_running_robot_is_ok_with_its_figures():
    st = robot_status({"late_commands": 0, "rtf": 0.123456789}, _robot())
    assert (st.level, st.message, st.name) == (DiagnosticStatus.OK, "running",
                                               "panda_sim: simulator")
    v = values(st)
    assert v["rtf"] == "0.123457" and v["command_success_rate"] == "0.99"
    assert v["command_period_s"] == "0" and v["stale_command_steps_total"] == "20"
    assert v["robot_mode"] == str(robot_modes.MOVE)


def test_the_worst_condition_sets_the_level():
    late = robot_status({"late_commands": 3}, _robot())
    assert (late.level, late.message) == (DiagnosticStatus.WARN, "3 late commands (> 1 ms)")
    stale = robot_status({"late_commands": 3}, _robot(stale=True))
    assert (stale.level, stale.message) == (DiagnosticStatus.WARN, "stale command: holding")
    reflex = robot_status({"late_commands": 3},
                          _robot(mode=robot_modes.REFLEX, stale=True,
                                 errors=("joint_velocity", "cartesian_reflex")))
    assert reflex.level == DiagnosticStatus.ERROR
    assert reflex.message == "reflex: cartesian_reflex, joint_velocity"


def test_the_array_holds_every_robot_named_and_is_stamped():
    arr = diagnostic_array({"late_commands": 0}, [_robot("left"), _robot("right")],
                           rospy.Time(5, 0))
    assert [s.name for s in arr.status] == ["panda_sim: simulator left",
                                           "panda_sim: simulator right"]
    assert [s.hardware_id for s in arr.status] == ["/left", "/right"]
    assert arr.header.stamp == rospy.Time(5, 0)
