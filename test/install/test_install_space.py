"""The install space works: ``catkin_make install`` of a fresh workspace holding this package,
then, with only that install space sourced, every module imports from it and sim.launch
(the simulator, robot_state_publisher and the URDF script) starts and publishes the robot state.

Run by tools/test.sh (needs ROS and the venv: ``bash tools/setup.sh``); about a minute.
"""
import json
import os
import subprocess
import sys
from pathlib import Path
from xmlrpc.client import ServerProxy

import pytest

from panda_sim.ros import processes

ROOT = Path(__file__).resolve().parents[2]
ROOMS = ("model", "sim", "features", "experiments", "ros")
STATE_TOPIC = "/panda_simulator/custom_franka_state_controller/robot_state"
#: a shell as a clean login gives it: no workspace sourced (so nothing of .ws/devel leaks in)
CLEAN_ENV = {"PATH": "/usr/local/bin:/usr/bin:/bin", "HOME": os.environ.get("HOME", "/tmp"),
             "LANG": "C.UTF-8"}

IMPORT_EVERY_MODULE = r"""
import importlib, json, pkgutil, sys
import panda_sim
names = [m.name for m in pkgutil.walk_packages(panda_sim.__path__, "panda_sim.")]
files = {n: importlib.import_module(n).__file__ for n in names}
print(json.dumps(files))
"""


def _node_cmdline(master, node):
    """The command line of a running node's process (its pid from its XML-RPC API)."""
    _, _, pid = ServerProxy(master.lookupNode(node)).getPid("/test_install")
    return Path(f"/proc/{pid}/cmdline").read_bytes().decode().split("\0")


@pytest.fixture(scope="module")
def install_space(tmp_path_factory):
    ws = tmp_path_factory.mktemp("install_ws")
    (ws / "src").mkdir()
    (ws / "src" / "panda_sim").symlink_to(ROOT)
    log = ws / "catkin_make.log"
    with open(log, "w") as out:
        proc = subprocess.run(["catkin_make", "install", "-DPYTHON_EXECUTABLE=/usr/bin/python3",
                               "-DCMAKE_BUILD_TYPE=Release", "-DCATKIN_ENABLE_TESTING=OFF"],
                              cwd=ws, env=CLEAN_ENV, stdout=out, stderr=subprocess.STDOUT,
                              timeout=600)
    assert proc.returncode == 0, log.read_text()[-4000:]
    return ws / "install"


@pytest.fixture(scope="module")
def install_env(install_space):
    """The environment of a shell that sourced only the install space, the venv's python3 first
    on PATH (the scripts' ``#!/usr/bin/env python3`` then finds pybullet)."""
    dump = subprocess.run(["bash", "-c", f"source '{install_space}/setup.bash' && env -0"],
                          env=CLEAN_ENV, stdout=subprocess.PIPE, check=True, timeout=60).stdout
    env = dict(item.split("=", 1) for item in dump.decode().split("\0") if "=" in item)
    env["PATH"] = f"{ROOT / '.venv' / 'bin'}:{env['PATH']}"
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    env["OPENBLAS_NUM_THREADS"] = "1"
    env["ROS_LOG_DIR"] = str(install_space.parent / "ros_log")
    return env


def test_the_install_space_holds_the_package(install_space):
    share = install_space / "share" / "panda_sim"
    for folder in ("launch", "config", "rviz", "scripts"):
        assert (share / folder).is_dir(), f"share/panda_sim/{folder} not installed"
    assert (share / "launch" / "main.launch").is_file()
    for script in ("panda_simulator", "panda_controller", "panda_urdf", "reproduce"):
        assert os.access(install_space / "lib" / "panda_sim" / script, os.X_OK), script
    package = install_space / "lib" / "python3" / "dist-packages" / "panda_sim"
    for room in ROOMS:
        assert (package / room / "__init__.py").is_file(), f"panda_sim.{room} not installed"
    assert (package / "msg" / "_RobotState.py").is_file()


def test_every_module_imports_from_the_install_space(install_space, install_env):
    proc = subprocess.run(["python3", "-c", IMPORT_EVERY_MODULE], env=install_env,
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-3000:]
    files = json.loads(proc.stdout.strip().splitlines()[-1])
    for room in ROOMS:
        assert f"panda_sim.{room}" in files, f"panda_sim.{room} not found in the install space"
    assert "panda_sim.ros.simulator_node" in files and "panda_sim.features.controller.controller_core" in files
    outside = {n: f for n, f in files.items() if not f.startswith(str(install_space))}
    assert not outside, f"imported from outside the install space: {outside}"
    assert len(files) > 60, sorted(files)


def test_the_simulator_starts_from_the_install_space(install_space, install_env, tmp_path):
    log = open(tmp_path / "graph.log", "w")
    with processes.PrivateMaster(env=install_env, log=log, caller_id="/test_install") as master:
        launch = processes.start(["roslaunch", "panda_sim", "sim.launch"], env=master.env,
                                 log=log)
        try:
            echo = subprocess.run(["rostopic", "echo", "-n", "1", STATE_TOPIC + "/robot_mode"],
                                  env=master.env, stdout=subprocess.PIPE,
                                  stderr=subprocess.STDOUT, text=True, timeout=120)
            publishers = dict(master.master.getSystemState()[0])
            cmdline = _node_cmdline(master.master, "/panda_simulator")
        finally:
            processes.stop(launch)
    log.close()
    graph_log = (tmp_path / "graph.log").read_text()
    modes = [line for line in echo.stdout.splitlines() if line.strip().isdigit()]
    assert echo.returncode == 0 and modes, echo.stdout[-2000:] + graph_log[-3000:]
    assert "/panda_simulator" in publishers.get(STATE_TOPIC, []), publishers
    assert any(arg.startswith(str(install_space / "lib" / "panda_sim")) for arg in cmdline), \
        cmdline


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-v"]))
