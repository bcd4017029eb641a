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
