"""The clients of the simulator's and the controller's services: a refused answer raised with
the node's message, a push sent as Gazebo's request in the world frame, a paused reset in its
order (service proxies stubbed: no master)."""
from types import SimpleNamespace

import pytest
import rospy

from panda_sim.model.interface_names import APPLY_BODY_WRENCH, PAUSE, RESET_CONTROLLER
from panda_sim.ros import sim_services
from panda_sim.ros.sim_services import (BODY, ControllerServices, ServiceRefused,
                                        SimulatorServices, checked)


class Proxy:
    calls = []

    def __init__(self, name, kind):
        self.name, self.kind = name, kind
        self.answer = SimpleNamespace(success=True, message="", status_message="")

    def __call__(self, *args, **kwargs):
        Proxy.calls.append((self.name, args, kwargs))
        return self.answer


@pytest.fixture(autouse=True)
def proxies(monkeypatch):
    Proxy.calls = []
    monkeypatch.setattr(sim_services.rospy, "ServiceProxy", Proxy)
    monkeypatch.setattr(sim_services.time, "sleep", lambda s: None)


def test_a_refused_answer_is_raised_with_the_nodes_message():
    ok = SimpleNamespace(success=True, message="")
    assert checked("reset", ok) is ok
    with pytest.raises(ServiceRefused, match="^reset refused: the arm is in a reflex$"):
        checked("reset", SimpleNamespace(success=False, message="the arm is in a reflex"))


def test_a_push_is_gazebos_request_in_the_world_frame():
    sim = SimulatorServices("/panda_simulator/")
    assert sim.pause.name == "/panda_simulator/" + PAUSE
    assert sim.apply_wrench.name == APPLY_BODY_WRENCH
    sim.push([0.0, 0.0, -5.0], 2.0)
    ((_, _, kw),) = Proxy.calls
    assert (kw["body_name"], kw["reference_frame"]) == (BODY, "world")
    assert (kw["wrench"].force.z, kw["wrench"].torque.x) == (-5.0, 0.0)
    assert kw["start_time"] == rospy.Time(0) and kw["duration"].to_sec() == 2.0
    sim.push([1.0, 0.0, 0.0], 0.5, start_s=3.0)
    assert Proxy.calls[-1][2]["start_time"].to_sec() == 3.0
    sim.apply_wrench.answer = SimpleNamespace(success=False, status_message="no such body")
    with pytest.raises(ServiceRefused, match="apply_body_wrench refused: no such body"):
        sim.push([1.0, 0.0, 0.0], 0.5)


def test_a_paused_reset_pauses_clears_resets_then_resets_the_controller():
    sim, ctrl = SimulatorServices("/sim/"), ControllerServices("/ctrl/")
    sim.paused_reset(ctrl)
    assert [name for name, _, _ in Proxy.calls] == [
        sim.pause.name, sim.clear_wrenches.name, sim.reset_arm.name, "/ctrl/" + RESET_CONTROLLER]
    assert Proxy.calls[1][1] == (BODY,)
    ctrl.reset.answer = SimpleNamespace(success=False, message="stopped")
    with pytest.raises(ServiceRefused, match="controller reset refused: stopped"):
        sim.paused_reset(ctrl)
