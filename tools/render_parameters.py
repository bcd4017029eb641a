#!/usr/bin/env python3
"""Render every file generated from the nodes' parameter tables, or check them.

    python3 tools/render_parameters.py           # rewrite what differs
    python3 tools/render_parameters.py --check   # exit 1 if a generated file differs

The tables: panda_sim.sim.parameters, panda_sim.features.controller.controller_parameters,
panda_sim.ros.state_monitor_parameters. Generated whole: config/sim.yaml, config/controller.yaml,
cfg/Controller.cfg. Generated between marker comments (the rest is written by hand):
launch/sim.launch and launch/controller.launch (the node's <arg> and <param> lines), the
parameter tables of docs/parameters.md and of any docs/*.md holding a marker
``<!-- BEGIN generated parameters <node>[: name name ...] ... -->``.
"""
import argparse
import glob
import os
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "src"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import parameter_rendering as render  # noqa: E402

SOURCES = {
    "panda_simulator": "panda_sim.sim.parameters",
    "panda_controller": "panda_sim.features.controller.controller_parameters",
    "state_monitor": "panda_sim.ros.state_monitor_parameters",
}

RECONFIGURE_DOC = """Live-tunable gains and thresholds of panda_controller (dynamic_reconfigure).

No ranges on purpose: dynamic_reconfigure would only clamp to them (a negative stiffness would
silently become the minimum) and lets NaN through, so every value reaches the node's callback,
which validates the whole set against the declared ranges and the library's own checks
(panda_sim.features.controller.controller_config.tuning_from_values) and refuses a bad update with a message,
keeping the previous values. Defaults: the table's, the damped compliance profile's for the
compliance entries (the node starts from ~compliance_profile instead)."""


def default_tables():
    """node -> its table."""
    from panda_sim.features.controller.controller_parameters import CONTROLLER_PARAMETERS
    from panda_sim.sim.parameters import SIMULATOR_PARAMETERS
    from panda_sim.ros.state_monitor_parameters import STATE_MONITOR_PARAMETERS
    return {t.node: t for t in (SIMULATOR_PARAMETERS, CONTROLLER_PARAMETERS,
                                STATE_MONITOR_PARAMETERS)}


def _read(root, relative):
    with open(os.path.join(root, relative)) as f:
        return f.read()


def _docs_blocks(text, tables):
    for key in render.marker_keys(text):
        what = key.split(None, 1)
        if what[0] != "parameters" or len(what) != 2:
            raise ValueError(f"unknown generated block {key!r}")
        node, _, names = what[1].partition(":")
        table = tables[node.strip()]
        lines = render.render_markdown(table, names.split() or None).rstrip("\n").split("\n")
        text = render.replace_block(text, key, [""] + lines + [""])
    return text


def rendered(root=ROOT, tables=None):
    """relative path -> the text it must hold (``tables``: node -> table, default the
    package's)."""
    tables = tables or default_tables()
    sim, ctrl = tables["panda_simulator"], tables["panda_controller"]
    out = {
        "config/sim.yaml": render.render_yaml(sim, SOURCES["panda_simulator"]),
        "config/controller.yaml": render.render_yaml(ctrl, SOURCES["panda_controller"]),
        "cfg/Controller.cfg": render.render_reconfigure(
            ctrl, SOURCES["panda_controller"], "panda_sim", "panda_controller", "Controller",
            RECONFIGURE_DOC),
    }
    for launch, table in (("launch/sim.launch", sim), ("launch/controller.launch", ctrl)):
        text = _read(root, launch)
        text = render.replace_block(text, f"args of {table.node}",
                                    render.render_launch_args(table))
        text = render.replace_block(text, f"params of {table.node}",
                                    render.render_launch_params(table))
        out[launch] = text
    for path in sorted(glob.glob(os.path.join(root, "docs", "*.md"))):
        text = _read(root, os.path.relpath(path, root))
        if render.marker_keys(text):
            out[os.path.relpath(path, root)] = _docs_blocks(text, tables)
    return out


def differing(root=ROOT, tables=None):
    """The generated files whose content differs from the tables' rendering."""
    out = []
    for relative, text in rendered(root, tables).items():
        path = os.path.join(root, relative)
        if not os.path.exists(path) or _read(root, relative) != text:
            out.append(relative)
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true",
                        help="change nothing; exit 1 if a generated file differs")
    args = parser.parse_args(argv)
    stale = differing(ROOT)
    if args.check:
        for relative in stale:
            print(f"{relative}: differs from the parameter tables; run "
                  f"python3 {render.GENERATOR}", file=sys.stderr)
        return 1 if stale else 0
    texts = rendered(ROOT)
    for relative in stale:
        with open(os.path.join(ROOT, relative), "w") as f:
            f.write(texts[relative])
        print(f"wrote {relative}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
