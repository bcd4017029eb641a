"""Which TCP ports a set of processes listens on, and on which address (Linux /proc; no ROS).

ROS 1 has no authentication: whoever can reach a node's XML-RPC or TCPROS port can command
the arm. :func:`listening_sockets` reads ``/proc/net/tcp`` and ``/proc/net/tcp6`` (sockets in
state LISTEN) and maps each socket's inode to the processes holding it through
``/proc/<pid>/fd``; :func:`is_loopback` tells a loopback-only bind (127.0.0.0/8, ::1, an
IPv4-mapped 127.x) from one reachable from other machines (0.0.0.0, ::, any real address).

The parsers take the files' text, so they are unit-tested without a running graph.
"""
import ipaddress
import os
import socket
import struct
from dataclasses import dataclass

#: /proc/net/tcp state column for LISTEN.
TCP_LISTEN = "0A"


@dataclass(frozen=True)
class ListeningSocket:
    address: str   # textual IP, e.g. "127.0.0.1", "0.0.0.0", "::"
    port: int
    inode: int
    ipv6: bool

    @property
    def loopback_only(self):
        return is_loopback(self.address)

    def __str__(self):
        host = f"[{self.address}]" if self.ipv6 else self.address
        return f"{host}:{self.port}"


def _hex_to_ip(hex_addr, ipv6):
    """/proc/net/tcp{,6} addresses: 32-bit words in host byte order (little-endian on x86)."""
    raw = bytes.fromhex(hex_addr)
    words = struct.unpack("<" + "I" * (len(raw) // 4), raw)
    packed = struct.pack(">" + "I" * len(words), *words)
    return socket.inet_ntop(socket.AF_INET6 if ipv6 else socket.AF_INET, packed)


def parse_proc_net_tcp(text, ipv6=False):
    """The LISTEN sockets of one ``/proc/net/tcp`` (or ``tcp6``) file's text."""
    out = []
    for line in text.splitlines()[1:]:
        fields = line.split()
        if len(fields) < 10 or fields[3] != TCP_LISTEN:
            continue
        addr_hex, port_hex = fields[1].split(":")
        out.append(ListeningSocket(_hex_to_ip(addr_hex, ipv6), int(port_hex, 16),
                                   int(fields[9]), ipv6))
    return out


def is_loopback(address):
    """True for 127.0.0.0/8, ::1 and ::ffff:127.x: reachable from this machine only."""
    ip = ipaddress.ip_address(address)
    if isinstance(ip, ipaddress.IPv6Address) and ip.ipv4_mapped is not None:
        ip = ip.ipv4_mapped
    return ip.is_loopback


def socket_inodes(pid, proc="/proc"):
    """The socket inodes process ``pid`` holds open (empty if it is gone or not ours)."""
    fd_dir = os.path.join(proc, str(pid), "fd")
    out = set()
    try:
        names = os.listdir(fd_dir)
    except OSError:
        return out
    for name in names:
        try:
            target = os.readlink(os.path.join(fd_dir, name))
        except OSError:
            continue
        if target.startswith("socket:["):
            out.add(int(target[len("socket:["):-1]))
    return out


def listening_sockets(pids, proc="/proc"):
    """``{pid: [ListeningSocket, ...]}`` for each pid in ``pids`` (sorted by port)."""
    sockets = []
    for name, v6 in (("tcp", False), ("tcp6", True)):
        try:
            with open(os.path.join(proc, "net", name)) as f:
                sockets.extend(parse_proc_net_tcp(f.read(), ipv6=v6))
        except OSError:
            continue
    by_inode = {s.inode: s for s in sockets}
    out = {}
    for pid in pids:
        held = socket_inodes(pid, proc)
        out[pid] = sorted((by_inode[i] for i in held if i in by_inode),
                          key=lambda s: (s.port, s.ipv6))
    return out
