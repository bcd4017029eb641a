"""Why main.launch and task_space.launch run the tuned profile at 15 rad/s in real time, in-process.

In real time the controller node answers each state after a delay (its own computation, rospy,
the other processes on a loaded machine); meanwhile the simulator goes on with the previous
torque, and holds the arm itself once that is stale (counted as a stale hold). Here the controller's core takes a
random time per state (exponential, seeded; states arriving meanwhile are dropped, as its
queue of one does) and its torque reaches the robot only then. The tuned profile's own
40 rad/s (16 ms of delay margin, docs/tuned_profile.md) spins the wrist into a joint-velocity
reflex within a second at a mean delay of 10 ms, as main.launch did in real time on a loaded
2-core machine before; the launch files' 15 rad/s follow the circle at twice that delay.
"""
import pathlib
import sys

import numpy as np

from panda_sim.features.controller.controller_config import (config_from_params,
                                                             resolve_tuning_values,
                                                             tuning_from_values)
from panda_sim.features.controller.controller_core import FeatureController
from panda_sim.features.paths import path_from_params
from panda_sim.model import robot_modes
from panda_sim.model.panda_model import NEUTRAL_Q_RAD
from panda_sim.experiments.inprocess import node_world, snapshot_of as snapshot, torque_command

ROOT = pathlib.Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "test" / "integration"))
import main_job_figures as fig  # noqa: E402

DT_S = 1e-3


def delayed_circle(gains, mean_delay_s, seconds, seed=1):
    """Robot modes seen (counts) and the time of a reflex (None) on the main job's circle."""
    rng = np.random.default_rng(seed)
    _, world = node_world({"plant_seed": 0})   # the default plant, arm 0 (not picked)
    try:
        arm = world.arms[0]
        arm.reset(NEUTRAL_Q_RAD)
        cfg = config_from_params({"goal_source": "path", "path_type": "cubic_circle",
                                  "profile": "tuned", "rate_hz": 1000.0})
        tuning = tuning_from_values(resolve_tuning_values(gains, cfg.compliance_profile), cfg)
        ctrl = FeatureController(cfg, tuning, arm.terms.T_base_ee, path_from_params(cfg.path_dict))
        pending, busy_until, modes = [], 0, {}
        for k in range(int(round(seconds / DT_S))):
            t = world.sim_time_s
            if k >= busy_until:       # the controller takes this state
                delay = max(1, int(round(rng.exponential(mean_delay_s / DT_S))))
                if ctrl.due(t):
                    ctrl.step(snapshot(arm, t), np.zeros(3), arm.terms.q_rad, arm.terms.dq_radps)
                pending.append((k + delay, ctrl.held_tau_nm.copy()))
                busy_until = k + delay
            while pending and pending[0][0] <= k:
                arm.robot.set_command(torque_command(pending.pop(0)[1]), t)
            world.step()
            mode = arm.robot.status.robot_mode
            modes[mode] = modes.get(mode, 0) + 1
            if mode == robot_modes.REFLEX:
                return modes, t
        return modes, None
    finally:
        world.close()


def test_the_profiles_own_gains_end_in_a_reflex_at_a_10_ms_delay():
    modes, reflex_s = delayed_circle({}, 0.010, 3.0)
    print(f"40 rad/s, 10 ms mean delay: modes {modes}, reflex at {reflex_s} s")
    assert reflex_s is not None


def test_the_launch_files_gains_follow_at_a_20_ms_delay():
    gains = fig.launch_gains("main.launch")
    assert gains == fig.launch_gains("task_space.launch")
    modes, reflex_s = delayed_circle(gains, 0.020, 6.0)
    print(f"{gains}, 20 ms mean delay: modes {modes}, reflex at {reflex_s} s")
    assert reflex_s is None
    assert modes.get(robot_modes.MOVE, 0) > 0.8 * sum(modes.values())
