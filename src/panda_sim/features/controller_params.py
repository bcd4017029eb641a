"""The controller node's parameters: defaults, validation, and the live-tunable set (no rospy).

Two kinds (both private ``~params`` of ``panda_controller``, declared in
``config/controller.yaml`` and exposed as args of ``launch/controller.launch``; a unit test
keeps the three equal):

* :data:`STATIC_DEFAULTS`, read once at start-up into a :class:`ControllerConfig`
  (:func:`config_from_params` validates them and names the bad one);
* :data:`TUNING_DEFAULTS`, the gains and thresholds a user tunes while it runs: the
  dynamic_reconfigure parameters of ``cfg/Controller.cfg``. :func:`tuning_from_values`
  validates a whole set with the library's own validators (dynamic_reconfigure clamps only
  to the ``.cfg`` range and lets NaN through, and ``Controller.cfg`` sets no ranges, so
  this is the one check). The compliance entries default to ``"profile"``: take the value
  of ``~compliance_profile`` (:func:`resolve_tuning_values`).

No rospy here: the node reads the parameter server, this module decides.
"""
import math
import numbers
from dataclasses import dataclass, replace
from typing import Optional

import numpy as np

from panda_sim.features.admittance import AdmittanceParams
from panda_sim.features.compliance import (ComplianceParams, ForceSignConvention, ReleaseBehaviour)
from panda_sim.features.operational_space_control import OscGains, ReferenceLimits
from panda_sim.features.paths import path_param_types
from panda_sim.features.task_space_control import TaskSpaceGains
from panda_sim.features.workspace import WallParams

#: Read once at start-up (types are checked against these defaults).
STATIC_DEFAULTS = dict(
    robot_namespace="panda_simulator",   # <ns>/custom_franka_state_controller/... topics
    base_frame="panda_link0",            # frame_id of everything published
    rate_hz=1000.0,                      # control rate; faster states get the held command
    law="pd",                            # "pd" (A.1-A.3), "compliance" (A.4) or "admittance"
    profile="thesis",                    # task-space law: "thesis" (PD) or "tuned" (OSC)
    goal_source="marker",                # "marker", "path" or "fixed"
    marker_enabled=True,                 # with goal_source path: the marker sets the orientation
    goal_on_drag=False,                  # marker: follow while dragging, not only on MOUSE_UP
    marker_scale_m=0.2,                  # interactive marker size
    fixed_goal_position_m=[],            # goal_source fixed: [x, y, z]; [] = the start position
    fixed_goal_orientation_xyzw=[],      # goal_source fixed: [x, y, z, w]; [] = the start one
    workspace_enabled=False,             # limit the EE to workspace_region
    workspace_mode="enforce",            # "enforce" (virtual wall + goals) or "goal_only" (A.2)
    workspace_region={"type": "sphere", "center": "start", "radius": 0.5},
    workspace_goal_policy="clamp",       # goal outside: "clamp" onto the region (A.2), "reject"
    wall_activation_margin_m=0.05,       # virtual wall: braking zone depth
    wall_approach_speed_mps=0.5,         # virtual wall: outward speed allowed at the zone's edge
    wall_force_ramp_m=0.002,             # virtual wall: outward command faded out over this
    wall_max_force_n=100.0,              # virtual wall: spring + brake cap
    waypoint_tolerance_m=0.01,           # union regions: when a waypoint counts as reached
    path_type="cubic_circle",            # see panda_sim.features.paths.path_from_params
    path_params={},                      # the path's fields; missing ones are the thesis's
    path_time_scale=1.0,                 # > 1 slows the path down
    path_loop=True,                      # run again (after an approach to the start) at the end
    path_approach_tolerance_m=0.005,     # the path starts once the EE is this close to its start
    path_check="warn",                   # feasibility check: "warn" or "refuse" (hold instead)
    path_max_contour_error_m=0.01,       # the check's tolerance on the predicted shape error
    compliance_profile="damped",         # "damped", "thesis" or "appendix_code"
    compliance_release="return_to_reference",  # or "stay_where_released"
    force_source="estimate",             # "estimate" (tip_state.O_F_ext_hat_K) or "applied_wrench"
    force_sign="environment_on_robot",   # the estimate's sign convention (the simulator's default)
    force_lowpass_time_constant_s=0.0,   # low-pass on the force, s; 0 = off
    torque_limit_scaling=True,           # scale the command so that no drive clips (keeps its direction)
    status_rate_hz=50.0,                 # goal and force topics
    marker_rate_hz=10.0,                 # /panda_sim/markers
    markers_topic="/panda_sim/markers",  # MarkerArray topic (rviz/panda.rviz shows it)
    force_arrow_m_per_n=0.005,           # force arrows' length per newton
    console_period_s=2.0,                # console summary period (sim time); 0 = off
    osc_max_speed_mps=0.15,              # tuned: a step goal's reference moves this fast at most
    osc_max_acceleration_mps2=1.0,       # tuned: ... and accelerates this much at most
    osc_max_angular_speed_radps=0.5,     # tuned: ... and turns this fast at most
)

