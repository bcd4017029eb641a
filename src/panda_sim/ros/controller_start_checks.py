"""What the controller node says when it starts (:mod:`panda_sim.ros.controller_node`): a
``~rate_hz`` too slow for the damping in use, the law's own rate and plant notes, and the
path's feasibility check (logged, and refused with ``~path_check refuse``).
"""
import rospy

from panda_sim.features.controller.control_period_checks import (check_path,
                                                                 damping_period_limits_s,
                                                                 period_warning)
from panda_sim.model import interface_names as names


def warn_at_start(cfg, tuning, law_type, snap):
    """Log the start's warnings; returns the damping's period limits at ``snap``."""
    limits = damping_period_limits_s(cfg, tuning, snap)
    if cfg.rate_hz > 0.0:
        warning = period_warning(limits, 1.0 / cfg.rate_hz)
        if warning:
            rospy.logwarn("panda_controller: at ~rate_hz %g: %s", cfg.rate_hz, warning)
    warning = law_type.rate_warning(cfg.rate_hz)
    if warning:
        rospy.logwarn("panda_controller: %s", warning)
    # the simulator's plant, when a panda_sim simulator runs (None on another robot)
    note = law_type.plant_note(rospy.get_param(
        names.private(names.SIMULATOR_NODE, names.SIMULATOR_PLANT), None))
    if note:
        rospy.logwarn("panda_controller: profile %s: %s", cfg.profile, note)
    return limits


def log_path_check(cfg, path, snap, tuning, law_type):
    """Check ``path`` from ``snap`` and log the outcome; returns (refused, the log line to say
    again when the path starts, for a recorder that connected after start-up)."""
    result = check_path(path, snap, tuning, cfg.path_max_contour_error_m,
                        tracking=law_type.checks_path_tracking)
    text = result.summary().replace("\n", " ")
    refused = not result.ok and cfg.path_check == "refuse"
    if result.ok:
        rospy.loginfo("panda_controller: path %s: %s", cfg.path_type, text)
    elif refused:
        rospy.logerr("panda_controller: path %s refused (~path_check refuse), holding the "
                     "start pose: %s", cfg.path_type, text)
    else:
        rospy.logwarn("panda_controller: path %s: %s", cfg.path_type, text)
    return refused, f"panda_controller: path {cfg.path_type}: {text}"
