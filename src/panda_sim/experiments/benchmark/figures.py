"""The benchmark's figures of a window (tools/benchmark.py): the simulator's /diagnostics windows
summed up, the real-time factor between two rows, a client's states and lags. Plain numpy; a
phase loads this module by path (it imports nothing of panda_sim).
"""
import json

import numpy as np


def window_figures(windows):
    """Summary of the simulator's 1 s windows."""
    def col(key):
        return np.array([w[key] for w in windows if isinstance(w.get(key), float)])
    rate, rtf = col("state_rate_hz"), col("real_time_factor")
    p50, p99, pmax = col("latency_p50_ms"), col("latency_p99_ms"), col("latency_max_ms")
    late, timed = col("late_commands").sum(), col("commands_timed").sum()
    sim = col("sim_time_s")
    wall = col("window_s").sum()
    modes = sorted({int(w["robot_mode"]) for w in windows if isinstance(w.get("robot_mode"), float)}
                   | set(windows[-1].get("all_modes", []) if windows else []))
    dropped = col("dropped_steps_total")
    return {
        "windows": len(windows),
        "state_rate_hz_mean": float(rate.mean()) if rate.size else 0.0,
        "state_rate_hz_min": float(rate.min()) if rate.size else 0.0,
        "rtf_mean": float(rtf.mean()) if rtf.size else 0.0,
        "rtf_min": float(rtf.min()) if rtf.size else 0.0,
        "rtf_max": float(rtf.max()) if rtf.size else 0.0,
        "sim_s_per_wall_s": float((sim[-1] - sim[0]) / col("window_s")[1:].sum())
        if sim.size > 1 else 0.0,
        "wall_s": float(wall),
        "latency_p50_ms": float(np.median(p50)) if p50.size else None,
        "latency_p99_ms": float(np.median(p99)) if p99.size else None,
        "latency_p99_worst_ms": float(p99.max()) if p99.size else None,
        "latency_max_ms": float(pmax.max()) if pmax.size else None,
        "late_commands": int(late), "commands_timed": int(timed),
        "states": int(round(float((rate * col("window_s")).sum()))) if rate.size == col("window_s").size else None,
        "dropped_steps": int(dropped.max() - dropped.min()) if dropped.size else 0,
        "robot_modes": modes,
    }


def rtf_of(rows, wall_stamps):
    """Simulated time advanced / wall time between the first and the last /diagnostics row:
    rows = [(receipt monotonic s, values)]; in real time the header stamp is wall-clock
    time taken with sim_time_s, else the receipt time is the wall clock."""
    rows = [(t, w) for t, w in rows if isinstance(w.get("sim_time_s"), float)]
    if len(rows) < 2:
        return None
    (ta, a), (tb, b) = rows[0], rows[-1]
    wall = (b["_stamp_s"] - a["_stamp_s"]) if wall_stamps else (tb - ta)
    if wall <= 0:
        return None
    return (b["sim_time_s"] - a["sim_time_s"]) / wall


def client_figures(stats_path, t0, t1):
    with open(stats_path) as f:
        s = json.load(f)
    t, lag = np.asarray(s["t_s"]), np.asarray(s["lag_s"])
    sel = (t >= t0) & (t <= t1)
    lag = 1e3 * lag[sel]
    return {"states_per_s": float(sel.sum() / (t1 - t0)),
            "lag_p50_ms": float(np.percentile(lag, 50)) if lag.size else None,
            "lag_p99_ms": float(np.percentile(lag, 99)) if lag.size else None,
            "lag_max_ms": float(lag.max()) if lag.size else None}
