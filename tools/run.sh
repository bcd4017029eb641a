#!/usr/bin/env bash
# The main job: set-up, then the simulated Panda with RViz when a display is available,
# headless otherwise (printing what a user needs to follow it). RUN_SECONDS=N stops after N s.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
bash tools/setup.sh
# shellcheck disable=SC1091
source tools/env.sh
rviz=false; [ -n "${DISPLAY:-}" ] && rviz=true
echo "run: roslaunch panda_sim main.launch rviz:=$rviz (Ctrl-C to stop)"
if [ -n "${RUN_SECONDS:-}" ]; then
  timeout --signal=INT --kill-after=10 "$RUN_SECONDS" roslaunch panda_sim main.launch rviz:=$rviz || [ $? = 124 ]
else
  exec roslaunch panda_sim main.launch rviz:=$rviz
fi