#: Compliance entries of the tuning set and their field in the library.
_COMPLIANCE_TOP = ("k_force", "k_smoothen", "force_damping_nspm", "speed_limit_mps",
                   "release_delay_s", "return_speed_mps", "brake_damping_nspm")
_COMPLIANCE_FILTER = ("drift_threshold_n", "minimum_force_n", "security_threshold_n",
                      "detection_delay_s", "keep_fraction")
COMPLIANCE_TUNING = _COMPLIANCE_TOP + _COMPLIANCE_FILTER
#: Entries where 0 means "none" (the library's ``None``).
_ZERO_MEANS_NONE = ("speed_limit_mps", "return_speed_mps")

#: Upper ends of the sane ranges of the tuning set (the library checks the lower ends: >= 0,
#: > 0, the drift < minimum < security order). Finite but absurd values would otherwise pass:
#: a P of 1e12 N/m makes the discrete loop unstable at any control rate (the drives' limits
#: then shake the arm into a reflex), a security threshold of 1e9 N switches the safety stop
#: off. Generous: an order of magnitude or more above every profile and launch file.
SANE_MAXIMA = dict(
    p_pos=1e4, p_ori=1e3, d_pos=2e3, d_ori=2e2,       # D dt / m < 2 at 1 kHz on about 1 kg
    wall_stiffness_n_per_m=1e6, wall_damping_n_s_per_m=1e4,
    null_space_stiffness_nmprad=1e3, null_space_damping_nmsprad=1e2,
    k_force=10.0, force_damping_nspm=1e4, brake_damping_nspm=1e4,
    speed_limit_mps=1.7, return_speed_mps=1.7,        # the Panda's Cartesian speed limit
    release_delay_s=10.0, detection_delay_s=10.0,
    security_threshold_n=1e3,                        # thesis 200 N
)
#: |k_smoothen| at most this: a share of the force (thesis +0.1, appendix code -0.1).
K_SMOOTHEN_MAX_ABS = 1.0

#: The dynamic_reconfigure parameters (cfg/Controller.cfg) and their start-up defaults.
TUNING_DEFAULTS = dict(
    p_pos=TaskSpaceGains().p_pos,
    p_ori=TaskSpaceGains().p_ori,
    d_pos=TaskSpaceGains().d_pos,
    d_ori=TaskSpaceGains().d_ori,
    wall_stiffness_n_per_m=WallParams().stiffness_npm,
    wall_damping_n_s_per_m=WallParams().damping_nspm,
    null_space_stiffness_nmprad=10.0,
    null_space_damping_nmsprad=2.0,
    **{name: "profile" for name in COMPLIANCE_TUNING},
    osc_kp_pos_per_s2=OscGains().kp_pos_per_s2,
    osc_kd_pos_per_s=OscGains().kd_pos_per_s,
    osc_kp_ori_per_s2=OscGains().kp_ori_per_s2,
    osc_kd_ori_per_s=OscGains().kd_ori_per_s,
    admittance_mass_kg=AdmittanceParams().virtual_mass_kg,
    admittance_damping_nspm=AdmittanceParams().virtual_damping_nspm,
    admittance_dead_band_n=AdmittanceParams().dead_band_n,
    admittance_force_time_constant_s=AdmittanceParams().force_time_constant_s,
    admittance_max_speed_mps=AdmittanceParams().max_speed_mps,
)

#: Upper ends of the tuned profile's and the admittance's entries: an OSC gain beyond these is
#: unstable at 1 kHz (``Kd dt < 2``, ``omega_n dt`` about 0.3), a speed beyond the Panda's
#: Cartesian limit 1.7 m/s.
OSC_ADMITTANCE_MAXIMA = dict(
    osc_kp_pos_per_s2=1e5, osc_kd_pos_per_s=1e3, osc_kp_ori_per_s2=1e5, osc_kd_ori_per_s=1e3,
    admittance_mass_kg=1e3, admittance_damping_nspm=1e4, admittance_dead_band_n=1e2,
    admittance_force_time_constant_s=10.0, admittance_max_speed_mps=1.7,
)

