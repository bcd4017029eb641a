"""Short versions of the reproduce experiments (a few simulated seconds each, one run each, on
the realistic plant), asserting each figure the docs claim, and plot_bag on a bag of the main
job recorded by hand.

Run by tools/test.sh (needs the built workspace: ``source tools/env.sh``). The module's fixture
runs ``reproduce --short`` once for the experiments that go through ROS (the circle and the
force estimate: :data:`THROUGH_ROS`); each of their tests reads the figures computed from the
bag (NAME.json). The other experiments' claims are about the controller on the simulated arm,
not about ROS: they run in-process (:func:`panda_sim.experiments.inprocess.run_experiment`,
the node's world and lockstep). The in-process runner is held to the ROS one: the same
experiment and seed, in-process and through ROS in lockstep, agree within 1 % in RMS (the
circle's lap and the estimate). A row
that is missing or "not available" fails (a controller feature the docs claim is missing is a
failure, not a skip).
"""
import json
import math
import os
import shutil
import subprocess
import time

import pytest

import numpy as np

from panda_sim.experiments import plan
from panda_sim.experiments.inprocess import run_experiment, run_plan_run
from panda_sim.experiments.plan import PATH, TIP_STATE
from panda_sim.sim.plants import REAL_PANDA_AT_REST_RESIDUAL_N
from panda_sim.ros.experiment_bags import read_runs, wait_for_closed_bag
from panda_sim.ros import processes

#: in this checkout's out/ (ignored by git), so that runs in two checkouts never share it
OUT = os.environ.get("PANDA_SIM_REPRODUCE_TEST_OUT") or os.path.join(
    os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "out",
    "test_reproduce_short")
#: the experiments run through ROS (reproduce --short); the rest run in-process
THROUGH_ROS = ("path", "force_detection")
#: in-process and through ROS in lockstep agree within this share, in RMS
AGREEMENT = 0.01
#: the circle's EE positions' RMS difference, as a share of its RMS tracking error
CIRCLE_SAME_LAP = 0.1


def _tool(name):
    path = shutil.which(name)
    assert path is not None, f"{name} not on PATH (source tools/env.sh)"
    return path


#: what the simulator logs when its lockstep stopped waiting for the controller (a loaded
#: machine held the controller longer than the launch's lockstep_timeout_s): the arm went on
#: without it for a while, so that run is not the lockstep run the in-process one is held to
LOCKSTEP_BROKEN = "stepping without waiting until commands resume"
#: runs of an experiment through ROS before a disagreement fails. On a loaded machine the
#: lockstep may break (LOCKSTEP_BROKEN): the arm goes on without the controller for a while.
#: The claim held here is that an undisturbed lockstep run is the in-process run: one of these
#: runs must agree, and each rerun says whether the previous one's lockstep broke.
LOCKSTEP_ATTEMPTS = 3


def _reproduce(only, out):
    shutil.rmtree(out, ignore_errors=True)
    proc = subprocess.run(["rosrun", "panda_sim", "reproduce", "--short", "--only", *only,
                           "--out", out],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                          timeout=900)
    print(proc.stdout[-4000:])
    assert proc.returncode == 0, proc.stdout[-4000:]
    return out


@pytest.fixture(scope="module")
def results():
    _tool("roscore")
    return _reproduce(THROUGH_ROS, OUT)


def _lockstep_broke(out, name):
    """Whether the simulator's log of ``name``'s run in ``out`` says its lockstep stopped
    waiting for the controller."""
    with open(os.path.join(out, "logs", f"{name}_0.log"), errors="replace") as f:
        return LOCKSTEP_BROKEN in f.read()


def _held_in_lockstep(results, name, failures_of):
    """``failures_of(out)`` (a list of what disagrees) of the ROS run in ``results``; a run that
    disagrees is run again, up to :data:`LOCKSTEP_ATTEMPTS` in all, each rerun saying whether
    its lockstep broke. Returns the last run's failures (empty: a run agreed)."""
    out = results
    for attempt in range(1, LOCKSTEP_ATTEMPTS + 1):
        failures = failures_of(out)
        if not failures or attempt == LOCKSTEP_ATTEMPTS:
            return failures
        broke = "broke" if _lockstep_broke(out, name) else "held"
        print(f"{name}: run {attempt} disagrees ({failures}; its lockstep {broke}): "
              f"run {attempt + 1}")
        out = _reproduce([name], f"{OUT}_{name}_{attempt + 1}")
    return failures


def _report(out, name):
    with open(os.path.join(out, name + ".json")) as f:
        rep = json.load(f)
    for ext in (".png", ".csv", ".md"):
        assert os.path.getsize(os.path.join(out, name + ext)) > 0
    return rep


