"""A private ROS master and child processes, each in its own process group.

Used by reproduce, the benchmark and the tests: :func:`free_port` for a master nobody else
uses, :func:`start` (a child in a new session, so its whole group can be signalled),
:func:`stop` (SIGINT, then SIGTERM, then SIGKILL, to the group), :func:`wait_master` and
:class:`PrivateMaster` (roscore on a free port, the environment that points at it).

Imports no other panda_sim module (tools/benchmark.py loads it by path, beside another tree's
package). rosgraph is imported on use.
"""
import contextlib
import os
import signal
import socket
import subprocess
import time

#: the signals :func:`stop` sends in turn, with how long each may take (s)
STOP_SEQUENCE = ((signal.SIGINT, 20.0), (signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0))


def free_port():
    """A TCP port on localhost that nothing listens on (the OS's choice)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


def master_env(port, base=None):
    """``base`` (default os.environ) pointed at a master on localhost:``port``, loopback only."""
    env = dict(os.environ if base is None else base,
               ROS_MASTER_URI=f"http://localhost:{port}", ROS_HOSTNAME="localhost")
    env.pop("ROS_IP", None)
    return env


def start(args, env=None, log=None, **popen_kw):
    """``args`` as a child in its own session (its group is signalled by :func:`stop`).

    ``log``: an open file for stdout and stderr (None: inherited)."""
    out = dict(stdout=log, stderr=subprocess.STDOUT) if log is not None else {}
    popen_kw.setdefault("stdin", subprocess.DEVNULL)
    return subprocess.Popen(args, env=env, start_new_session=True, **out, **popen_kw)


def signal_group(proc, sig):
    """Send ``sig`` to ``proc``'s process group; False once it is gone."""
    if proc is None or proc.poll() is not None:
        return False
    try:
        os.killpg(proc.pid, sig)
    except ProcessLookupError:
        return False
    return True


def stop(proc, sequence=STOP_SEQUENCE):
    """Stop a child started by :func:`start` and its group: each signal of ``sequence`` in
    turn until it has exited. A child already gone is left alone."""
    for sig, wait_s in sequence:
        if not signal_group(proc, sig):
            return
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(wait_s)
            return


def stop_all(procs, sequence=STOP_SEQUENCE):
    """:func:`stop` for several children at once: each signal goes to every group still alive,
    then all are waited for (so N children take one timeout, not N)."""
    procs = [p for p in procs if p is not None]
    for sig, wait_s in sequence:
        alive = [p for p in procs if signal_group(p, sig)]
        if not alive:
            return
        deadline = time.monotonic() + wait_s
        for p in alive:
            with contextlib.suppress(subprocess.TimeoutExpired):
                p.wait(max(0.0, deadline - time.monotonic()))


def wait_master(uri, caller_id="/panda_sim_processes", timeout_s=60.0, proc=None):
    """The rosgraph.Master at ``uri`` once it answers; RuntimeError after ``timeout_s`` or as
    soon as ``proc`` (the process meant to start it) has exited."""
    import rosgraph
    master = rosgraph.Master(caller_id, master_uri=uri)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if master.is_online():
            return master
        if proc is not None and proc.poll() is not None:
            raise RuntimeError(f"the process meant to start the master at {uri} exited "
                               f"(code {proc.returncode})")
        time.sleep(0.2)
    raise RuntimeError(f"no ROS master at {uri} after {timeout_s:.0f} s")


class PrivateMaster:
    """``roscore`` on a free port, stopped on exit: ``with PrivateMaster() as m: m.env ...``."""

    def __init__(self, env=None, log=None, caller_id="/panda_sim_processes", timeout_s=60.0):
        self.port = free_port()
        self.uri = f"http://localhost:{self.port}"
        self.env = master_env(self.port, env)
        self._log, self._caller_id, self._timeout_s = log, caller_id, timeout_s
        self.proc = None
        self.master = None

    def start(self):
        self.proc = start(["roscore", "-p", str(self.port)], env=self.env, log=self._log)
        try:
            self.master = wait_master(self.uri, self._caller_id, self._timeout_s, self.proc)
        except BaseException:
            self.stop()
            raise
        return self

    def stop(self):
        stop(self.proc)

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()
