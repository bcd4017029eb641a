"""From a bag's runs to an experiment's figures: per experiment the rows, the notes and the
data its plot draws.

``analyze(name, runs)`` turns the :class:`~panda_sim.experiments.run_data.RunData` of one bag
into a :class:`~panda_sim.experiments.report.Report`. The metrics themselves are
:mod:`panda_sim.experiments.metrics`; this module picks the windows and the runs. The plots
are :mod:`panda_sim.experiments.plots`, the CSV, Markdown and JSON
:mod:`panda_sim.experiments.report`.
"""
import re
import numpy as np

from panda_sim.experiments import metrics as em
from panda_sim.experiments import plan
from panda_sim.experiments import thesis_results as thesis
from panda_sim.experiments.report import (
    Curve,
    ForceDetectionPlot,
    PathPanel,
    PathPlot,
    ProfilesPlot,
    Report,
    TimePlot,
)
from panda_sim.model import robot_modes
from panda_sim.model.panda_model import PANDA_LIMITS
from panda_sim.sim.plants import REAL_PANDA_AT_REST_RESIDUAL_N
from panda_sim.features.workspace import WallParams

# -- helpers ---------------------------------------------------------------------------------
def _slice(t, *arrays, start=-np.inf, end=np.inf):
    m = em.window_mask(t, start, end)
    return (t[m],) + tuple(a[m] for a in arrays)


def _reflex_logs(run):
    """The simulator's 'reflex at t=...' errors."""
    return [m for m in run.logs if "reflex at t=" in m[3] and m[2] >= 4]


def _event_time(text, default):
    """The robot time of a controller event '[t=12.345 s] ...'."""
    m = re.match(r"\[t=([\d.]+) s\]", text)
    return float(m.group(1)) if m else default


def _reflex_note(reflex_logs):
    """'reflex at t=1.208 s: joint_velocity_violation at panda_joint4' from the simulator's log."""
    if not reflex_logs:
        return ""
    text = reflex_logs[0][3]
    m = re.search(r"reflex at t=([\d.]+) s: [a-z_]+, ([a-z_]+) at (panda_joint\d)", text)
    return f"reflex at t={m.group(1)} s: {m.group(2)} at {m.group(3)}" if m else text[:80]


# -- 1 force detection -------------------------------------------------------------------------
def _group_by_label(runs):
    """[(label, [runs])] in first-seen order: the runs of one configuration (a run per trial
    when every trial has its own seeded plant)."""
    groups = {}
    for run in runs:
        groups.setdefault(run.label, []).append(run)
    return list(groups.items())


def _run_arg(runs, key, default=None):
    """A launch arg of the runs (from their start markers), or ``default``."""
    for run in runs:
        v = run.meta.get("args", {}).get(key)
        if v is not None:
            return v
    return default


def _span(values, fmt="{:g}"):
    """'0.3' or '0.3-0.5': the range of the values as measured."""
    vals = sorted(set(float(v) for v in values))
    if not vals:
        return "-"
    if len(vals) == 1:
        return fmt.format(vals[0])
    return f"{fmt.format(vals[0])}-{fmt.format(vals[-1])}"


