#!/usr/bin/env python3
"""Figures of the external-force estimator on the simulated Panda (prints them; asserts nothing).

Usage (from the repository root)::

    .venv/bin/python tools/force_estimate_report.py [--quick] [--cost-steps N]

1. Applied vs estimated force at the flange point, per axis, 0.3 s after the onset, with the
   arm holding the neutral pose; then the same while the arm moves, and at the link7 centre of
   mass (Gazebo's body-wrench point).
2. Settling time (2 %) of the estimate after a step force.
3. At-rest residual (no force) with the model error off and on.
4. Sensor noise: what a Gaussian torque-sensor noise does to the estimate.
5. Call order: the error when the simulator calls the estimator at the wrong moment.
6. Per-step cost of ``ExternalForceEstimator.update`` on this machine.

Errors are relative to |F|; "leak" is the largest force component on the other axes.
"""
import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

import pybullet  # noqa: E402

from panda_sim.sim.external_force_estimator import (EstimatorParams,  # noqa: E402
                                                ExternalForceEstimator, TorqueSensorNoise)
from panda_sim.sim.joint_command import TORQUE_MODE, ParsedCommand  # noqa: E402
from panda_sim.sim.momentum_observer import DEFAULT_GAIN_PER_S  # noqa: E402
from panda_sim.model.panda_model import NEUTRAL_Q_RAD  # noqa: E402
from panda_sim.sim.pybullet_arm import PyBulletWorld  # noqa: E402
from panda_sim.sim.simulated_robot import SimulatedRobot  # noqa: E402

DT = 1e-3
ONSET_S = 0.05
SETTLE_S = 0.3
KP = np.array([600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0])
KD = np.array([50.0, 50.0, 50.0, 40.0, 15.0, 10.0, 4.0])
OTHER_POSE = NEUTRAL_Q_RAD + np.array([0.4, 0.3, -0.5, 0.6, 0.7, -0.4, 0.2])


def moving_effort(t, q, dq):
    amp = 0.05 * np.array([1.0, 0.5, 1.0, -0.5, 1.0, 0.5, 1.0])
    w = 2.0 * np.pi
    return KP * (NEUTRAL_Q_RAD + amp * np.sin(w * t) - q) + KD * (amp * w * np.cos(w * t) - dq)


class Rig:
    def __init__(self):
        self.world = PyBulletWorld(time_step_s=DT)
        self.arm = self.world.add_arm()
        self.robot = SimulatedRobot(self.arm, DT)

    def run(self, est, seconds, force_n=None, point="ee", effort=None, q0=NEUTRAL_Q_RAD,
            order="right", noise=None):
        """Returns times, wrench_o per step, max |dq| and whether a drive saturated (both from
        0.3 s after the onset on), and the application point minus the EE point per step."""
        arm, robot = self.arm, self.robot
        robot.reset(q0)
        est.reset()
        link = arm.hand_link if point == "ee" else arm.link_ids["panda_link7"]
        n = int(round(seconds / DT))
        wrench, dq_max, levers, saturated = np.zeros((n, 6)), 0.0, np.zeros((n, 3)), False
        for k in range(n):
            t = k * DT
            q, dq = arm.joint_state()
            if effort is not None:
                robot.set_command(ParsedCommand(TORQUE_MODE, effort=effort(t, q, dq)), t)
            p_ee = arm.link_pose("panda_hand")[:3, 3]
            p = p_ee if point == "ee" else np.array(
                pybullet.getLinkState(arm.body, link, physicsClientId=arm.client)[0])
            levers[k] = p - p_ee
            if force_n is not None and t >= ONSET_S - 1e-9:
                pybullet.applyExternalForce(arm.body, link, [float(f) for f in force_n],
                                            p.tolist(), pybullet.WORLD_FRAME,
                                            physicsClientId=arm.client)
            if order == "before_torques":  # status still holds the previous step's torque
                tau = robot.status.tau_applied_nm.copy()
                wrench[k] = est.update(q, dq, noise(tau) if noise else tau).wrench_o
            robot.compute_torques(t)
            tau = robot.status.tau_applied_nm.copy()
            if order == "right":
                wrench[k] = est.update(q, dq, noise(tau) if noise else tau).wrench_o
            self.world.step()
            robot.check_limits()
            if order == "after_step":  # the new state with the torque that led to it
                q1, dq1 = arm.joint_state()
                wrench[k] = est.update(q1, dq1, noise(tau) if noise else tau).wrench_o
            if t >= ONSET_S + SETTLE_S:
                saturated |= bool(robot.status.torque_saturated.any())
                dq_max = max(dq_max, float(np.abs(dq).max()))
        return np.arange(n) * DT, wrench, dq_max, saturated, levers


