"""Network namespaces for the fleet tests: each role on its own "machine", linked to the router's.

Every namespace is joined to the root namespace (where the router runs) by a veth pair on its own
/30 of 10.231.X.0/24; nothing is routed between namespaces, so all traffic crosses the router.
``Network.remove`` deletes every link and namespace it made, whatever state the test left.
"""

from __future__ import annotations

import os
import secrets
import shutil
import subprocess
from dataclasses import dataclass, field


def ip(*args: str, check: bool = True) -> subprocess.CompletedProcess[str]:
    """Run ``ip ARGS``; a failure raises with ip's own message."""
    out = subprocess.run(["ip", *args], capture_output=True, text=True, timeout=10)
    if check and out.returncode != 0:
        raise RuntimeError(f"ip {' '.join(args)}: {out.stderr.strip()}")
    return out


def unavailable() -> str | None:
    """Why network namespaces cannot be made here, or None when they can."""
    if shutil.which("ip") is None:
        return "no `ip` command (install iproute2)"
    if os.geteuid() != 0:
        return "network namespaces need root"
    probe = f"onsprobe{secrets.token_hex(3)}"
    made = ip("netns", "add", probe, check=False)
    if made.returncode != 0:
        return f"`ip netns add` fails here: {made.stderr.strip()}"
    ip("netns", "del", probe, check=False)
    return None


def free_subnet() -> int:
    """An X of 10.231.X.0/24 that no interface here uses (another test run may hold one)."""
    used = ip("-o", "addr").stdout
    free = [x for x in range(1, 255) if f"10.231.{x}." not in used]
    return free[secrets.randbelow(len(free))]


@dataclass
class Link:
    """One namespace and its veth pair: ``host`` (root side, the router's address) and ``addr``."""

    ns: str
    dev: str
    host: str
    addr: str


@dataclass
class Network:
    """Namespaces made for one test, each linked to the root namespace."""

    tag: str = field(default_factory=lambda: secrets.token_hex(2))
    subnet: int = field(default_factory=free_subnet)
    links: dict[str, Link] = field(default_factory=dict)

    def add(self, role: str) -> Link:
        """A namespace for ``role`` with a veth pair on the next /30."""
        i = len(self.links)
        link = Link(ns=f"onsite-{self.tag}-{role}", dev=f"o{self.tag}{i}h",
                    host=f"10.231.{self.subnet}.{4 * i + 1}", addr=f"10.231.{self.subnet}.{4 * i + 2}")
        self.links[role] = link
        peer = f"o{self.tag}{i}n"
        ip("netns", "add", link.ns)
        ip("link", "add", link.dev, "type", "veth", "peer", "name", peer)
        ip("link", "set", peer, "netns", link.ns)
        ip("addr", "add", f"{link.host}/30", "dev", link.dev)
        ip("link", "set", link.dev, "up")
        for cmd in (["addr", "add", f"{link.addr}/30", "dev", peer], ["link", "set", peer, "up"],
                    ["link", "set", "lo", "up"]):
            ip("-n", link.ns, *cmd)
        return link

    def cut(self, role: str, down: bool = True) -> None:
        """Cut (or restore) ``role``'s link, as a cable pulled out."""
        ip("link", "set", self.links[role].dev, "down" if down else "up")

    def remove(self) -> None:
        """Delete every link and namespace made (ignoring those already gone)."""
        for link in self.links.values():
            ip("link", "del", link.dev, check=False)
            ip("netns", "del", link.ns, check=False)
        self.links.clear()