def _trial_figures(run, m, tau_max):
    """(detected, saturated, reflex, moved_m, reflex delay or None, residual or None) of one
    trial marker ``m`` of ``run``."""
    onset = m["t0"] + m["onset_s"]
    end = onset + m["duration_s"]
    refl = em.first_time(*_slice(run.mode_t, run.robot_mode == robot_modes.REFLEX,
                                 start=onset, end=end + 0.2)) if run.mode_t.size else None
    t, f = _slice(run.tip_t, run.tip_force_n, start=onset + m["settle_after_onset_s"],
                  end=end if refl is None else min(end, refl))
    detected = f.mean(axis=0) if len(t) else np.full(3, np.nan)
    if refl is not None and refl < onset + m["settle_after_onset_s"]:
        # a reflex before the settled window: the estimate as the reflex struck
        t, f = _slice(run.tip_t, run.tip_force_n, start=onset, end=refl)
        detected = f[-1] if len(t) else np.full(3, np.nan)
    tr, fr = _slice(run.tip_t, run.tip_force_n, start=m["t0"] + 0.3, end=onset - 0.05)
    residual = fr.mean(axis=0) if len(tr) else None
    _, e = _slice(run.effort_t, run.effort_nm, start=onset, end=end)
    saturated = bool(len(e) and (np.abs(e) >= 0.99 * tau_max).any())
    tp, xp = _slice(run.tip_t, run.tip_position_m, start=onset - 0.01, end=end)
    moved = float(em.displacement_m(xp, xp[0]).max()) if len(tp) else float("nan")
    return (detected, saturated, refl is not None, moved,
            None if refl is None else refl - onset, residual)


