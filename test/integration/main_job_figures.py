"""The main job's figures (``make run``: main.launch's circle), from end-effector positions
(no rospy): shared by the rostest (main_job.test) and the in-process test
(test/unit/system/test_main_job_circle.py).

* coverage: the fraction of the circle's diameter the hand spans along y and z
  (:func:`thesis_law.circle_coverage`);
* the distance from the path's curve: each position's distance to the nearest point of the
  commanded circle (the thesis's cubic one, path.launch's default), whose mean the tests bound;
* the distance from the ideal circle of radius 0.15 m (:func:`thesis_law.circle_radial_error_m`),
  printed beside it: the cubic circle itself is 6.8 mm from it on average.
"""
import pathlib
import xml.etree.ElementTree as ET

import numpy as np

from panda_sim.features.controller.controller_config import config_from_params
from panda_sim.features.paths import path_from_params

import thesis_law as law

#: what the main job must show (``RUN_SECONDS=30 make run``)
MAX_START_DELAY_S = 5.0
MIN_COVERAGE = 0.8
MAX_MEAN_DISTANCE_M = 0.010
#: the share of robot states in MOVE, in real time: the simulator holds the arm (IDLE) once a
#: machine stall keeps the controller's torques from it for the command timeout (0.2 s), and
#: this VM stalls for 10-200 ms several times a minute (docs/simulator.md, Command timing)
MIN_MOVE_SHARE = 0.97


#: the tuned profile's gains main.launch sets for real time
GAIN_ARGS = ("osc_kp_pos_per_s2", "osc_kd_pos_per_s", "osc_kp_ori_per_s2", "osc_kd_ori_per_s")
LAUNCH_DIR = pathlib.Path(__file__).resolve().parents[2] / "launch"


def launch_gains(name="main.launch"):
    """``{arg: value}`` of the tuned gains a launch file declares (its defaults)."""
    root = ET.parse(LAUNCH_DIR / name).getroot()
    return {a.get("name"): float(a.get("default")) for a in root.iter("arg")
            if a.get("name") in GAIN_ARGS}


def path_curve_m(count=4001):
    """Points (count, 3) along the main job's path (path.launch's default circle)."""
    path = path_from_params(config_from_params({"goal_source": "path",
                                                "path_type": "cubic_circle"}).path_dict)
    return np.array([path.position(t) for t in np.linspace(0.0, path.duration_s, count)])


def distance_to_curve_m(points_m, curve_m=None):
    """Each point's distance (m) to the nearest of the curve's points (default: the path's)."""
    curve = path_curve_m() if curve_m is None else curve_m
    p = np.asarray(points_m, dtype=float).reshape(-1, 3)
    out = np.empty(len(p))
    for i in range(0, len(p), 500):
        block = p[i:i + 500]
        out[i:i + 500] = np.sqrt(((block[:, None, :] - curve[None]) ** 2).sum(-1)).min(1)
    return out


def figures(ee_all_m, ee_after_start_m):
    """``{coverage_y, coverage_z, mean_to_path_m, max_to_path_m, mean_to_circle_m}``: the
    coverage over every position, the distances over those after the path started."""
    span_y, span_z = law.circle_coverage(ee_all_m)
    to_path = distance_to_curve_m(ee_after_start_m)
    return {"coverage_y": span_y, "coverage_z": span_z,
            "mean_to_path_m": float(to_path.mean()), "max_to_path_m": float(to_path.max()),
            "mean_to_circle_m": float(law.circle_radial_error_m(ee_after_start_m).mean())}


def describe(f):
    """One line of :func:`figures`."""
    return (f"coverage y {f['coverage_y']:.0%} z {f['coverage_z']:.0%}; mean distance from the "
            f"path {f['mean_to_path_m'] * 1e3:.1f} mm (max {f['max_to_path_m'] * 1e3:.1f} mm), "
            f"from the ideal circle {f['mean_to_circle_m'] * 1e3:.1f} mm")
