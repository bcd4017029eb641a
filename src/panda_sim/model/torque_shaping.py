"""What the Panda's drives do to a torque request: saturate it and limit its rate."""
import numpy as np


def shape_torque(tau_request_nm, tau_previous_nm, tau_max_nm, dtau_max_nmps, dt_s):
    """Clip ``tau_request_nm`` to +-``tau_max_nm`` and its change to ``dtau_max_nmps * dt_s``.

    Returns ``(tau_nm, saturated)`` where ``saturated`` is a bool array of the joints whose
    request was changed by either limit. (Runs every 1 ms: plain minimum/maximum, which cost a
    fraction of ``np.clip`` on 7-vectors.)
    """
    request = np.asarray(tau_request_nm, dtype=float)
    previous = np.asarray(tau_previous_nm, dtype=float)
    step = np.asarray(dtau_max_nmps, dtype=float) * dt_s
    tau = np.minimum(np.maximum(request, previous - step), previous + step)
    tau_max = np.asarray(tau_max_nm, dtype=float)
    tau = np.minimum(np.maximum(tau, -tau_max), tau_max)
    return tau, tau != request


def scale_into_limits(tau_command_nm, gravity_nm, tau_max_nm):
    """Scale a controller's torque command uniformly so that the drives need not clip it.

    The simulator (like franka's gravity-compensating drives) adds ``gravity_nm`` to the
    command and clips each joint's total to +-``tau_max_nm``. Per-joint clipping changes the
    direction of the command: a braking wrench whose wrist share is clipped no longer brakes
    along the motion, and the unclipped joints spin up. Scaling the whole vector by the largest
    ``s`` in [0, 1] with ``|s tau + g| <= tau_max`` for every joint keeps its direction.

    Returns ``(tau_nm, scale)``; ``scale`` is 1.0 when nothing needed scaling and 0.0 when
    gravity alone uses a joint's whole range in the command's direction.
    """
    tau = np.asarray(tau_command_nm, dtype=float)
    g = np.asarray(gravity_nm, dtype=float)
    tau_max = np.asarray(tau_max_nm, dtype=float)
    total = tau + g
    if total.ndim == 1 and total.shape == tau_max.shape:   # the usual case, on lists
        if all(a <= b for a, b in zip(np.abs(total).tolist(), tau_max.tolist())):
            return tau, 1.0
    elif np.all(np.abs(total) <= tau_max):
        return tau, 1.0
    # room for the command in its own direction: tau_max - g going up, tau_max + g going down
    room = np.where(tau > 0.0, tau_max - g, tau_max + g)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        ratio = np.where(tau != 0.0, np.maximum(room, 0.0) / np.abs(tau), np.inf)
    scale = float(min(1.0, np.min(ratio)))
    return tau * scale, scale
