"""Start-up checks of a controller configuration against the arm (no rospy).

The controller node runs these on its first robot state and warns (or, for a path with
``path_check: refuse``, holds): a path beyond the Panda's limits or the PD's tracking, and a
control period too long for the damping in use.
"""
import math

import numpy as np

from panda_sim.features.arm_inertia import cartesian_inertia_kg
from panda_sim.features.path_feasibility import check_path_feasibility
from panda_sim.features.tracking_law import tracking_law_type


def check_path(path, snapshot, tuning, max_contour_error_m, tracking=True):
    """``check_path_feasibility`` with the arm's inertia and Jacobian at ``snapshot``.

    ``tracking`` False checks the limits only: the tuned profile tracks the path with its
    velocity and acceleration fed forward, which the PD prediction does not model."""
    return check_path_feasibility(
        path, inertia_kg=cartesian_inertia_kg(snapshot.jacobian, snapshot.mass_matrix),
        gains=tuning.gains, jacobian=snapshot.jacobian, max_contour_error_m=max_contour_error_m,
        check_tracking=tracking)


def damping_period_limits_s(config, tuning, snapshot):
    """Largest stable control period for each damping term in use, ``2 m_min / D`` (s).

    A damper ``D`` acting on the velocity through a zero-order hold of period ``dt`` is
    unstable on a mass ``m`` once ``D dt / m >= 2``; ``m_min`` is the lightest principal
    Cartesian mass at ``snapshot`` (its J and M). Empty if the inertia cannot be computed.
    """
    try:
        m_min = float(np.min(np.linalg.eigvalsh(
            cartesian_inertia_kg(snapshot.jacobian, snapshot.mass_matrix))))
    except (ValueError, np.linalg.LinAlgError):
        return {}
    terms = dict(tracking_law_type(config).damping_terms(tuning))
    if config.workspace_enabled and config.workspace_mode == "enforce":
        terms["wall_damping_nspm"] = tuning.wall.damping_nspm
    if config.law == "compliance":
        terms["force_damping_nspm"] = tuning.compliance.force_damping_nspm
        terms["brake_damping_nspm"] = tuning.compliance.brake_damping_nspm
    if config.law == "admittance":
        terms["brake_damping_nspm"] = tuning.admittance.brake_damping_nspm
    return {name: (2.0 * m_min / d if d > 0.0 else math.inf, d, m_min)
            for name, d in terms.items()}


def period_warning(limits, period_s):
    """A message if ``period_s`` reaches the smallest limit of :func:`damping_period_limits_s`
    (None otherwise)."""
    if not limits:
        return None
    name, (limit_s, d, m_min) = min(limits.items(), key=lambda kv: kv[1][0])
    if period_s < limit_s:
        return None
    return (f"control period {period_s * 1e3:.1f} ms is at or above {name} = {d:g} N s/m's "
            f"stability limit 2 m / D = {limit_s * 1e3:.1f} ms ({m_min:.2f} kg, the lightest "
            f"Cartesian direction): the damping drives the arm unstable; states must arrive "
            f"faster (~rate_hz, the simulator's rate, the machine's load) or {name} be lower")
