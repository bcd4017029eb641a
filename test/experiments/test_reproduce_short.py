"""Short versions of the reproduce experiments (a few simulated seconds each), asserting each
figure against its target, and plot_bag on a bag of the main job recorded by hand.

Run by tools/test.sh (needs the built workspace: ``source tools/env.sh``). Each test reads the
figures ``reproduce --short`` computed from its bag (NAME.json).
"""
import json
import math
import os
import shutil
import subprocess
import time

import pytest

from panda_sim.experiments.plan import PATH, TIP_STATE
from panda_sim.ros.experiment_bags import wait_for_closed_bag
from panda_sim.ros import processes

OUT = os.environ.get("PANDA_SIM_REPRODUCE_TEST_OUT", "/tmp/panda_sim_reproduce_short")


def _tool(name):
    path = shutil.which(name)
    if path is None:
        pytest.skip(f"{name} not on PATH (source tools/env.sh)")
    return path


@pytest.fixture(scope="module")
def results():
    _tool("roscore")
    shutil.rmtree(OUT, ignore_errors=True)
    proc = subprocess.run(["rosrun", "panda_sim", "reproduce", "--short", "--out", OUT],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                          timeout=900)
    print(proc.stdout[-4000:])
    assert proc.returncode == 0, proc.stdout[-4000:]
    return OUT


def _report(out, name):
    with open(os.path.join(out, name + ".json")) as f:
        rep = json.load(f)
    for ext in (".png", ".csv", ".md"):
        assert os.path.getsize(os.path.join(out, name + ext)) > 0
    return rep


def _row(rep, label, **match):
    for r in rep["rows"]:
        if r["run"] == label and all(r.get(k) == v for k, v in match.items()):
            if str(r.get("status", "")).startswith("not available"):
                pytest.skip(f"{rep['name']} '{label}': {r['status']}")
            return r
    raise AssertionError(f"no row {label!r} {match} in {rep['rows']}")


def test_force_detection_within_2_percent_with_limits_lifted(results):
    rep = _report(results, "force_detection")
    r = _row(rep, "lifted limits (UNPHYSICAL), ideal model", applied=[0.0, 0.0, -100.0])
    print(f"detected {r['detected']} N: {r['ratio_pct']:.2f} % along F, leak {r['leak_pct']:.2f} %")
    assert abs(r["ratio_pct"] - 100.0) < 2.0
    assert r["leak_pct"] < 2.0
    rest = _row(rep, "lifted limits (UNPHYSICAL), ideal model", status="at rest (residual)")
    assert max(abs(v) for v in rest["detected"]) < 0.5  # noise only, the model is exact


def test_workspace_never_beyond_the_boundary(results):
    rep = _report(results, "workspace")
    r = _row(rep, "thesis gains, virtual wall (ours), reflexes relaxed")
    print(f"excursion {r['excursion_mm']:.2f} mm, steady {r['steady_mm']:.1f} mm")
    # the wall is a spring-damper (3000 N/m, 150 N s/m): the thesis PD, 0.45 m from its goal,
    # arrives fast and the wall yields a few millimetres (5.7 mm in the full run)
    assert r["excursion_mm"] <= 8.0
    assert abs(r["steady_mm"]) <= 3.0      # then it rests on the boundary
    assert r["excursion_mm"] > -20.0       # it got to the boundary (the goal lies beyond)


def test_circle_tracking_of_the_tuned_profile_under_2_mm(results):
    rep = _report(results, "path")
    r = _row(rep, "tuned, 10 s lap")
    print(f"RMS {r['rms_mm']:.2f} mm, max {r['max_mm']:.2f} mm, feasibility {r['feasibility']}")
    assert r["rms_mm"] < 2.0


def test_stiffness_deviation_of_the_tuned_profile_under_2_mm(results):
    rep = _report(results, "stiffness")
    r = _row(rep, "tuned, thesis compliance")
    print(f"max deviation {r['max_dev_mm']:.2f} mm under 5 N")
    assert r["max_dev_mm"] < 2.0


