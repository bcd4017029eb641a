"""tools/test_summary.py: the verdict of ``make test`` over JUnit files written in tmp dirs (the
shapes rostest, rosunit and pytest write), so that a lost suite can never pass."""
import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
_spec = importlib.util.spec_from_file_location("test_summary", ROOT / "tools" / "test_summary.py")
ts = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(ts)

VERDICT = re.compile(r"^\d+ passed, \d+ failed(, \d+ skipped)?$")


# -- fixture files, in the shapes the tools write ----------------------------------------------
def case(name, outcome="pass", file=None):
    attrs = f'classname="__main__.T" name="{name}" time="0.1"' + (f' file="{file}"' if file else "")
    body = {"pass": "",
            "failure": '<failure type="AssertionError">1 != 2\nTraceback ...</failure>',
            "error": '<error type="RuntimeError">boom</error>',
            "skipped": '<skipped type="pytest.skip" message="no display">skip</skipped>'}[outcome]
    return f"<testcase {attrs}>{body}</testcase>" if body else f"<testcase {attrs} />"


def suite_xml(*cases, wrap=False):
    inner = (f'<testsuite errors="0" failures="0" name="unittest.suite.TestSuite" '
             f'tests="{len(cases)}">' + "".join(cases) + "</testsuite>")
    body = f"<testsuites>{inner}</testsuites>" if wrap else inner
    return '<?xml version="1.0" encoding="utf-8"?>' + body


def wrapper_xml(name, problem=None):
    """rostest's rostest-test_integration_<stem>.xml: one test case per <test> node; a failure
    when the node wrote no results, an error when it ran past its time-limit."""
    if problem == "no results":
        body = (f'<failure type="AssertionError">False is not true : test [{name}] did not '
                f'generate test results\n  File "runner.py", line 164</failure>')
    elif problem == "timeout":
        body = (f'<error type="RLTestTimeoutException">max time [5.0s] allotted for test '
                f'[{name}] of type [panda_sim/test_{name}.py]\n  File "runner.py"</error>')
    else:
        body = ""
    c = f'<testcase classname="rostest.runner.RosTest" name="test{name}" time="1.0">{body}</testcase>'
    return suite_xml(c)


@pytest.fixture
def results(tmp_path):
    d = tmp_path / "results"
    d.mkdir()
    return d


ROSTEST = ts.RostestSuite("collision", ("collision",))
UNIT = ts.PytestSuite("unit", ("test/unit/test_a.py", "test/unit/test_b.py"))


def write_rostest(results, wrapper=None, inner=None, suite=ROSTEST):
    if wrapper is not None:
        (results / suite.wrapper_file).write_text(wrapper)
    if inner is not None:
        (results / f"rosunit-{suite.test_names[0]}.xml").write_text(inner)


def write_pytest(results, xml=None, rc=0, suite=UNIT):
    if xml is not None:
        (results / suite.junit_file).write_text(xml)
    if rc is not None:
        (results / suite.rc_file).write_text(f"{rc}\n")


def unit_xml(*outcomes):
    files = ["test/unit/test_a.py", "test/unit/test_b.py"]
    return suite_xml(*(case(f"t{i}", o, files[i % 2]) for i, o in enumerate(outcomes)), wrap=True)


def only_rostest(results, run_tests_rc=0):
    return ts.summarize([ROSTEST], [], results, run_tests_rc)


def problems_text(report):
    return " | ".join(f"{k}: {'; '.join(v)}" for k, v in report.problems.items())


# -- the happy path ------------------------------------------------------------------------------
def test_happy_path_counts_the_inner_test_cases_not_the_wrapper(results):
    write_rostest(results, wrapper_xml("collision"), suite_xml(case("a"), case("b"), case("c")))
    write_pytest(results, unit_xml("pass", "pass", "skipped"))
    r = ts.summarize([ROSTEST], [UNIT], results, 0)
    assert r.problems == {}
    assert (r.counts.passed, r.counts.failed, r.counts.skipped) == (5, 0, 1)
    assert ts.verdict_line(r.counts) == "5 passed, 0 failed, 1 skipped"


def test_failures_and_errors_are_failed_and_named(results):
    write_rostest(results, wrapper_xml("collision"),
                  suite_xml(case("ok"), case("bad", "failure"), case("worse", "error")))
    r = only_rostest(results)
    assert (r.counts.passed, r.counts.failed, r.counts.skipped) == (1, 2, 0)
    assert r.problems == {}
    assert any("bad: 1 != 2" in f for f in r.failures)
    assert any("worse: boom" in f for f in r.failures)
    assert ts.verdict_line(r.counts) == "1 passed, 2 failed"


# -- lost rostest suites ---------------------------------------------------------------------------
def test_missing_inner_file_fails_with_rostests_reason(results):
    write_rostest(results, wrapper_xml("collision", "no results"))
    r = only_rostest(results)
    text = problems_text(r)
    assert "rostest collision" in text and "rosunit-collision.xml is missing" in text
    assert "did not generate test results" in text
    assert r.counts.failed == 1


