"""The state monitor's parameters (``scripts/state_monitor``, private ``~name``).

The one declaration: its table in ``docs/parameters.md`` is rendered from
:data:`STATE_MONITOR_PARAMETERS` (``python3 tools/render_parameters.py``).
"""
from panda_sim.model.interface_names import (CONTROLLER_NODE, GOAL, ROBOT_STATE,
                                             SIMULATOR_NAMESPACE, private)
from panda_sim.model.parameter_table import Parameter, ParameterTable

STATE_MONITOR_PARAMETERS = ParameterTable("state_monitor", summary=(
    "Parameters of the console state monitor (scripts/state_monitor, started by "
    "launch/main.launch), private to it (~name)."), parameters=[
    Parameter("period_s", 2.0, "s",
              "print rate, EE position, mode and errors every this long; 0 = print nothing",
              minimum=0.0),
    Parameter("robot_namespace", SIMULATOR_NAMESPACE, "",
              f"reads <ns>/{ROBOT_STATE}"),
    Parameter("goal_topic", private(CONTROLLER_NODE, GOAL), "",
              "the controller's goal (PoseStamped): the tracking error |e| = |EE - goal| is "
              "printed beside the EE; empty = none"),
])

__all__ = ["STATE_MONITOR_PARAMETERS"]
