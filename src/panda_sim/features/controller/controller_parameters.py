"""The controller node's parameters (``scripts/panda_controller``, private ``~name``).

The one declaration: ``config/controller.yaml``, the args of ``launch/controller.launch``,
``cfg/Controller.cfg`` (the ``live`` ones: dynamic_reconfigure) and the controller's table in
``docs/parameters.md`` are rendered from :data:`CONTROLLER_PARAMETERS`
(``python3 tools/render_parameters.py``). Two kinds:

* static, read once at start-up into a ``ControllerConfig``
  (:mod:`panda_sim.features.controller.controller_config`);
* live, the gains and thresholds a user tunes while it runs. The compliance entries default to
  ``"profile"``: the value of ``~compliance_profile`` (:func:`profile_values`); the ``.cfg``
  starts from the damped profile's. Their ranges are upper ends too: finite but absurd values
  would otherwise pass (a P of 1e12 N/m makes the discrete loop unstable at any control rate,
  a security threshold of 1e9 N switches the safety stop off); generous, an order of magnitude
  or more above every profile and launch file.

Defaults that belong to a library object are taken from it.
"""
from panda_sim.features.admittance import AdmittanceParams
from panda_sim.features.compliance import ComplianceParams, ReleaseBehaviour
from panda_sim.model.force_sign import ENVIRONMENT_ON_ROBOT, FORCE_SIGN_NAMES
from panda_sim.model import interface_names as names
from panda_sim.model.interface_names import CONTROLLER_MARKERS
from panda_sim.features.operational_space_control import OscGains
from panda_sim.model.parameter_table import Parameter, ParameterTable
from panda_sim.features.paths import path_param_types
from panda_sim.features.task_space_control import TaskSpaceGains
from panda_sim.features.workspace import WallParams

#: The compliance profiles (``~compliance_profile``).
PROFILES = {
    "damped": ComplianceParams.damped,
    "thesis_text": ComplianceParams.thesis_text,
    "appendix_code": ComplianceParams.appendix_code,
}

#: Compliance entries of the live set and their field in the library: ComplianceParams' own
#: and its force filter's.
COMPLIANCE_TOP = ("k_force", "k_smoothen", "force_damping_nspm", "speed_limit_mps",
                  "release_delay_s", "return_speed_mps", "brake_damping_nspm")
COMPLIANCE_FILTER = ("drift_threshold_n", "minimum_force_n", "security_threshold_n",
                     "detection_delay_s", "keep_fraction")
COMPLIANCE_TUNING = COMPLIANCE_TOP + COMPLIANCE_FILTER
#: Entries where 0 means "none" (the library's ``None``).
ZERO_MEANS_NONE = ("speed_limit_mps", "return_speed_mps")


def profile_values(profile):
    """The live compliance entries' values of a compliance profile (``None`` shown as 0)."""
    params = PROFILES[profile]()
    out = {name: getattr(params, name) for name in COMPLIANCE_TOP}
    out.update({name: getattr(params.force_filter, name) for name in COMPLIANCE_FILTER})
    return {k: (0.0 if v is None and k in ZERO_MEANS_NONE else float(v)) for k, v in out.items()}


_DAMPED = profile_values("damped")
_GAINS, _WALL, _OSC, _ADM = TaskSpaceGains(), WallParams(), OscGains(), AdmittanceParams()


def _compliance(name, unit, description, **limits):
    """A live compliance entry: ``"profile"`` by default, the damped profile's in the .cfg."""
    return Parameter(name, "profile", unit, description, kind="float", special=("profile",),
                     live=True, section=_COMPLIANCE_LIVE, group="compliance",
                     reconfigure_default=_DAMPED[name], **limits)


def _live(name, default, unit, description, section, group, **limits):
    return Parameter(name, float(default), unit, description, live=True, section=section,
                     group=group, **limits)


_PACING = "robot and pacing"
_COMPOSITION = "composition"
_WORKSPACE = "workspace limitation (A.2)"
_PATH = "path (A.3)"
_COMPLIANCE = "compliance (A.4); its gains and thresholds are live, below"
_SHOWS = "what it shows"
_OSC_LIMITS = ("tuned profile (OSC): how a step goal's reference moves (a path's points are "
               "tracked directly)")