def test_timed_out_node_fails(results):
    write_rostest(results, wrapper_xml("collision", "timeout"))
    text = problems_text(only_rostest(results))
    assert "is missing" in text and "max time [5.0s]" in text


def test_empty_inner_file_fails_although_rostest_passed_its_wrapper(results):
    # what a test node killed by SIGTERM mid-run leaves: rostest counts it as 1 passed test
    write_rostest(results, wrapper_xml("collision"), "")
    r = only_rostest(results)
    assert "rosunit-collision.xml is empty" in problems_text(r)
    assert r.counts.failed == 1 and r.counts.passed == 0


def test_unparsable_file_fails_without_a_traceback(results):
    write_rostest(results, wrapper_xml("collision"), '<?xml version="1.0"?><testsuite tests="3"')
    assert "is not valid XML" in problems_text(only_rostest(results))


def test_zero_tests_fails(results):
    write_rostest(results, wrapper_xml("collision"), suite_xml())
    assert "holds no test case" in problems_text(only_rostest(results))


def test_missing_wrapper_and_inner_is_one_failed_suite(results):
    r = only_rostest(results)
    text = problems_text(r)
    assert "rostest-test_integration_collision.xml is missing" in text
    assert "rosunit-collision.xml is missing" in text
    assert r.counts.failed == 1


def test_wrapper_failure_with_results_present_still_fails(results):
    write_rostest(results, wrapper_xml("collision", "timeout"), suite_xml(case("a")))
    r = only_rostest(results)
    assert "max time" in problems_text(r)
    assert (r.counts.passed, r.counts.failed) == (1, 1)


def test_a_test_file_whose_names_cannot_be_read_fails(results):
    suite = ts.RostestSuite("broken", (), "cannot read its test names (bad XML)")
    r = ts.summarize([suite], [], results, 0)
    assert "rostest broken: cannot read its test names" in problems_text(r)


def test_run_tests_failure_or_absence_fails(results):
    write_rostest(results, wrapper_xml("collision"), suite_xml(case("a")))
    assert "exited 2" in problems_text(only_rostest(results, run_tests_rc=2))
    assert "did not run" in problems_text(only_rostest(results, run_tests_rc=None))
    assert only_rostest(results, run_tests_rc=0).problems == {}


# -- pytest suites -------------------------------------------------------------------------------
@pytest.mark.parametrize("rc", [2, 3, 4, 5])
def test_pytest_crash_or_no_tests_fails(results, rc):
    write_pytest(results, unit_xml("pass", "pass"), rc=rc)
    text = problems_text(ts.summarize([], [UNIT], results, None))
    assert f"pytest test/unit: pytest exited {rc} ({ts.PYTEST_EXIT[rc]})" in text


def test_pytest_that_did_not_run_fails(results):
    text = problems_text(ts.summarize([], [UNIT], results, None))
    assert "did not run" in text and "pytest-unit.xml is missing" in text


def test_pytest_failures_are_counted(results):
    write_pytest(results, unit_xml("pass", "failure", "error"), rc=1)
    r = ts.summarize([], [UNIT], results, None)
    assert r.problems == {}
    assert (r.counts.passed, r.counts.failed) == (1, 2)


def test_pytest_exit_1_without_a_failure_fails(results):
    write_pytest(results, unit_xml("pass", "pass"), rc=1)
    assert "no failure" in problems_text(ts.summarize([], [UNIT], results, None))


def test_a_test_file_that_ran_no_test_case_fails(results):
    xml = suite_xml(case("t0", file="test/unit/test_a.py"), wrap=True)
    write_pytest(results, xml, rc=0)
    text = problems_text(ts.summarize([], [UNIT], results, None))
    assert "no test case from test/unit/test_b.py" in text
    assert "test_a.py" not in text


def test_pytest_classname_identifies_the_file_without_the_file_attribute(results):
    xml = suite_xml('<testcase classname="test.unit.test_a.TestX" name="t" />',
                    '<testcase classname="test.unit.test_b" name="u" />', wrap=True)
    write_pytest(results, xml, rc=0)
    assert ts.summarize([], [UNIT], results, None).problems == {}


# -- the command line on a tree ------------------------------------------------------------------
def make_tree(tmp_path):
    root = tmp_path / "tree"
    (root / "test" / "integration").mkdir(parents=True)
    (root / "test" / "unit").mkdir()
    (root / "test" / "integration" / "x.test").write_text(
        '<launch><test test-name="x_node" pkg="panda_sim" type="test_x.py"/></launch>')
    (root / "test" / "unit" / "test_a.py").write_text("def test_a():\n    pass\n")
    res = root / "results"
    res.mkdir()
    return root, res


def run_main(root, res, capsys, monkeypatch, only=""):
    monkeypatch.setenv(ts.ONLY_ENV, only)
    monkeypatch.setattr(ts, "rostest_names", lambda path: ("x_node",))
    rc = ts.main(["summary", str(root), str(res)])
    lines = capsys.readouterr().out.strip().splitlines()
    return rc, lines


