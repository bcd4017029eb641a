#!/usr/bin/env python3
"""Exposure of the running graph: every listening socket of every process, loopback or not.

ROS 1 has no authentication, so whoever reaches a node's port can command the arm. With
tools/env.sh (ROS_HOSTNAME=localhost) rosmaster, roslaunch and every rospy node bind their
XML-RPC and TCPROS servers to 127.0.0.1 (rosgraph.network.get_bind_address). roscpp's XML-RPC
server (XmlRpc++) always binds INADDR_ANY: rosout's and robot_state_publisher's (and RViz's)
XML-RPC ports listen on all interfaces whatever ROS_HOSTNAME says; their TCPROS servers follow
ROS_HOSTNAME. The test prints the table and fails if any other socket is reachable from outside.
"""
import os
import time
import unittest
import xmlrpc.client
from urllib.parse import urlparse

import rosgraph
import rospy
import rostest
from geometry_msgs.msg import PoseStamped

from panda_sim.experiments.listening_sockets import listening_sockets

#: The main job's nodes (launch/main.launch) and its rosout (exposure.test renames it: rostest
#: reserves the name /rosout and starts none).
EXPECTED_NODES = ("/panda_simulator", "/panda_controller", "/robot_state_publisher",
                  "/state_monitor", "/rosout_of_main_job")
CALLER = "/test_exposure"


def runtime(pid):
    """'rospy' for a Python process, 'roscpp' otherwise (rosout, robot_state_publisher, rviz)."""
    try:
        exe = os.path.basename(os.path.realpath(f"/proc/{pid}/exe"))
    except OSError:
        return "?"
    return "rospy" if exe.startswith("python") else "roscpp"


def graph_processes():
    """{pid: (name, runtime, XML-RPC port or None)}: the master, every node, and roslaunch
    (rostest's process, this test's parent)."""
    master = rosgraph.Master(CALLER)
    out = {master.getPid(): ("rosmaster", "rospy", urlparse(master.getUri()).port)}
    publishers, subscribers, services = master.getSystemState()
    nodes = {n for group in (publishers, subscribers, services) for _, ns in group for n in ns}
    for name in sorted(nodes):
        uri = master.lookupNode(name)
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid(CALLER)
        if code == 1:
            out[pid] = (name, runtime(pid), urlparse(uri).port)
    out.setdefault(os.getppid(), ("roslaunch (rostest)", runtime(os.getppid()), None))
    return out


class ExposureTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_exposure")
        # the graph runs: the controller publishes its goal once it has commanded the arm
        rospy.wait_for_message("/panda_controller/goal", PoseStamped, timeout=90)
        deadline = time.monotonic() + 30
        while True:
            cls.procs = graph_processes()
            names = {v[0] for v in cls.procs.values()}
            if all(n in names for n in EXPECTED_NODES) or time.monotonic() > deadline:
                break
            time.sleep(0.5)
        cls.sockets = listening_sockets(cls.procs)

    def test_a_every_node_of_the_main_job_is_listed(self):
        names = {v[0] for v in self.procs.values()}
        for n in EXPECTED_NODES + ("rosmaster",):
            self.assertIn(n, names)
        for pid, (name, _, xmlrpc_port) in self.procs.items():
            if xmlrpc_port is not None and name != "rosmaster":
                ports = [s.port for s in self.sockets[pid]]
                self.assertIn(xmlrpc_port, ports, f"{name}: its XML-RPC port is not listed")

    def test_b_only_roscpp_xmlrpc_servers_listen_beyond_loopback(self):
        print(f"\nROS_HOSTNAME={os.environ.get('ROS_HOSTNAME')!r} "
              f"ROS_IP={os.environ.get('ROS_IP')!r} ROS_MASTER_URI={rosgraph.get_master_uri()}")
        print(f"{'process':28s} {'pid':>7s} {'runtime':8s} {'socket':24s} {'role':9s} bound")
        exposed, unconfinable = [], []
        for pid, (name, rt, xmlrpc_port) in sorted(self.procs.items(), key=lambda kv: kv[1][0]):
            for s in self.sockets[pid]:
                if name == "rosmaster":   # rostest runs the master and roslaunch in-process
                    role = "master" if s.port == xmlrpc_port else "roslaunch"
                else:
                    role = "XML-RPC" if s.port == xmlrpc_port else "TCPROS"
                if s.loopback_only:
                    where = "loopback only"
                elif rt == "roscpp" and role == "XML-RPC":
                    where = "ALL INTERFACES (roscpp's XmlRpc++ cannot bind loopback)"
                    unconfinable.append(f"{name} {s}")
                else:
                    where = "ALL INTERFACES (could be loopback: a fault)"
                    exposed.append(f"{name} ({rt} {role}) {s}")
                print(f"{name:28s} {pid:7d} {rt:8s} {str(s):24s} {role:9s} {where}")
        print("cannot be confined by ROS_HOSTNAME (confine the graph with a network namespace "
              "or a firewall rule, docs/safety_input.md): " + (", ".join(unconfinable) or "none"))
        self.assertEqual(exposed, [], "sockets on all interfaces that ROS_HOSTNAME=localhost "
                         "(tools/env.sh) would have kept on loopback")


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "exposure", ExposureTest)
