"""The simulator's set-up: its parameter table's values turned into the world's objects (no ROS).

:func:`simulator_setup` takes the validated values of
:data:`~panda_sim.sim.parameters.SIMULATOR_PARAMETERS` (by name) and returns a
:class:`SimulatorSetup`: the plant, the robots (their names, bases and
:class:`~panda_sim.sim.simulated_robot.RobotParams`), the estimator's parameters, the contact
thresholds, the command watchdog's parameters, the obstacles, the pacing and the interface
settings. :func:`build_world` makes the PyBullet world of a set-up. The simulator node
(:mod:`panda_sim.ros.simulator_node`) reads the values from its private parameters and wires
the result to topics; an in-process run builds the same world from the same values
(``SIMULATOR_PARAMETERS.validated(overrides)``), so the two are one world.

Every declared parameter reaches one of these objects (``test_simulator_setup``).
"""
from dataclasses import dataclass
from typing import Tuple

import numpy as np

from panda_sim.model.dynamics import PandaDynamics
from panda_sim.model.panda_model import N_JOINTS, PANDA_LIMITS
from panda_sim.sim.command_watchdog import WatchdogParams
from panda_sim.sim.contact_monitor import ContactThresholds
from panda_sim.sim.external_force_estimator import EstimatorParams
from panda_sim.sim.joint_sensors import JointSensors
from panda_sim.sim.momentum_observer import MomentumObserverParams
from panda_sim.sim.obstacles import obstacles_from_param
from panda_sim.sim.plants import PlantSpec, load_plant_file, plant_by_name
from panda_sim.sim.simulated_robot import RobotParams
from panda_sim.sim.world import SimWorld

def validate_joint_positions(q):
    """Return an error message for a bad joint-position vector, or None."""
    q = np.asarray(q, dtype=float).ravel()
    if q.shape != (N_JOINTS,):
        return f"expected {N_JOINTS} joint positions, got {q.shape[0]}"
    if not np.all(np.isfinite(q)):
        return f"joint positions must be finite, got {q.tolist()}"
    bad = np.nonzero((q < PANDA_LIMITS.q_min_rad) | (q > PANDA_LIMITS.q_max_rad))[0]
    if bad.size:
        return ("joint positions outside the Panda's limits at "
                + ", ".join(f"panda_joint{i + 1}={q[i]:.4f} not in "
                            f"[{PANDA_LIMITS.q_min_rad[i]}, {PANDA_LIMITS.q_max_rad[i]}]"
                            for i in bad))
    return None


def robots_from_param(value):
    """``~robots``: [] (one robot, root namespace) or a list of {name, base_position}; returns
    ``[(name, (x, y, z)), ...]`` (name "" for the single robot at the root)."""
    if not value:
        return [("", (0.0, 0.0, 0.0))]
    out = []
    for i, r in enumerate(value):
        if not isinstance(r, dict) or not isinstance(r.get("name"), str) or not r["name"].strip("/"):
            raise ValueError(f"~robots[{i}] must be a dict with a non-empty 'name', got {r!r}")
        base = r.get("base_position", [0.0, 0.0, 0.0])
        if len(base) != 3 or not np.all(np.isfinite(np.asarray(base, float))):
            raise ValueError(f"~robots[{i}].base_position must be 3 finite numbers, got {base!r}")
        out.append((r["name"].strip("/"), tuple(float(v) for v in base)))
    names = [n for n, _ in out]
    if len(set(names)) != len(names):
        raise ValueError(f"~robots names repeat: {names}")
    return out


@dataclass(frozen=True)
class Pacing:
    """How the loop runs: ``dt_s`` the physics step, a state every ``publish_every`` steps;
    lockstep or real time (at ``real_time_factor``, making up at most ``max_catch_up_s``)."""

    dt_s: float
    publish_every: int
    real_time_factor: float
    max_catch_up_s: float
    lockstep: bool
    lockstep_timeout_s: float
    start_paused: bool
    diagnostics_period_s: float

    @property
    def state_period_s(self):
        return self.publish_every * self.dt_s


