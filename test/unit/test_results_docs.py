"""The docs' figures are the committed run's: docs/RESULTS.md and every generated block of the
docs equal what panda_sim.experiments.results_docs makes of docs/results/*.json (tools/render_results.py)."""
import json
import os
import shutil

import pytest

from panda_sim.experiments import benchmark_table
from panda_sim.experiments import results_docs as rd

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RESULTS = os.path.join(ROOT, rd.RESULTS_DIR)


def test_every_doc_figure_equals_the_committed_json():
    stale = rd.stale_docs(ROOT)
    assert not stale, (f"{stale} differ from {rd.RESULTS_DIR}/*.json: rerun "
                       f"'python3 tools/render_results.py' (or 'make results')")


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
