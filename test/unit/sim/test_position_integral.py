"""The joint position loop's integral action on a plant that is not its model: the realistic
plant (perturbed inertials, sliding and static friction, sensor noise and offsets) driven
in-process by the controller box on the nominal model, as the simulator node wires it (no ROS).

franka_ros_interface's move_to_neutral sends a two-point trajectory (the current pose at
1e-4 s, the target at ``max(|dq| / v_max, 0.5) / 0.15`` s) and returns 0.5 s after the result;
its hand must be at the pose by then, and the arm must come to rest without a stick-slip
cycle."""
import numpy as np
import pytest

from panda_sim.sim.contact_monitor import ContactThresholds
from panda_sim.model.dynamics import PandaDynamics
from panda_sim.sim.external_force_estimator import EstimatorParams
from panda_sim.sim.joint_sensors import JointSensors
from panda_sim.sim.joint_trajectory import start_execution, validate_goal
from panda_sim.model.panda_model import ARM_JOINT_NAMES, NEUTRAL_Q_RAD, PANDA_LIMITS
from panda_sim.sim.plants import plant_by_name
from panda_sim.sim.world import SimWorld
from panda_sim.model import robot_modes
from panda_sim.sim.simulated_robot import RobotParams
from pushed_arm import PushedArm

DT = 1e-3
#: starts away from the neutral pose: FRI's test pose, a long move, a short one
STARTS = {
    "fri_test": (0.3, -0.2, 0.25, 0.3, -0.3, 0.2, 0.4),
    "long": (-0.5, 0.3, -0.4, -0.5, 0.6, -0.3, -0.8),
    "short": (0.05, 0.02, -0.03, 0.04, 0.05, -0.02, 0.06),
}
TOLERANCE_RAD = 1e-3
#: what the integral may add to a joint's excursion past its target once the move ended (rad):
#: a joint lagging by its friction at the end of a move integrates part of that lag
OVERSHOOT_RAD = 0.4e-3




def realistic_world(seed, **robot_params):
    """A world with one realistic arm (seed ``seed``) wired as the simulator node wires it."""
    plant = plant_by_name("realistic", seed=seed)
    s = plant.sensors
    world = SimWorld(DT)
    arm = world.add_arm(
        RobotParams(friction=True, static_friction=plant.static_friction,
                    torque_sensor_noise_std_nm=s.torque_noise_std_nm,
                    torque_sensor_bias_nm=s.torque_bias_nm, **robot_params),
        EstimatorParams(inertials=plant.model_inertials), ContactThresholds().validated(),
        model=PandaDynamics(plant.model_inertials),
        sensors=JointSensors(s.encoder_resolution_rad, s.velocity_noise_std_radps, seed),
        plant=plant)
    return world, arm


def run(world, seconds, record=None):
    arm = world.arms[0]
    for _ in range(int(round(seconds / DT))):
        world.step()
        if record is not None:
            record.append(arm.arm.joint_state()[0])


def move_like_fri(world, arm, target, speed=0.15):
    """FRI's trajectory goal to ``target``; returns the time of its last point (s)."""
    q, dq = arm.arm.joint_state()
    duration_s = max(np.max(np.abs(target - q) / PANDA_LIMITS.dq_max_radps), 0.5) / speed
    goal = validate_goal(list(ARM_JOINT_NAMES), [1e-4, duration_s], [q.tolist(), list(target)],
                         [[1e-4] * 7] * 2, goal_time_tolerance_s=0.1)
    now = world.sim_time_s
    execution = start_execution(goal, None, now, q, dq)
    assert arm.robot.set_trajectory(execution, now)
    return now + duration_s, execution


def neutral_move(seed, start, after_s=3.0, **robot_params):
    """For a move from ``start`` (after a 0.5 s hold there) to the neutral pose: the errors
    |q - neutral| (rad, per step and joint) from the goal on, how far each joint went past its
    target in the direction it came from (rad, per step and joint), the hand's distance from
    its goal (m, per step) and the time (s from the goal) of the last point."""
    world, arm = realistic_world(seed, **robot_params)
    try:
        arm.reset(NEUTRAL_Q_RAD + np.asarray(STARTS[start]))
        run(world, 0.5)
        t0 = world.sim_time_s
        t_end, execution = move_like_fri(world, arm, NEUTRAL_Q_RAD)
        q_start = arm.arm.joint_state()[0]
        p_goal = arm.model.T_base_ee(NEUTRAL_Q_RAD)[:3, 3]
        record, hand = [], []
        for _ in range(int(round((t_end - t0 + after_s) / DT))):
            world.step()
            record.append(arm.arm.joint_state()[0])
            hand.append(np.linalg.norm(arm.terms.T_base_ee[:3, 3] - p_goal))
        assert execution.outcome is not None and execution.outcome.succeeded
        assert arm.robot.status.robot_mode == robot_modes.MOVE and not arm.robot.status.errors
        q = np.array(record)
        # > 0 where a joint is past the target in the direction it came from
        past = np.sign(NEUTRAL_Q_RAD - q_start) * (q - NEUTRAL_Q_RAD)
        return np.abs(q - NEUTRAL_Q_RAD), past, np.array(hand), q, t_end - t0
    finally:
        world.close()


def index(t_s):
    return int(round(t_s / DT)) - 1


def window_speeds_radps(q, window_s=0.1):
    """Each joint's mean speed over consecutive windows (rad/s): motion, not sensor jitter."""
    n = int(round(window_s / DT))
    return np.abs(q[n::n] - q[:-n:n]) / window_s