@dataclass(frozen=True)
class RobotSetup:
    """One arm: its name ("" for the single robot at the root), its base in the world, its
    controller box's parameters and the seed of its joint sensors."""

    name: str
    base_position_m: Tuple[float, float, float]
    params: RobotParams
    sensor_seed: int


@dataclass(frozen=True)
class SimulatorSetup:
    """The world's objects as :func:`simulator_setup` makes them from the parameter values."""

    pacing: Pacing
    gui: bool
    plant: PlantSpec
    robots: tuple            # RobotSetup per arm
    estimator: EstimatorParams
    contact: ContactThresholds
    watchdog: WatchdogParams
    obstacles: tuple         # obstacles.Box
    ee_tcp: bool
    finger_opening_m: float
    initial_q_rad: tuple
    robot_namespace: str
    gripper_publish_rate_hz: float
    franka_state_publish_rate_hz: float
    franka_controller: str
    tf_joint_states_rate_hz: float

    @property
    def unphysical(self):
        """Torque limits, torque-rate limit and reflexes are off: not a Panda any more."""
        return self.robots[0].params.lift_limits_unphysical


def _pacing(p):
    dt_s = 1.0 / p["physics_rate_hz"]
    return Pacing(dt_s=dt_s,
                  publish_every=max(1, int(round(p["physics_rate_hz"] / p["publish_rate_hz"]))),
                  real_time_factor=p["real_time_factor"], max_catch_up_s=p["max_catch_up_s"],
                  lockstep=p["lockstep"], lockstep_timeout_s=p["lockstep_timeout_s"],
                  start_paused=p["start_paused"], diagnostics_period_s=p["diagnostics_period_s"])


def _robot_params(p, plant, index):
    return RobotParams(
        command_timeout_s=p["command_timeout_s"], fci_timing=bool(p["fci_timing"]),
        command_hold_periods=float(p["command_hold_periods"]),
        fci_rate_limiting=bool(p["fci_rate_limiting"]),
        hold_stiffness_nmprad=np.asarray(p["hold_stiffness_nmprad"], float),
        hold_damping_nmsprad=np.asarray(p["hold_damping_nmsprad"], float),
        hold_integral_gain_nmpradps=np.asarray(p["hold_integral_gain_nmpradps"], float),
        hold_integral_limit_nm=np.asarray(p["hold_integral_limit_nm"], float),
        hold_integral_speed_radps=float(p["hold_integral_speed_radps"]),
        hold_integral_decay_s=float(p["hold_integral_decay_s"]),
        lift_limits_unphysical=p["lift_limits_unphysical"],
        impedance_stiffness_nmprad=np.asarray(p["impedance_stiffness_nmprad"], float),
        impedance_damping_nmsprad=np.asarray(p["impedance_damping_nmsprad"], float),
        impedance_effort_feedforward=p["impedance_effort_feedforward"],
        speed_ratio=p["speed_ratio"],
        friction=float(plant.identified_friction) or float(bool(p["friction"])),
        static_friction=plant.static_friction,
        # the plant's sensors unless a noise is asked for explicitly
        torque_sensor_noise_std_nm=p["torque_sensor_noise_std_nm"]
        or plant.sensors.torque_noise_std_nm,
        torque_sensor_bias_nm=plant.sensors.torque_bias_nm,
        torque_sensor_noise_seed=p["torque_sensor_noise_seed"] + index)