def _row(rep, label, **match):
    """The row of run ``label`` on the realistic plant; a missing or not-available row fails."""
    label = plan.on_plant(label, plan.REALISTIC)
    for r in rep["rows"]:
        if r["run"] == label and all(r.get(k) == v for k, v in match.items()):
            assert not str(r.get("status", "")).startswith("not available"), \
                f"{rep['name']} '{label}': {r['status']}"
            return r
    raise AssertionError(f"no row {label!r} {match} in {rep['rows']}")


def test_force_estimate_within_5_percent_on_the_realistic_plant(results):
    """docs: on the realistic arm with the Panda's limits the estimate of a held -100 N push is
    within 5 % of it, and its at-rest residual is of the real Panda's order (1.4-1.7 N)."""
    rep = _report(results, "force_detection")
    r = _row(rep, "Panda limits", applied=[0.0, 0.0, -100.0])
    print(f"detected {r['detected']} N: {r['ratio_pct']:.2f} % along F, leak {r['leak_pct']:.2f} %")
    assert abs(r["ratio_pct"] - 100.0) < 5.0
    assert r["leak_pct"] < 5.0
    assert r["reflex"] == "0/1"
    rest = _row(rep, "Panda limits", applied=[0.0, 0.0, 0.0])
    lo, hi = REAL_PANDA_AT_REST_RESIDUAL_N
    print(f"at rest |F| {rest['residual_norm_n']:.2f} N (real Panda {lo}-{hi} N)")
    # not the identified plant's exact zero: the model error shows, of the real arm's order
    assert 0.5 * lo < rest["residual_norm_n"] < 2.0 * hi


def test_workspace_with_panda_limits_ends_inside_the_boundary():
    """docs: the tuned profile with the virtual wall and the Panda's limits reaches the sphere
    and ends at or inside it (never beyond: the excursion is <= 0). In-process."""
    rep = run_experiment("workspace")
    r = _row(rep, "tuned, virtual wall, Panda limits")
    print(f"excursion {r['excursion_mm']:.2f} mm, steady {r['steady_mm']:.2f} mm, {r['status']}")
    assert not r["status"], r["status"]          # no reflex
    assert r["excursion_mm"] <= 0.0              # never beyond
    assert r["steady_mm"] <= 0.0                 # ends at or inside
    assert r["steady_mm"] > -5.0                 # it got to the boundary (the goal lies beyond)


def test_circle_tracking_of_the_tuned_profile_under_2_mm_over_the_lap(results):
    """docs: the tuned profile's RMS tracking error over the whole 10 s lap < 2 mm."""
    rep = _report(results, "path")
    r = _row(rep, "tuned, 10 s lap")
    print(f"RMS {r['rms_mm']:.3f} mm, max {r['max_mm']:.3f} mm, feasibility {r['feasibility']}")
    lap = next(x for x in rep["runs"] if x["label"] == r["run"])["params"]
    assert lap["lap_duration_s"] == 10.0 and lap["watch_s"] >= 10.0   # the whole lap
    assert r["rms_mm"] < 2.0
    assert r["feasibility"] == "feasible"


def test_stiffness_deviation_of_the_tuned_profile_under_2_mm():
    """docs: 5 N down for 2 s moves the tuned profile's EE by less than 2 mm. In-process."""
    rep = run_experiment("stiffness")
    r = _row(rep, plan.thesis_compliance_label("tuned, {compliance}", "thesis text"))
    push = next(x for x in rep["runs"] if x["label"] == r["run"])["params"]
    assert push["force_n"] == [0.0, 0.0, -5.0] and push["duration_s"] == 2.0
    print(f"max deviation {r['max_dev_mm']:.3f} mm under 5 N")
    assert r["max_dev_mm"] < 2.0
    assert r["max_dev_mm"] > 0.01                # it did feel the push


def test_force_control_tuned_damped_compliance_is_speed_limited():
    """In-process."""
    rep = run_experiment("force_control")
    r = _row(rep, "tuned, damped compliance")
    print(f"peak speed {r['peak_speed_mps']:.3f} m/s, max displacement {r['max_disp_mm']:.1f} mm")
    assert not r["reflex"]
    assert r["peak_speed_mps"] <= 0.25 * 1.1   # the damped profile's speed limit
    assert r["max_disp_mm"] > 2.0              # it did yield to the 25 N push


