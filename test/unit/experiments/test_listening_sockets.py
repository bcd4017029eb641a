"""panda_sim.experiments.listening_sockets: /proc/net/tcp{,6} parsing and the loopback test."""
import os
import socket

import pytest

from panda_sim.experiments.listening_sockets import (is_loopback, listening_sockets,
                                                     parse_proc_net_tcp, socket_inodes)

HEADER = ("  sl  local_address rem_address   st tx_queue rx_queue tr tm->when retrnsmt   uid  "
          "timeout inode\n")
TCP = HEADER + (
    "   0: 0100007F:2CA7 00000000:0000 0A 00000000:00000000 00:00000000 00000000     0        0 "
    "144576 1 00000000e91f771e 100 0 0 10 0\n"
    "   1: 00000000:07E8 00000000:0000 0A 00000000:00000000 00:00000000 00000000     0        0 "
    "1265 1 0000000012c0d10a 100 0 0 10 0\n"
    "   2: 0100007F:2CA7 0100007F:D2B4 01 00000000:00000000 00:00000000 00000000     0        0 "
    "150001 1 0000000012c0d10a 20 4 30 10 -1\n"   # ESTABLISHED: not a listener
    "   3: 0F02000A:1F90 00000000:0000 0A 00000000:00000000 00:00000000 00000000     0        0 "
    "777 1 0000000012c0d10a 100 0 0 10 0\n")
TCP6 = HEADER + (
    "   0: 00000000000000000000000001000000:2CA8 00000000000000000000000000000000:0000 0A "
    "00000000:00000000 00:00000000 00000000     0        0 2001 1 0000000000000000 100 0 0 10 0\n"
    "   1: 00000000000000000000000000000000:0016 00000000000000000000000000000000:0000 0A "
    "00000000:00000000 00:00000000 00000000     0        0 2002 1 0000000000000000 100 0 0 10 0\n"
    "   2: 0000000000000000FFFF00000100007F:2CA9 00000000000000000000000000000000:0000 0A "
    "00000000:00000000 00:00000000 00000000     0        0 2003 1 0000000000000000 100 0 0 10 0\n")


def test_ipv4_listeners_and_their_addresses():
    socks = parse_proc_net_tcp(TCP)
    assert [(s.address, s.port, s.inode) for s in socks] == [
        ("127.0.0.1", 11431, 144576), ("0.0.0.0", 2024, 1265), ("10.0.2.15", 8080, 777)]
    assert [s.loopback_only for s in socks] == [True, False, False]
    assert str(socks[0]) == "127.0.0.1:11431"


def test_ipv6_listeners_and_their_addresses():
    socks = parse_proc_net_tcp(TCP6, ipv6=True)
    assert [(s.address, s.port) for s in socks] == [("::1", 11432), ("::", 22),
                                                    ("::ffff:127.0.0.1", 11433)]
    assert [s.loopback_only for s in socks] == [True, False, True]
    assert str(socks[1]) == "[::]:22"


@pytest.mark.parametrize("address,loopback", [("127.0.0.1", True), ("127.1.2.3", True),
                                              ("::1", True), ("0.0.0.0", False), ("::", False),
                                              ("192.168.1.4", False), ("::ffff:10.0.0.1", False)])
def test_is_loopback(address, loopback):
    assert is_loopback(address) is loopback


def test_this_process_listening_on_loopback_and_on_all_interfaces():
    """Against the real /proc: two sockets of ours, one per kind, found with their bind."""
    local, anywhere = socket.socket(), socket.socket()
    try:
        local.bind(("127.0.0.1", 0))
        anywhere.bind(("0.0.0.0", 0))
        local.listen()
        anywhere.listen()
        pid = os.getpid()
        assert socket_inodes(pid)
        found = {s.port: s for s in listening_sockets([pid])[pid]}
        assert found[local.getsockname()[1]].loopback_only
        assert not found[anywhere.getsockname()[1]].loopback_only
    finally:
        local.close()
        anywhere.close()


def test_a_process_that_is_gone_has_no_sockets():
    assert listening_sockets([2 ** 22 + 12345]) == {2 ** 22 + 12345: []}
