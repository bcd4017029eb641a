"""The docs' figures are the committed run's: docs/RESULTS.md and every generated block of the
docs equal what panda_sim.experiments.results_docs makes of docs/results/*.json (tools/render_results.py)."""
import json
import os
import shutil

import pytest

from panda_sim.experiments import benchmark_table, plan, source_digest, sweep_report
from panda_sim.experiments import results_docs as rd

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
RESULTS = os.path.join(ROOT, rd.RESULTS_DIR)


def test_every_doc_figure_equals_the_committed_json():
    stale = rd.stale_docs(ROOT)
    assert not stale, (f"{stale} differ from {rd.RESULTS_DIR}/*.json: rerun "
                       f"'python3 tools/render_results.py' (or 'make results')")


def test_every_committed_run_gives_the_tree_s_figures():
    """make check-fresh inside make test: a change to what a committed run (results,
    benchmark, sweep) depends on fails the suite until that run is redone."""
    stale = rd.stale_runs(ROOT)
    assert not stale, "\n".join(f"{k}: {v}" for k, v in stale.items()) + \
        "\nrerun them (make results; make bench; make sweep) and commit their output"


def test_the_committed_run_names_its_commit_and_was_clean():
    with open(os.path.join(RESULTS, "run.json")) as f:
        meta = json.load(f)
    assert meta["commit"] and len(meta["commit"]) == 40
    assert meta["clean"], "the committed run was made with uncommitted changes"
    with open(os.path.join(ROOT, rd.RESULTS_MD)) as f:
        text = f.read()
    assert meta["commit"] in text and meta["machine"] in text and meta["started_utc"] in text


def test_a_changed_figure_in_the_json_is_a_stale_doc(tmp_path):
    """The check can fail: one figure changed in a copy of the JSON changes the docs."""
    results = tmp_path / "results"
    shutil.copytree(RESULTS, results)
    name = next(n for n in ("path", "stiffness", "force_detection")
                if (results / f"{n}.json").exists())
    rep = json.loads((results / f"{name}.json").read_text())
    key = next(k for k in ("rms_mm", "max_dev_mm", "ratio_pct")
               if any(isinstance(r.get(k), float) for r in rep["rows"]))
    row = next(r for r in rep["rows"] if isinstance(r.get(key), float))
    row[key] = row[key] * 3.0 + 1.0
    (results / f"{name}.json").write_text(json.dumps(rep))
    now = rd.rendered(ROOT)
    changed = rd.rendered(ROOT, results_dir=str(results))
    assert now[rd.RESULTS_MD] != changed[rd.RESULTS_MD]


def test_every_marked_block_exists_once():
    for name, files in rd.BLOCKS.items():
        for rel in files:
            with open(os.path.join(ROOT, rel)) as f:
                text = f.read()
            assert text.count(f"<!-- {name}:begin -->") == 1, (rel, name)
            assert text.count(f"<!-- {name}:end -->") == 1, (rel, name)


def test_a_missing_block_is_an_error():
    with pytest.raises(ValueError):
        rd.replace_block("no markers here", "results-summary", "x")


def test_thesis_numbers_name_their_source():
    meta, reports = rd.load_run(RESULTS)
    rows = rd.summary_rows(reports)
    force = [r for r in rows if r[0].startswith("1 ")]
    assert force and all(r[1] == "-" or "text" in r[1] or "Fig." in r[1] for r in force)
    leak = next(r for r in rows if "leakage" in r[0])
    assert "27 % at 200 N" in leak[1] and "50 % at 400 N" in leak[1]        # the text
    assert "25.6 %" in leak[1] and "42.1 %" in leak[1]                      # Fig. 4.9's table


# ----------------------------------------------------------------------------- the benchmark
BENCH_JSON = os.path.join(ROOT, benchmark_table.BENCHMARK_JSON)


def test_the_benchmark_block_is_the_committed_run(tmp_path):
    """The README's figures are the committed benchmark run's: a changed figure in a copy of
    its JSON changes the block, and the block names the run's commit and date."""
    with open(BENCH_JSON) as f:
        run = json.load(f)
    readme = rd.rendered(ROOT)["README.md"]
    assert run["machine"]["date"] in readme
    assert run["commits"]["this"].split()[0] in readme
    step = run["results"]["this"]["step"]["step"]
    assert f"{step['p50_us']:.0f} / {step['p99_us']:.0f}" in readme
    step["p50_us"] = step["p50_us"] * 3.0 + 1.0
    changed = tmp_path / "benchmark.json"
    changed.write_text(json.dumps(run))
    assert rd.rendered(ROOT, benchmark_json=str(changed))["README.md"] != readme


