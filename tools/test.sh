#!/usr/bin/env bash
# The whole test suite: set-up, the rostest integration tests (catkin_make run_tests), then each
# pytest directory (unit tests without a ROS master, the RViz screenshot, the short experiments).
# The verdict comes from tools/test_summary.py: it knows from the tree which suites must report
# (every test/integration/*.test, every other test/<dir>), fails naming each suite whose results
# are missing, empty, unparsable or hold no test, a crashed pytest and a failed run_tests, and
# prints "N passed, N failed[, N skipped]" last. The exit code is non-zero on any failure.
# PANDA_SIM_LONG=1 also runs the long suites. PANDA_SIM_TEST_ONLY="stem dir ..." (development
# only) runs just those suites; such a run never exits 0.
set -uo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
bash tools/setup.sh || exit 1
# shellcheck disable=SC1091
source tools/env.sh
results="$ROOT/.ws/build/test_results"
out="$results/panda_sim"
log="$ROOT/.ws/build/rostest.log"
rm -rf "$results"; mkdir -p "$out"
plan=$(python3 tools/test_summary.py plan "$ROOT") || { echo "test: cannot list the suites"; exit 1; }
rostests=$(awk '$1 == "rostest" {print $2}' <<<"$plan")
pytests=$(awk '$1 == "pytest" {print $2}' <<<"$plan")

if [ -n "$rostests" ]; then
  echo "test: rostest integration tests (catkin_make run_tests; log: $log)"
  if [ -z "${PANDA_SIM_TEST_ONLY:-}" ]; then
    targets=(run_tests)
  else
    targets=()
    for t in $rostests; do targets+=("run_tests_panda_sim_rostest_test_integration_$t.test"); done
  fi
  rc=0
  (cd .ws && catkin_make "${targets[@]}" -DPYTHON_EXECUTABLE=/usr/bin/python3 >"$log" 2>&1) || rc=$?
  echo "$rc" >"$out/run_tests.rc"
  [ "$rc" = 0 ] || echo "test: catkin_make run_tests exited $rc (log: $log)"
  grep -E '^\[ROSTEST\]|^ *\[(passed|FAILURE|ERROR)\]|SUMMARY|\* RESULT|\* TESTS|\* ERRORS|\* FAILURES' "$log" || true
fi

for dir in $pytests; do
  name=$(basename "$dir")
  echo "test: pytest $dir"
  rc=0
  python3 -m pytest "$dir" -q -p no:cacheprovider --junitxml="$out/pytest-$name.xml" || rc=$?
  echo "$rc" >"$out/pytest-$name.rc"
done

echo "test: results"
catkin_test_results --verbose "$results" || true
python3 tools/test_summary.py summary "$ROOT" "$out"