def errors(w, force):
    axis = int(np.argmax(np.abs(force)))
    mag = np.linalg.norm(force)
    err = w[..., :3] - force
    others = [i for i in range(3) if i != axis]
    return np.abs(err[..., axis]) / mag, np.abs(err[..., others]).max(axis=-1) / mag


def force_table(rig, est, title, forces, **kw):
    print(f"\n{title}")
    print(f"{'applied F (N)':>22} | {'estimated at +0.3 s (N)':>27} | {'err %':>6} {'leak %':>6} "
          f"{'|M| Nm':>7} | {'worst err/leak % over +0.3..0.5 s':>33} | sat")
    for f in forces:
        force = np.array(f, float)
        t, w, dq_max, sat, levers = rig.run(est, ONSET_S + SETTLE_S + 0.2, force, **kw)
        k = int(round((ONSET_S + SETTLE_S) / DT))
        e, leak = errors(w[k], force)
        win = t >= ONSET_S + SETTLE_S - 1e-9
        ew, lw = errors(w[win], force)
        moment = w[k, 3:]
        if kw.get("point") == "com":
            moment = moment - np.cross(levers[k], force)  # what is left of (c - p) x F
        est_txt = np.array2string(w[k, :3], precision=2, floatmode="fixed", suppress_small=True)
        print(f"{np.array2string(force, precision=0, floatmode='fixed'):>22} | {est_txt:>27} | "
              f"{100 * e:6.3f} {100 * leak:6.3f} {np.linalg.norm(moment):7.4f} | "
              f"{100 * ew.max():15.3f} {100 * lw.max():17.3f} | {'yes' if sat else 'no'}"
              + (f"   (max |dq| {dq_max:.2f} rad/s in the window)" if kw.get("effort") else ""))


def settling_time(rig, est, force):
    t, w, *_ = rig.run(est, ONSET_S + 0.5, np.array(force))
    e, leak = errors(w, np.array(force))
    bad = np.flatnonzero((np.maximum(e, leak) > 0.02) & (t >= ONSET_S - 1e-9))
    return t[bad.max() + 1] - ONSET_S if len(bad) else 0.0


def residual(rig, est, q0):
    _, w, *_ = rig.run(est, 0.5, q0=q0)
    return np.linalg.norm(w[-1, :3]), np.linalg.norm(w[-1, 3:])


