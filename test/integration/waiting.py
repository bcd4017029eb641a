"""Waiting on a condition in the integration tests (wall clock, generous limits)."""
import time


def wait_for(predicate, timeout_s=30.0, period_s=0.05):
    """Poll ``predicate`` until it returns something true (returned) or ``timeout_s`` of wall
    time passed (its last value is returned)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(period_s)
    return predicate()