def analyze_force_detection(runs):
    rep = Report("force_detection", "1. Force detection (thesis 4.3.1, Fig. 4.9)", [
        ("run", "configuration"), ("applied", "applied F (N)"), ("detected", "detected mean (N)"),
        ("ratio_pct", "along F %"), ("leak_pct", "leak %"), ("arms", "arms"),
        ("seeds", "arms' seeds"), ("replays", "replays per arm"),
        ("spread_pct", "trial spread of along F, max - min (%)"),
        ("thesis_detected", "thesis detected (N), Fig. 4.9 table"),
        ("thesis_ratio_pct", "thesis along F %, Fig. 4.9 table"),
        ("thesis_leak_pct", "thesis leak %, Fig. 4.9 table"),
        ("saturated", "trials over the torque limits"),
        ("reflex", "reflex trials"), ("moved_mm", "EE moved (mm)"), ("status", "note")])
    rep.thesis = ("section 4.3.1 reads the wrist force of Gazebo's simulated robot; its text "
                  "gives 97/90/86/80 % of -100/-200/-300/-400 N on z and a leakage of 27 % at "
                  "200 N and 50 % at 400 N; the table of Fig. 4.9 (the thesis columns below) "
                  "gives 97.7/90.9/86.8/80.4 % and 25.6 % and 42.1 %; at rest (text) "
                  f"{list(thesis.AT_REST_RESIDUAL_N)} N. Ours is a momentum observer on the "
                  "measured joint torques.")
    tau_max = PANDA_LIMITS.tau_max_nm
    lo, hi = REAL_PANDA_AT_REST_RESIDUAL_N
    series = {}
    windows = dict(onset=[], duration=[], settle=[])
    for label, group in _group_by_label(runs):
        by_force, residuals, seeds = {}, [], set()
        for run in group:
            for m in run.markers_of("trial"):
                windows["onset"].append(m["onset_s"])
                windows["duration"].append(m["duration_s"])
                windows["settle"].append(m["settle_after_onset_s"])
                if m.get("seed") is not None:
                    seeds.add(int(m["seed"]))
                fig = _trial_figures(run, m, tau_max)
                if fig[5] is not None:
                    residuals.append(fig[5])
                by_force.setdefault(tuple(m["force_n"]), []).append(fig[:5])
                if m["trial"] == 0:
                    ts, fs = _slice(run.tip_t, run.tip_force_n, start=m["t0"],
                                    end=m["t0"] + m["onset_s"] + m["duration_s"] + 0.1)
                    series.setdefault(label, []).append((tuple(m["force_n"]), ts - m["t0"], fs))
        # independent arms: one per seed (the identified plant: the one model = plant arm);
        # every trial of an arm beyond its first is a replay of the same arm
        arms = len(seeds) or 1
        counts = dict(arms=arms, seeds=sorted(seeds) or None)
        for force, items in by_force.items():
            det = np.array([i[0] for i in items])
            ok = np.all(np.isfinite(det), axis=1)
            mean = det[ok].mean(axis=0) if ok.any() else np.full(3, np.nan)
            ratios = [em.detection_ratio(d, force)[0] for d in det[ok]]
            along, leak = em.detection_ratio(mean, force) if ok.any() else (np.nan, np.nan)
            th = thesis.thesis_detected_n(force)
            th_along, th_leak = em.detection_ratio(th, force) if th else (None, None)
            n = len(items)
            note = ""
            delays = [i[4] for i in items if i[4] is not None]
            if delays:
                note = (f"joint velocity reflex {1000 * min(delays):.0f}-"
                        f"{1000 * max(delays):.0f} ms after onset: the estimate as it struck")
            rep.rows.append(dict(
                run=label, applied=list(force), detected=[round(v, 2) for v in mean],
                ratio_pct=100 * along, leak_pct=100 * leak, **counts, replays=n // arms,
                spread_pct=100 * (max(ratios) - min(ratios)) if len(ratios) > 1 else None,
                thesis_detected=[round(v, 2) for v in th] if th else None,
                thesis_ratio_pct=100 * th_along if th else None,
                thesis_leak_pct=100 * th_leak if th else None,
                saturated=f"{sum(i[1] for i in items)}/{n}",
                reflex=f"{sum(i[2] for i in items)}/{n}",
                moved_mm=1000 * float(np.nanmax([i[3] for i in items])), status=note))
        if residuals:
            res = np.mean(residuals, axis=0)
            norms = [float(np.linalg.norm(r)) for r in residuals]
            rep.rows.append(dict(run=label, applied=[0.0, 0.0, 0.0],
                                 detected=[round(v, 3) for v in res],
                                 **counts, replays=len(residuals) // arms,
                                 residual_norm_n=float(np.mean(norms)),
                                 residual_norm_min_n=min(norms),
                                 residual_norm_max_n=max(norms),
                                 thesis_detected=list(thesis.AT_REST_RESIDUAL_N),
                                 status=f"at rest (residual): |F| {_span(norms, '{:.2f}')} N "
                                        f"(real Panda {lo}-{hi} N)"))
    rep.notes += [
        "along F: the mean detected force projected on the applied direction over the settled "
        f"window ({_span(windows['settle'])} s after onset to the end of the "
        f"{_span(windows['duration'])} s push, onset {_span(windows['onset'])} s after the reset;"
        " a reflex before that: the estimate at the reflex, still rising: the observer needs "
        "about 45 ms), as a share of |F|; leak: the largest cross-axis component as a share of "
        "|F|; the mean over every trial: each arm's replays. Spread: the largest minus the "
        "smallest trial's share along F ('-' with one trial).",
        "arms: independent arms (the realistic plant: one per seed, its own perturbed inertials, "
        "sensor offsets and noise; the identified plant: the one arm that is its model); replays"
        " per arm: trials on the same arm (at rest: one per push, each reset to the same pose), "
        "which are not independent samples.",
        "identified plant (model = plant): no sensor noise, lockstep, so every trial is the "
        "same and one is run; realistic plant: one simulator per trial, trial k with plant_seed"
        " and torque-sensor noise seed k (the seeds column): a different arm (perturbed "
        "inertials, sensor offsets) and noise per trial; the model is the nominal arm.",
        f"{plan.LIFTED_LABEL} = lift_limits_unphysical:=true (and the controller's "
        "torque_limit_scaling off): not a Panda any more, but what the thesis's Gazebo arm did;"
        " 'trials over the torque limits' counts trials whose measured joint torque reached "
        "87/12 Nm (with the limits lifted: would have saturated a Panda); with the Panda's "
        "limits those joints saturate, the arm gives way (EE moved, the simulator's hold spring"
        " behind it) and may end in a joint-limit reflex (the estimate is averaged until then).",
        "at rest: the estimate from 0.3 s after the reset to 0.05 s before the onset, averaged "
        f"per trial; |F| the range over every arm's replays, against the real Panda's {lo}-{hi} N "
        "pose-dependent offset (franka_ros issue 404) and the thesis's Gazebo value (text).",
    ] if runs else []
    if series:
        labels = [label for label, _ in _group_by_label(runs)]
        forces = [f for f in thesis.FIG_4_9_DETECTED_N]
        ratios = {}
        for lab in labels:
            vals = []
            for f in forces:
                r = next((r for r in rep.rows if r["run"] == lab and tuple(r["applied"]) == f), None)
                vals.append(r["ratio_pct"] if r and r.get("ratio_pct") is not None else np.nan)
            ratios[lab] = vals
        lab = next((lab for lab in labels if plan.PLANT_LABEL[plan.REALISTIC] in lab), labels[0])
        rep.plot = ForceDetectionPlot(
            forces_n=forces,
            thesis_ratio_pct=[100 * em.detection_ratio(thesis.FIG_4_9_DETECTED_N[f], f)[0]
                              for f in forces],
            ratio_pct=ratios, trace_label=lab, traces=series.get(lab, []))
    return rep


