#!/usr/bin/env bash
# The default suite N times in a row (default 3) while one extra process keeps a core busy, as
# on a shared machine: `make test-loaded` (N=...). Each run's verdict line, duration and load
# average go to out/test_loaded/summary.txt (each run's whole output beside it); the exit code
# is 0 only if every run was green. The busy process is this script's own child, ended by PID.
set -uo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
runs=${N:-3}
out="$ROOT/out/test_loaded"
mkdir -p "$out"
summary="$out/summary.txt"
/usr/bin/python3 -c 'while True: pass' &
busy=$!
trap 'kill "$busy" 2>/dev/null' EXIT
{
  echo "# make test x$runs with one busy core, $(date -u '+%Y-%m-%d %H:%M UTC'), $(git log -1 --format='%h %s' | cut -c1-100)"
  echo "# machine: nproc $(nproc), $(uname -r)"
} >"$summary"
green=0
for i in $(seq 1 "$runs"); do
  start=$(date +%s)
  rc=0
  bash tools/test.sh >"$out/run$i.log" 2>&1 || rc=$?
  verdict=$(grep -E '^[0-9]+ passed, [0-9]+ failed' "$out/run$i.log" | tail -1)
  line="run $i: exit $rc, ${verdict:-no verdict}, $(( $(date +%s) - start )) s, load average $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "$line" | tee -a "$summary"
  [ "$rc" = 0 ] && green=$((green + 1))
  grep -E '^(SUITE )?FAILED ' "$out/run$i.log" | head -20 >>"$summary" || true
done
echo "$green of $runs runs green" | tee -a "$summary"
[ "$green" = "$runs" ]
