"""The realistic arm at rest under a zero-torque client, in-process: it stays where it is (the
drives' static friction holds the model's gravity error), moves under a light push, and its
at-rest force estimate is what it was without static friction (the link-side torque sensor
reads the torque the friction holds). The simulated arm is wired as the simulator node wires
it, on the default plant; each seed is a different arm, and the seeds are those the issue of
robustness names (0-9), not picked."""
import numpy as np
import pytest

from panda_sim.model.dynamics import PandaDynamics
from panda_sim.model.panda_model import ARM_JOINT_NAMES, NEUTRAL_Q_RAD
from panda_sim.model import robot_modes
from panda_sim.sim.contact_monitor import ContactThresholds
from panda_sim.sim.external_force_estimator import EstimatorParams
from panda_sim.sim.joint_command import TORQUE_MODE, parse_joint_command
from panda_sim.sim.joint_sensors import JointSensors
from panda_sim.sim.plants import plant_by_name
from panda_sim.sim.simulated_robot import RobotParams
from panda_sim.sim.world import SimWorld

DT_S = 1e-3
ZERO_TORQUE = parse_joint_command(TORQUE_MODE, ARM_JOINT_NAMES, (), (), [0.0] * 7)
#: reachable poses around the neutral one (rad offsets), one per seed below
POSE_OFFSETS_RAD = (
    (0.0,) * 7,
    (0.6, 0.3, -0.4, 0.5, 0.3, -0.3, 0.5),
    (-0.6, -0.3, 0.4, -0.4, -0.5, 0.4, -0.6),
    (0.3, 0.5, 0.3, 0.6, -0.6, 0.6, 0.2),
    (-0.4, -0.5, -0.3, -0.3, 0.6, -0.5, -0.4),
)


def realistic_arm(seed, static_friction=True):
    plant = plant_by_name("realistic", seed=seed)
    s = plant.sensors
    world = SimWorld(DT_S)
    arm = world.add_arm(
        RobotParams(friction=True,
                    static_friction=plant.static_friction if static_friction else None,
                    torque_sensor_noise_std_nm=s.torque_noise_std_nm,
                    torque_sensor_bias_nm=s.torque_bias_nm),
        EstimatorParams(inertials=plant.model_inertials), ContactThresholds().validated(),
        model=PandaDynamics(plant.model_inertials),
        sensors=JointSensors(s.encoder_resolution_rad, s.velocity_noise_std_radps, seed),
        plant=plant)
    return world, arm


def zero_torque(world, arm, seconds, force_n=None, until_m=None):
    """A 100 Hz zero-torque client for ``seconds``, with ``force_n`` (base frame) at the hand;
    returns the largest hand displacement (m) and the time it first reached ``until_m``."""
    p0 = arm.terms.T_base_ee[:3, 3].copy()
    body = arm.lumped["panda_hand"]
    wrenches = None if force_n is None else {arm: {body: (np.asarray(force_n), np.zeros(3))}}
    largest, reached_s = 0.0, None
    for k in range(int(round(seconds / DT_S))):
        if k % 10 == 0:
            arm.robot.set_command(ZERO_TORQUE, world.sim_time_s)
        world.step(wrenches)
        d = float(np.linalg.norm(arm.terms.T_base_ee[:3, 3] - p0))
        largest = max(largest, d)
        if until_m is not None and d >= until_m:
            reached_s = world.sim_time_s
            break
    return largest, reached_s


@pytest.mark.parametrize("seed", range(10))
def test_a_zero_torque_client_holds_the_hand_within_a_millimetre_for_ten_seconds(seed):
    """Seeds 0-9 at the neutral pose, and each at one of the spread of poses."""
    for q in (NEUTRAL_Q_RAD, NEUTRAL_Q_RAD + np.asarray(POSE_OFFSETS_RAD[seed % 5])):
        world, arm = realistic_arm(seed)
        try:
            arm.reset(q)
            moved_m, _ = zero_torque(world, arm, 10.0)
            print(f"seed {seed}: hand moved {moved_m * 1e3:.3f} mm in 10 s")
            assert moved_m < 1e-3
            assert arm.robot.status.robot_mode == robot_modes.MOVE
            assert not arm.robot.status.errors
        finally:
            world.close()


@pytest.mark.parametrize("axis", range(3))
def test_ten_newtons_at_the_hand_move_it_five_millimetres_within_two_seconds(axis):
    for sign in (1.0, -1.0):
        world, arm = realistic_arm(0)
        try:
            arm.reset(NEUTRAL_Q_RAD)
            force = np.zeros(3)
            force[axis] = 10.0 * sign
            _, reached_s = zero_torque(world, arm, 2.0, force, until_m=5e-3)
            print(f"{sign * 10:+.0f} N along {'xyz'[axis]}: 5 mm after {reached_s} s")
            assert reached_s is not None and reached_s <= 2.0
        finally:
            world.close()


def test_the_at_rest_estimate_is_unchanged_by_static_friction():
    """Seeds 1-5, the arm held at the neutral pose: |F| within 0.1 N with and without it."""
    for seed in range(1, 6):
        forces = []
        for static in (False, True):
            world, arm = realistic_arm(seed, static_friction=static)
            try:
                arm.reset(NEUTRAL_Q_RAD)
                for _ in range(1000):
                    world.step()
                forces.append(float(np.linalg.norm(arm.estimate.wrench_o[:3])))
            finally:
                world.close()
        print(f"seed {seed}: at-rest |F| {forces[0]:.3f} N without static friction, "
              f"{forces[1]:.3f} N with it")
        assert abs(forces[1] - forces[0]) < 0.1


def test_the_breakaway_force_at_the_hand_is_a_light_push():
    """The smallest force at the hand (seed 0, neutral pose, +-x, +-y, +-z) that moves it 1 mm
    within 0.5 s, bisected to 0.3 N: what docs/plants.md reports per axis."""
    found = {}
    for axis in range(3):
        for sign in (1.0, -1.0):
            lo, hi = 0.0, 10.0
            while hi - lo > 0.3:
                mid = 0.5 * (lo + hi)
                world, arm = realistic_arm(0)
                try:
                    arm.reset(NEUTRAL_Q_RAD)
                    force = np.zeros(3)
                    force[axis] = mid * sign
                    _, reached_s = zero_torque(world, arm, 0.5, force, until_m=1e-3)
                finally:
                    world.close()
                lo, hi = (lo, mid) if reached_s is not None else (mid, hi)
            found[f"{'+' if sign > 0 else '-'}{'xyz'[axis]}"] = hi
    print("breakaway force at the hand (N):", {k: round(v, 1) for k, v in found.items()})
    # a joint already loaded by the model's gravity error towards its breakaway gives way to
    # a fraction of a newton in that direction
    assert all(f < 10.0 for f in found.values())
