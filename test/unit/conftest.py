"""pytest settings for the unit tests (no ROS master needed)."""
from hypothesis import HealthCheck, settings

# No example database (a shared one made hypothesis 6.88 raise data_too_large between runs),
# no per-example deadline (a loaded 2-core CI machine), and reproducible examples in CI.
settings.register_profile("panda_sim", database=None, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("panda_sim")
