"""The simulated arms (plants) the simulator can run, and what the robot's model of each is.

A real Panda's controller computes with a nominal model of an arm that differs from it: link
inertials identified to within some per cent, joint friction the model does not contain,
torque sensors with noise and offsets, quantised encoders. :class:`PlantSpec` says what one
simulated arm is made of (the plant, simulated by PyBullet) and which inertials the robot's
model (:class:`~panda_sim.model.dynamics.PandaDynamics`) has; :func:`plant_by_name` builds
the three the simulator offers (``~plant``):

``identified``
    The identified Panda (Gaz et al. 2019), and the model is the same arm: model = plant,
    frictionless, noise-free. For unit-level checks of the laws, not for figures about a robot.
``gazebo``
    panda_simulator's arm as the thesis ran it (:data:`~panda_sim.model.panda_model.GAZEBO_INERTIALS`,
    from its description's revision of 2021-06): the identified links with a 0.73 kg hand and
    0.1 kg fingers, the joints' viscous damping and no dry friction (the description's
    ``friction`` never acted in Gazebo: see
    :data:`~panda_sim.model.panda_model.GAZEBO_JOINT_DAMPING_NMSPRAD`). The model is the same
    arm. panda_simulator's world had gravity off (``panda_gazebo/worlds/panda.world`` from
    2020-03-26 on); here gravity acts and the robot's model compensates it, exactly, since
    model = plant and it is evaluated at the exact state every physics step: to a torque
    client the two are the same arm, and the simulator's torque path, sensors and observer stay
    those of every other plant (what differs: the drives' torque limits carry the gravity
    share, as on a real Panda).
``realistic``
    What a real Panda has and its model does not: the identified inertials perturbed with a
    seed (masses, centres of mass, inertias; see :data:`REALISTIC_PERTURBATION`), an optional
    payload the model does not know, the identified joint friction and static friction at rest
    (:data:`REALISTIC_BREAKAWAY_NM`, :mod:`~panda_sim.sim.joint_friction`), torque-sensor noise
    and per-joint offsets, quantised encoders and velocity noise. The model is the nominal
    identified arm, evaluated at the measured state, as libfranka's model library is.

No ROS, no PyBullet.
"""
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from panda_sim.model.dynamics import PandaDynamics
from panda_sim.model.panda_model import (FRICTION_A_NM, GAZEBO_INERTIALS,
                                         GAZEBO_JOINT_DAMPING_NMSPRAD, IDENTIFIED_INERTIALS,
                                         N_JOINTS, NEUTRAL_Q_RAD, LinkInertial)
from panda_sim.sim.joint_friction import StaticFrictionParams

PLANT_NAMES = ("identified", "gazebo", "realistic")

#: The real Panda's pose-dependent external-force offset at rest (N, |F|), what the realistic
#: plant is calibrated against (franka_ros issue 404).
REAL_PANDA_AT_REST_RESIDUAL_N = (1.4, 1.7)

#: The links whose inertials the realistic plant perturbs (those with mass, in URDF order).
PERTURBED_LINKS = tuple(f"panda_link{i}" for i in range(1, 8)) + ("panda_hand",)
#: Bound of the realistic torque sensors' per-joint offsets (Nm), drawn uniformly per seed.
REALISTIC_TORQUE_BIAS_NM = 0.15
#: Standard deviation of their noise (Nm): a few hundredths, an assumption (Franka publishes
#: none), the order of strain-gauge joint torque sensors.
REALISTIC_TORQUE_NOISE_NM = 0.03
#: Encoder quantum (rad): 20 bits per turn, an assumption of the order of the Panda's.
REALISTIC_ENCODER_RESOLUTION_RAD = 2.0 * np.pi / 2 ** 20
#: Standard deviation of the measured joint velocity's noise (rad/s), an assumption.
REALISTIC_VELOCITY_NOISE_RADPS = 1e-3