# -- 2 workspace ---------------------------------------------------------------------------------
def analyze_workspace(runs):
    rep = Report("workspace", "2. Workspace limitation (thesis 5.1, Fig. 5.2)", [
        ("run", "run"), ("radius_m", "sphere radius (m)"),
        ("steady_mm", "steady-state distance to boundary (mm)"),
        ("excursion_mm", "max excursion beyond (mm)"), ("reach_s", "time to 5 mm of boundary (s)"),
        ("status", "note")])
    rep.thesis = thesis.CHAPTER5_CLAIMS["workspace"]
    curves = []
    wall = WallParams()
    wall_k = [float(_run_arg([r], "wall_stiffness_npm", wall.stiffness_npm)) for r in runs]
    wall_d = [float(_run_arg([r], "wall_damping_nspm", wall.damping_nspm)) for r in runs]
    run_s = []
    for run in runs:
        center, radius = _sphere_from_logs(run)
        for m in run.markers_of("window") or [dict(t0=run.tip_t[0], run_s=run.tip_t[-1] -
                                                   run.tip_t[0], radius_m=radius)]:
            run_s.append(m["run_s"])
            t, x = _slice(run.tip_t, run.tip_position_m, start=m["t0"], end=m["t0"] + m["run_s"])
            if len(t) < 2:
                continue
            d = em.distance_to_sphere_surface_m(x, x[0] if center is None else center,
                                                radius or m["radius_m"])
            steady = float(em.window_mean(t, d, t[-1] - 1.0, t[-1]))
            reach = em.first_time(t, d >= -0.005)
            refl = _reflex_logs(run)
            rep.rows.append(dict(run=run.label, radius_m=m["radius_m"], steady_mm=1000 * steady,
                                 excursion_mm=1000 * float(d.max()),
                                 reach_s=None if reach is None else reach - t[0],
                                 status=_reflex_note(refl)))
            curves.append(Curve(run.label, t - t[0], 1000 * d))
    rep.plot = TimePlot(curves)
    rep.notes += [
        "the thesis's sphere is 0.5 m around the default EE pose with the goal on +x beyond it; "
        "with the hand pointing down the Panda reaches only about 0.40 m along +x from there, "
        "so the sphere used is the largest reachable one (see the radius column); goal 0.8 m "
        "along +x, clamped onto the sphere.",
        "steady state: mean distance to the surface over the last 1 s (negative = inside); "
        "excursion: the largest distance beyond it (must be <= 0; the virtual wall is a "
        f"spring-damper, {_span(wall_k)} N/m and {_span(wall_d)} N s/m in these runs, that "
        "yields a few millimetres to an arm arriving as fast as the thesis gains bring it; "
        "A.2's goal clamping alone lets the underdamped PD overshoot by centimetres).",
        f"watched for {_span(run_s)} s of simulated time from the start.",
    ]
    return rep


_SPHERE = re.compile(r"SphereRegion\(center_m=\[([^\]]+)\], radius_m=([0-9.eE+-]+)\)")