PROFILES = {
    "damped": ComplianceParams.damped,
    "thesis": ComplianceParams.thesis,
    "appendix_code": ComplianceParams.appendix_code,
}

_CHOICES = dict(
    law=("pd", "compliance", "admittance"),
    profile=("thesis", "tuned"),
    goal_source=("marker", "path", "fixed"),
    workspace_mode=("enforce", "goal_only"),
    workspace_goal_policy=("clamp", "reject"),
    path_check=("warn", "refuse"),
    compliance_profile=tuple(PROFILES),
    compliance_release=tuple(b.value for b in ReleaseBehaviour),
    force_source=("estimate", "applied_wrench"),
    force_sign=tuple(c.value for c in ForceSignConvention),
)
_POSITIVE = ("marker_scale_m", "wall_activation_margin_m", "wall_force_ramp_m",
             "wall_max_force_n", "waypoint_tolerance_m", "path_time_scale",
             "path_approach_tolerance_m", "path_max_contour_error_m", "osc_max_speed_mps",
             "osc_max_acceleration_mps2", "osc_max_angular_speed_radps")
_NON_NEGATIVE = ("rate_hz", "wall_approach_speed_mps", "force_lowpass_time_constant_s",
                 "status_rate_hz", "marker_rate_hz", "force_arrow_m_per_n", "console_period_s")


def _is_number(value):
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _check_type(name, value, default):
    """The value with the default's type (ints accepted for floats), or ValueError."""
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ValueError(f"~{name} must be true or false, got {value!r}")
        return value
    if isinstance(default, float):
        if not _is_number(value):
            raise ValueError(f"~{name} must be a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"~{name} must be finite, got {value!r}")
        return value
    if isinstance(default, str):
        if not isinstance(value, str):
            raise ValueError(f"~{name} must be a string, got {value!r}")
        return value
    if isinstance(default, list):
        if not isinstance(value, (list, tuple)):
            raise ValueError(f"~{name} must be a list, got {value!r}")
        return list(value)
    if isinstance(default, dict):
        if not isinstance(value, dict):
            raise ValueError(f"~{name} must be a dict, got {value!r}")
        return dict(value)
    return value


def _finite_vector(name, value, size):
    if len(value) == 0:
        return None
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"~{name} must be [] or {size} numbers, got {value!r}") from None
    if arr.shape != (size,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"~{name} must be [] or {size} finite numbers, got {value!r}")
    return arr


@dataclass(frozen=True)
class ControllerConfig:
    """The validated start-up parameters (see :data:`STATIC_DEFAULTS` for their meaning)."""

    robot_namespace: str
    base_frame: str
    rate_hz: float
    law: str
    profile: str
    goal_source: str
    marker_enabled: bool
    goal_on_drag: bool
    marker_scale_m: float
    fixed_goal_position_m: Optional[np.ndarray]
    fixed_goal_orientation_xyzw: Optional[np.ndarray]
    workspace_enabled: bool
    workspace_mode: str
    workspace_region: dict
    workspace_goal_policy: str
    wall_activation_margin_m: float
    wall_approach_speed_mps: float
    wall_force_ramp_m: float
    wall_max_force_n: float
    waypoint_tolerance_m: float
    path_type: str
    path_params: dict
    path_time_scale: float
    path_loop: bool
    path_approach_tolerance_m: float
    path_check: str
    path_max_contour_error_m: float
    compliance_profile: str
    compliance_release: str
    force_source: str
    force_sign: str
    force_lowpass_time_constant_s: float
    torque_limit_scaling: bool
    status_rate_hz: float
    marker_rate_hz: float
    markers_topic: str
    force_arrow_m_per_n: float
    console_period_s: float
    osc_max_speed_mps: float
    osc_max_acceleration_mps2: float
    osc_max_angular_speed_radps: float

    @property
    def uses_osc(self):
        """Is the task-space law the operational-space controller (``profile`` tuned, or the
        admittance, which always tracks its reference with it)?"""
        return self.profile == "tuned" or self.law == "admittance"

    @property
    def reference_limits(self):
        """The tuned profile's :class:`ReferenceLimits` (step-goal shaping)."""
        return ReferenceLimits(self.osc_max_speed_mps, self.osc_max_acceleration_mps2,
                               self.osc_max_angular_speed_radps).validated()

    @property
    def path_dict(self):
        """The ``path_from_params`` dict of ``path_type``, ``path_params``, ``path_time_scale``."""
        d = dict(self.path_params)
        d["type"] = self.path_type
        if self.path_time_scale != 1.0:
            d["time_scale"] = self.path_time_scale
        return d

    @property
    def uses_marker(self):
        """Does the node run the interactive marker server?"""
        return self.goal_source == "marker" or (self.goal_source == "path" and self.marker_enabled)


