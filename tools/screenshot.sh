#!/usr/bin/env bash
# Screenshot of RViz for a launch file, rendered under Xvfb (software GL; no GPU needed).
#   tools/screenshot.sh LAUNCH_FILE OUT.png [SECONDS]     e.g. tools/screenshot.sh task_space.launch docs/img/task_space.png
# Starts its own Xvfb and ROS master on free numbers, waits SECONDS (default 25) for RViz to
# render, grabs the screen (xwd | convert) and stops everything.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
launch=${1:?launch file}; out=${2:?output png}; wait_s=${3:-25}
# shellcheck disable=SC1091
source "$ROOT/tools/env.sh"
disp=$(( 90 + RANDOM % 9 )); port=$(( 11600 + RANDOM % 300 ))
Xvfb ":$disp" -screen 0 1280x800x24 -nolisten tcp >/dev/null 2>&1 & xvfb=$!
export DISPLAY=":$disp" ROS_MASTER_URI="http://localhost:$port"
roslaunch -p "$port" panda_sim "$launch" rviz:=true >/tmp/panda_sim_screenshot_$disp.log 2>&1 & rl=$!
trap 'kill -INT $rl 2>/dev/null; sleep 3; kill $rl $xvfb 2>/dev/null || true' EXIT
sleep "$wait_s"
mkdir -p "$(dirname "$out")"
xwd -root -silent -display ":$disp" | convert xwd:- "$out"
echo "screenshot: $out"
