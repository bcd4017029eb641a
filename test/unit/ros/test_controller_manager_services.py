"""The controller-manager services of one arm: the running controller listed with its joints,
a strict stop of it holding the arm, a refused switch or load named and nothing changed
(rospy's services and parameters stubbed: no master)."""
import threading
from types import SimpleNamespace

import pytest

from panda_sim.model.interface_names import (LIST_CONTROLLERS, LOAD_CONTROLLER, SWITCH_CONTROLLER,
                                             UNLOAD_CONTROLLER, RobotNames)
from panda_sim.ros import controller_manager_services as cms
from panda_sim.sim.controller_manager import RUNNING, STOPPED, STRICT
from panda_sim.sim.joint_command import TORQUE_MODE
from panda_sim.srv import (ListControllersRequest, LoadControllerRequest,
                           SwitchControllerRequest, UnloadControllerRequest)

POS = "panda_simulator/position_joint_position_controller"
TOR = "panda_simulator/effort_joint_torque_controller"


class Arm:
    def __init__(self):
        self.command = (None, -1.0, False)   # (mode, stamp, fresh): no command yet
        self.holds = 0

    def command_info(self, _now_s):
        return self.command

    def hold_here(self):
        self.holds += 1


@pytest.fixture
def services(monkeypatch):
    handlers = {}
    monkeypatch.setattr(cms.rospy, "Service",
                        lambda name, kind, handler: handlers.__setitem__(name, handler))
    monkeypatch.setattr(cms.rospy, "get_param", lambda name, default: default)
    monkeypatch.setattr(cms.rospy, "loginfo", lambda *args: None)
    rejected = []
    context = SimpleNamespace(lock=threading.Lock(), clock=SimpleNamespace(sim_time_s=1.0),
                              reject=lambda kind, message: rejected.append((kind, message)))
    arm = Arm()
    names = RobotNames()
    server = cms.ControllerManagerServices(context, SimpleNamespace(robot=arm), names, "")
    call = {short: handlers[names.in_root(short)] for short in
            (LIST_CONTROLLERS, SWITCH_CONTROLLER, LOAD_CONTROLLER, UNLOAD_CONTROLLER)}
    return server, call, arm, rejected


def _states(call):
    return {c.name: c.state for c in call[LIST_CONTROLLERS](ListControllersRequest()).controller}


def test_the_default_controller_runs_on_the_arms_joints(services):
    _, call, _, _ = services
    listed = {c.name: c for c in call[LIST_CONTROLLERS](ListControllersRequest()).controller}
    assert listed[POS].state == RUNNING and listed[TOR].state == STOPPED
    assert listed[POS].claimed_resources[0].resources == [f"panda_joint{i}" for i in range(1, 8)]


def test_a_strict_stop_of_the_running_controller_holds_the_arm(services):
    server, call, arm, rejected = services
    arm.command = (TORQUE_MODE, 1.0, True)
    assert _states(call)[TOR] == RUNNING and server.accepts(TORQUE_MODE)
    ok = call[SWITCH_CONTROLLER](SwitchControllerRequest(stop_controllers=[TOR],
                                                         strictness=STRICT)).ok
    assert ok and arm.holds == 1 and rejected == []
    arm.command = (TORQUE_MODE, 1.0, False)   # the command timed out: the stop outlasts it
    states = _states(call)
    assert states[TOR] == STOPPED and states[POS] == STOPPED


def test_a_refused_switch_load_or_unload_is_named_and_changes_nothing(services):
    _, call, arm, rejected = services
    before = _states(call)
    assert not call[SWITCH_CONTROLLER](SwitchControllerRequest(
        start_controllers=["no_such_controller"], strictness=STRICT)).ok
    assert not call[LOAD_CONTROLLER](LoadControllerRequest(name="no_such_controller")).ok
    assert not call[UNLOAD_CONTROLLER](UnloadControllerRequest(name=POS)).ok   # it runs
    assert [kind for kind, _ in rejected] == ["switch_controller", "load_controller",
                                              "unload_controller"]
    assert "nothing changed" in rejected[0][1] and "'no_such_controller'" in rejected[1][1]
    assert _states(call) == before and arm.holds == 0
