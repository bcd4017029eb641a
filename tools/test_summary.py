#!/usr/bin/env python3
"""The verdict of ``make test``: which suites must report, what they reported, one last line.

The suites a run must see come from the tree, not from a list kept by hand:

* every ``test/integration/*.test`` is a rostest suite (CMakeLists.txt adds each one). catkin's
  ``run_tests`` makes rostest write a wrapper file ``rostest-test_integration_<stem>.xml`` (one
  test case per ``<test>`` node: did it run and write its results) and the test node itself
  writes ``rosunit-<test-name>.xml`` with the real test cases. The test names are read from the
  launch file with roslaunch's own loader (args and includes resolved, as rostest does).
* every other directory ``test/<name>/`` holding ``test_*.py`` files (in it or in its
  subdirectories, e.g. ``test/unit/sim/test_gripper.py``) is a pytest suite;
  tools/test.sh runs it with ``--junitxml pytest-<name>.xml`` and writes pytest's exit code to
  ``pytest-<name>.rc``. Each of its ``test_*.py`` files must show up in that file.

A suite fails (and is named) when a result file is missing, empty, unparsable or holds no test
case, when rostest reports that a test node died or timed out, when pytest crashed (exit codes
other than 0 and 1; 5, no tests collected, too) or when ``catkin_make run_tests`` itself failed
(its exit code in ``run_tests.rc``; test failures do not change it, a build error does).

The last line printed is ``N passed, N failed, N skipped``: test cases counted from the files
(a test case with a failure or an error is failed), plus one failure per suite that failed as
a whole. The exit
code is 0 only when nothing failed and every suite reported.

``PANDA_SIM_TEST_ONLY`` (development only: space- or comma-separated rostest stems and pytest
directory names) restricts the plan and the expected suites; such a run never exits 0.

Standard library only, apart from roslaunch's loader for the test names (imported on use); the
JUnit files are read by tools/junit_results.py.

Usage:
  test_summary.py plan ROOT             the suites to run: "rostest STEM" / "pytest test/NAME"
  test_summary.py summary ROOT RESULTS  the verdict over RESULTS (.ws/build/test_results/panda_sim)
"""
import argparse
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from junit_results import Counts, JunitError, file_seen, read_junit  # noqa: E402

ONLY_ENV = "PANDA_SIM_TEST_ONLY"
#: pytest's exit codes (pytest.ExitCode)
PYTEST_EXIT = {0: "all passed", 1: "tests failed", 2: "interrupted (e.g. a collection error)",
               3: "internal error", 4: "usage error", 5: "no tests collected"}
RESTRICTED_EXIT = 2


@dataclass(frozen=True)
class RostestSuite:
    stem: str                 # test/integration/<stem>.test
    test_names: tuple         # each <test test-name=...>
    error: str = ""           # why the test names could not be read

    @property
    def wrapper_file(self):
        return f"rostest-test_integration_{self.stem}.xml"


@dataclass(frozen=True)
class PytestSuite:
    name: str                 # test/<name>
    test_files: tuple         # paths relative to the root, e.g. "test/unit/model/test_cubic.py"

    @property
    def junit_file(self):
        return f"pytest-{self.name}.xml"

    @property
    def rc_file(self):
        return f"pytest-{self.name}.rc"


@dataclass
class Report:
    counts: Counts = field(default_factory=Counts)
    problems: dict = field(default_factory=dict)   # {suite: [what is wrong, ...]}
    lines: list = field(default_factory=list)      # one per suite that reported test cases
    failures: list = field(default_factory=list)   # "suite: test case: message"

    def problem(self, suite, text):
        """A suite that failed as a whole: one failure, however many reasons."""
        if suite not in self.problems:
            self.problems[suite] = []
            self.counts.failed += 1
        self.problems[suite].append(text)

    def suite_counts(self, suite, counts):
        self.counts.add(counts)
        if counts.total:
            self.lines.append(f"{suite}: {counts.passed} passed, {counts.failed} failed, "
                              f"{counts.skipped} skipped")


# -- the suites the tree defines ----------------------------------------------------------------
def rostest_names(test_file):
    """The test names of one .test file, as rostest reads them (roslaunch's loader)."""
    import roslaunch.config
    config = roslaunch.config.load_config_default([str(test_file)], None, verbose=False)
    return tuple(t.test_name for t in config.tests)


def rostest_suites(root, names_of=rostest_names):
    out = []
    for path in sorted((Path(root) / "test" / "integration").glob("*.test")):
        try:
            out.append(RostestSuite(path.stem, tuple(names_of(path))))
        except Exception as e:   # noqa: BLE001 - any loader failure is this suite's failure
            out.append(RostestSuite(path.stem, (), f"cannot read its test names ({e})"))
    return out


def pytest_suites(root):
    root = Path(root)
    out = []
    for d in sorted(p for p in (root / "test").iterdir() if p.is_dir()):
        if d.name == "integration":
            continue
        files = tuple(sorted(str(f.relative_to(root)) for f in d.rglob("test_*.py")))
        if files:
            out.append(PytestSuite(d.name, files))
    return out


