"""The nodes' parameter tables: the generated files equal their rendering, the rendering reads
back as the tables' defaults, a new parameter reaches every generated file, and values are
checked against their declaration with one message idiom."""
import importlib.util
import math
import os
import re
import shutil
import xml.etree.ElementTree as ET

import pytest
import yaml

from panda_sim.features.controller.controller_parameters import (CONTROLLER_PARAMETERS,
                                                                 profile_values)
from panda_sim.model.parameter_table import Parameter, ParameterTable
from panda_sim.features.controller import controller_config
from panda_sim.sim.parameters import SIMULATOR_PARAMETERS
from panda_sim.ros.state_monitor_parameters import STATE_MONITOR_PARAMETERS

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
_spec = importlib.util.spec_from_file_location(
    "render_parameters", os.path.join(ROOT, "tools", "render_parameters.py"))
tool = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(tool)

#: What the tool writes (whole files, or blocks between markers).
GENERATED = {"config/sim.yaml", "config/controller.yaml", "cfg/Controller.cfg",
             "launch/sim.launch", "launch/controller.launch", "docs/parameters.md"}


def _launch(text, node_type):
    root = ET.fromstring(text)
    args = {a.get("name"): a.get("default") for a in root.findall("arg")}
    node = next(n for n in root.iter("node") if n.get("type") == node_type)
    params = {(p.get("name") or p.get("param")): (p.get("value") or p.text)
              for p in node if p.tag in ("param", "rosparam")}
    return args, params


def _copy_tree(tmp_path):
    for relative in ("config", "cfg", "launch", "docs"):
        shutil.copytree(os.path.join(ROOT, relative), tmp_path / relative)
    return str(tmp_path)


# ----------------------------------------------------------------------------- generation

def test_generated_files_equal_the_tables():
    """``python3 tools/render_parameters.py --check``: a hand edit of a generated file (or a
    table change without rerunning the tool) fails here."""
    assert tool.differing() == []
    assert GENERATED <= set(tool.rendered())


@pytest.mark.parametrize("relative, old, new", [
    ("config/controller.yaml", "p_pos: 50.0", "p_pos: 60.0"),
    ("launch/sim.launch", '<arg name="rate" default="1000.0"', '<arg name="rate" default="100.0"'),
    ("cfg/Controller.cfg", '"p_pos", double_t, 0,', '"p_pos", double_t, 1,'),
    ("docs/parameters.md", "| `p_pos` *live* | `50.0`", "| `p_pos` *live* | `60.0`"),
])
def test_a_hand_edit_of_a_generated_line_is_found(tmp_path, relative, old, new):
    root = _copy_tree(tmp_path)
    path = os.path.join(root, relative)
    text = open(path).read()
    assert old in text
    with open(path, "w") as f:
        f.write(text.replace(old, new, 1))
    assert tool.differing(root) == [relative]


def test_the_check_exits_non_zero_on_a_difference_and_rendering_repairs_it(tmp_path,
                                                                          monkeypatch):
    root = _copy_tree(tmp_path)
    with open(os.path.join(root, "config/sim.yaml"), "a") as f:
        f.write("gui: true\n")
    monkeypatch.setattr(tool, "ROOT", root)
    assert tool.main(["--check"]) == 1
    assert tool.main([]) == 0
    assert tool.main(["--check"]) == 0
    assert open(os.path.join(root, "config/sim.yaml")).read() == open(
        os.path.join(ROOT, "config/sim.yaml")).read()


def test_rendered_files_read_back_as_the_defaults():
    """The yaml files, the launch args and the .cfg defaults hold the tables' defaults (the
    renderer's number, list and dict spellings read back as the same values)."""
    for table, relative in ((SIMULATOR_PARAMETERS, "config/sim.yaml"),
                            (CONTROLLER_PARAMETERS, "config/controller.yaml")):
        with open(os.path.join(ROOT, relative)) as f:
            assert yaml.safe_load(f) == table.defaults(), relative
    for table, relative in ((SIMULATOR_PARAMETERS, "launch/sim.launch"),
                            (CONTROLLER_PARAMETERS, "launch/controller.launch")):
        args, params = _launch(open(os.path.join(ROOT, relative)).read(), table.node)
        assert set(params) == set(table.names), relative
        for p in table:
            # a str parameter's launch param is type="str": its text as it is
            text = args[p.arg]
            assert (text if p.kind == "str" else yaml.safe_load(text)) == p.default, p.name
            assert params[p.name] == f"$(arg {p.arg})", p.name
    assert SIMULATOR_PARAMETERS["publish_rate_hz"].arg == "rate"
    cfg = open(os.path.join(ROOT, "cfg/Controller.cfg")).read()
    found = dict(re.findall(r'\.add\("(\w+)", double_t, 0, "[^"]*", ([-\d.e+]+)\)', cfg))
    expected = {**CONTROLLER_PARAMETERS.defaults(live=True), **profile_values("damped")}
    assert {k: float(v) for k, v in found.items()} == expected


