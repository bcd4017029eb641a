#!/usr/bin/env python3
"""The thesis's circle (path.launch's: the cubic circle of appendix A.3, the controller at 1 kHz)
in one process, without ROS: :class:`~panda_sim.experiments.inprocess.LockstepSession`, the
simulator node's world and lockstep with the controller node's cycle. Prints the circle's
progress and, last, one JSON line: ``sim_s_per_cpu_s`` (simulated seconds per CPU second: real
time per core), ``sim_s_per_wall_s``, and the mean CPU time per simulated millisecond of the
world's step (``world_step_us``), of the controller's answer (``controller_step_us``: the state's snapshot,
the controller, the command's hand-over) and of the rest of the loop (``rest_us``); the CPU
time is shared out as the wall time was.

    OPENBLAS_NUM_THREADS=1 python3 tools/bench_inprocess.py [--seconds 10] [--plant realistic]
        [--profile thesis|tuned]
"""
import argparse
import json
import time

from panda_sim.experiments.inprocess import FeatureControllerAnswer, LockstepSession
from panda_sim.sim.plants import PLANT_NAMES


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="simulated seconds (default 10)")
    ap.add_argument("--plant", default="realistic", choices=PLANT_NAMES)
    ap.add_argument("--plant-seed", type=int, default=1)
    ap.add_argument("--profile", default="thesis", choices=("thesis", "tuned"))
    args = ap.parse_args()

    controller = FeatureControllerAnswer(dict(goal_source="path", path_type="cubic_circle",
                                              profile=args.profile, rate_hz=1000.0))
    session = LockstepSession(dict(plant=args.plant, plant_seed=args.plant_seed,
                                   torque_sensor_noise_seed=args.plant_seed, lockstep=True),
                              controller, record=False, timing=True)
    session.world_s = session.controller_s = 0.0
    steps0 = session.world.step_count
    wall0, cpu0 = time.perf_counter(), time.process_time()
    next_print_s = 2.0
    while session.now_s < args.seconds - 1e-9:
        session.step_state()
        if session.now_s >= next_print_s - 1e-9:
            next_print_s += 2.0
            p = session.arm.terms.T_base_ee[:3, 3]
            print(f"t = {session.now_s:5.2f} s  EE ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m  "
                  f"mode {session.arm.robot.status.robot_mode}", flush=True)
    wall = time.perf_counter() - wall0
    cpu = time.process_time() - cpu0
    steps = session.world.step_count - steps0
    session.close()
    sim_s = steps * session.world.dt_s
    # the loop's CPU time shared out as its wall time was (perf_counter is cheap enough to
    # read around every step; the CPU clocks cost microseconds a reading)
    share = cpu / wall
    world_us = session.world_s * share / steps * 1e6
    controller_us = session.controller_s * share / steps * 1e6
    print(json.dumps({"sim_s": round(sim_s, 3), "wall_s": round(wall, 3), "cpu_s": round(cpu, 3),
                      "sim_s_per_wall_s": round(sim_s / wall, 3),
                      "sim_s_per_cpu_s": round(sim_s / cpu, 3),
                      "world_step_us": round(world_us, 1),
                      "controller_step_us": round(controller_us, 1),
                      "rest_us": round(cpu / steps * 1e6 - world_us - controller_us, 1),
                      "plant": args.plant, "profile": args.profile}))


if __name__ == "__main__":
    main()