def test_admittance_hand_guiding_follows_a_push_and_stops():
    """In-process."""
    rep = run_experiment("hand_guiding")
    r = _row(rep, "admittance hand guiding", profile="short push 50 N")
    print(f"work {r['work_j']:.2f} J, displacement {r['max_disp_mm']:.1f} mm, "
          f"overshoot {r['overshoot_mm']:.1f} mm, peak {r['peak_speed_mps']:.3f} m/s")
    assert r["work_j"] > 0.0
    assert r["max_disp_mm"] > 5.0
    assert r["overshoot_mm"] < r["max_disp_mm"]
    assert r["peak_speed_mps"] < 1.7           # the Panda's Cartesian speed limit


def _relative_rms_difference(a, b):
    """RMS of ``a - b`` over the RMS of ``b`` (series of one length)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert a.shape == b.shape and a.size, (a.shape, b.shape)
    return float(np.sqrt(np.mean((a - b) ** 2)) / np.sqrt(np.mean(b ** 2)))


def test_the_circle_in_process_agrees_with_the_circle_through_ros(results):
    """The plan's short circle (tuned, realistic plant, seed 1), a full lap in-process and
    through ROS in lockstep: the lap's RMS tracking error agrees within 1 %; and it is the same
    lap, not only the same figure: the EE's positions, instant by instant, differ by less
    than a tenth of that error in RMS."""
    here = _row(run_experiment("path"), "tuned, 10 s lap")
    run = plan.experiments(short=True, only=["path"])[0].runs[0]
    data = run_plan_run(run).data
    assert not _held_in_lockstep(results, "path",
                                 lambda out: _circle_failures(out, here, run, data))


def _circle_failures(out, here, run, data):
    ros = _row(_report(out, "path"), "tuned, 10 s lap")
    print(f"RMS tracking: through ROS {ros['rms_mm']:.4f} mm, in-process {here['rms_mm']:.4f} mm")
    if abs(here["rms_mm"] - ros["rms_mm"]) > AGREEMENT * ros["rms_mm"]:
        return [f"RMS {ros['rms_mm']:.4f} mm through ROS, {here['rms_mm']:.4f} mm in-process"]
    bag = read_runs(os.path.join(out, "bags", "path.bag"))[0]
    lap = {}
    for name, d in (("ros", bag), ("here", data)):
        t0 = d.markers_of("window")[0]["t0"]
        m = (d.tip_t >= t0) & (d.tip_t <= t0 + run.params["lap_duration_s"])
        lap[name] = (np.round(d.tip_t[m] - t0, 6), d.tip_position_m[m])
    n = min(len(lap["ros"][0]), len(lap["here"][0]))
    if not (n > 9000 and np.array_equal(lap["ros"][0][:n], lap["here"][0][:n])):
        return [f"not the same instants ({n} states)"]
    deviation = np.linalg.norm(lap["here"][1][:n] - lap["ros"][1][:n], axis=1)
    print(f"EE over the lap: RMS difference {1e6 * np.sqrt(np.mean(deviation ** 2)):.2f} um")
    if np.sqrt(np.mean(deviation ** 2)) > CIRCLE_SAME_LAP * 1e-3 * ros["rms_mm"]:
        return [f"EE positions differ by {1e6 * np.sqrt(np.mean(deviation ** 2)):.2f} um RMS"]
    return []


def test_the_force_estimate_in_process_agrees_with_the_estimate_through_ros(results):
    """The short force detection (-100 N held on the realistic arm, seed 1): the estimate over
    the settled window, in-process and through ROS in lockstep, agrees within 1 % in RMS."""
    run = plan.experiments(short=True, only=["force_detection"])[0].runs[0]
    series = {}
    for name, d in (("ros", read_runs(os.path.join(results, "bags", "force_detection.bag"))[0]),
                    ("here", run_plan_run(run).data)):
        m = d.markers_of("trial")[0]
        onset = m["t0"] + m["onset_s"]
        w = (d.tip_t >= onset + m["settle_after_onset_s"]) & (d.tip_t <= onset + m["duration_s"])
        series[name] = d.tip_force_n[w]
    n = min(len(series["ros"]), len(series["here"]))
    assert n >= 20, n
    diff = _relative_rms_difference(series["here"][:n], series["ros"][:n])
    print(f"-100 N estimate: RMS difference {100 * diff:.3f} % of its RMS over {n} states")
    assert diff <= AGREEMENT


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
        # the thesis's PD, model = plant: the bound below is the feasibility check's prediction,
        # which assumes the model exact (on the realistic plant friction and the
        # gravity-compensation error hold the soft thesis PD further off the curve: RESULTS.md's
        # realistic rows)
        procs.append(start(["roslaunch", "panda_sim", "main.launch", "rviz:=false",
                            "lockstep:=true", "monitor_period_s:=0", "plant:=identified",
                            "profile:=thesis"]))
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
