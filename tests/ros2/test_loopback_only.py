"""Discovery stays on this machine: in a network namespace with loopback and one more link (an
address of its own, IPv6 off), a simulated ROS 2 robot and the ros2 backend find each other and
drive, and not one packet leaves by the other link."""

from __future__ import annotations

import json
import secrets
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
from netns import free_subnet, ip, unavailable
from ros2proc import HERE, Ros2Domain
from rosproc import wait_for_file

pytestmark = pytest.mark.xdist_group("ros2_netns")


@pytest.fixture
def namespace() -> Iterator[tuple[str, str]]:
    """A namespace with ``lo`` up and a veth end with an IPv4 address (IPv6 off); its names."""
    why = unavailable()
    if why is not None:
        pytest.skip(why)
    tag = secrets.token_hex(2)
    ns, inside, outside = f"onsr2{tag}", f"r2in{tag}", f"r2out{tag}"
    ip("netns", "add", ns)
    try:
        ip("link", "add", outside, "type", "veth", "peer", "name", inside)
        ip("link", "set", inside, "netns", ns)
        subprocess.run(["ip", "netns", "exec", ns, "sysctl", "-q", "-w",
                        f"net.ipv6.conf.{inside}.disable_ipv6=1"], check=True, timeout=10)
        ip("-n", ns, "addr", "add", f"10.231.{free_subnet()}.2/30", "dev", inside)
        for link in ("lo", inside):
            ip("-n", ns, "link", "set", link, "up")
        ip("link", "set", outside, "up")
        yield ns, inside
    finally:
        ip("link", "del", outside, check=False)
        ip("netns", "del", ns, check=False)


def sent(ns: str, link: str) -> int:
    """The packets ``link`` in ``ns`` has sent."""
    out = subprocess.run(["ip", "netns", "exec", ns, "cat", f"/sys/class/net/{link}/statistics/tx_packets"],
                         capture_output=True, text=True, check=True, timeout=10)
    return int(out.stdout)


def test_a_robot_and_its_backend_talk_over_loopback_only(namespace: tuple[str, str], tmp_path: Path,
                                                         ros2: Ros2Domain) -> None:
    ns, link = namespace
    domain = Ros2Domain(tmp_path, ros2.domain)
    inside = ["ip", "netns", "exec", ns, sys.executable]
    before = sent(ns, link)
    config = tmp_path / "robot1.yaml"
    sim = domain.start("sim", *inside, "-m", "onsite", "ros2", "sim-robot", "--robot", "robot1",
                       "--time-scale", "0.01", "--write-config", str(config))
    try:
        wait_for_file(config, sim)
        calls = [{"skill": "navigation", "argument": "kitchen"},
                 {"skill": "object_detection", "argument": "apple"}]
        out = subprocess.run([*inside, str(HERE / "drive.py"), "robot1", str(config), json.dumps(calls)],
                             capture_output=True, text=True, env=domain.env, timeout=60)
    finally:
        domain.stop()
    done = json.loads(out.stdout.strip().splitlines()[-1])
    assert [o["ok"] for o in done["outcomes"]] == [True, True], done
    assert sent(ns, link) == before  # discovery and data stayed on loopback
