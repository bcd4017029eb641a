"""The safety stop under a push on the default realistic plant, in-process (no ROS).

The push: a body wrench at panda_link7's centre of mass along +-x, +-y and -z (base frame),
ramped from 0 to 120 N in 1.2 s and then kept, on the arm at the neutral pose holding its
start pose with the compliance law (A.4) at 1 kHz; the controller sees it only through the
simulator's external-force estimate (environment on robot), as the node does.

Asserted, with the tuned profile and the default damped compliance (security threshold
80 N): the stop fires along every direction, at most 50 ms after the estimate's magnitude first
reaches 80 N, and the hand then moves less than 5 mm while the push is at most 100 N, with no
joint reflex up to 100 N, along +x, +-y and -z. Along -x the wrist cannot hold it: at the neutral pose the
push's moment and gravity load panda_joint6 in the same sense, its 12 Nm are reached near
90 N, and the arm gives way into a joint reflex near 100 N (asserted: the hand moves less
than 5 mm while the push is at most 90 N, panda_joint6 at its limit, then a reflex). Printed
per direction (docs/safety.md quotes them): the stop's latency, the applied push then, the
hand's largest distance from where it stopped while the push is at most 100 N (90 N along -x),
and a joint reflex (its time, the push then). With the thesis's PD and compliance profile
(200 N), the push spins a joint into its velocity reflex in stiffness mode, before any stop
(asserted, the push then printed): its 50 N/m do not hold the arm.
"""

import numpy as np
import pytest

from panda_sim.model.force_sign import force_env_on_robot_n
from panda_sim.features.controller.controller_config import (config_from_params,
                                                             resolve_tuning_values,
                                                             tuning_from_values)
from panda_sim.features.controller.controller_core import FeatureController
from panda_sim.model import robot_modes
from panda_sim.model.panda_model import NEUTRAL_Q_RAD, PANDA_LIMITS
from panda_sim.experiments.inprocess import node_world, snapshot_of as snapshot, torque_command


DT_S = 1e-3
PUSH_START_S, RAMP_S, PEAK_N = 0.3, 1.2, 120.0
HELD_PUSH_N = 100.0
MAX_MOVED_M = 5e-3
#: along -x the wrist holds the stop up to about this push (see the module docstring)
WRIST_HELD_PUSH_N = 90.0
WRIST_JOINT = 5   # panda_joint6
WRIST_TAU_MAX_NM = float(PANDA_LIMITS.tau_max_nm[WRIST_JOINT])
MAX_LATENCY_S = 0.050
DIRECTIONS = {"+x": (1, 0, 0), "-x": (-1, 0, 0), "+y": (0, 1, 0), "-y": (0, -1, 0),
              "-z": (0, 0, -1)}


def push_n(t_s):
    return PEAK_N * min(max(t_s - PUSH_START_S, 0.0) / RAMP_S, 1.0)


def pushed(direction, profile="tuned", compliance_profile="damped", seconds=1.8,
           held_push_n=HELD_PUSH_N):
    """``{latency_s, push_at_stop_n, moved_m, reflex, wrist_peak_nm}`` of one push (None where
    nothing happened); ``moved_m`` is while the push is at most ``held_push_n``; ``reflex`` is
    ``(time_s, push_n)``; ``wrist_peak_nm`` panda_joint6's largest drive torque after the stop
    (until a reflex)."""
    _, world = node_world({"plant_seed": 0})   # the default plant, arm 0 (not picked)
    try:
        arm = world.arms[0]
        arm.reset(NEUTRAL_Q_RAD)
        cfg = config_from_params({"goal_source": "marker", "law": "compliance",
                                  "compliance_profile": compliance_profile,
                                  "profile": profile, "rate_hz": 1000.0})
        tuning = tuning_from_values(resolve_tuning_values({}, cfg.compliance_profile), cfg)
        threshold_n = tuning.compliance.force_filter.security_threshold_n
        ctrl = FeatureController(cfg, tuning, arm.terms.T_base_ee, None)
        u = np.asarray(direction, dtype=float)
        crossed = stopped = x_stop = reflex = None
        moved = wrist = 0.0
        while world.sim_time_s < seconds:
            t = world.sim_time_s
            snap = snapshot(arm, t)
            force = force_env_on_robot_n(snap.wrench_ext_o[:3], "environment_on_robot")
            if crossed is None and np.linalg.norm(force) >= threshold_n:
                crossed = t
            if ctrl.due(t):
                result = ctrl.step(snap, force, arm.terms.q_rad, arm.terms.dq_radps)
                if result.mode == "safety_stop" and stopped is None:
                    stopped, x_stop = t, arm.terms.T_base_ee[:3, 3].copy()
            arm.robot.set_command(torque_command(ctrl.held_tau_nm), t)
            f = push_n(t)
            world.step({arm: {"panda_link7": (f * u, np.zeros(3))}} if f > 0.0 else None)
            if x_stop is not None and push_n(world.sim_time_s) <= held_push_n:
                moved = max(moved, float(np.linalg.norm(arm.terms.T_base_ee[:3, 3] - x_stop)))
            if x_stop is not None and reflex is None:
                wrist = max(wrist, abs(float(arm.robot.status.tau_motor_nm[WRIST_JOINT])))
            if reflex is None and arm.robot.status.robot_mode == robot_modes.REFLEX:
                reflex = (world.sim_time_s, push_n(world.sim_time_s))
        return {"threshold_n": threshold_n,
                "latency_s": None if stopped is None or crossed is None else stopped - crossed,
                "push_at_stop_n": None if stopped is None else push_n(stopped),
                "moved_m": None if stopped is None else moved, "reflex": reflex,
                "held_push_n": held_push_n, "wrist_peak_nm": wrist}
    finally:
        world.close()


def describe(name, r):
    stop = ("no stop" if r["latency_s"] is None else
            f"stop {r['latency_s'] * 1e3:.0f} ms after the estimate reached "
            f"{r['threshold_n']:g} N (push {r['push_at_stop_n']:.0f} N), hand then moved "
            f"{r['moved_m'] * 1e3:.1f} mm while the push <= {r['held_push_n']:g} N, "
            f"panda_joint6 up to {r['wrist_peak_nm']:.1f} Nm")
    reflex = "no reflex" if r["reflex"] is None else \
        f"joint reflex at {r['reflex'][0]:.2f} s (push {r['reflex'][1]:.0f} N)"
    return f"{name}: {stop}; {reflex}"


@pytest.mark.parametrize("name", list(DIRECTIONS))
def test_the_stop_fires_within_50_ms_of_the_estimate_reaching_80_n_and_holds(name):
    wrist_bound = name == "-x"
    r = pushed(DIRECTIONS[name], held_push_n=WRIST_HELD_PUSH_N if wrist_bound else HELD_PUSH_N)
    print("tuned, damped (80 N), " + describe(name, r))
    assert r["latency_s"] is not None, "no safety stop"
    assert r["latency_s"] <= MAX_LATENCY_S
    assert r["moved_m"] < MAX_MOVED_M
    if wrist_bound:
        assert r["wrist_peak_nm"] >= WRIST_TAU_MAX_NM - 0.1
        assert r["reflex"] is not None and r["reflex"][1] < PEAK_N
    else:
        assert r["reflex"] is None or r["reflex"][1] > HELD_PUSH_N


def test_the_thesis_pd_gives_way_to_the_push_before_any_stop():
    for name, u in DIRECTIONS.items():
        r = pushed(u, "thesis", "thesis_text", seconds=1.0)
        print("thesis PD, thesis_text (200 N), " + describe(name, r))
        assert r["reflex"] is not None and r["latency_s"] is None