_PD_LIVE = "live: the PD (thesis A.1-A.3) and the virtual wall"
_NULL_LIVE = "live: the null-space posture term"
_COMPLIANCE_LIVE = ("live: compliance (A.4); 'profile' takes the value of ~compliance_profile, "
                    "a number overrides it")
_OSC_LIVE = ("live: tuned profile (OSC), per-axis gains of the shaped loop "
             "ddx = a_d + Kd (v_d - v) + Kp e")
_ADM_LIVE = ("live: admittance (law admittance), M_v a + D_v v = F_h; security_threshold_n and "
             "brake_damping_nspm as compliance")
_POSITIVE = dict(minimum=0.0, minimum_exclusive=True)
_NON_NEGATIVE = dict(minimum=0.0)

CONTROLLER_PARAMETERS = ParameterTable("panda_controller", summary=(
    "Parameters of the controller node (scripts/panda_controller), private to it (~name); "
    "each is an arg of launch/controller.launch; the live ones are dynamic_reconfigure "
    "parameters (cfg/Controller.cfg), validated by the node on every update."), parameters=[
    # -- static
    Parameter("robot_namespace", names.SIMULATOR_NAMESPACE, "",
              f"<ns>/{names.STATE_CONTROLLER}{{robot_state,tip_state}}, "
              f"<ns>/{names.JOINT_COMMANDS}", section=_PACING),
    Parameter("base_frame", "panda_link0", "", "frame_id of everything published",
              section=_PACING),
    Parameter("rate_hz", 1000.0, "Hz",
              "control rate (thesis: 100); states in between get the held command; "
              "0 = every state", **_NON_NEGATIVE, section=_PACING),
    Parameter("law", "pd", "",
              "pd (A.1-A.3: F = P e - D v, tau = J^T F), compliance (A.4 state machine around "
              "the PD), admittance (hand guiding: a virtual mass-damper driven by the force, "
              "tracked by the tuned OSC; docs/tuned_profile.md) or cartesian_impedance "
              "(franka_example_controllers' law and interface: docs/franka_ros.md)",
              choices=("pd", "compliance", "admittance", "cartesian_impedance"),
              section=_COMPOSITION),
    Parameter("profile", "thesis", "",
              "task-space law: thesis (the PD, thesis gains) or tuned (operational-space "
              "control: inertia shaping, feed-forward; needs 1 kHz; docs/tuned_profile.md)",
              choices=("thesis", "tuned"), section=_COMPOSITION),
    Parameter("goal_source", "marker", "", "marker (RViz, basic_control), path, or fixed",
              choices=("marker", "path", "fixed"), section=_COMPOSITION),
    Parameter("marker_enabled", True, "",
              "goal_source path: run the marker too; it sets the goal orientation (as in A.3)",
              section=_COMPOSITION),
    Parameter("goal_on_drag", False, "",
              "false: the goal is taken on MOUSE_UP (A.1); true: it follows while dragging",
              section=_COMPOSITION),
    Parameter("marker_scale_m", 0.2, "m", "interactive marker size", **_POSITIVE,
              section=_COMPOSITION),
    Parameter("fixed_goal_position_m", [], "m",
              "goal_source fixed: [x, y, z] in base_frame; [] = the start position",
              section=_COMPOSITION),
    Parameter("fixed_goal_orientation_xyzw", [], "",
              "goal_source fixed: a quaternion [x, y, z, w]; [] = the start orientation",
              section=_COMPOSITION),
    Parameter("workspace_enabled", False, "", "limit the EE to workspace_region",
              section=_WORKSPACE),
    Parameter("workspace_mode", "enforce", "",
              "enforce: goals clamped AND a virtual wall during motion; goal_only: goals "
              "clamped (A.2)", choices=("enforce", "goal_only"), section=_WORKSPACE),
    Parameter("workspace_region", {"type": "sphere", "center": "start", "radius": 0.5}, "m",
              "thesis 5.1; sphere (center, radius), box (min, max), cylinder, polytope (A, b), "
              "union (pieces) (panda_sim.features.workspace.region_from_params); center 'start' = the "
              "start EE position; union goals go via legal waypoints", section=_WORKSPACE),
    Parameter("workspace_goal_policy", "clamp", "",
              "a goal outside: clamp it onto the region (A.2) or reject it (previous goal kept)",
              choices=("clamp", "reject"), section=_WORKSPACE),
    Parameter("wall_activation_margin_m", 0.05, "m",
              "virtual wall (stiffness/damping: live): braking zone depth", **_POSITIVE,
              section=_WORKSPACE),
    Parameter("wall_approach_speed_mps", 0.5, "m/s",
              "virtual wall: outward speed allowed at the braking zone's inner edge",
              **_NON_NEGATIVE, section=_WORKSPACE),
    Parameter("wall_force_ramp_m", 0.002, "m",
              "virtual wall: the outward command is faded out over this", **_POSITIVE,
              section=_WORKSPACE),
    Parameter("wall_max_force_n", 100.0, "N", "virtual wall: cap of spring + brake",
              **_POSITIVE, section=_WORKSPACE),
    Parameter("waypoint_tolerance_m", 0.01, "m",
              "union regions: a waypoint counts as reached this close", **_POSITIVE,
              section=_WORKSPACE),
    Parameter("path_type", "cubic_circle", "", "the path (panda_sim.features.paths.path_from_params)",
              choices=tuple(path_param_types()), section=_PATH),
    Parameter("path_params", {}, "",
              "the path's fields (panda_sim.features.paths.path_from_params); missing = the thesis's",
              section=_PATH),
    Parameter("path_time_scale", 1.0, "", "> 1 slows the path down", **_POSITIVE,
              section=_PATH),
    Parameter("path_loop", True, "",
              "at the end, approach the start again and rerun (the thesis loops)",
              section=_PATH),
    Parameter("path_approach_tolerance_m", 0.005, "m",
              "the path's clock starts once the EE is this close to its start", **_POSITIVE,
              section=_PATH),
    Parameter("path_check", "warn", "",
              "feasibility check against the Panda's limits and the PD's tracking: warn, or "
              "refuse (hold instead)", choices=("warn", "refuse"), section=_PATH),
    Parameter("path_max_contour_error_m", 0.01, "m",
              "the check's tolerance on the predicted shape error", **_POSITIVE, section=_PATH),
    Parameter("compliance_profile", "damped", "",
              "damped (default), thesis_text (the prose), appendix_code (A.4's constants)",
              choices=tuple(PROFILES), section=_COMPLIANCE),
    Parameter("compliance_release", "return_to_reference", "",
              "after a release: return to the reference, or stay where released",
              choices=tuple(b.value for b in ReleaseBehaviour), section=_COMPLIANCE),
    Parameter("force_source", "estimate", "",
              "estimate: tip_state.O_F_ext_hat_K; applied_wrench: the simulator's ground truth "
              f"<ns>/{names.APPLIED_WRENCH} (experiments)", choices=("estimate", "applied_wrench"),
              section=_COMPLIANCE),
    Parameter("force_sign", ENVIRONMENT_ON_ROBOT, "",
              "how the estimate is signed (the simulator's ~force_sign; libfranka: "
              "robot_on_environment)", choices=FORCE_SIGN_NAMES,
              section=_COMPLIANCE),
    Parameter("force_lowpass_time_constant_s", 0.0, "s",
              "first-order low-pass on the force; 0 = off", **_NON_NEGATIVE,
              section=_COMPLIANCE),
    Parameter("torque_limit_scaling", True, "",
              "scale the whole command so that, with the simulator's gravity share, no joint "
              "exceeds its torque limit (per-joint clipping by the drives would turn a brake "
              "into a spin); false with lift_limits_unphysical", section=_COMPLIANCE),
    Parameter("status_rate_hz", 50.0, "Hz",
              "~goal, ~force/detected, ~force/filtered (robot time)", **_NON_NEGATIVE,
              section=_SHOWS),
    Parameter("marker_rate_hz", 10.0, "Hz", "the MarkerArray", **_NON_NEGATIVE,
              section=_SHOWS),
    Parameter("markers_topic", CONTROLLER_MARKERS, "",
              "the MarkerArray topic (rviz/panda.rviz and rviz/features.rviz show it)",
              section=_SHOWS),
    Parameter("force_arrow_mpn", 0.005, "m/N", "force arrows: length per newton",
              **_NON_NEGATIVE, section=_SHOWS),
    Parameter("console_period_s", 2.0, "s",
              "a one-line summary on the console every so often (robot time); 0 = off",
              **_NON_NEGATIVE, section=_SHOWS),
    Parameter("osc_max_speed_mps", 0.15, "m/s",
              "at most this fast (also the cap of the position correction: no fast catch-up "
              "after a stall)", **_POSITIVE, section=_OSC_LIMITS),
    Parameter("osc_max_acceleration_mps2", 1.0, "m/s^2",
              "accelerating / braking at most this much", **_POSITIVE, section=_OSC_LIMITS),
    Parameter("osc_max_angular_speed_radps", 0.5, "rad/s",
              "turning at most this fast (also the cap of the orientation correction)",
              **_POSITIVE, section=_OSC_LIMITS),
    # -- live
    _live("p_pos", _GAINS.p_pos, "N/m", "position stiffness P_pos (thesis)",
          _PD_LIVE, "pd_gains", minimum=0.0, maximum=1e4),
    _live("p_ori", _GAINS.p_ori, "Nm", "orientation stiffness P_ori, per unit of sin(theta/2) "
          "(thesis)", _PD_LIVE, "pd_gains", minimum=0.0, maximum=1e3),
    _live("d_pos", _GAINS.d_pos, "N s/m", "position damping D_pos (thesis; D dt / m < 2 at "
          "1 kHz on about 1 kg)", _PD_LIVE, "pd_gains", minimum=0.0, maximum=2e3),
    _live("d_ori", _GAINS.d_ori, "Nm s/rad", "orientation damping D_ori (thesis)",
          _PD_LIVE, "pd_gains", minimum=0.0, maximum=2e2),
    _live("wall_stiffness_npm", _WALL.stiffness_npm, "N/m",
          "virtual wall spring beyond the boundary", _PD_LIVE, "workspace_wall",
          minimum=0.0, maximum=1e6),
    _live("wall_damping_nspm", _WALL.damping_nspm, "N s/m",
          "virtual wall braking damper", _PD_LIVE, "workspace_wall", minimum=0.0,
          maximum=1e4),
    _live("null_space_stiffness_nmprad", 10.0, "Nm/rad",
          "posture spring to the start joint positions, in the Jacobian's null space (not in "
          "the thesis: keeps the elbow from drifting into a limit)", _NULL_LIVE, "null_space",
          minimum=0.0, maximum=1e3),
    _live("null_space_damping_nmsprad", 2.0, "Nm s/rad",
          "joint damping in the Jacobian's null space", _NULL_LIVE, "null_space",
          minimum=0.0, maximum=1e2),
    _compliance("k_force", "", "force-mode gain on the operator's force (1.2)",
                minimum=0.0, minimum_exclusive=True, maximum=10.0),
    _compliance("k_smoothen", "", "share of the force added in stiffness mode, signed "
                "(thesis +0.1; appendix code -0.1)", minimum=-1.0, maximum=1.0),
    _compliance("force_damping_nspm", "N s/m", "force-mode damping D (damped 400, thesis 0)",
                minimum=0.0, maximum=1e4),
    _compliance("speed_limit_mps", "m/s", "force-mode steady speed limit (damped 0.25); "
                "0 = none (needs D > 0); the Panda's Cartesian limit is 1.7",
                minimum=0.0, maximum=1.7),
    _compliance("release_delay_s", "s", "force must stay below the minimum this long to "
                "release (damped 0.1, thesis 0)", minimum=0.0, maximum=10.0),
    _compliance("return_speed_mps", "m/s", "speed of the return to the reference (damped "
                "0.1); 0 = jump", minimum=0.0, maximum=1.7),
    _compliance("brake_damping_nspm", "N s/m", "brake damping of a FAULT (non-finite input; "
                "a safety stop holds its pose instead) (400)",
                minimum=0.0, maximum=1e4),
    _compliance("drift_threshold_n", "N", "signal drift: forces at or below are noise (2); "
                "drift < minimum < security", minimum=0.0),
    _compliance("minimum_force_n", "N", "a force above this, held for the delay, starts "
                "force mode (20)", minimum=0.0),
    _compliance("security_threshold_n", "N", "a force at or above this is a safety stop "
                "(damped 80, within what the 12 Nm wrist holds; thesis 200), above the minimum",
                minimum=0.0, maximum=1e3),
    _compliance("detection_delay_s", "s", "how long a force must persist above the minimum "
                "(0.3; appendix code 0); force thresholds and delays change in stiffness mode "
                "only", minimum=0.0, maximum=10.0),
    _compliance("keep_fraction", "", "dominant-axis filter: keep components at least this "
                "share of the largest (damped 0.3, thesis 0.2)", minimum=0.0, maximum=1.0),
    _live("osc_kp_pos_per_s2", _OSC.kp_pos_per_s2, "1/s^2",
          "position stiffness per unit mass Kp (omega_n 40 rad/s; beyond the maximum unstable "
          "at 1 kHz)", _OSC_LIVE, "tuned_profile", minimum=0.0, maximum=1e5),
    _live("osc_kd_pos_per_s", _OSC.kd_pos_per_s, "1/s",
          "position damping per unit mass Kd (critical: 2 sqrt(Kp); Kd dt < 2)", _OSC_LIVE,
          "tuned_profile", minimum=0.0, maximum=1e3),
    _live("osc_kp_ori_per_s2", _OSC.kp_ori_per_s2, "1/s^2",
          "orientation stiffness per unit inertia", _OSC_LIVE, "tuned_profile", minimum=0.0,
          maximum=1e5),
    _live("osc_kd_ori_per_s", _OSC.kd_ori_per_s, "1/s", "orientation damping per unit inertia",
          _OSC_LIVE, "tuned_profile", minimum=0.0, maximum=1e3),
    _live("admittance_mass_kg", _ADM.virtual_mass_kg, "kg", "virtual mass M_v", _ADM_LIVE,
          "admittance", minimum=0.0, minimum_exclusive=True, maximum=1e3),
    _live("admittance_damping_nspm", _ADM.virtual_damping_nspm, "N s/m",
          "virtual damping D_v: steady speed F / D_v", _ADM_LIVE, "admittance",
          minimum=0.0, minimum_exclusive=True, maximum=1e4),
    _live("admittance_dead_band_n", _ADM.dead_band_n, "N",
          "forces below this are ignored; below security_threshold_n", _ADM_LIVE,
          "admittance", minimum=0.0, maximum=1e2),
    _live("admittance_force_time_constant_s", _ADM.force_time_constant_s, "s",
          "first-order low-pass on the force; 0 = off", _ADM_LIVE, "admittance",
          minimum=0.0, maximum=10.0),
    _live("admittance_max_speed_mps", _ADM.max_speed_mps, "m/s",
          "reference speed cap (ISO 10218-1 hand guiding at reduced speed, as the damped "
          "compliance; the Panda's Cartesian limit is 1.7)", _ADM_LIVE, "admittance",
          minimum=0.0, minimum_exclusive=True, maximum=1.7),
])

#: Read once at start-up: name -> default.
STATIC_DEFAULTS = CONTROLLER_PARAMETERS.defaults(live=False)
#: The live (dynamic_reconfigure) parameters and their start-up defaults.
TUNING_DEFAULTS = CONTROLLER_PARAMETERS.defaults(live=True)
#: The upper ends of the live parameters' ranges.
SANE_MAXIMA = {p.name: p.maximum for p in CONTROLLER_PARAMETERS
               if p.live and p.maximum is not None}

__all__ = ["CONTROLLER_PARAMETERS", "STATIC_DEFAULTS", "TUNING_DEFAULTS", "SANE_MAXIMA",
           "PROFILES", "COMPLIANCE_TOP", "COMPLIANCE_FILTER", "COMPLIANCE_TUNING",
           "ZERO_MEANS_NONE", "profile_values"]