def write_tree_results(res, inner):
    (res / "run_tests.rc").write_text("0\n")
    (res / "rostest-test_integration_x.xml").write_text(wrapper_xml("x_node"))
    (res / "rosunit-x_node.xml").write_text(inner)
    (res / "pytest-unit.xml").write_text(
        suite_xml(case("test_a", file="test/unit/test_a.py"), wrap=True))
    (res / "pytest-unit.rc").write_text("0\n")


def test_main_green_run_exits_0_with_the_verdict_last(tmp_path, capsys, monkeypatch):
    root, res = make_tree(tmp_path)
    write_tree_results(res, suite_xml(case("a"), case("b")))
    rc, lines = run_main(root, res, capsys, monkeypatch)
    assert rc == 0
    assert lines[-1] == "3 passed, 0 failed"
    assert VERDICT.match(lines[-1])


def test_main_names_a_lost_suite_and_exits_non_zero(tmp_path, capsys, monkeypatch):
    root, res = make_tree(tmp_path)
    write_tree_results(res, "")
    rc, lines = run_main(root, res, capsys, monkeypatch)
    assert rc == 1
    assert lines[-1] == "1 passed, 1 failed"
    assert any(line.startswith("SUITE FAILED rostest x:") and "empty" in line for line in lines)


def test_main_a_new_test_file_is_expected_at_once(tmp_path, capsys, monkeypatch):
    root, res = make_tree(tmp_path)
    write_tree_results(res, suite_xml(case("a")))
    (root / "test" / "integration" / "y.test").write_text("<launch/>")
    (root / "test" / "unit" / "test_new.py").write_text("def test_n():\n    pass\n")
    rc, lines = run_main(root, res, capsys, monkeypatch)
    assert rc == 1
    out = "\n".join(lines)
    assert "SUITE FAILED rostest y:" in out
    assert "no test case from test/unit/test_new.py" in out


def test_a_test_file_in_a_subdirectory_belongs_to_its_suite_and_must_report(tmp_path, capsys,
                                                                             monkeypatch):
    root, res = make_tree(tmp_path)
    (root / "test" / "unit" / "sim").mkdir()
    (root / "test" / "unit" / "sim" / "test_c.py").write_text("def test_c():\n    pass\n")
    (root / "test" / "unit" / "sim" / "helper.py").write_text("")
    assert ts.pytest_suites(root) == [
        ts.PytestSuite("unit", ("test/unit/sim/test_c.py", "test/unit/test_a.py"))]
    write_tree_results(res, suite_xml(case("a")))
    rc, lines = run_main(root, res, capsys, monkeypatch)
    assert rc == 1 and "no test case from test/unit/sim/test_c.py" in "\n".join(lines)
    # reported by file (xunit1) or by classname only (xunit2): seen, and counted
    for nested in (case("test_c", file="test/unit/sim/test_c.py"),
                   '<testcase classname="test.unit.sim.test_c" name="test_c" />'):
        (res / "pytest-unit.xml").write_text(
            suite_xml(case("test_a", file="test/unit/test_a.py"), nested, wrap=True))
        rc, lines = run_main(root, res, capsys, monkeypatch)
        assert rc == 0 and lines[-1] == "3 passed, 0 failed"
        assert "  pytest test/unit: 2 passed, 0 failed, 0 skipped" in lines


def test_a_suite_whose_tests_are_all_in_subdirectories_is_still_a_suite(tmp_path):
    (tmp_path / "test" / "unit" / "ros").mkdir(parents=True)
    (tmp_path / "test" / "unit" / "ros" / "test_d.py").write_text("")
    (tmp_path / "test" / "unit" / "data").mkdir()
    assert ts.pytest_suites(tmp_path) == [ts.PytestSuite("unit", ("test/unit/ros/test_d.py",))]


def test_main_restricted_run_never_exits_0(tmp_path, capsys, monkeypatch):
    root, res = make_tree(tmp_path)
    write_tree_results(res, suite_xml(case("a")))
    rc, lines = run_main(root, res, capsys, monkeypatch, only="unit")
    assert rc == ts.RESTRICTED_EXIT
    assert VERDICT.match(lines[-1]) and lines[-1] == "1 passed, 0 failed"
    assert any("RESTRICTED RUN" in line for line in lines)


# -- the suites of this repository -------------------------------------------------------------
def test_every_rostest_file_of_the_repository_is_expected_with_its_test_names():
    suites = {s.stem: s for s in ts.rostest_suites(ROOT)}
    stems = {p.stem for p in (ROOT / "test" / "integration").glob("*.test")}
    assert set(suites) == stems
    assert all(not s.error and s.test_names for s in suites.values()), suites
    # the name comes through an include's arg, as rostest resolves it
    assert suites["sim_force_libfranka_sign"].test_names == ("sim_force_libfranka_sign",)


def test_every_pytest_directory_of_the_repository_is_expected():
    suites = {s.name: s for s in ts.pytest_suites(ROOT)}
    assert {"unit", "experiments", "screenshot"} <= set(suites)
    assert "integration" not in suites
    assert "test/unit/tools/test_test_summary.py" in suites["unit"].test_files