def _sphere_from_logs(run):
    """The controller's sphere as it logged it at start (centre, radius), or (None, None)."""
    for _, _, _, text in run.logs:
        m = _SPHERE.search(text)
        if m:
            return np.array([float(v) for v in m.group(1).split(",")]), float(m.group(2))
    return None, None


# -- 3 path --------------------------------------------------------------------------------------
_STARTED = re.compile(r"\[t=([\d.]+) s\] path started \(lap \d+, ([\d.]+) s\)")


def _path_window(run):
    """(t0, t1, t_plot) of one lap: the reproduce marker, else the controller's 'path started'
    log; the plot shows the EE until t_plot (after the lap, as it catches up)."""
    marks = run.markers_of("window")
    if marks:
        m = marks[0]
        return m["t0"], m["t0"] + min(m["watch_s"], m["lap_duration_s"]), m["t0"] + m["watch_s"]
    for text in list(run.events) + [lg[3] for lg in run.logs]:
        g = _STARTED.search(text)
        if g:
            t0, lap = float(g.group(1)), float(g.group(2))
            return t0, t0 + lap, t0 + lap
    if run.goal_t.size:
        return run.goal_t[0], run.goal_t[-1], run.goal_t[-1]
    return run.tip_t[0], run.tip_t[-1], run.tip_t[-1]


def _feasibility(run):
    for _, node, _, text in run.logs:
        if "panda_controller: path" in text and ("feasible" in text):
            body = text.split(": ", 2)[-1]
            head = body.split("  ")[0].split(" - ")[0]
            return head.strip(), body
    return None, None


def path_report_for(runs):
    rep = Report("path", "3. Path planning: the 10 s circle of A.3 (thesis 5.2, Fig. 5.3)", [
        ("run", "run"), ("rms_mm", "RMS tracking error (mm)"), ("max_mm", "max tracking (mm)"),
        ("contour_rms_mm", "RMS contour error (mm)"), ("contour_max_mm", "max contour (mm)"),
        ("feasibility", "feasibility check"), ("status", "note")])
    rep.thesis = thesis.CHAPTER5_CLAIMS["path"]
    panels = []
    for run in runs:
        t0, t1, t_plot = _path_window(run)
        tg, xg = _slice(run.goal_t, run.goal_position_m, start=t0, end=t1)
        ta, xa = _slice(run.tip_t, run.tip_position_m, start=t0, end=t1)
        if len(tg) < 2 or len(ta) < 2:
            rep.rows.append(dict(run=run.label, status="no data in the lap window"))
            panels.append(None)
            continue
        err = em.tracking_errors_m(tg, xg, ta, xa)
        curve = run.path_m if len(run.path_m) > 1 else xg
        contour = em.contour_errors_m(xa, curve)
        head, full = _feasibility(run)
        rep.rows.append(dict(run=run.label, rms_mm=1000 * em.rms(err), max_mm=1000 * err.max(),
                             contour_rms_mm=1000 * em.rms(contour),
                             contour_max_mm=1000 * contour.max(),
                             feasibility=head or "-", status="", feasibility_text=full))
        _, xp = _slice(run.tip_t, run.tip_position_m, start=t0, end=t_plot)
        panels.append(PathPanel(run.label, curve, xp))
    rep.plot = PathPlot(panels)
    rep.notes += [
        "tracking error: distance from the EE to the path point of the same instant (the "
        "controller's ~goal, 50 Hz); contour error: distance from the EE to the nearest point "
        "of the desired curve (the shape). With a too short travel time the thesis saw a "
        "'rhomboid'; here the thesis PD (0.2 s behind the goal, D/P) cannot follow a 2 s lap: "
        "the EE cuts inside the curve and trails it, and the feasibility check says so.",
        "feasibility check: the controller's own check at start (Panda limits and the PD's "
        "predicted tracking), read from /rosout in the bag.",
    ]
    return rep


