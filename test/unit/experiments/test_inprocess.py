"""The in-process experiment runner's interface: a plan run's values split between the
simulator and the controller, figures as a JSON-able dict, a user's controller as a callable.
(That its figures are the ROS run's: test/experiments/test_reproduce_short.py.)"""
import json

import numpy as np

from panda_sim.experiments import plan
from panda_sim.experiments.inprocess import StateSnapshot, run_experiment, run_values


def test_a_plan_run_s_args_go_to_the_parameters_that_declare_them():
    run = plan.experiments(short=True, only=["stiffness"])[0].runs[0]
    sim, ctrl = run_values(run)
    assert sim["plant"] == "realistic" and sim["plant_seed"] == 1
    assert sim["lockstep"] is True
    assert ctrl["profile"] == "tuned" and ctrl["law"] == "compliance"
    assert ctrl["compliance_profile"] == "thesis_text" and ctrl["rate_hz"] == 1000.0
    assert "profile" not in sim and "plant" not in ctrl
    force = plan.experiments(short=True, only=["force_detection"])[0].runs[0]
    assert run_values(force)[0]["publish_rate_hz"] == 100.0


def test_the_force_estimate_comes_back_as_plain_json_with_its_cost():
    out = run_experiment("force_detection")
    assert json.loads(json.dumps(out)) == out
    row = next(r for r in out["rows"] if r["applied"] == [0.0, 0.0, -100.0])
    assert abs(row["ratio_pct"] - 100.0) < 5.0
    assert out["runs"][0]["sim_values"]["plant"] == "realistic"
    assert out["cost"]["sim_s"] > 1.0 and out["cost"]["states"] > 100


def test_a_user_s_callable_controller_answers_every_state_and_sim_values_choose_the_plant():
    seen = []

    def hold_still(snap):
        assert isinstance(snap, StateSnapshot)
        seen.append(snap.time_s)
        return -2.0 * snap.dq_radps   # joint damping on top of the robot's gravity compensation

    out = run_experiment("stiffness", controller=hold_still, sim_values={"plant": "identified"})
    assert json.loads(json.dumps(out)) == out
    assert out["runs"][0]["controller"] == "callable"
    assert out["runs"][0]["sim_values"]["plant"] == "identified"
    assert len(seen) == out["cost"]["states"]
    assert np.all(np.diff(seen) >= 0.0)
    assert out["rows"] and out["rows"][0]["max_dev_mm"] > 0.0   # a push moved the damped arm
