# Source this to use panda_sim from a shell: the workspace, the venv's python3 first on PATH
# (so '#!/usr/bin/env python3' nodes find pybullet), and a loopback-only ROS network.
_PANDA_SIM_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
set +u
# shellcheck disable=SC1091
source "$_PANDA_SIM_ROOT/.ws/devel/setup.bash"
export PATH="$_PANDA_SIM_ROOT/.venv/bin:$PATH"
# loopback only, unless an address was chosen (ROS_IP or ROS_HOSTNAME; docs/safety_input.md)
[ -n "${ROS_IP:-}" ] || export ROS_HOSTNAME="${ROS_HOSTNAME:-localhost}"
export ROS_MASTER_URI="${ROS_MASTER_URI:-http://localhost:11311}"
export PYTHONDONTWRITEBYTECODE=1
# Debian's OpenBLAS (pthreads) keeps a worker thread spinning after each LAPACK call: a 1 kHz
# loop calling np.linalg would burn a second core for nothing.
export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"
