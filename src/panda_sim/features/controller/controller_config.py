"""The controller node's parameters as the controller uses them (no rospy).

The parameters are declared in :mod:`panda_sim.features.controller.controller_parameters` (names, defaults, units,
ranges; the yaml, launch and ``.cfg`` files are rendered from it). Here they become library
objects:

* the static ones, read once at start-up, a :class:`ControllerConfig`
  (:func:`config_from_params` validates them and names the bad one);
* the live ones (dynamic_reconfigure): :func:`tuning_from_values` validates a whole set, each
  value against its declared range and then with the library's own validators (the order of the
  force thresholds, ...): dynamic_reconfigure clamps only to the ``.cfg`` range and lets NaN
  through, and ``Controller.cfg`` sets no ranges, so this is the one check. The compliance
  entries default to ``"profile"``: the value of ``~compliance_profile``
  (:func:`resolve_tuning_values`).

No rospy here: the node reads the parameter server, this module decides.
"""
from dataclasses import dataclass, replace
from typing import Optional

import numpy as np

from panda_sim.features.admittance import AdmittanceParams
from panda_sim.features.compliance import ComplianceParams, ReleaseBehaviour
from panda_sim.features.controller.controller_parameters import (COMPLIANCE_FILTER, COMPLIANCE_TOP,
                                             COMPLIANCE_TUNING, CONTROLLER_PARAMETERS, PROFILES,
                                             SANE_MAXIMA, STATIC_DEFAULTS, TUNING_DEFAULTS,
                                             ZERO_MEANS_NONE, profile_values)
from panda_sim.features.operational_space_control import OscGains, ReferenceLimits
from panda_sim.features.task_space_control import TaskSpaceGains
from panda_sim.features.workspace import WallParams
from panda_sim.model.validation import fail, finite_vector


def _optional_vector(name, value, size):
    """``~name``: [] (None) or ``size`` finite numbers (an array)."""
    if len(value) == 0:
        return None
    try:
        return finite_vector("~" + name, value, size)
    except ValueError:
        fail("~" + name, f"[] or {size} finite numbers", value)


@dataclass(frozen=True)
class ControllerConfig:
    """The validated start-up parameters (their meaning: :mod:`panda_sim.features.controller.controller_parameters`)."""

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
    force_arrow_mpn: float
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

    Missing keys take their defaults; unknown keys are ignored here (the live set is
    read separately).

    :raises ValueError: the first bad parameter, named.
    """
    values = CONTROLLER_PARAMETERS.validated(raw, live=False)
    values["fixed_goal_position_m"] = _optional_vector(
        "fixed_goal_position_m", values["fixed_goal_position_m"], 3)
    q = _optional_vector("fixed_goal_orientation_xyzw", values["fixed_goal_orientation_xyzw"], 4)
    if q is not None and np.linalg.norm(q) < 1e-6:
        raise ValueError("~fixed_goal_orientation_xyzw has zero norm; it is not a rotation")
    values["fixed_goal_orientation_xyzw"] = q
    if "type" in values["path_params"] or "time_scale" in values["path_params"]:
        raise ValueError("~path_params holds the path's fields only; set ~path_type and "
                         "~path_time_scale for 'type' and 'time_scale'")
    return ControllerConfig(**values)


# ----------------------------------------------------------------------------- tuning

@dataclass(frozen=True)
class Tuning:
    """A validated set of the live-tunable parameters, as library objects."""

    values: dict                    # name -> float, every live parameter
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
        return any(self.values[n] != other.values[n] for n in COMPLIANCE_FILTER)


def resolve_tuning_values(raw, profile):
    """Start-up tuning values: ``raw`` (parameter server) over the defaults, ``"profile"``
    entries from the compliance profile.

    :raises ValueError: an entry out of its declared range, or ``"profile"`` where that
        is not a compliance entry.
    """
    from_profile = profile_values(profile)
    out = {}
    for p in CONTROLLER_PARAMETERS:
        if p.live:
            value = p.validated(raw.get(p.name, p.default))
            out[p.name] = from_profile[p.name] if value == "profile" else value
    return out


def tuning_from_values(values, config):
    """Validate a full set of live values: each against its declared range, then the library's
    validators (which see the whole set).

    :param values: name -> number for every live parameter (extra keys, such
        as dynamic_reconfigure's ``groups``, are ignored).
    :param config: the :class:`ControllerConfig` (profile, release behaviour, low-pass).
    :returns: :class:`Tuning`.
    :raises ValueError: a NaN/inf, a negative gain or stiffness, thresholds out of order
        (drift < minimum < security), ... with a message naming the parameter.
    """
    clean = {}
    for p in CONTROLLER_PARAMETERS:
        if p.live:
            if p.name not in values:
                raise ValueError(f"~{p.name} is missing")
            clean[p.name] = p.validated(values[p.name], special=False)
    gains = TaskSpaceGains(p_pos=clean["p_pos"], p_ori=clean["p_ori"], d_pos=clean["d_pos"],
                           d_ori=clean["d_ori"]).validated()
    wall = WallParams(stiffness_npm=clean["wall_stiffness_npm"],
                      damping_nspm=clean["wall_damping_nspm"],
                      activation_margin_m=config.wall_activation_margin_m,
                      approach_speed_mps=config.wall_approach_speed_mps,
                      force_ramp_m=config.wall_force_ramp_m,
                      max_wall_force_n=config.wall_max_force_n).validated()
    base = PROFILES[config.compliance_profile]()
    lowpass = config.force_lowpass_time_constant_s or None
    try:
        force_filter = replace(base.force_filter, lowpass_time_constant_s=lowpass,
                               **{n: clean[n] for n in COMPLIANCE_FILTER})
        compliance = replace(
            base, force_filter=force_filter,
            release_behaviour=ReleaseBehaviour(config.compliance_release),
            **{n: (None if n in ZERO_MEANS_NONE and clean[n] == 0.0 else clean[n])
               for n in COMPLIANCE_TOP})
    except ValueError as exc:
        raise ValueError(str(exc)) from None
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
