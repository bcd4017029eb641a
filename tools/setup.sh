#!/usr/bin/env bash
# Installs what panda_sim needs on Debian 12 and builds the catkin workspace. Idempotent: a
# second run only rebuilds (incrementally). Needs root or sudo for apt.
#   Debian packages: tools/apt-packages.txt (by explicit name, from Debian's own archive)
#   PyPI packages:   requirements.txt, pinned, into .venv (from /usr/bin/python3, system site)
#   workspace:       .ws/ (src/panda_sim -> this checkout, and the vendors' message packages
#                    that tools/vendor_msgs.py generates), built with catkin_make
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"

mapfile -t PACKAGES < <(grep -vE '^\s*(#|$)' tools/apt-packages.txt)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  $SUDO apt-get update -q
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}"
fi

if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv from /usr/bin/python3 (with system site packages)"
  /usr/bin/python3 -m venv --system-site-packages .venv
fi
want=$(sha256sum requirements.txt | cut -d' ' -f1)
if [ "$(cat .venv/.requirements.sha256 2>/dev/null)" != "$want" ]; then
  echo "setup: installing pinned PyPI packages into .venv"
  .venv/bin/python -m pip install -q --disable-pip-version-check -r requirements.txt
  echo "$want" > .venv/.requirements.sha256
fi

mkdir -p .ws/src
[ -L .ws/src/panda_sim ] || ln -sfn ../.. .ws/src/panda_sim
# the vendors' message packages (tools/vendor_msgs.py's table) under their own names
/usr/bin/python3 tools/vendor_msgs.py .ws/src
echo "setup: building the catkin workspace (.ws)"
(cd .ws && catkin_make -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=Release >/tmp/panda_sim_build.log 2>&1) \
  || { tail -40 /tmp/panda_sim_build.log; echo "setup: catkin_make failed (log: /tmp/panda_sim_build.log)"; exit 1; }
echo "setup: done"
