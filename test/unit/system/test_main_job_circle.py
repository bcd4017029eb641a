"""The main job's circle (main.launch: path.launch's cubic circle, the tuned profile at
1 kHz with the gains main.launch sets for real time) on the default realistic plant, in-process: the simulated arm and the controller's core
answering every state, as the nodes do in lockstep (panda_sim.experiments.inprocess's loop).

* the tuned profile starts the circle well within 5 s, then its hand spans more than 80 % of
  the circle's diameter along y and z and stays within 10 mm of the path on average
  (test/integration/main_job_figures.py), the robot in MOVE throughout, no joint faster than
  a fifth of its velocity limit;
* the same after a 0.3 s stall of the commands in the middle of the lap (the robot holds the
  arm itself, IDLE): the path's clock waits, nothing runs away, no reflex;
* the thesis profile's PD rests centimetres short of the circle's start on this plant
  (docs/plants.md); the path starts anyway once the arm has settled, with the residual in
  the event, instead of waiting for ever.

main_job.test asserts the same figures on main.launch in real time.
"""
import pathlib
import sys

import numpy as np
import pytest

from panda_sim.features.controller.controller_config import (config_from_params,
                                                             resolve_tuning_values,
                                                             tuning_from_values)
from panda_sim.features.controller.controller_core import FeatureController
from panda_sim.features.paths import path_from_params
from panda_sim.model import robot_modes
from panda_sim.model.panda_model import NEUTRAL_Q_RAD, PANDA_LIMITS
from panda_sim.experiments.inprocess import node_world, snapshot_of as snapshot, torque_command

ROOT = pathlib.Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "test" / "integration"))
import main_job_figures as fig  # noqa: E402

DT_S = 1e-3
LAP_S = 10.0


def run_main_job(profile, seconds, stall_at_s=None, stall_s=0.0, rate_hz=1000.0):
    """EE positions (n, 3) and times, the events with their times, the robot modes seen and
    the largest joint speed as a share of its limit."""
    _, world = node_world({"plant_seed": 0})   # the default plant, arm 0 (not picked)
    try:
        arm = world.arms[0]
        arm.reset(NEUTRAL_Q_RAD)
        cfg = config_from_params({"goal_source": "path", "path_type": "cubic_circle",
                                  "profile": profile, "rate_hz": rate_hz})
        tuning = tuning_from_values(resolve_tuning_values(fig.launch_gains(),
                                                          cfg.compliance_profile), cfg)
        ctrl = FeatureController(cfg, tuning, arm.terms.T_base_ee, path_from_params(cfg.path_dict))
        ts, ee, events, modes, speed = [], [], [], set(), 0.0
        stalled = False
        while world.sim_time_s < seconds:
            t = world.sim_time_s
            if stall_at_s is not None and not stalled and t >= stall_at_s:
                stalled = True
                for _ in range(int(round(stall_s / DT_S))):   # no command: the robot holds
                    world.step()
                    modes.add(arm.robot.status.robot_mode)
                t = world.sim_time_s
            if ctrl.due(t):
                result = ctrl.step(snapshot(arm, t), np.zeros(3), arm.terms.q_rad,
                                   arm.terms.dq_radps)
                events += [(t, e) for e in result.events]
            arm.robot.set_command(torque_command(ctrl.held_tau_nm), t)
            world.step()
            ts.append(world.sim_time_s)
            ee.append(arm.terms.T_base_ee[:3, 3].copy())
            modes.add(arm.robot.status.robot_mode)
            speed = max(speed, float(np.max(np.abs(arm.terms.dq_radps)
                                            / PANDA_LIMITS.dq_max_radps)))
        return np.array(ts), np.array(ee), events, modes, speed
    finally:
        world.close()


def started_at_s(events):
    return next(t for t, e in events if e.startswith("path started"))


@pytest.mark.parametrize("stall", [False, True], ids=["steady", "stall"])
def test_the_tuned_main_job_follows_its_circle_on_the_realistic_plant(stall):
    t, ee, events, modes, speed = run_main_job("tuned", LAP_S + 1.5, stall_at_s=5.0 if stall
                                               else None, stall_s=0.3)
    t0 = started_at_s(events)
    f = fig.figures(ee, ee[t >= t0])
    print(f"tuned{' with a 0.3 s stall' if stall else ''}: path started at {t0:.2f} s; "
          f"{fig.describe(f)}; modes {sorted(modes)}; peak joint speed {speed:.0%} of its limit")
    assert t0 <= fig.MAX_START_DELAY_S
    assert f["coverage_y"] >= fig.MIN_COVERAGE and f["coverage_z"] >= fig.MIN_COVERAGE
    assert f["mean_to_path_m"] <= fig.MAX_MEAN_DISTANCE_M
    assert robot_modes.REFLEX not in modes
    if not stall:
        assert modes == {robot_modes.MOVE}
    assert speed < 0.2


def test_the_thesis_main_job_starts_its_path_from_where_the_arm_settled():
    t, ee, events, modes, speed = run_main_job("thesis", 4.0, rate_hz=100.0)
    text = [e for _, e in events if e.startswith("path started")]
    print(f"thesis: {text}")
    assert text and "settled" in text[0]
    assert started_at_s(events) <= fig.MAX_START_DELAY_S
    assert robot_modes.REFLEX not in modes
