"""The benchmark's closing table from its ``result.json`` (``tools/benchmark.py``; no ROS).

One row per figure: the figure, one cell per tree (this tree, then the baseline), the target.
A window whose arm was not moving under its client (a robot mode other than MOVE) is marked
so and compared with nothing.
``tools/benchmark.py`` prints it at the end of a run
(:mod:`panda_sim.experiments.benchmark.report`); ``tools/render_results.py`` writes it,
with the run's date, machine and commits, into the README's ``benchmark`` block from the
committed ``docs/benchmark_result.json``.
"""
import os

#: The committed run (``make bench``'s ``out/bench/result.json``) and its printout.
BENCHMARK_JSON = os.path.join("docs", "benchmark_result.json")
BENCHMARK_MD = os.path.join("docs", "benchmark_result.md")
#: The phases with rows in the table, in its order.
PHASES = ("step", "realtime", "rviz", "realistic", "robots", "circle", "inprocess")
#: franka_core_msgs' robot modes, as a window records them.
MODE_NAMES = {0: "OTHER", 1: "IDLE", 2: "MOVE", 3: "GUIDING", 4: "REFLEX", 5: "USER_STOPPED"}
#: The mode of an arm that moves under its client's commands: a window that saw any other
#: (IDLE: the commands were not taken; REFLEX: the arm was braked) timed a stopped arm.
MOVING_MODE = 2


def stopped_modes(window):
    """The names of the modes other than MOVE a window (a phase's figures) saw, [] if none."""
    modes = (window or {}).get("modes") or []
    return [MODE_NAMES.get(m, str(m)) for m in modes if m != MOVING_MODE]


def marked(cell, window):
    """``cell``, marked when its window's arm was not moving under its client: such a figure
    times a braked or idle arm and is compared with nothing."""
    odd = stopped_modes(window)
    return cell if not odd or cell == "n/a" else f"{cell} [{'/'.join(odd)}: not compared]"


def fmt(value, spec=".0f", unit=""):
    """``value`` formatted, ``n/a`` when missing."""
    return "n/a" if value is None else f"{value:{spec}}{unit}"


def stall_cell(stall):
    """``max / total`` ms of a stall probe's window."""
    return "n/a" if not stall else f"{stall['max_ms']:.0f} / {stall['total_ms']:.0f}"


def split_cell(cells):
    """``a / b / c``, or ``n/a`` when none is known."""
    return "n/a" if all(c == "n/a" for c in cells) else " / ".join(cells)


def table_rows(results, labels):
    """``[(phase, figure, [cell per label], target)]`` of every figure, in :data:`PHASES`
    order."""
    def get(label, *path):
        x = results.get(label)
        for p in path:
            if isinstance(x, dict):
                x = x.get(p)
            elif isinstance(x, list) and isinstance(p, int) and p < len(x):
                x = x[p]
            else:
                return None
        return x

    def us(label, what):
        p50, p99 = get(label, "step", what, "p50_us"), get(label, "step", what, "p99_us")
        return "n/a" if p50 is None else f"{p50:.0f} / {p99:.0f}"

    def client(label, phase, key, spec):
        return marked(fmt(get(label, phase, "clients", 0, key), spec), get(label, phase))

    def inprocess(label, profile, key, spec):
        runs = get(label, "inprocess", "profiles")
        if runs is None and profile == "thesis":   # a result of one run, the thesis gains
            return fmt(get(label, "inprocess", "raw", key), spec)
        return fmt(get(label, "inprocess", "profiles", profile, key), spec)

    def robots(label, n):
        r = get(label, f"robots{n}")
        if r is None:
            return "n/a"
        low = min(c["states_per_s"] for c in r["clients"])
        return marked(f"{low:.0f} ({fmt(r['rtf'], '.3f')})", r)

    rows = [
        ("step", "physics step, CPU p50 / p99 (us)", lambda l: us(l, "step"),
         "<= 250 (stretch 150)"),
        ("step", "one full state, CPU p50 / p99 (us)", lambda l: us(l, "state"), "<= 300"),
        ("step", "stall probe in the step phase, max / total (ms)",
         lambda l: stall_cell(get(l, "step", "stall")), "-")]
    # (phase, title, states/s target, lag target): with RViz (software GL) beside it the
    # simulator must leave RViz its core: at most half a core for one 1 kHz client
    for phase, title, target, lag_target in (
            ("realtime", "no RViz", ">= 900", "<= 2 (quiet machine)"),
            ("rviz", "RViz open", ">= 950", "<= 5"),
            ("realistic", "realistic plant, no RViz", ">= 900", "<= 2 (quiet machine)")):
        rows += [
            (phase, f"1 kHz client, {title}: states/s received",
             lambda l, p=phase: client(l, p, "states_per_s", ".0f"), target),
            (phase, "  real-time factor over the window",
             lambda l, p=phase: marked(fmt(get(l, p, "rtf"), ".4f"), get(l, p)), ">= 0.99"),
            (phase, "  lag p99, stamp to client (ms)",
             lambda l, p=phase: client(l, p, "lag_p99_ms", ".1f"), lag_target),
            (phase, "  simulator CPU (% of a core)",
             lambda l, p=phase: marked(fmt(None if get(l, p, "sim_cpu_share") is None
                                           else 100 * get(l, p, "sim_cpu_share"), ".0f"),
                                       get(l, p)), "<= 50"),
            (phase, "  stall probe, max / total (ms)",
             lambda l, p=phase: stall_cell(get(l, p, "stall")), "-")]
    for n in (1, 2, 4):
        rows.append(("robots", f"{n} robot(s), 1 kHz: lowest states/s per client (RTF)",
                     lambda l, n=n: robots(l, n), "-"))
    rows += [
        ("circle", "circle, lockstep at 1 kHz (simulated s / wall s)",
         lambda l: marked(fmt(get(l, "circle", "sim_s_per_wall_s"), ".3f"), get(l, "circle")),
         ">= 1"),
        ("inprocess", "circle, in-process without ROS (simulated s / wall s)",
         lambda l: "n/a" if get(l, "inprocess", "available") is False else
         fmt(get(l, "inprocess", "sim_s_per_wall_s"), ".2f"), ">= 3")]
    for profile in ("thesis", "tuned"):
        rows += [
            ("inprocess", f"  {profile} gains: simulated s per CPU s (real time per core)",
             lambda l, p=profile: inprocess(l, p, "sim_s_per_cpu_s", ".2f"),
             ">= 5 (stretch 10)"),
            # the step phase holds an idle arm (the joint hold loop runs); this is the step a
            # torque client's arm takes
            ("inprocess", f"  {profile} gains: world / controller / rest, CPU per simulated "
                          "ms (us)",
             lambda l, p=profile: split_cell([inprocess(l, p, k, ".0f") for k in (
                 "world_step_us", "controller_step_us", "rest_us")]),
             "<= 110 / 70 / 20")]
    return [(phase, name, [fn(l) for l in labels], target) for phase, name, fn, target in rows]