def selected(names, only=None):
    """``names`` restricted to ``only`` (``PANDA_SIM_TEST_ONLY``'s text); all when unset."""
    if not only or not only.strip():
        return list(names)
    wanted = set(only.replace(",", " ").split())
    return [n for n in names if n in wanted]


# -- the verdict --------------------------------------------------------------------------------
def _read_rc(path):
    try:
        return int(Path(path).read_text().strip())
    except (OSError, ValueError):
        return None


def summarize_rostest(suite, results, report):
    label = f"rostest {suite.stem}"
    if suite.error:
        report.problem(label, suite.error)
        return
    if not suite.test_names:
        report.problem(label, "the launch file declares no <test>")
        return
    try:
        wrapper = read_junit(results / suite.wrapper_file)
    except JunitError as e:
        report.problem(label, str(e))
        wrapper = None
    counts = Counts()
    lost = False
    for name in suite.test_names:
        try:
            inner = read_junit(results / f"rosunit-{name}.xml")
        except JunitError as e:
            lost = True
            why = "; ".join(wrapper.failures) if wrapper is not None and wrapper.failures else ""
            report.problem(label, f"{e}" + (f" (rostest: {why})" if why else ""))
            continue
        counts.add(inner.counts)
        report.failures += [f"{label}: {f}" for f in inner.failures]
    if wrapper is not None and wrapper.failures and not lost:
        # every node's results were read, yet rostest failed the run (a fixture node that did
        # not launch, a timeout after the file was written)
        report.problem(label, "rostest: " + "; ".join(wrapper.failures))
    report.suite_counts(label, counts)


def summarize_pytest(suite, results, report):
    label = f"pytest test/{suite.name}"
    rc = _read_rc(results / suite.rc_file)
    if rc is None:
        report.problem(label, f"did not run ({suite.rc_file} missing)")
    elif rc not in (0, 1):
        report.problem(label, f"pytest exited {rc} ({PYTEST_EXIT.get(rc, 'unknown')})")
    try:
        junit = read_junit(results / suite.junit_file)
    except JunitError as e:
        report.problem(label, str(e))
        return
    if rc == 1 and junit.counts.failed == 0:
        report.problem(label, "pytest exited 1 but its results show no failure")
    for f in suite.test_files:
        if not file_seen(f, junit.files):
            report.problem(label, f"no test case from {f}")
    report.suite_counts(label, junit.counts)
    report.failures += [f"{label}: {f}" for f in junit.failures]


def summarize(rostests, pytests, results, run_tests_rc):
    """The report over ``results`` for the expected suites; ``run_tests_rc`` is catkin_make
    run_tests' exit code (None: it did not run, which is a problem when rostests are
    expected)."""
    results = Path(results)
    report = Report()
    if rostests:
        if run_tests_rc is None:
            report.problem("catkin_make run_tests", "did not run (run_tests.rc missing)")
        elif run_tests_rc != 0:
            report.problem("catkin_make run_tests",
                           f"exited {run_tests_rc} (a build or CMake error; see its log)")
    for s in rostests:
        summarize_rostest(s, results, report)
    for s in pytests:
        summarize_pytest(s, results, report)
    return report


def verdict_line(counts):
    line = f"{counts.passed} passed, {counts.failed} failed"
    return line + (f", {counts.skipped} skipped" if counts.skipped else "")


def _plan(root, only):
    rostests = [s for s in rostest_suites(root) if s.stem in selected([s.stem], only)]
    pytests = [s for s in pytest_suites(root) if s.name in selected([s.name], only)]
    return rostests, pytests


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("plan")
    p.add_argument("root")
    s = sub.add_parser("summary")
    s.add_argument("root")
    s.add_argument("results")
    a = ap.parse_args(argv)
    only = os.environ.get(ONLY_ENV, "")
    rostests, pytests = _plan(a.root, only)
    if a.cmd == "plan":
        for r in rostests:
            print(f"rostest {r.stem}")
        for t in pytests:
            print(f"pytest test/{t.name}")
        return 0
    results = Path(a.results)
    report = summarize(rostests, pytests, results, _read_rc(results / "run_tests.rc"))
    n_all = len(rostest_suites(a.root)) + len(pytest_suites(a.root))
    print(f"test summary: {len(rostests)} rostest and {len(pytests)} pytest suites expected")
    for line in report.lines:
        print("  " + line)
    for f in report.failures:
        print("FAILED " + f)
    for suite, texts in report.problems.items():
        print(f"SUITE FAILED {suite}: " + "; ".join(texts))
    restricted = len(rostests) + len(pytests) < n_all
    if restricted:
        print(f"RESTRICTED RUN ({ONLY_ENV}={only!r}): {n_all - len(rostests) - len(pytests)} "
              "suites not run; not a verdict on the suite")
    print(verdict_line(report.counts))
    if report.counts.failed:
        return 1
    return RESTRICTED_EXIT if restricted else 0


if __name__ == "__main__":
    sys.exit(main())
