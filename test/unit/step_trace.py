"""A reference trace of the in-process circle, step by step, and its replay.

:func:`record` runs the circle (the plan's cubic circle, 1 kHz, one profile, the realistic
plant with its sensors, friction and observer) in a
:class:`~panda_sim.experiments.inprocess.LockstepSession` and keeps, per state: the measured
joints and the estimate the controller read, the controller's torque and the torque the world
applied. ``python3 test/unit/step_trace.py`` writes the trace files of the reference code
(``test/unit/data/step_trace_<profile>.npz``); ``test_step_equivalence`` replays them.
"""
import argparse
import pathlib

import numpy as np

from panda_sim.experiments.inprocess import FeatureControllerAnswer, LockstepSession

DATA = pathlib.Path(__file__).resolve().parent / "data"
SECONDS = 10.0
PROFILES = ("thesis", "tuned")
SIM_VALUES = dict(plant="realistic", plant_seed=1, torque_sensor_noise_seed=1, lockstep=True)


def controller(profile):
    return FeatureControllerAnswer(dict(goal_source="path", path_type="cubic_circle",
                                        profile=profile, rate_hz=1000.0))


class TracingAnswer:
    """Answers with ``inner`` and keeps what it read and answered."""

    def __init__(self, inner):
        self.inner = inner
        self.log = inner.log
        self.rows = []

    def __call__(self, snap):
        tau = self.inner(snap)
        self.rows.append((snap.time_s, snap.robot_mode, snap.q_rad.copy(), snap.dq_radps.copy(),
                          np.array(snap.wrench_ext_o),
                          np.full(7, np.nan) if tau is None else np.array(tau)))
        return tau


def record(profile, seconds=SECONDS):
    """The trace (a dict of arrays) of ``seconds`` of the circle with ``profile``."""
    answer = TracingAnswer(controller(profile))
    session = LockstepSession(SIM_VALUES, answer, record=False)
    applied = []
    try:
        while session.now_s < seconds - 1e-9:
            session.step_state()
            applied.append(np.array(session.arm.robot.status.tau_applied_nm))
    finally:
        session.close()
    rows = answer.rows[:len(applied)]
    return dict(time_s=np.array([r[0] for r in rows]), robot_mode=np.array([r[1] for r in rows]),
                q_rad=np.array([r[2] for r in rows]), dq_radps=np.array([r[3] for r in rows]),
                wrench_o=np.array([r[4] for r in rows]),
                tau_controller_nm=np.array([r[5] for r in rows]),
                tau_applied_nm=np.array(applied))


def path(profile):
    return DATA / f"step_trace_{profile}.npz"


def load(profile):
    with np.load(path(profile)) as f:
        return {k: f[k] for k in f.files}


def main():
    ap = argparse.ArgumentParser(description="write the reference step traces")
    ap.add_argument("--profiles", nargs="+", default=list(PROFILES))
    a = ap.parse_args()
    DATA.mkdir(exist_ok=True)
    for profile in a.profiles:
        np.savez_compressed(path(profile), **record(profile))
        print(path(profile), path(profile).stat().st_size, "bytes")


if __name__ == "__main__":
    main()