@pytest.mark.parametrize("seed,start", [(0, "fri_test"), (1, "long"), (2, "short"),
                                        (3, "fri_test")])
def test_move_to_neutral_converges_without_a_limit_cycle_on_the_realistic_plant(seed, start):
    """The plant's static friction holds each joint's last bit of error until the loop's
    integral has wound past its breakaway torque or closed it within the pre-sliding
    displacement: joint 7 (1.1 Nm breakaway on a 50 Nm/rad loop) is the slowest, freed by the
    wrist's faster integral."""
    error, past, hand_m, q, t_end = neutral_move(seed, start)
    k_result, k_return = index(t_end + 0.01), index(t_end + 0.5)
    print(f"seed {seed} {start}: error at the result {np.round(1e3 * error[k_result], 2)} mrad; "
          f"hand {1e3 * hand_m[k_return]:.3f} mm from its goal at FRI's return, "
          f"{1e3 * hand_m[index(t_end + 1.0)]:.3f} mm a second after the last point")
    # when the result arrives (the monitor's 10 ms after the last point)
    assert error[k_result, :6].max() < 1.5 * TOLERANCE_RAD
    assert error[k_result, 6] < 3.0 * TOLERANCE_RAD
    # every joint within the tolerance when FRI returns; the hand at its goal then, and closer
    # a second after the last point
    assert error[k_return].max() < TOLERANCE_RAD
    assert hand_m[k_return] < 0.5e-3 and hand_m[index(t_end + 1.0)] < 0.25e-3
    # settled: from a second after the last point on, no joint moves (no stick-slip cycle)
    assert window_speeds_radps(q[index(t_end + 1.0):]).max() < 1e-3
    assert np.all(error[-1] <= error[index(t_end + 1.0)] + 5e-5)
    # no overshoot: after the last point no joint passes its target by more than it already
    # had (the spring's share of the model error) plus OVERSHOOT_RAD
    k = index(t_end)
    overshoot = past[k:].max(axis=0) - np.maximum(past[k], 0.0)
    assert overshoot.max() < OVERSHOOT_RAD


def test_without_the_integral_the_model_error_stays():
    """The figure above is the integral's: switched off, the static error stays."""
    error, _, _, _, t_end = neutral_move(0, "fri_test", hold_integral_gain_nmpradps=np.zeros(7))
    assert error[index(t_end + 1.0):].max(axis=1).min() > 5e-4


def push_and_release(tau_ext_nm, seconds=2.0, **robot_params):
    """Hold the neutral pose, push with ``tau_ext_nm`` for ``seconds``, release: ``q - q_hold``
    (rad, per step) while pushed and after, and the integral torque at the release."""
    world, arm = realistic_world(4, **robot_params)
    try:
        arm.reset(NEUTRAL_Q_RAD)
        run(world, 1.0)
        q_hold = arm.robot._hold_q.copy()
        plant = arm.robot.arm
        arm.robot.arm = PushedArm(plant, tau_ext_nm)
        pushed, released = [], []
        run(world, seconds, pushed)
        integral_nm = arm.robot._integral.torque_nm.copy()
        arm.robot.arm = plant
        run(world, 2.0, released)
        assert arm.robot.status.robot_mode == robot_modes.IDLE
        return np.array(pushed) - q_hold, np.array(released) - q_hold, integral_nm
    finally:
        world.close()


def test_a_small_push_is_integrated_away_and_released_without_windup():
    # 3 Nm on joint 2: 5 mrad on its 600 Nm/rad spring, within the integral's 12 Nm
    pushed, released, integral = push_and_release([0, 3.0, 0, 0, 0, 0, 0])
    assert pushed[:, 1].max() > 3e-3                # the spring yields first
    # then the integral takes the push (the stuck joint's last 0.1 mrad within its pre-sliding
    # displacement takes longer)
    assert np.abs(pushed[-1]).max() < 2e-4
    # the integral holds the push, give or take what the stuck joint's friction holds
    breakaway_nm = plant_by_name("realistic").static_friction.breakaway_nm[1]
    assert integral[1] == pytest.approx(-3.0, abs=0.3 + breakaway_nm)
    # the release is a 3 Nm step the other way: 5 mrad at most, then back
    assert -released[:, 1].max() < 1e-4 and released[:, 1].min() > -6e-3
    assert np.abs(released[-1]).max() < 1e-4


def test_a_push_beyond_the_clamp_does_not_wind_the_integral_up():
    # 30 Nm on joint 2: 50 mrad, beyond the 12 Nm / 600 Nm/rad band: a push, not a model error
    pushed, released, integral = push_and_release([0, 30.0, 0, 0, 0, 0, 0])
    assert pushed[-1, 1] == pytest.approx(30.0 / 600.0, rel=0.1)   # the spring alone takes it
    # the joint moved while the spring yielded: it integrated next to nothing
    assert abs(integral[1]) < 0.05 * RobotParams().hold_integral_limit_nm[1]
    # the release: back, swinging past the hold pose no more than the spring-damper alone
    # does (with the integral off), then settled
    _, released_pd, _ = push_and_release([0, 30.0, 0, 0, 0, 0, 0],
                                         hold_integral_gain_nmpradps=np.zeros(7))
    assert released[:, 1].min() > released_pd[:, 1].min() - 0.2e-3
    assert np.abs(released[-1]).max() < 1e-4