def table_lines(results, labels, heads, phases):
    """The Markdown table of ``phases``' rows (``heads``: one column title per label)."""
    rows = [r for r in table_rows(results, labels) if r[0] in phases]
    if not rows:
        return []
    lines = ["| figure | " + " | ".join(heads) + " | target |",
             "|---|" + "---|" * len(heads) + "---|"]
    for _, name, cells, target in rows:
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {target} |")
    return lines


def heads_of(run):
    """Column titles of a ``result.json``: ``this tree (COMMIT)``, ``baseline COMMIT``."""
    commits = run.get("commits", {})
    out = []
    for label in run["results"]:
        commit = commits.get(label, "").split(" ")[0]
        out.append((f"this tree ({commit})" if commit else "this tree") if label == "this"
                   else f"baseline {commit}".rstrip())
    return out


def run_stamp(run):
    """What the run's figures ran on: the commits, the plant and its arms, the profile."""
    commits = run.get("commits", {})
    trees = ", ".join(f"{'this tree' if label == 'this' else 'baseline'} at commit "
                      f"`{commits.get(label, '').split(' ')[0] or 'unknown'}`"
                      for label in run["results"])
    plant = run.get("plant")
    plant_text = (f"the {plant} plant, 1 arm (no seed)" if plant
                  else "plant not recorded by this run")
    if (run["results"].get("this") or {}).get("realistic"):
        plant_text += " (the realistic-plant rows: this tree's default plant, seed 0)"
    return (f"{trees}; {plant_text}; profile: the launch files' defaults (the circle: the "
            f"thesis gains)")


def summary_block(run, stale=""):
    """The README's block: the run's date, machine and stamp (:func:`run_stamp`; ``stale``:
    why the tree no longer gives its figures, if it does not), then every figure it has."""
    labels = list(run["results"])
    phases = [p for p in PHASES if any(
        (p in run["results"][l]) or (p == "robots" and "robots1" in run["results"][l])
        for l in labels)]
    m = run["machine"]
    head = (f"From one run, `make bench` on {m['host']} ({m['nproc']} cores, {m['cpu']}, "
            f"Linux {m['kernel']}), {m['date']}, load average at the start "
            f"{' '.join(f'{x:.2f}' for x in m['load'])}: {run_stamp(run)}; generated by "
            f"`tools/render_results.py` from `{BENCHMARK_JSON}` (the printout: "
            f"`{BENCHMARK_MD}`).")
    lines = [head, ""] + ([f"**{stale}**", ""] if stale else [])
    return "\n".join(lines + table_lines(run["results"], labels, heads_of(run), phases))
