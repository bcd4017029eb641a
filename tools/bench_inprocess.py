#!/usr/bin/env python3
"""The thesis's circle (path.launch's defaults: the cubic circle of appendix A.3, the PD with
the thesis's gains at 1 kHz) in one process, without ROS: :class:`~panda_sim.sim.world.SimWorld`
stepping the simulated Panda and the controller core answering every state, as the nodes do
over topics in lockstep. Prints the circle's progress and, last, one JSON line with
``sim_s_per_wall_s`` (simulated seconds per wall second), the per-step CPU time of the world
alone (``world_step_us``) and of the controller (``controller_step_us``).

    python3 tools/bench_inprocess.py [--seconds 10] [--plant identified]
"""
import argparse
import json
import time
from types import SimpleNamespace

import numpy as np

from panda_sim.sim.contact_monitor import ContactThresholds
from panda_sim.model.dynamics import PandaDynamics
from panda_sim.sim.external_force_estimator import EstimatorParams
from panda_sim.sim.joint_command import TORQUE_MODE, parse_joint_command
from panda_sim.model.panda_model import ARM_JOINT_NAMES, NEUTRAL_Q_RAD
from panda_sim.sim.plants import PLANT_NAMES, plant_by_name
from panda_sim.features.paths import path_from_params
from panda_sim.features.controller_core import FeatureController
from panda_sim.features.controller_config import (config_from_params, resolve_tuning_values,
                                                  tuning_from_values)
from panda_sim.sim.world import SimWorld
from panda_sim.sim.simulated_robot import RobotParams

DT_S = 1e-3


def snapshot(arm, time_s):
    """What the controller reads from RobotState/EndPointState, from the arm's observed state."""
    t = arm.terms
    return SimpleNamespace(time_s=time_s, T_base_ee=t.T_base_ee, jacobian=t.jacobian_ee,
                           twist=t.jacobian_ee @ t.dq_radps, mass_matrix=t.mass_matrix,
                           gravity_nm=t.gravity_nm, coriolis_nm=t.coriolis_nm,
                           wrench_ext_o=arm.estimate.wrench_o, robot_mode=arm.robot.status.robot_mode)


def control_step(arm, ctrl, time_s):
    """The controller's answer to the arm's state now, as the node gives it over topics: a
    fresh torque when due (no external force), the held one in between, as a command."""
    snap = snapshot(arm, time_s)
    if ctrl.due(time_s):
        ctrl.step(snap, np.zeros(3), arm.terms.q_rad, arm.terms.dq_radps)
    tau = ctrl.held_tau_nm
    if tau is not None:
        arm.robot.set_command(torque_command(tau), time_s)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="simulated seconds (default 10)")
    ap.add_argument("--plant", default="identified", choices=PLANT_NAMES)
    args = ap.parse_args()

    plant = plant_by_name(args.plant)
    world = SimWorld(DT_S)
    arm = world.add_arm(RobotParams(), EstimatorParams(inertials=plant.inertials),
                        ContactThresholds().validated(), model=PandaDynamics(plant.inertials),
                        plant=plant)
    arm.reset(NEUTRAL_Q_RAD)
    cfg = config_from_params({"goal_source": "path", "path_type": "cubic_circle"})
    tuning = tuning_from_values(resolve_tuning_values({}, cfg.compliance_profile), cfg)
    ctrl = FeatureController(cfg, tuning, arm.terms.T_base_ee, path_from_params(cfg.path_dict))

    steps = int(round(args.seconds / DT_S))
    world_cpu = ctrl_cpu = 0.0
    wall0 = time.monotonic()
    cpu0 = time.process_time()
    for k in range(steps):
        c0 = time.process_time()
        control_step(arm, ctrl, world.sim_time_s)
        c1 = time.process_time()
        world.step()
        c2 = time.process_time()
        ctrl_cpu += c1 - c0
        world_cpu += c2 - c1
        if (k + 1) % 2000 == 0:
            p = arm.terms.T_base_ee[:3, 3]
            print(f"t = {world.sim_time_s:5.2f} s  EE ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m  "
                  f"mode {arm.robot.status.robot_mode}", flush=True)
    wall = time.monotonic() - wall0
    cpu = time.process_time() - cpu0
    world.close()
    print(json.dumps({"sim_s": world.sim_time_s, "wall_s": round(wall, 3),
                      "sim_s_per_wall_s": round(world.sim_time_s / wall, 3),
                      "cpu_s": round(cpu, 3),
                      "world_step_us": round(world_cpu / steps * 1e6, 1),
                      "controller_step_us": round(ctrl_cpu / steps * 1e6, 1),
                      "plant": args.plant}))


def torque_command(tau_nm):
    """A TORQUE_MODE command, parsed as the simulator parses a JointCommand."""
    return parse_joint_command(TORQUE_MODE, ARM_JOINT_NAMES, (), (), tau_nm)


if __name__ == "__main__":
    main()