def test_force_control_tuned_damped_compliance_is_speed_limited(results):
    rep = _report(results, "force_control")
    r = _row(rep, "tuned, damped compliance")
    print(f"peak speed {r['peak_speed_mps']:.3f} m/s, max displacement {r['max_disp_mm']:.1f} mm")
    assert not r["reflex"]
    assert r["peak_speed_mps"] <= 0.25 * 1.1   # the damped profile's speed limit
    assert r["max_disp_mm"] > 2.0              # it did yield to the 25 N push


def test_admittance_hand_guiding_follows_a_push_and_stops(results):
    rep = _report(results, "hand_guiding")
    r = _row(rep, "admittance hand guiding", profile="short push 50 N")
    print(f"work {r['work_j']:.2f} J, displacement {r['max_disp_mm']:.1f} mm, "
          f"overshoot {r['overshoot_mm']:.1f} mm, peak {r['peak_speed_mps']:.3f} m/s")
    assert r["work_j"] > 0.0
    assert r["max_disp_mm"] > 5.0
    assert r["overshoot_mm"] < r["max_disp_mm"]
    assert r["peak_speed_mps"] < 1.7           # the Panda's Cartesian speed limit


def _wait_sim_time(env, t_s, timeout_s):
    """True once /clock reached ``t_s`` (polled with rostopic)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            out = subprocess.run(["rostopic", "echo", "-n", "1", "/clock/clock/secs"], env=env,
                                 stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                                 timeout=30).stdout
        except subprocess.TimeoutExpired:
            continue
        secs = [int(w) for w in out.split() if w.isdigit()]
        if secs and secs[0] >= t_s:
            return True
        time.sleep(2.0)
    return False


def test_plot_bag_on_a_bag_of_the_main_job(tmp_path):
    """A user's ``rosbag record`` of ``make run`` (main.launch, the circle; in lockstep here) with the
    topic list of docs/reproduce.md goes through plot_bag and gives the path plot."""
    _tool("roscore")
    port = processes.free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://localhost:{port}", ROS_HOSTNAME="localhost")
    logs = open(tmp_path / "graph.log", "w")

    def start(args):
        return subprocess.Popen(args, env=env, stdout=logs, stderr=subprocess.STDOUT,
                                start_new_session=True)
    bag = tmp_path / "main.bag"
    core = start(["roscore", "-p", str(port)])
    procs = []
    try:
        processes.wait_master(env["ROS_MASTER_URI"], "/test_reproduce", 60.0, core)
        topics = [TIP_STATE, "/panda_controller/goal", PATH, "/rosout", "/clock"]
        procs.append(start(["rosbag", "record", "-O", str(bag), *topics]))
        time.sleep(2.0)
        procs.append(start(["roslaunch", "panda_sim", "main.launch", "rviz:=false",
                            "lockstep:=true", "monitor_period_s:=0"]))
        reached = _wait_sim_time(env, 3.0, timeout_s=300.0)
    finally:
        for p in reversed(procs):
            processes.stop(p)
        processes.stop(core)
        logs.close()
    assert reached, (tmp_path / "graph.log").read_text()[-3000:]
    assert wait_for_closed_bag(str(bag)), "rosbag record wrote no bag"
    out_dir = tmp_path / "plots"
    proc = subprocess.run(["rosrun", "panda_sim", "plot_bag", str(bag), "--experiment", "path",
                           "--out", str(out_dir)], env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, timeout=300)
    print(proc.stdout)
    assert proc.returncode == 0, proc.stdout
    assert (out_dir / "path.png").stat().st_size > 10000
    rep = json.loads((out_dir / "path.json").read_text())
    row = rep["rows"][0]
    # the thesis gains lag the circle in time (the check predicts up to 31 mm to the goal) but
    # keep its shape (up to 8.5 mm to the curve); the lag is not asserted: main.launch's 50 ms
    # lockstep timeout lets a loaded machine drop the controller for a while (the arm holds)
    assert math.isfinite(row["rms_mm"]) and row["rms_mm"] > 0.1, row
    assert row["contour_rms_mm"] < 15.0, row
    assert row["feasibility"] == "feasible", row