@dataclass(frozen=True)
class Perturbation:
    """Uniform, independent per link: mass x (1 +- ``mass_fraction``), centre of mass +-
    ``com_offset_m`` per axis, inertia tensor x (1 +- ``inertia_fraction``) (one factor per
    link, so the tensor stays physical)."""

    mass_fraction: float = 0.05
    com_offset_m: float = 0.005
    inertia_fraction: float = 0.2


#: The realistic plant's inertial perturbation: masses +-5 %, centres of mass +-5 mm, inertia
#: tensors +-20 %, of the order of an identification's uncertainty. With these bounds and the
#: torque sensors' offsets (:data:`REALISTIC_TORQUE_BIAS_NM`) the observer's at-rest wrench
#: estimate on the nominal model has a median of about 0.9 N over seeds and poses, below the
#: real Panda's reported 1.4-1.7 N pose-dependent offset
#: (https://github.com/frankaemika/franka_ros/issues/404), which also holds the real robot's
#: unmodelled cables and its own sensor drift; ``test_plants`` reports and pins it.
REALISTIC_PERTURBATION = Perturbation()

#: Breakaway torque of each joint's static friction (Nm): twice the amplitude ``A`` of the
#: identified sliding friction (Gaz et al. 2019, :data:`~panda_sim.model.panda_model.FRICTION_A_NM`).
#: An assumption: Franka publishes no breakaway figures, and a gear's static friction exceeding
#: its saturated sliding friction is the usual picture. It exceeds the realistic plant's
#: gravity error on every joint with a margin (``test_plants``: seeds 0-999), so a zero-torque
#: client's arm rests, and 10 N at the hand breaks it free.
REALISTIC_BREAKAWAY_NM = 2.0 * FRICTION_A_NM
#: Speed over which the static share of friction falls (rad/s): 37 % of the breakaway torque
#: at this speed, under 2 % at twice it; moving joints keep the identified friction alone.
REALISTIC_STRIBECK_SPEED_RADPS = 0.01
#: How far a stuck joint yields before it slips (rad): its static friction's pre-sliding
#: displacement, of the order of a harmonic drive's (a milliradian: an assumption). A joint
#: loop whose error is within it converges without slipping.
REALISTIC_PRESLIDING_DISPLACEMENT_RAD = 1e-3


def realistic_static_friction(breakaway_nm=REALISTIC_BREAKAWAY_NM,
                              stribeck_speed_radps=REALISTIC_STRIBECK_SPEED_RADPS,
                              presliding_displacement_rad=REALISTIC_PRESLIDING_DISPLACEMENT_RAD):
    """:class:`~panda_sim.sim.joint_friction.StaticFrictionParams` for the realistic plant:
    ``breakaway_nm`` per joint reached at ``presliding_displacement_rad``, the bristles
    critically damped on the nominal arm's joint inertias at the neutral pose (each joint's
    with the others free, ``1 / (M^-1)_ii``)."""
    breakaway = np.asarray(breakaway_nm, dtype=float)
    stiffness = breakaway / float(presliding_displacement_rad)
    M = PandaDynamics().evaluate(NEUTRAL_Q_RAD, np.zeros(N_JOINTS)).mass_matrix
    inertia = 1.0 / np.diag(np.linalg.inv(M))
    return StaticFrictionParams(breakaway_nm=breakaway, stiffness_nmprad=stiffness,
                                damping_nmsprad=2.0 * np.sqrt(stiffness * inertia),
                                stribeck_speed_radps=stribeck_speed_radps)


@dataclass(frozen=True)
class SensorSpec:
    """The robot's joint sensors. ``torque_noise_std_nm``: Gaussian noise of the link-side
    torque sensors; ``torque_bias_nm``: their per-joint offsets; ``encoder_resolution_rad``:
    position quantum (0: exact); ``velocity_noise_std_radps``: Gaussian noise of the measured
    joint velocities."""

    torque_noise_std_nm: float = 0.0
    torque_bias_nm: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS))
    encoder_resolution_rad: float = 0.0
    velocity_noise_std_radps: float = 0.0

    @property
    def exact_state(self):
        return self.encoder_resolution_rad == 0.0 and self.velocity_noise_std_radps == 0.0


