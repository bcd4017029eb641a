"""The thesis's A.1 law (test/integration/thesis_law.py, the same code the rostest clients run) on
the simulated robot, offline and deterministic: no master, the robot driven in-process at 1 kHz,
the client's torque computed at 100 Hz from the state of its sample, applied one sample (10 ms)
later and held (zero-order hold) until the next one, as a 100 Hz rospy client's torques are.

* Identified arm (``plant identified``): the thesis's gains are unstable at the wrist. Joint 7's
  inertia is about 0.008 kg m^2, so the orientation damping D_ori = 1 Nm s/rad removes
  D_ori T / I = 1 x 0.01 / 0.008 = 1.25 of the wrist's velocity per 10 ms sample: with one
  sample of delay a discrete damper with a gain above 1 per sample overshoots and grows. A goal
  10 cm above the start ends in a joint_velocity_violation reflex at panda_joint7 within a
  second. The thesis tuned its gains on panda_simulator's arm (0.3 kg m^2 on every link).
* panda_simulator's arm (``plant gazebo``: heavy links, joint damping and dry friction): the
  same goal is approached without a reflex but the arm stops several cm short, where
  P_pos e through the Jacobian no longer beats the dry friction (0.5 Nm at joints 4 and 6,
  2-5 Nm at joints 1-3): 50 N/m x 5 cm = 2.5 N. Without the dry friction (damping kept) the
  arm reaches the goal within 1 cm in a few seconds: the stall is the friction's.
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

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "integration"))
import thesis_law as law  # noqa: E402

DT_S = 1e-3
STEPS_PER_SAMPLE = 10          # 100 Hz client on the 1 kHz robot
GOAL_OFFSET_M = np.array([0.0, 0.0, 0.10])


def run_a1(plant, duration_s, offset_m=GOAL_OFFSET_M):
    """A.1 towards start + offset for ``duration_s``: dict of the outcome."""
    world = PyBulletWorld(time_step_s=DT_S)
    try:
        arm = world.add_arm(plant=plant)
        model = PandaDynamics(plant.inertials)
        robot = SimulatedRobot(arm, DT_S, RobotParams(), model=model)
        robot.reset(NEUTRAL_Q_RAD)
        T0 = model.T_base_ee(np.asarray(NEUTRAL_Q_RAD))
        goal_m, R_goal = T0[:3, 3] + offset_m, T0[:3, :3]
        pending = None         # computed at the last sample, applied at this one
        distance_m = []
        for k in range(int(round(duration_s / DT_S))):
            now_s = k * DT_S
            terms = model.evaluate(*arm.joint_state())
            if k % STEPS_PER_SAMPLE == 0:
                if pending is not None:
                    robot.set_command(ParsedCommand(TORQUE_MODE, effort=pending), now_s)
                twist = terms.jacobian_ee @ terms.dq_radps
                pending, _ = law.pd_torque(terms.T_base_ee, twist, terms.jacobian_ee,
                                           goal_m, R_goal)
                distance_m.append(float(np.linalg.norm(terms.T_base_ee[:3, 3] - goal_m)))
            robot.compute_torques(now_s, terms)
            world.step()
            q, dq = arm.joint_state()
            if robot.check_limits(q, dq):
                return dict(reflex_s=now_s, errors=set(robot.status.errors), dq_radps=dq,
                            distance_m=np.array(distance_m))
        return dict(reflex_s=None, errors=set(), distance_m=np.array(distance_m))
    finally:
        world.close()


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


def test_gazebo_arm_stalls_short_of_the_goal_on_its_dry_friction():
    out = run_a1(plant_by_name("gazebo"), 8.0)
    assert out["reflex_s"] is None, out["errors"]
    d = out["distance_m"]
    assert d[-1] < 0.8 * d[0], "the arm did not move towards the goal"
    assert d[-1] > 0.02, f"stopped {d[-1] * 1e3:.1f} mm from the goal: no stall"
    assert abs(d[-1] - d[-100]) < 1e-3, "still moving after 7 s"


@pytest.mark.parametrize("offset_m", [[0.0, 0.0, 0.12], [0.0, 0.12, 0.0]])
def test_gazebo_arm_without_dry_friction_reaches_the_goal(offset_m):
    plant = dataclasses.replace(plant_by_name("gazebo"), name="gazebo_without_dry_friction",
                                joint_coulomb_friction_nm=np.zeros(7))
    out = run_a1(plant, 5.0, np.array(offset_m))
    assert out["reflex_s"] is None, out["errors"]
    assert out["distance_m"][-1] < 0.01
