"""Each node's parameters: code defaults == config/*.yaml == launch arg defaults."""
import os
import xml.etree.ElementTree as ET

import pytest
import yaml

from panda_sim.sim_config import SIM_DEFAULTS

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
#: launch arg names that differ from the parameter name
ARG_FOR_PARAM = {"publish_rate_hz": "rate"}


def _launch_args(path):
    root = ET.parse(path).getroot()
    return {a.get("name"): a.get("default") for a in root.findall("arg")}


def _node_params(path, node_name):
    root = ET.parse(path).getroot()
    node = next(n for n in root.iter("node") if n.get("name") == node_name)
    return {p.get("name") or p.get("param") for p in list(node) if p.tag in ("param", "rosparam")}


@pytest.mark.parametrize("config,launch,node,defaults", [
    ("config/sim.yaml", "launch/sim.launch", "panda_simulator", SIM_DEFAULTS),
])
def test_defaults_agree(config, launch, node, defaults):
    with open(os.path.join(ROOT, config)) as f:
        from_yaml = yaml.safe_load(f)
    assert from_yaml == defaults
    args = _launch_args(os.path.join(ROOT, launch))
    assert _node_params(os.path.join(ROOT, launch), node) == set(defaults)
    for name, value in defaults.items():
        arg = args[ARG_FOR_PARAM.get(name, name)]
        assert yaml.safe_load(arg) == value, name