# -- 4 stiffness / 5 force control -----------------------------------------------------------------
def _push_window(run):
    marks = run.markers_of("window")
    if marks:
        m = marks[0]
        return m["t0"], m["onset_s"], m["onset_s"] + m["duration_s"], \
            m["onset_s"] + m["duration_s"] + m["tail_s"]
    on, off = em.step_interval_s(run.applied_t, run.applied_force_n, 0.5)
    if on is None:
        return run.tip_t[0], run.tip_t[0], run.tip_t[-1], run.tip_t[-1]
    return max(run.tip_t[0], on - 0.5), on, off, run.tip_t[-1]


def analyze_stiffness(runs):
    rep = Report("stiffness", "4. Stiffness control: 5 N down for 2 s (thesis 5.3, Fig. 5.4)", [
        ("run", "run"), ("max_dev_mm", "max deviation (mm)"),
        ("end_dev_mm", "deviation at the end of the push (mm)"),
        ("after_mm", "deviation 1 s after release (mm)"), ("status", "note")])
    rep.thesis = thesis.CHAPTER5_CLAIMS["stiffness"]
    curves = []
    pushes, durations, off, on = [], [], 0.0, 0.0
    for run in runs:
        t0, on, off, end = _push_window(run)
        durations.append(round(off - on, 3))
        for m in run.markers_of("window")[:1]:
            pushes.append(m["force_n"][2])
        tb, xb = _slice(run.tip_t, run.tip_position_m, start=on - 0.2, end=on)
        t, x = _slice(run.tip_t, run.tip_position_m, start=t0, end=end)
        if len(tb) == 0 or len(t) < 2:
            rep.rows.append(dict(run=run.label, status="no data"))
            continue
        x0 = xb.mean(axis=0)
        dev = em.displacement_m(x, x0)
        push = em.window_mask(t, on, off)
        after = em.window_mask(t, off + 1.0 - 0.05, off + 1.0 + 0.05)
        rep.rows.append(dict(run=run.label, max_dev_mm=1000 * dev[push].max(),
                             end_dev_mm=1000 * dev[push][-1],
                             after_mm=1000 * dev[after].mean() if after.any() else None,
                             status=""))
        curves.append(Curve(f"{run.label}: z error", t - on, 1000 * (x[:, 2] - x0[2])))
    rep.plot = TimePlot(curves, push_s=off - on)
    rep.notes += ["deviation: distance of the EE from where it rested before the push "
                  f"(the thesis's 'error'; a push of {_span(pushes)} N on z for "
                  f"{_span(durations)} s); grey band: the push."]
    return rep


def analyze_force_control(runs):
    rep = Report("force_control", "5. Force control: 25 N on z for 0.5 s (thesis 5.3, Fig. 5.5)", [
        ("run", "run"), ("peak_speed_mps", "peak speed (m/s)"), ("peak_vz_mps", "peak v_z (m/s)"),
        ("max_disp_mm", "max displacement (mm)"), ("final_disp_mm", "displacement at the end (mm)"),
        ("reflex", "reflex"), ("status", "note")])
    rep.thesis = thesis.CHAPTER5_CLAIMS["force_control"]
    curves = []
    pushes, durations, push_s = [], [], 0.0
    for run in runs:
        t0, on, off, end = _push_window(run)
        push_s = off - on
        durations.append(round(push_s, 3))
        for m in run.markers_of("window")[:1]:
            pushes.append(m["force_n"][2])
        t, x = _slice(run.tip_t, run.tip_position_m, start=on - 0.2, end=end)
        if len(t) < 3:
            rep.rows.append(dict(run=run.label, status="no data"))
            continue
        v = em.velocity_from_positions(t, x)
        disp = em.displacement_m(x, x[0])
        refl = _reflex_logs(run)
        rep.rows.append(dict(run=run.label, peak_speed_mps=em.peak_norm(v),
                             peak_vz_mps=float(v[np.argmax(np.abs(v[:, 2])), 2]),
                             max_disp_mm=1000 * disp.max(), final_disp_mm=1000 * disp[-1],
                             reflex=bool(refl), status=_reflex_note(refl)))
        curves.append(Curve(run.label, t - on, v[:, 2]))
    rep.plot = TimePlot(curves, push_s=push_s)
    rep.notes += ["velocity: central differences of the EE position (1 kHz); the push "
                  f"({_span(pushes)} N on z, {_span(durations)} s) acts on "
                  "panda_link7; grey band: the push."]
    return rep


