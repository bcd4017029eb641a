"""The thesis's A.1 law (test/integration/thesis_law.py, the same code the rostest clients run) on
the simulated robot, offline and deterministic: no master, the robot driven in-process at 1 kHz,
the client's torque computed at 100 Hz from the state of its sample, applied one sample (10 ms)
later and held (zero-order hold) until the next one, as a 100 Hz rospy client's torques are.

* Identified arm (``plant identified``, no joint damping): the thesis's gains are unstable at
  the wrist. Joint 7's inertia is about 0.008 kg m^2, so the orientation damping
  D_ori = 1 Nm s/rad removes D_ori T / I = 1 x 0.01 / 0.008 = 1.25 of the wrist's velocity per
  10 ms sample: with one sample of delay a discrete damper with a gain above 1 per sample
  overshoots and grows. A goal 10 cm above the start ends in a joint_velocity_violation reflex
  at panda_joint7 within a second.
* panda_simulator's arm (``plant gazebo``): its wrist is as light (the same identified links,
  a 0.73 kg hand), but its joints' viscous damping (1 Nm s/rad at joint 7, acting continuously
  in the plant) takes most of the wrist's velocity out within each sample, and the delayed
  controller damper no longer overshoots: goals 12 cm away along x, y or z are reached within
  1 cm in 1.5-3 s, and within a millimetre by 10 s. The damping is what makes the gains
  stable: half of it still is, a quarter of it or none is not (a joint-7 velocity reflex).
"""
import dataclasses
import pathlib
import sys

import numpy as np
import pytest

from panda_sim.model.dynamics import PandaDynamics
from panda_sim.sim.joint_command import TORQUE_MODE, ParsedCommand
from panda_sim.model.panda_model import NEUTRAL_Q_RAD
from panda_sim.sim.plants import plant_by_name
from panda_sim.sim.pybullet_arm import PyBulletWorld
from panda_sim.sim.simulated_robot import RobotParams, SimulatedRobot

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "integration"))
import thesis_law as law  # noqa: E402

DT_S = 1e-3
STEPS_PER_SAMPLE = 10          # 100 Hz client on the 1 kHz robot
GOAL_OFFSET_M = np.array([0.0, 0.0, 0.10])


def run_law(plant, duration_s, goal_at):
    """The law for ``duration_s``, its goal position at each sample ``goal_at(t_s, p_start)``
    (the orientation: the start one). A dict of the outcome: ``reflex_s`` (None: no reflex),
    ``errors``, and per sample ``t_s``, ``goal_m``, ``ee_m`` and ``distance_m``."""
    world = PyBulletWorld(time_step_s=DT_S)
    try:
        arm = world.add_arm(plant=plant)
        model = PandaDynamics(plant.inertials)
        robot = SimulatedRobot(arm, DT_S, RobotParams(), model=model)
        robot.reset(NEUTRAL_Q_RAD)
        T0 = model.T_base_ee(np.asarray(NEUTRAL_Q_RAD))
        p_start, R_goal = T0[:3, 3], T0[:3, :3]
        pending = None         # computed at the last sample, applied at this one
        out = dict(reflex_s=None, errors=set(), t_s=[], goal_m=[], ee_m=[])
        for k in range(int(round(duration_s / DT_S))):
            now_s = k * DT_S
            terms = model.evaluate(*arm.joint_state())
            if k % STEPS_PER_SAMPLE == 0:
                if pending is not None:
                    robot.set_command(ParsedCommand(TORQUE_MODE, effort=pending), now_s)
                twist = terms.jacobian_ee @ terms.dq_radps
                goal_m = goal_at(now_s, p_start)
                pending, _ = law.pd_torque(terms.T_base_ee, twist, terms.jacobian_ee,
                                           goal_m, R_goal)
                out["t_s"].append(now_s)
                out["goal_m"].append(goal_m)
                out["ee_m"].append(terms.T_base_ee[:3, 3].copy())
            robot.compute_torques(now_s, terms)
            world.step()
            q, dq = arm.joint_state()
            if robot.check_limits(q, dq):
                out.update(reflex_s=now_s, errors=set(robot.status.errors), dq_radps=dq)
                break
        out = {k: np.array(v) if isinstance(v, list) else v for k, v in out.items()}
        out["distance_m"] = np.linalg.norm(out["ee_m"] - out["goal_m"], axis=1)
        return out
    finally:
        world.close()