def test_the_benchmark_printout_is_of_the_same_run():
    with open(BENCH_JSON) as f:
        run = json.load(f)
    with open(os.path.join(ROOT, benchmark_table.BENCHMARK_MD)) as f:
        printout = f.read()
    assert run["machine"]["date"] in printout
    assert run["commits"]["this"] in printout


# ----------------------------------------------------------------------------- the stamps


def _block(text, name):
    return text.split(f"<!-- {name}:begin -->")[1].split(f"<!-- {name}:end -->")[0]


def _stamped_copy(tmp_path, stamp):
    """A copy of the committed run's JSON with ``stamp`` recorded."""
    results = tmp_path / "results"
    shutil.copytree(RESULTS, results)
    meta = json.loads((results / "run.json").read_text())
    meta[source_digest.STAMP_KEY] = stamp
    (results / "run.json").write_text(json.dumps(meta))
    return str(results)


def test_every_block_names_its_run_plants_arms_and_profiles():
    meta, reports = rd.load_run(RESULTS)
    docs = rd.rendered(ROOT)
    commit = meta["commit"][:12]
    for name, files in rd.BLOCKS.items():
        for rel in files:
            stamp = _block(docs[rel], name).strip().split("\n")[0]
            assert f"at commit `{commit}`" in stamp, (rel, name)
            assert rd.run_scope(reports, rd.BLOCK_EXPERIMENTS[name]) in stamp, (rel, name)
            assert "identified plant: 1 arm" in stamp and "realistic plant: " in stamp
            assert "arms, seeds 1-5" in stamp, "force detection's independent arms"
    tuned = rd.run_scope(reports, rd.BLOCK_EXPERIMENTS["results-tuned"])
    assert "profiles: thesis gains, tuned" in tuned
    assert "no controller" in rd.run_scope(reports, ("force_detection",))


def test_a_thesis_compliance_run_is_named_as_its_row_names_it():
    for sign, k in plan.THESIS_COMPLIANCE_SIGNS:
        name = rd._compliance_text(dict(compliance_profile="thesis_text", k_smoothen=k))
        assert name == f"thesis compliance ({sign}: k_smoothen {float(k):+g})"
    assert rd._compliance_text({}) == "damped"
    assert rd._compliance_text(dict(compliance_profile="thesis_text", k_smoothen="0.3")) == \
        "thesis_text (k_smoothen +0.3)"


def test_arms_and_replays_are_counted_apart():
    assert rd.arm_counts(dict(arms=5, seeds=[1, 2, 3, 4, 5], replays=8)) == (5, [1, 2, 3, 4, 5], 8)
    # a run recorded before the two columns: trials of every arm, with the seeds
    assert rd.arm_counts(dict(trials="40 (1, 2, 3, 4, 5)")) == (5, [1, 2, 3, 4, 5], 8)
    assert rd.arm_counts(dict(trials="8")) == (1, [], 8)
    assert rd._trials(dict(arms=5, seeds=[1, 2, 3, 4, 5], replays=8)) == \
        "5 arms, seeds 1-5, 8 replays each"
    assert rd._trials(dict(arms=1, seeds=None, replays=8)) == "1 arm, 8 replays"
    assert rd._trials(dict(arms=2, seeds=[1, 3], replays=1)) == "2 arms, seeds 1, 3"
    _, reports = rd.load_run(RESULTS)
    real_rest = rd._at_rest(reports)[1]
    if real_rest is not None:
        assert "40 trials" not in rd._residual(real_rest)


def test_a_stale_run_is_stamped_stale_naming_the_changed_files(tmp_path):
    """Fresh: no stale line; one file's recorded digest differs from the tree: every block
    says 'stale since COMMIT: 1 file changed' naming it; so a committed doc with the wrong
    stamp differs from what is rendered, and the doc test above fails on it."""
    stamp = source_digest.source_stamp(ROOT)
    fresh = rd.rendered(ROOT, results_dir=_stamped_copy(tmp_path / "a", stamp))
    changed = "src/panda_sim/experiments/plan.py"
    old = dict(stamp, files=dict(stamp["files"], **{changed: "0" * 16}))
    stale = rd.rendered(ROOT, results_dir=_stamped_copy(tmp_path / "b", old))
    line = f"stale since {stamp['commit'][:12]}: 1 file changed ({changed})"
    for name, files in rd.BLOCKS.items():
        for rel in files:
            assert "stale" not in _block(fresh[rel], name), (rel, name)
            assert line in _block(stale[rel], name), (rel, name)
    assert "**stale" not in fresh[rd.RESULTS_MD] and line in stale[rd.RESULTS_MD]