# -- 6 hand guiding -------------------------------------------------------------------------------
def analyze_hand_guiding(runs):
    rep = Report("hand_guiding", "6. Hand guiding: thesis compliance vs admittance (chapter 6)", [
        ("run", "controller"), ("profile", "push profile"), ("work_j", "operator work (J)"),
        ("force_10cm_n", "peak force to move 10 cm (N)"), ("max_disp_mm", "max displacement (mm)"),
        ("overshoot_mm", "overshoot after release (mm)"), ("peak_speed_mps", "peak speed (m/s)"),
        ("status", "note")])
    rep.thesis = thesis.CHAPTER5_CLAIMS["hand_guiding"]
    profiles = []
    for run in runs:
        for m in run.markers_of("profile"):
            if m["name"] not in profiles:
                profiles.append(m["name"])
    curves = {name: [] for name in profiles}
    ramps = []
    for run in runs:
        for m in run.markers_of("profile"):
            ramps.append(m.get("ramp_s", plan.PUSH_RAMP_S))
            end = m["release_s"] + m["rest_s"] - 0.02  # the next profile's reset comes after
            t, x = _slice(run.tip_t, run.tip_position_m, start=m["onset_s"] - 0.05, end=end)
            if len(t) < 3 or run.applied_t.size < 2:
                rep.rows.append(dict(run=run.label, profile=m["name"], status="no data"))
                continue
            f = em.interpolate(t, run.applied_t, run.applied_force_n)
            pf = em.push_figures(t, f, x, m["release_s"])
            refl = [lg for lg in _reflex_logs(run) if m["onset_s"] - 0.01 <= lg[0] <= end]
            stop = [e for e in run.events if "SAFETY_STOP" in e
                    and m["onset_s"] <= _event_time(e, -1.0) <= end]
            note = "; ".join(s for s in (_reflex_note(refl),
                                         "safety stop" if stop else "") if s)
            rep.rows.append(dict(run=run.label, profile=m["name"], work_j=pf.work_j,
                                 force_10cm_n=pf.force_to_move_10cm_n
                                 if pf.force_to_move_10cm_n is not None else "not reached",
                                 max_disp_mm=1000 * pf.max_displacement_m,
                                 overshoot_mm=1000 * pf.overshoot_m,
                                 peak_speed_mps=pf.peak_speed_mps, status=note))
            curves[m["name"]].append(Curve(run.label, t - m["onset_s"],
                                           1000 * em.displacement_m(x, x[0])))
    rep.plot = ProfilesPlot(profiles, curves)
    rep.notes += [
        f"push profiles: trapezoids along +y on panda_link7 ({_span(ramps)} s ramps), like a "
        "hand's short "
        "pushes and steady pulls; operator work: the integral of F . v (applied force, EE "
        "velocity) from the onset until 'rest' after release; peak force to move 10 cm: the "
        "largest force applied until the tool was 10 cm from its start; overshoot: travel along "
        "the push after the release."]
    return rep


ANALYZERS = dict(force_detection=analyze_force_detection, workspace=analyze_workspace,
                 path=path_report_for, stiffness=analyze_stiffness,
                 force_control=analyze_force_control, hand_guiding=analyze_hand_guiding)


def analyze(name, runs):
    if name not in ANALYZERS:
        raise ValueError(f"unknown experiment {name!r}; known: {sorted(ANALYZERS)}")
    return ANALYZERS[name](runs)
