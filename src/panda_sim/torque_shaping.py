"""What the Panda's drives do to a torque request: saturate it and limit its rate."""
import numpy as np


def shape_torque(tau_request_nm, tau_previous_nm, tau_max_nm, dtau_max_nmps, dt_s):
    """Clip ``tau_request_nm`` to +-``tau_max_nm`` and its change to ``dtau_max_nmps * dt_s``.

    Returns ``(tau_nm, saturated)`` where ``saturated`` is a bool array of the joints whose
    request was changed by either limit.
    """
    request = np.asarray(tau_request_nm, dtype=float)
    previous = np.asarray(tau_previous_nm, dtype=float)
    step = np.asarray(dtau_max_nmps, dtype=float) * dt_s
    tau = np.clip(request, previous - step, previous + step)
    tau = np.clip(tau, -np.asarray(tau_max_nm), np.asarray(tau_max_nm))
    return tau, ~np.isclose(tau, request, rtol=0.0, atol=1e-12)