def run_a1(plant, duration_s, offset_m=GOAL_OFFSET_M):
    """A.1 towards start + offset for ``duration_s``."""
    return run_law(plant, duration_s, lambda t_s, p_start: p_start + offset_m)


def test_identified_arm_wrist_is_unstable_with_the_thesis_gains():
    out = run_a1(plant_by_name("identified"), 3.0)
    assert out["reflex_s"] is not None, "no reflex: the wrist was stable"
    assert "joint_velocity_violation" in out["errors"], out["errors"]
    dq = np.abs(out["dq_radps"])
    # the fastest joint is a wrist joint, at or beyond its 2.61 rad/s limit: joint 7
    assert int(np.argmax(dq)) == 6, f"joint speeds {np.round(dq, 2)}"
    assert out["reflex_s"] < 1.0
    # long before the goal: the instability, not the motion, ends the run
    assert out["distance_m"].min() > 0.05


@pytest.mark.parametrize("offset_m", [[0.0, 0.0, 0.12], [0.0, 0.12, 0.0], [0.12, 0.0, 0.0]])
def test_gazebo_arm_reaches_a_marker_goal_with_the_thesis_gains(offset_m):
    """Within 1 cm in under 4 s (the thesis's client: 10 s), and it stays there."""
    out = run_a1(plant_by_name("gazebo"), 10.0, np.array(offset_m))
    assert out["reflex_s"] is None, out["errors"]
    d = out["distance_m"]
    reached = np.flatnonzero(d < 0.01)
    assert reached.size and reached[0] / law.RATE_HZ < 4.0, f"closest {d.min() * 1e3:.1f} mm"
    assert d[reached[0]:].max() < 0.01, "left the goal again"
    assert d[-1] < 1e-3, f"{d[-1] * 1e3:.2f} mm from the goal after 10 s"


@pytest.mark.parametrize("damping_fraction", [0.0, 0.25])
def test_gazebo_arm_with_less_joint_damping_is_unstable_with_the_thesis_gains(damping_fraction):
    gz = plant_by_name("gazebo")
    plant = dataclasses.replace(gz, name="gazebo_less_damped",
                                joint_damping_nmsprad=damping_fraction * gz.joint_damping_nmsprad)
    out = run_a1(plant, 3.0)
    assert "joint_velocity_violation" in out["errors"], out["errors"]
    assert int(np.argmax(np.abs(out["dq_radps"]))) == 6, "not the wrist"


def test_gazebo_arm_follows_the_a3_circle():
    """A.3 after A.1's 12 cm goal (as thesis_clients.test runs them): the second lap covers
    most of the circle's diameter on each axis, lagging the moving goal."""
    a1_s = 5.0

    def goal_at(t_s, p_start):
        if t_s < a1_s:
            return p_start + np.array([0.0, 0.0, 0.12])
        return law.circle_goal_m(t_s - a1_s)

    out = run_law(plant_by_name("gazebo"), a1_s + 2 * law.CIRCLE_PERIOD_S, goal_at)
    assert out["reflex_s"] is None, out["errors"]
    second = out["t_s"] >= a1_s + law.CIRCLE_PERIOD_S
    span_y, span_z = law.circle_coverage(out["ee_m"][second])
    lag_s, lagged_rms_m = law.tracking_lag_s(out["goal_m"][second], out["ee_m"][second])
    print(f"offline A.3 lap 2: span y {span_y:.0%}, z {span_z:.0%} of the diameter; lag "
          f"{lag_s:.2f} s (then {lagged_rms_m * 1e3:.0f} mm RMS from the goal)")
    assert span_y >= 0.7 and span_z >= 0.7
    assert 0.1 < lag_s < 1.5