def test_adding_a_static_controller_parameter_reaches_the_yaml_launch_and_docs():
    extra = Parameter("example_mode", "off", "", "an example mode", choices=("off", "on"),
                      section="composition")
    tables = {**tool.default_tables(), "panda_controller": CONTROLLER_PARAMETERS.extended(extra)}
    before, after = tool.rendered(), tool.rendered(tables=tables)
    assert {k for k in after if after[k] != before[k]} == {
        "config/controller.yaml", "launch/controller.launch", "docs/parameters.md"}
    assert yaml.safe_load(after["config/controller.yaml"])["example_mode"] == "off"
    args, params = _launch(after["launch/controller.launch"], "panda_controller")
    assert args["example_mode"] == "off" and params["example_mode"] == "$(arg example_mode)"
    # yaml reads a bare off as false: the docs show the quoted default
    assert "| `example_mode` | `'off'` |  | off \\| on | an example mode |" in after[
        "docs/parameters.md"]
    with pytest.raises(ValueError, match=r"^~example_mode must be one of \['off', 'on'\], "
                                         r"got 'x'$"):
        tables["panda_controller"].validated({"example_mode": "x"})


def test_adding_a_controller_parameter_reaches_every_generated_file(monkeypatch):
    """docs/parameters.md's claim: one Parameter in the table, and the yaml, the launch arg and
    param, the .cfg entry and the docs' table gain it; nothing else is rendered differently,
    and the live set the node reads and validates holds it."""
    extra = Parameter("example_gain_per_s", 2.5, "1/s", "an example gain", minimum=0.0,
                      maximum=10.0, live=True, section="live: the example", group="example")
    tables = {**tool.default_tables(), "panda_controller": CONTROLLER_PARAMETERS.extended(extra)}
    before, after = tool.rendered(), tool.rendered(tables=tables)
    changed = {k for k in after if after[k] != before[k]}
    assert changed == {"config/controller.yaml", "launch/controller.launch",
                       "cfg/Controller.cfg", "docs/parameters.md"}
    assert yaml.safe_load(after["config/controller.yaml"])["example_gain_per_s"] == 2.5
    args, params = _launch(after["launch/controller.launch"], "panda_controller")
    assert args["example_gain_per_s"] == "2.5"
    assert params["example_gain_per_s"] == "$(arg example_gain_per_s)"
    assert re.search(r'example = gen\.add_group\("example"\)\nexample\.add\("example_gain_per_s", '
                     r'double_t, 0, "[^"]*", 2\.5\)', after["cfg/Controller.cfg"])
    assert re.search(r"\| `example_gain_per_s` \*live\* \| `2.5` \| 1/s \| \[0, 10\] \| "
                     r"an example gain \|", after["docs/parameters.md"])
    # the node's start-up values and every live update go through the table
    monkeypatch.setattr(controller_config, "CONTROLLER_PARAMETERS", tables["panda_controller"])
    values = controller_config.resolve_tuning_values({}, "damped")
    assert values["example_gain_per_s"] == 2.5
    cfg = controller_config.config_from_params({})
    assert controller_config.tuning_from_values(values, cfg).values["example_gain_per_s"] == 2.5
    with pytest.raises(ValueError, match=r"~example_gain_per_s must be in \[0, 10\], got 11.0"):
        controller_config.tuning_from_values({**values, "example_gain_per_s": 11.0}, cfg)


# ----------------------------------------------------------------------------- declarations

@pytest.mark.parametrize("table", [SIMULATOR_PARAMETERS, CONTROLLER_PARAMETERS,
                                   STATE_MONITOR_PARAMETERS])
def test_every_parameter_has_a_description_and_its_range_is_stated(table):
    for p in table:
        assert p.description and '"' not in p.description, p.name
        if p.kind in ("int", "float"):
            assert p.minimum is not None or p.maximum is not None, p.name
        if p.live:
            assert p.group and p.unit is not None, p.name


