#!/usr/bin/env bash
# The whole test suite: set-up, unit tests (pytest, no ROS master), then the rostest
# integration tests (catkin_make run_tests). Fails when any test fails: the verdict comes from
# catkin_test_results over every JUnit file, not from run_tests' exit code (always 0).
# PANDA_SIM_LONG=1 also runs the long suites.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
bash tools/setup.sh
# shellcheck disable=SC1091
source tools/env.sh
results="$ROOT/.ws/build/test_results"
rm -rf "$results"; mkdir -p "$results/panda_sim"

echo "test: rostest integration tests (catkin_make run_tests)"
(cd .ws && catkin_make run_tests -DPYTHON_EXECUTABLE=/usr/bin/python3 >/tmp/panda_sim_rostest.log 2>&1) \
  || echo "test: catkin_make run_tests exited non-zero (log: /tmp/panda_sim_rostest.log)"
grep -E '^\[ROSTEST\]|^ *\[(passed|FAILURE|ERROR)\]|SUMMARY|\* RESULT|\* TESTS|\* ERRORS|\* FAILURES' /tmp/panda_sim_rostest.log || true

echo "test: unit tests (pytest, no ROS master)"
python3 -m pytest test/unit -q -p no:cacheprovider --junitxml="$results/panda_sim/pytest-unit.xml" || true

echo "test: RViz screenshot under Xvfb (out/screenshots/)"
python3 -m pytest test/screenshot -q -p no:cacheprovider --junitxml="$results/panda_sim/pytest-screenshot.xml" || true

echo "test: short reproduce experiments (own master on a free port; docs/reproduce.md)"
python3 -m pytest test/experiments -q -p no:cacheprovider --junitxml="$results/panda_sim/pytest-experiments.xml" || true

echo "test: results"
rc=0
catkin_test_results --verbose "$results" || rc=$?
python3 - "$results" <<'PY'
import glob, sys, xml.etree.ElementTree as ET
tests = failed = skipped = 0
for path in glob.glob(sys.argv[1] + "/**/*.xml", recursive=True):
    root = ET.parse(path).getroot()
    for s in ([root] if root.tag == "testsuite" else root.iter("testsuite")):
        tests += int(s.get("tests", 0)); skipped += int(s.get("skipped", 0))
        failed += int(s.get("failures", 0)) + int(s.get("errors", 0))
print(f"{tests - failed - skipped} passed, {failed} failed, {skipped} skipped")
PY
exit $rc