def config_from_params(raw):
    """Validate start-up parameters (a dict of what the parameter server holds).

    Missing keys take :data:`STATIC_DEFAULTS`; unknown keys are ignored here (the tuning
    set is read separately).

    :raises ValueError: the first bad parameter, named.
    """
    values = {}
    for name, default in STATIC_DEFAULTS.items():
        values[name] = _check_type(name, raw.get(name, default), default)
    for name, choices in _CHOICES.items():
        if values[name] not in choices:
            raise ValueError(f"~{name} must be one of {list(choices)}, got {values[name]!r}")
    for name in _POSITIVE:
        if values[name] <= 0.0:
            raise ValueError(f"~{name} must be > 0, got {values[name]!r}")
    for name in _NON_NEGATIVE:
        if values[name] < 0.0:
            raise ValueError(f"~{name} must be >= 0, got {values[name]!r}")
    values["fixed_goal_position_m"] = _finite_vector(
        "fixed_goal_position_m", values["fixed_goal_position_m"], 3)
    q = _finite_vector("fixed_goal_orientation_xyzw", values["fixed_goal_orientation_xyzw"], 4)
    if q is not None and np.linalg.norm(q) < 1e-6:
        raise ValueError("~fixed_goal_orientation_xyzw has zero norm; it is not a rotation")
    values["fixed_goal_orientation_xyzw"] = q
    if values["path_type"] not in path_param_types():
        raise ValueError(f"~path_type must be one of {sorted(path_param_types())}, got "
                         f"{values['path_type']!r}")
    if "type" in values["path_params"] or "time_scale" in values["path_params"]:
        raise ValueError("~path_params holds the path's fields only; set ~path_type and "
                         "~path_time_scale for 'type' and 'time_scale'")
    return ControllerConfig(**values)


# ----------------------------------------------------------------------------- tuning

@dataclass(frozen=True)
class Tuning:
    """A validated set of the live-tunable parameters, as library objects."""

    values: dict                    # name -> float, every key of TUNING_DEFAULTS
    gains: TaskSpaceGains
    wall: WallParams
    compliance: ComplianceParams
    osc: OscGains = OscGains()
    admittance: AdmittanceParams = AdmittanceParams()

    @property
    def null_space_stiffness_nmprad(self):
        return self.values["null_space_stiffness_nmprad"]

    @property
    def null_space_damping_nmsprad(self):
        return self.values["null_space_damping_nmsprad"]

    def differs_in_force_filter(self, other):
        """True if the force detection thresholds/delays differ (the filter must be rebuilt)."""
        return any(self.values[n] != other.values[n] for n in _COMPLIANCE_FILTER)


def profile_values(profile):
    """The tuning entries' values of a compliance profile (``None`` shown as 0)."""
    params = PROFILES[profile]()
    out = {name: getattr(params, name) for name in _COMPLIANCE_TOP}
    out.update({name: getattr(params.force_filter, name) for name in _COMPLIANCE_FILTER})
    return {k: (0.0 if v is None and k in _ZERO_MEANS_NONE else float(v)) for k, v in out.items()}


def resolve_tuning_values(raw, profile):
    """Start-up tuning values: ``raw`` (parameter server) over the defaults, ``"profile"``
    entries from the compliance profile.

    :raises ValueError: an entry that is neither a number nor ``"profile"``.
    """
    from_profile = profile_values(profile)
    out = {}
    for name, default in TUNING_DEFAULTS.items():
        value = raw.get(name, default)
        if value == "profile":
            if name not in from_profile:
                raise ValueError(f"~{name} cannot be 'profile': it is not a compliance entry")
            value = from_profile[name]
        if not _is_number(value):
            raise ValueError(f"~{name} must be a number"
                             + (" or 'profile'" if name in from_profile else "")
                             + f", got {value!r}")
        out[name] = float(value)
    return out