def simulator_setup(p):
    """The world's objects from the simulator's parameter values ``p`` (name -> value, as
    ``SIMULATOR_PARAMETERS.validated`` returns them).

    :raises ValueError: a value the table's own checks cannot judge (the start pose, the
        robots, the obstacles, the thresholds' order), naming its parameter.
    """
    err = validate_joint_positions(p["initial_joint_positions"])
    if err:
        raise ValueError("~initial_joint_positions: " + err)
    if p["plant_file"]:
        try:
            plant = load_plant_file(p["plant_file"])
        except OSError as e:
            raise ValueError(f"~plant_file: {e}") from None
        except ValueError as e:
            raise ValueError(f"~plant_file {p['plant_file']}: {e}") from None
    else:
        plant = plant_by_name(p["plant"], seed=int(p["plant_seed"]),
                              payload_kg=float(p["plant_payload_kg"]))
    pacing = _pacing(p)
    placements = robots_from_param(p["robots"])
    ee_tcp = p["ee_frame"] == "tcp"
    return SimulatorSetup(
        pacing=pacing, gui=p["gui"], plant=plant,
        robots=tuple(RobotSetup(name, base, _robot_params(p, plant, i), plant.seed + i)
                     for i, (name, base) in enumerate(placements)),
        estimator=EstimatorParams(
            observer=MomentumObserverParams(gain_per_s=p["observer_gain_per_s"],
                                            filter_time_constant_s=p["observer_filter_s"]),
            time_step_s=pacing.dt_s, ee_tcp=ee_tcp, finger_opening_m=p["finger_opening_m"],
            force_sign=p["force_sign"], mass_error_fraction=p["estimator_mass_error_fraction"],
            mass_error_pattern=p["estimator_mass_error_pattern"],
            inertials=plant.model_inertials),
        contact=ContactThresholds(
            joint_contact_nm=np.full(N_JOINTS, p["joint_contact_threshold_nm"]),
            joint_collision_nm=np.full(N_JOINTS, p["joint_collision_threshold_nm"]),
            cartesian_contact=np.r_[np.full(3, p["cartesian_contact_threshold_n"]),
                                    np.full(3, p["cartesian_contact_threshold_nm"])],
            cartesian_collision=np.r_[np.full(3, p["cartesian_collision_threshold_n"]),
                                      np.full(3, p["cartesian_collision_threshold_nm"])],
            collision_reflex=p["collision_reflex"]).validated(),
        watchdog=WatchdogParams(fci_timing=bool(p["fci_timing"]),
                                missed_cycles_max=int(p["fci_missed_cycles_max"])),
        obstacles=tuple(obstacles_from_param(p["obstacles"])),
        ee_tcp=ee_tcp, finger_opening_m=p["finger_opening_m"],
        initial_q_rad=tuple(p["initial_joint_positions"]),
        robot_namespace=p["robot_namespace"],
        gripper_publish_rate_hz=p["gripper_publish_rate_hz"],
        franka_state_publish_rate_hz=p["franka_state_publish_rate_hz"],
        franka_controller=p["franka_controller"],
        tf_joint_states_rate_hz=p["tf_joint_states_rate_hz"])


def build_world(setup):
    """The PyBullet world of a :class:`SimulatorSetup`: its obstacles, then its arms in order,
    each at the start pose. Returns the :class:`~panda_sim.sim.world.SimWorld` (its ``arms``
    in the order of ``setup.robots``)."""
    world = SimWorld(setup.pacing.dt_s, gui=setup.gui)
    for box in setup.obstacles:
        world.add_obstacle(box)
    plant = setup.plant
    for robot in setup.robots:
        # the robot's model: the plant's nominal inertials (not its damping or friction)
        model = PandaDynamics(plant.model_inertials, ee_tcp=setup.ee_tcp,
                              finger_opening_m=setup.finger_opening_m)
        s = plant.sensors
        sensors = JointSensors(s.encoder_resolution_rad, s.velocity_noise_std_radps,
                               seed=robot.sensor_seed)
        arm = world.add_arm(robot.params, setup.estimator, setup.contact, model=model,
                            sensors=sensors, watchdog_params=setup.watchdog,
                            base_position_m=robot.base_position_m, ee_tcp=setup.ee_tcp,
                            plant=plant, finger_opening_m=setup.finger_opening_m)
        arm.reset(setup.initial_q_rad)
    return world


__all__ = ["Pacing", "RobotSetup", "SimulatorSetup", "build_world",
           "robots_from_param", "simulator_setup", "validate_joint_positions"]