def cost(rig, est, steps):
    """update() wall time per step while the arm moves, pushed (us): min, median, p99."""
    arm, robot = rig.arm, rig.robot
    robot.reset(NEUTRAL_Q_RAD)
    est.reset()
    times = np.zeros(steps)
    for k in range(steps):
        t = k * DT
        q, dq = arm.joint_state()
        robot.set_command(ParsedCommand(TORQUE_MODE, effort=moving_effort(t, q, dq)), t)
        pybullet.applyExternalForce(arm.body, arm.hand_link, [0.0, 0.0, -30.0],
                                    arm.link_pose("panda_hand")[:3, 3].tolist(),
                                    pybullet.WORLD_FRAME, physicsClientId=arm.client)
        robot.compute_torques(t)
        tau = robot.status.tau_applied_nm
        t0 = time.perf_counter()
        est.update(q, dq, tau)
        times[k] = time.perf_counter() - t0
        rig.world.step()
    us = times * 1e6
    return us.min(), np.median(us), np.percentile(us, 99)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer forces")
    ap.add_argument("--cost-steps", type=int, default=5000)
    args = ap.parse_args()
    rig = Rig()
    est = ExternalForceEstimator(EstimatorParams(time_step_s=DT))
    p = est.params.observer
    print(f"observer gain K_O = {DEFAULT_GAIN_PER_S:g} /s per joint (time constant "
          f"{1000 / DEFAULT_GAIN_PER_S:g} ms), output low-pass "
          f"{1000 * p.filter_time_constant_s:g} ms; the wrench is computed from the filtered "
          f"torques; sign {est.params.force_sign}")

    mags = (30.0, 100.0) if args.quick else (30.0, 60.0, 100.0)
    forces = []
    for axis in range(3):
        for m in mags:
            for s in (-1.0, 1.0):
                f = np.zeros(3)
                # -100 N along x is beyond what joint 6 can hold at the neutral pose (~89 N)
                f[axis] = s * (80.0 if (axis == 0 and s < 0 and m == 100.0) else m)
                forces.append(f)
    force_table(rig, est, "1a. force at the flange point, arm holding the neutral pose", forces)
    force_table(rig, est, "1b. while the arm moves (joint-impedance sine, 1 Hz, 0.05 rad)",
                [(0, 0, -100.0), (100.0, 0, 0), (0, -100.0, 0), (-60.0, 0, 0), (0, 60.0, 0)],
                effort=moving_effort)
    force_table(rig, est, "1c. force at the link7 centre of mass (|M| = moment minus (c - p) x F)",
                [(100.0, 0, 0), (0, -100.0, 0), (0, 0, -80.0), (0, 0, 100.0)], point="com")

    print("\n2. settling time to 2 % after a step force")
    for f in [(0, 0, -100.0), (100.0, 0, 0), (0, 60.0, 0)]:
        print(f"   F = {f}: {1000 * settling_time(rig, est, f):.0f} ms")

    print("\n3. at-rest residual, no force (|F| N, |M| Nm) at the neutral / another pose")
    vals = [residual(rig, est, q) for q in (NEUTRAL_Q_RAD, OTHER_POSE)]
    print("   model error off: " + ", ".join(f"{f:.2e} N {m:.2e} Nm" for f, m in vals))
    for frac, pattern in [(0.05, "alternating"), (0.10, "alternating"), (0.05, "uniform"),
                          (0.05, "random")]:
        with ExternalForceEstimator(EstimatorParams(mass_error_fraction=frac,
                                                    mass_error_pattern=pattern)) as e2:
            vals = [residual(rig, e2, q) for q in (NEUTRAL_Q_RAD, OTHER_POSE)]
        print(f"   mass error {frac:.2f} {pattern:>11}: " + ", ".join(
            f"{f:.3f} N {m:.3f} Nm" for f, m in vals))
    print("   (the real Panda: about 1.4-1.7 N and 0.45 Nm, github.com/frankaemika/franka_ros/issues/404)")

    print("\n4. torque-sensor noise at rest (std of |F| over 0.4 s)")
    for std in (0.01, 0.05, 0.1):
        _, w, *_ = rig.run(est, 0.5, noise=TorqueSensorNoise(std, seed=1))
        f = w[100:, :3]
        print(f"   sensor std {std:.2f} Nm: force std per axis "
              f"{np.array2string(f.std(axis=0), precision=3)} N, "
              f"max |F| {np.linalg.norm(f, axis=1).max():.3f} N")

    print("\n5. call order (force -100 N z while moving; worst error/leak % over +0.3..0.5 s)")
    for order, what in [("right", "after compute_torques, before the step (right)"),
                        ("after_step", "after the step, new q/dq with that torque"),
                        ("before_torques", "before compute_torques (previous torque)")]:
        force = np.array([0.0, 0.0, -100.0])
        t, w, *_ = rig.run(est, ONSET_S + SETTLE_S + 0.2, force, effort=moving_effort, order=order)
        win = t >= ONSET_S + SETTLE_S - 1e-9
        e, leak = errors(w[win], force)
        print(f"   {what:<50}: {100 * e.max():.3f} / {100 * leak.max():.3f}")

    print("\n6. per-step cost of ExternalForceEstimator.update (us)")
    lo, med, p99 = cost(rig, est, args.cost_steps)
    load = os.getloadavg()[0]
    print(f"   min {lo:.1f}, median {med:.1f}, p99 {p99:.1f}   "
          f"(load average {load:.1f} on {os.cpu_count()} cores)")
    est.close()
    rig.world.close()


if __name__ == "__main__":
    main()