def tuning_from_values(values, config):
    """Validate a full set of tuning values; the library's validators decide.

    :param values: name -> number for every key of :data:`TUNING_DEFAULTS` (extra keys, such
        as dynamic_reconfigure's ``groups``, are ignored).
    :param config: the :class:`ControllerConfig` (profile, release behaviour, low-pass).
    :returns: :class:`Tuning`.
    :raises ValueError: a NaN/inf, a negative gain or stiffness, thresholds out of order
        (drift < minimum < security), ... with a message naming the parameter.
    """
    clean = {}
    for name in TUNING_DEFAULTS:
        if name not in values:
            raise ValueError(f"{name} is missing")
        v = values[name]
        if not _is_number(v) or not math.isfinite(float(v)):
            raise ValueError(f"{name} must be a finite number, got {v!r}")
        clean[name] = float(v)
        if name in SANE_MAXIMA and clean[name] > SANE_MAXIMA[name]:
            raise ValueError(f"{name} must be at most {SANE_MAXIMA[name]:g} (a sane range), "
                             f"got {clean[name]!r}")
    if abs(clean["k_smoothen"]) > K_SMOOTHEN_MAX_ABS:
        raise ValueError(f"k_smoothen must be within +-{K_SMOOTHEN_MAX_ABS:g} (a share of the "
                         f"force), got {clean['k_smoothen']!r}")
    gains = TaskSpaceGains(p_pos=clean["p_pos"], p_ori=clean["p_ori"], d_pos=clean["d_pos"],
                           d_ori=clean["d_ori"]).validated()
    wall = WallParams(stiffness_npm=clean["wall_stiffness_n_per_m"],
                      damping_nspm=clean["wall_damping_n_s_per_m"],
                      activation_margin_m=config.wall_activation_margin_m,
                      approach_speed_mps=config.wall_approach_speed_mps,
                      force_ramp_m=config.wall_force_ramp_m,
                      max_wall_force_n=config.wall_max_force_n).validated()
    for name in ("null_space_stiffness_nmprad", "null_space_damping_nmsprad"):
        if clean[name] < 0.0:
            raise ValueError(f"{name} must be >= 0, got {clean[name]!r}")
    for name in _ZERO_MEANS_NONE:
        if clean[name] < 0.0:
            raise ValueError(f"{name} must be >= 0 (0: none), got {clean[name]!r}")
    base = PROFILES[config.compliance_profile]()
    lowpass = config.force_lowpass_time_constant_s or None
    try:
        force_filter = replace(base.force_filter, lowpass_time_constant_s=lowpass,
                               **{n: clean[n] for n in _COMPLIANCE_FILTER})
        compliance = replace(
            base, force_filter=force_filter,
            release_behaviour=ReleaseBehaviour(config.compliance_release),
            **{n: (None if n in _ZERO_MEANS_NONE and clean[n] == 0.0 else clean[n])
               for n in _COMPLIANCE_TOP})
    except ValueError as exc:
        raise ValueError(str(exc)) from None
    for name, maximum in OSC_ADMITTANCE_MAXIMA.items():
        if clean[name] > maximum:
            raise ValueError(f"{name} must be at most {maximum:g}, got {clean[name]!r}")
    osc = OscGains(clean["osc_kp_pos_per_s2"], clean["osc_kd_pos_per_s"],
                   clean["osc_kp_ori_per_s2"], clean["osc_kd_ori_per_s"]).validated()
    admittance = AdmittanceParams(
        virtual_mass_kg=clean["admittance_mass_kg"],
        virtual_damping_nspm=clean["admittance_damping_nspm"],
        dead_band_n=clean["admittance_dead_band_n"],
        force_time_constant_s=clean["admittance_force_time_constant_s"],
        max_speed_mps=clean["admittance_max_speed_mps"],
        security_threshold_n=clean["security_threshold_n"],
        brake_damping_nspm=clean["brake_damping_nspm"])
    return Tuning(values=clean, gains=gains, wall=wall, compliance=compliance, osc=osc,
                  admittance=admittance)


def tuning_description(tuning, profile):
    """``"damped"`` or ``"damped (tuned: k_force=1.5)"``: the profile and what differs."""
    base = profile_values(profile)
    changed = [f"{k}={tuning.values[k]:g}" for k in COMPLIANCE_TUNING
               if tuning.values[k] != base[k]]
    return profile + (f" (tuned: {', '.join(changed)})" if changed else "")


__all__ = ["STATIC_DEFAULTS", "TUNING_DEFAULTS", "COMPLIANCE_TUNING", "PROFILES", "SANE_MAXIMA",
           "ControllerConfig", "config_from_params", "Tuning", "profile_values",
           "resolve_tuning_values", "tuning_from_values", "tuning_description"]