@dataclass(frozen=True)
class PlantSpec:
    """What one simulated arm is made of, and what the robot's model of it is.

    ``inertials``: the plant's link mass properties; ``model_inertials``: the robot's model's;
    ``joint_damping_nmsprad``: viscous joint damping; ``identified_friction``: the identified friction model
    (:func:`~panda_sim.model.panda_model.friction_torque_nm`) between drive and link (True, or
    a float: that model scaled by it; False or 0: none);
    ``static_friction``: the drives' stick-slip friction at rest
    (:class:`~panda_sim.sim.joint_friction.StaticFrictionParams`, None: none); ``sensors``: the joint sensors; ``seed``: what drew the perturbation and the noise.
    """

    name: str
    inertials: dict
    model_inertials: dict
    joint_damping_nmsprad: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS))
    identified_friction: float = False
    static_friction: Optional[StaticFrictionParams] = None
    sensors: SensorSpec = field(default_factory=SensorSpec)
    seed: int = 0


def perturbed_inertials(inertials, seed, perturbation=REALISTIC_PERTURBATION,
                        links=PERTURBED_LINKS):
    """``inertials`` with each of ``links`` perturbed, drawn from ``seed`` (reproducible)."""
    rng = np.random.default_rng(seed)
    out = dict(inertials)
    p = perturbation
    for name in links:
        li = inertials[name]
        m = li.mass_kg * (1.0 + rng.uniform(-p.mass_fraction, p.mass_fraction))
        com = tuple(float(c + d) for c, d in
                    zip(li.com_m, rng.uniform(-p.com_offset_m, p.com_offset_m, 3)))
        k = 1.0 + rng.uniform(-p.inertia_fraction, p.inertia_fraction)
        out[name] = LinkInertial(float(m), com, tuple(float(v) * k for v in li.inertia))
    return out


def with_payload(inertials, payload_kg, com_in_hand_m=(0.0, 0.0, 0.1)):
    """``inertials`` with a point payload of ``payload_kg`` added to the hand at
    ``com_in_hand_m`` (the hand's frame), which the robot's model does not know."""
    if payload_kg < 0.0 or not np.isfinite(payload_kg):
        raise ValueError(f"payload must be finite and >= 0 kg, got {payload_kg!r}")
    if payload_kg == 0.0:
        return dict(inertials)
    hand = inertials["panda_hand"]
    m = hand.mass_kg + payload_kg
    com = (np.asarray(hand.com_m) * hand.mass_kg + np.asarray(com_in_hand_m) * payload_kg) / m
    out = dict(inertials)
    out["panda_hand"] = LinkInertial(m, tuple(float(c) for c in com), hand.inertia)
    return out


def plant_by_name(name, seed=0, payload_kg=0.0):
    """The plant ``name`` (one of :data:`PLANT_NAMES`); ``seed`` and ``payload_kg`` shape the
    realistic one. ValueError for an unknown name."""
    if name == "identified":
        return PlantSpec("identified", IDENTIFIED_INERTIALS, IDENTIFIED_INERTIALS)
    if name == "gazebo":
        return PlantSpec("gazebo", GAZEBO_INERTIALS, GAZEBO_INERTIALS,
                         GAZEBO_JOINT_DAMPING_NMSPRAD)
    if name == "realistic":
        rng = np.random.default_rng([int(seed), 1])
        sensors = SensorSpec(
            torque_noise_std_nm=REALISTIC_TORQUE_NOISE_NM,
            torque_bias_nm=rng.uniform(-REALISTIC_TORQUE_BIAS_NM, REALISTIC_TORQUE_BIAS_NM,
                                       N_JOINTS),
            encoder_resolution_rad=REALISTIC_ENCODER_RESOLUTION_RAD,
            velocity_noise_std_radps=REALISTIC_VELOCITY_NOISE_RADPS)
        inertials = with_payload(perturbed_inertials(IDENTIFIED_INERTIALS, seed), payload_kg)
        return PlantSpec("realistic", inertials, IDENTIFIED_INERTIALS,
                         identified_friction=True, static_friction=realistic_static_friction(),
                         sensors=sensors, seed=int(seed))
    raise ValueError(f"unknown plant {name!r}; expected one of {PLANT_NAMES}")