#: The one name suffix of each unit.
SUFFIX_OF_UNIT = {
    "m": "_m", "s": "_s", "Hz": "_hz", "kg": "_kg", "N": "_n", "Nm": "_nm",
    "m/s": "_mps", "m/s^2": "_mps2", "rad/s": "_radps", "m/N": "_mpn",
    "N/m": "_npm", "N s/m": "_nspm", "Nm/rad": "_nmprad", "Nm s/rad": "_nmsprad",
    "Nm/(rad s)": "_nmpradps", "1/s": "_per_s", "1/s^2": "_per_s2",
}
#: Names without their unit's suffix: the thesis's gains (A.1's P and D), structured values
#: whose unit is their fields'.
UNSUFFIXED = {"p_pos", "d_pos", "p_ori", "d_ori", "obstacles", "workspace_region",
              "initial_joint_positions"}


@pytest.mark.parametrize("table", [SIMULATOR_PARAMETERS, CONTROLLER_PARAMETERS,
                                   STATE_MONITOR_PARAMETERS])
def test_each_unit_is_spelled_one_way_in_the_names(table):
    for p in table:
        if not p.unit or p.name in UNSUFFIXED:
            continue
        assert p.unit in SUFFIX_OF_UNIT, f"{p.name}: unit {p.unit!r} has no declared suffix"
        assert p.name.endswith(SUFFIX_OF_UNIT[p.unit]), \
            f"{p.name} ({p.unit}) should end in {SUFFIX_OF_UNIT[p.unit]}"
    for p in table:
        for unit, suffix in SUFFIX_OF_UNIT.items():
            if p.name.endswith(suffix) and p.unit != unit and not any(
                    p.name.endswith(longer) and len(longer) > len(suffix)
                    for longer in SUFFIX_OF_UNIT.values()):
                pytest.fail(f"{p.name} ends in {suffix} ({unit}) but its unit is {p.unit!r}")


def test_validation_names_the_parameter_in_one_idiom():
    rate = Parameter("rate_hz", 100.0, "Hz", "a rate", minimum=0.0, minimum_exclusive=True)
    assert rate.validated(50) == 50.0 and isinstance(rate.validated(50), float)
    for bad, requirement in ((0.0, "> 0"), (-1, "> 0"), (math.nan, "finite"),
                             (True, "a number"), ("fast", "a number")):
        with pytest.raises(ValueError) as exc:
            rate.validated(bad)
        assert str(exc.value) == f"~rate_hz must be {requirement}, got {bad!r}"
    share = Parameter("share", 0.5, "", "a share", minimum=0.0, maximum=1.0)
    with pytest.raises(ValueError, match=r"^~share must be in \[0, 1\], got 1.5$"):
        share.validated(1.5)
    mode = Parameter("mode", "a", "", "a mode", choices=("a", "b"))
    with pytest.raises(ValueError, match=r"^~mode must be one of \['a', 'b'\], got 'c'$"):
        mode.validated("c")
    seed = Parameter("seed", 0, "", "a seed", minimum=0)
    with pytest.raises(ValueError, match=r"^~seed must be an integer, got 1.5$"):
        seed.validated(1.5)
    flag = Parameter("flag", False, "", "a flag")
    with pytest.raises(ValueError, match=r"^~flag must be true or false, got 'yes'$"):
        flag.validated("yes")
    gains = Parameter("gains", [1.0, 2.0], "N/m", "two gains", length=2, minimum=0.0)
    assert gains.validated((1, 2)) == [1.0, 2.0]
    with pytest.raises(ValueError, match=r"^~gains must be 2 finite numbers >= 0, got \[1.0\]$"):
        gains.validated([1.0])
    with pytest.raises(ValueError, match=r"~gains must be 2 finite numbers >= 0"):
        gains.validated([1.0, -2.0])
    k = Parameter("k", "profile", "", "a gain", kind="float", special=("profile",), minimum=0.0,
                  live=True, group="g")
    assert k.validated("profile") == "profile"
    with pytest.raises(ValueError, match=r"^~k must be a number, got 'profile'$"):
        k.validated("profile", special=False)


def test_a_table_refuses_repeated_names_and_defaults_outside_their_range():
    p = Parameter("x", 1.0, "m", "a length", minimum=0.0)
    with pytest.raises(ValueError, match="declared twice"):
        ParameterTable("node", [p, p])
    with pytest.raises(ValueError, match=r"~y must be >= 0, got -1.0"):
        Parameter("y", -1.0, "m", "a length", minimum=0.0)
    table = ParameterTable("node", [p])
    assert table.validated({}) == {"x": 1.0}
    assert table.validated({"x": 2, "unknown": 3}) == {"x": 2.0}
    with pytest.raises(ValueError, match="~x"):
        table.validated({"x": -2.0})
