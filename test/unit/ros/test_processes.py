"""Child processes in their own groups: a free port, a master's environment (loopback only),
a child stopped by the first signal of the sequence it does not ignore, a master that never
came named (children of this test only, each stopped by it)."""
import signal
import socket
import subprocess
import sys

import pytest

from panda_sim.ros import processes

IGNORES_SIGINT = [sys.executable, "-c",
                  "import signal, time; signal.signal(signal.SIGINT, signal.SIG_IGN); "
                  "print('ready', flush=True); time.sleep(60)"]


def test_a_free_port_can_be_bound():
    port = processes.free_port()
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("localhost", port))


def test_the_masters_environment_is_loopback_only():
    env = processes.master_env(11999, base={"ROS_IP": "10.0.0.5", "PATH": "/bin"})
    assert env == {"ROS_MASTER_URI": "http://localhost:11999", "ROS_HOSTNAME": "localhost",
                   "PATH": "/bin"}


def _started():
    proc = processes.start(IGNORES_SIGINT, stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    return proc


def test_a_child_that_ignores_sigint_is_stopped_by_sigterm():
    proc = _started()
    try:
        processes.stop(proc, sequence=((signal.SIGINT, 0.3), (signal.SIGTERM, 10.0)))
        assert proc.returncode == -signal.SIGTERM
        assert processes.signal_group(proc, signal.SIGTERM) is False   # gone: left alone
    finally:
        processes.stop(proc)


def test_stop_all_signals_every_group_at_once():
    procs = [_started(), _started()]
    try:
        processes.stop_all(procs + [None], sequence=((signal.SIGINT, 0.3),
                                                     (signal.SIGKILL, 10.0)))
        assert [p.returncode for p in procs] == [-signal.SIGKILL] * 2
    finally:
        processes.stop_all(procs)


def test_waiting_for_a_master_whose_process_exited_fails_at_once():
    proc = processes.start([sys.executable, "-c", "pass"])
    proc.wait(10.0)
    uri = f"http://localhost:{processes.free_port()}"
    with pytest.raises(RuntimeError, match="exited"):
        processes.wait_master(uri, timeout_s=30.0, proc=proc)
    with pytest.raises(RuntimeError, match="no ROS master"):
        processes.wait_master(uri, timeout_s=0.3)