#: The keys of a plant file (:func:`plant_from_draws`): one drawn arm as numbers.
PLANT_FILE_KEYS = ("mass_factor", "com_offset_m", "inertia_factor", "payload_kg",
                   "friction_scale", "static_friction_scale", "torque_noise_std_nm",
                   "torque_bias_nm", "velocity_noise_std_radps", "noise_seed")


def plant_from_draws(draws):
    """The realistic plant of one drawn arm, from its numbers rather than a seed: ``draws`` (a
    plant file's dict, :data:`PLANT_FILE_KEYS`) holds per link of :data:`PERTURBED_LINKS` a
    ``mass_factor``, a ``com_offset_m`` (3, added to the identified centre of mass) and an
    ``inertia_factor``; the ``payload_kg`` at the hand; the identified sliding friction scaled
    by ``friction_scale`` and the static friction's breakaway torques by
    ``static_friction_scale``; the torque sensors' ``torque_noise_std_nm`` and per-joint
    ``torque_bias_nm`` (7), the ``velocity_noise_std_radps``, and the ``noise_seed`` of the
    noise itself. The model is the nominal identified arm. ValueError names a missing or bad
    key."""
    missing = [k for k in PLANT_FILE_KEYS if k not in draws]
    if missing:
        raise ValueError(f"plant file: missing {missing}")
    out = dict(IDENTIFIED_INERTIALS)
    for name in PERTURBED_LINKS:
        li = IDENTIFIED_INERTIALS[name]
        try:
            m = float(draws["mass_factor"][name])
            d = np.asarray(draws["com_offset_m"][name], dtype=float).reshape(3)
            k = float(draws["inertia_factor"][name])
        except (KeyError, TypeError, ValueError) as e:
            raise ValueError(f"plant file: link {name}: {e}") from None
        if not (m > 0.0 and k > 0.0 and np.isfinite(d).all()):
            raise ValueError(f"plant file: link {name}: factors must be > 0, offsets finite")
        out[name] = LinkInertial(li.mass_kg * m, tuple(float(c + o) for c, o in zip(li.com_m, d)),
                                 tuple(float(v) * k for v in li.inertia))
    bias = np.asarray(draws["torque_bias_nm"], dtype=float)
    scales = [float(draws[k]) for k in ("friction_scale", "static_friction_scale",
                                        "torque_noise_std_nm", "velocity_noise_std_radps")]
    if bias.shape != (N_JOINTS,) or not np.isfinite(bias).all() or min(scales) < 0.0:
        raise ValueError("plant file: torque_bias_nm must be 7 finite numbers and the scales "
                         "and noises >= 0")
    friction_scale, static_scale, torque_noise, velocity_noise = scales
    sensors = SensorSpec(torque_noise_std_nm=torque_noise, torque_bias_nm=bias,
                         encoder_resolution_rad=REALISTIC_ENCODER_RESOLUTION_RAD,
                         velocity_noise_std_radps=velocity_noise)
    static = (realistic_static_friction(REALISTIC_BREAKAWAY_NM * static_scale)
              if static_scale > 0.0 else None)
    return PlantSpec("realistic", with_payload(out, float(draws["payload_kg"])),
                     IDENTIFIED_INERTIALS, identified_friction=friction_scale,
                     static_friction=static, sensors=sensors, seed=int(draws["noise_seed"]))


def load_plant_file(path):
    """:func:`plant_from_draws` of a plant file (JSON, or YAML: a JSON file is YAML too)."""
    import yaml
    with open(path) as f:
        return plant_from_draws(yaml.safe_load(f))
