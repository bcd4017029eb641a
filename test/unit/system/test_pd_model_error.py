"""The controller's PD (the thesis's gains) on a plant that is not its model, in-process.

The controller node's core (``FeatureController``, goal_source fixed, 1 kHz) commands the
simulated arm towards a resting goal 10.7 cm along x from the neutral pose, as a drag of the
RViz marker does. Gravity compensation is the robot's model; on the realistic plant the arm's
inertials differ from it and its joints have static friction, and the thesis's PD (P 50 N/m)
has no integral term, so the arm stops where the PD's Cartesian spring no longer beats the
joints' breakaway torques and the model's gravity error: several centimetres short of the goal
(docs/plants.md states the range this test asserts). The tuned profile, which adds
integral action, reaches the same goal within a millimetre; on the identified plant (model =
plant) both do.
"""
import numpy as np
import pytest

from panda_sim.experiments.inprocess import FeatureControllerAnswer, LockstepSession

SETTLE_S = 14.0   # the thesis gains ring slowly (about 4 s a swing) before they rest
GOAL_OFFSET_M = np.array([0.107, 0.0, 0.0])
#: the range docs/plants.md gives for the thesis's PD on the realistic plant
THESIS_PD_REST_ERROR_M = (0.03, 0.107)
AT_GOAL_M = 0.001


def rest_error_m(plant_name, seed=0, profile="thesis"):
    """Distance (m) from the goal after SETTLE_S, and the robot mode then (the simulator
    node's world of ``plant_name`` and ``seed``, in lockstep with the controller's cycle)."""
    session = LockstepSession(dict(plant=plant_name, plant_seed=seed,
                                   torque_sensor_noise_seed=seed), record=False)
    try:
        goal_m = session.arm.terms.T_base_ee[:3, 3] + GOAL_OFFSET_M
        session.attach(FeatureControllerAnswer({"goal_source": "fixed", "profile": profile,
                                                "rate_hz": 1000.0,
                                                "fixed_goal_position_m": goal_m.tolist()}))
        session.run_until(SETTLE_S)
        return (float(np.linalg.norm(session.arm.terms.T_base_ee[:3, 3] - goal_m)),
                session.arm.robot.status.robot_mode)
    finally:
        session.close()


@pytest.mark.parametrize("seed", [0, 3])
def test_the_thesis_pd_rests_centimetres_from_the_goal_on_the_realistic_plant(seed):
    error_m, mode = rest_error_m("realistic", seed)
    print(f"realistic seed {seed}: thesis PD at rest {error_m * 100:.2f} cm from the goal")
    assert mode == 2
    lo, hi = THESIS_PD_REST_ERROR_M
    assert lo < error_m < hi


def test_the_tuned_profile_reaches_the_goal_on_the_realistic_plant():
    error_m, mode = rest_error_m("realistic", 0, profile="tuned")
    print(f"realistic seed 0: tuned profile at rest {error_m * 1e3:.2f} mm from the goal")
    assert mode == 2
    assert error_m < AT_GOAL_M


def test_the_thesis_pd_reaches_the_goal_when_the_model_is_the_plant():
    error_m, mode = rest_error_m("identified")
    assert mode == 2
    assert error_m < AT_GOAL_M