def test_a_run_without_a_digest_is_stamped_stale(tmp_path):
    results = tmp_path / "results"
    shutil.copytree(RESULTS, results)
    meta = json.loads((results / "run.json").read_text())
    meta.pop(source_digest.STAMP_KEY, None)
    (results / "run.json").write_text(json.dumps(meta))
    docs = rd.rendered(ROOT, results_dir=str(results))
    assert "recorded no source digest" in docs["docs/plants.md"]
    bench = json.loads(open(BENCH_JSON).read())
    bench.pop(source_digest.STAMP_KEY, None)
    (tmp_path / "bench.json").write_text(json.dumps(bench))
    readme = rd.rendered(ROOT, benchmark_json=str(tmp_path / "bench.json"))["README.md"]
    assert "recorded no source digest" in _block(readme, "benchmark")


def test_the_guard_names_each_stale_run_and_its_changed_files(tmp_path):
    """make check-fresh's verdict (results_docs.stale_runs) on a small tree: fresh after
    the runs, stale naming the file after a code edit, fresh again after a comment edit only."""
    root = tmp_path / "tree"
    (root / "src").mkdir(parents=True)
    (root / "src" / "law.py").write_text("GAIN = 1.0  # N/m\n")
    stamp = source_digest.source_stamp(str(root))
    for rel in rd.COMMITTED_RUNS.values():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps({source_digest.STAMP_KEY: stamp}))
    assert rd.stale_runs(str(root)) == {}
    (root / "src" / "law.py").write_text("GAIN = 1.0  # the gain, N/m\n")
    assert rd.stale_runs(str(root)) == {}
    (root / "src" / "law.py").write_text("GAIN = 2.0\n")
    stale = rd.stale_runs(str(root))
    assert set(stale) == set(rd.COMMITTED_RUNS)
    assert all("1 file changed (src/law.py)" in why for why in stale.values())


def test_the_benchmark_block_names_its_run_and_says_when_it_is_stale(tmp_path):
    bench = json.loads(open(BENCH_JSON).read())
    stamp = source_digest.source_stamp(ROOT, tools=("tools/benchmark.py",))
    bench.update({source_digest.STAMP_KEY: stamp, "plant": "identified"})
    path = tmp_path / "bench.json"
    path.write_text(json.dumps(bench))
    block = _block(rd.rendered(ROOT, benchmark_json=str(path))["README.md"], "benchmark")
    commit = bench["commits"]["this"].split()[0]
    assert f"this tree at commit `{commit}`" in block and "identified plant, 1 arm" in block
    assert "stale" not in block
    bench[source_digest.STAMP_KEY] = dict(stamp, files=dict(stamp["files"],
                                                            **{"tools/benchmark.py": "0" * 16}))
    path.write_text(json.dumps(bench))
    block = _block(rd.rendered(ROOT, benchmark_json=str(path))["README.md"], "benchmark")
    assert f"stale since {stamp['commit'][:12]}: 1 file changed (tools/benchmark.py)" in block


def test_the_robustness_block_is_the_committed_sweep_and_says_when_it_is_stale(tmp_path):
    sweep_json = os.path.join(ROOT, rd.COMMITTED_RUNS["sweep"])
    summary = json.loads(open(sweep_json).read())
    block = _block(rd.rendered(ROOT)["README.md"], "robustness")
    arms = max(r["n"] for r in summary["rows"])
    assert f"of {arms} drawn realistic arms" in block and summary["cost"] in block
    assert all(f"on {r['meeting']} of {r['n']} arms" in block
               for r in summary["rows"] if "meeting" in r)
    stamp = summary[source_digest.STAMP_KEY]
    changed = dict(stamp, files=dict(stamp["files"], **{"sweeps/default.yaml": "0" * 16}))
    text = sweep_report.readme_block(dict(summary, source=changed),
                                     stale=source_digest.stale_note(ROOT, dict(source=changed)))
    assert "stale since" in text and "sweeps/default.yaml" in text
