"""The step's equivalence with the reference code: its trace (``step_trace``, recorded before
the step was made faster) replayed.

Open loop: the controller is given the recorded states (the measured joints, the model's terms
there, the estimate) and must answer each with the recorded torque within 1e-9 Nm. Closed loop:
the same 10 s run again (same plant, seed and controller) must apply the recorded torque at
every physics step and command the recorded torque at every state, within 1e-9 Nm: the world's
step, the model, the sensors' random draws (their order included) and the controller all
unchanged.
"""
import numpy as np
import pytest

import step_trace
from panda_sim.experiments.inprocess import StateSnapshot
from panda_sim.sim.parameters import SIMULATOR_PARAMETERS
from panda_sim.sim.simulator_setup import simulator_setup
from panda_sim.model.dynamics import PandaDynamics

TOLERANCE_NM = 1e-9


def _model():
    setup = simulator_setup(SIMULATOR_PARAMETERS.validated(step_trace.SIM_VALUES))
    return PandaDynamics(setup.plant.model_inertials, ee_tcp=setup.ee_tcp,
                         finger_opening_m=setup.finger_opening_m)


@pytest.mark.parametrize("profile", step_trace.PROFILES)
def test_the_controller_answers_the_recorded_states_with_the_recorded_torques(profile):
    ref = step_trace.load(profile)
    model = _model()
    answer = step_trace.controller(profile)
    worst = 0.0
    for k, t_s in enumerate(ref["time_s"]):
        terms = model.evaluate(ref["q_rad"][k], ref["dq_radps"][k])
        snap = StateSnapshot(time_s=float(t_s), T_base_ee=terms.T_base_ee,
                             jacobian=terms.jacobian_ee, twist=terms.jacobian_ee @ terms.dq_radps,
                             mass_matrix=terms.mass_matrix, gravity_nm=terms.gravity_nm,
                             coriolis_nm=terms.coriolis_nm, wrench_ext_o=ref["wrench_o"][k],
                             robot_mode=int(ref["robot_mode"][k]), q_rad=terms.q_rad,
                             dq_radps=terms.dq_radps, tau_measured_nm=np.zeros(7),
                             applied_wrench_o=np.zeros(6))
        tau = answer(snap)
        worst = max(worst, float(np.max(np.abs(tau - ref["tau_controller_nm"][k]))))
        assert worst <= TOLERANCE_NM, f"state {k} (t = {t_s:.3f} s): {tau} vs " \
                                      f"{ref['tau_controller_nm'][k]}"
    print(f"{profile}: {len(ref['time_s'])} states, largest difference {worst:.3g} Nm")


@pytest.mark.parametrize("profile", step_trace.PROFILES)
def test_the_closed_loop_run_applies_the_recorded_torques(profile):
    ref = step_trace.load(profile)
    now = step_trace.record(profile, seconds=ref["time_s"].size * 1e-3)
    for key, tol in (("tau_applied_nm", TOLERANCE_NM), ("tau_controller_nm", TOLERANCE_NM),
                     ("wrench_o", 1e-9), ("q_rad", 1e-12), ("dq_radps", 1e-9)):
        diff = np.abs(now[key] - ref[key])
        k = int(np.argmax(diff.max(axis=1)))
        print(f"{profile} {key}: largest difference {diff.max():.3g} at step {k}")
        assert diff.max() <= tol, f"{key} differs by {diff.max():.3g} at step {k}"
    assert np.array_equal(now["robot_mode"], ref["robot_mode"])
