"""Gazebo's body-wrench services on the simulated world: a push on panda_link7 (bare or
``model::link``) acts on its arm's body for its duration, a bad request is rejected and named,
clearing removes it (rospy's services stubbed, the arm in-process: no master)."""
import threading
from types import SimpleNamespace

import pytest
import rospy

from panda_sim.model.interface_names import APPLY_BODY_WRENCH, CLEAR_BODY_WRENCHES
from panda_sim.model.panda_model import NEUTRAL_Q_RAD
from panda_sim.ros import wrench_services as ws
from panda_sim.sim.contact_monitor import ContactThresholds
from panda_sim.sim.external_force_estimator import EstimatorParams
from panda_sim.sim.simulated_robot import RobotParams
from panda_sim.sim.world import SimWorld
from panda_sim.srv import ApplyBodyWrenchRequest, BodyRequestRequest

DT = 1e-3


@pytest.fixture
def served(monkeypatch):
    handlers = {}
    monkeypatch.setattr(ws.rospy, "Service",
                        lambda name, kind, handler: handlers.__setitem__(name, handler))
    world = SimWorld(DT)
    arm = world.add_arm(RobotParams(), EstimatorParams(), ContactThresholds().validated())
    arm.reset(NEUTRAL_Q_RAD)
    rejected = []
    clock = SimpleNamespace(sim_time_s=1.0, to_sim_s=lambda stamp: stamp.to_sec())
    context = SimpleNamespace(lock=threading.Lock(), clock=clock,
                              reject=lambda kind, message: rejected.append((kind, message)))
    services = ws.WrenchServices(context, [("panda", arm)])
    yield services, handlers, arm, rejected
    world.close()


def _push(body, fz, duration_s=0.5, frame="world"):
    req = ApplyBodyWrenchRequest(body_name=body, reference_frame=frame)
    req.wrench.force.z = fz
    req.duration = rospy.Duration.from_sec(duration_s)
    return req


@pytest.mark.parametrize("body", ["panda::panda_link7", "panda_link7"])
def test_a_push_acts_on_its_arms_body_for_its_duration(served, body):
    services, handlers, arm, rejected = served
    response = handlers[APPLY_BODY_WRENCH](_push(body, -20.0))
    assert response.success and rejected == []
    (wrenches,) = services.active(1.0, DT).values()
    ((force, _torque),) = wrenches.values()
    assert list(force) == [0.0, 0.0, -20.0]
    steps = [services.active(1.0 + k * DT, DT) for k in range(1, 700)]   # the world's steps
    assert sum(a is not None for a in steps) == 499 and steps[-1] is None   # 0.5 s in all


def test_a_bad_push_is_rejected_and_named(served):
    _, handlers, _, rejected = served
    response = handlers[APPLY_BODY_WRENCH](_push("panda::no_such_link", -20.0))
    assert not response.success and response.status_message
    assert rejected == [("apply_body_wrench", response.status_message)]


def test_clearing_removes_the_wrenches_and_an_unknown_body_is_named(served):
    services, handlers, _, rejected = served
    handlers[APPLY_BODY_WRENCH](_push("panda_link7", -20.0, duration_s=-1.0))   # until cleared
    assert services.active(5.0, DT) is not None
    handlers[CLEAR_BODY_WRENCHES](BodyRequestRequest(body_name="panda::panda_link7"))
    assert services.active(5.0, DT) is None
    handlers[CLEAR_BODY_WRENCHES](BodyRequestRequest(body_name="table"))
    assert rejected == [("clear_body_wrenches", "body [table] does not exist")]
