"""Network namespaces joined by veth links, made and removed by a test (Linux, root).

:class:`NamespaceLab` makes namespaces ``<prefix>-<name>`` and point-to-point veth links with
addresses of 10.254.0.0/16 that exist only inside the lab (the host end of a host link
included, removed with it). Deleting a namespace deletes its veth ends, so :meth:`close`
leaves nothing behind even after a failed test.
"""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import dataclass, field

IP = "/usr/sbin/ip" if os.path.exists("/usr/sbin/ip") else "ip"


def _ip(*args: str, netns: str | None = None) -> None:
    command = [IP, *(["-n", netns] if netns else []), *args]
    result = subprocess.run(command, capture_output=True, text=True, check=False)
    if result.returncode != 0:
        raise RuntimeError(f"{' '.join(command)}: {result.stderr.strip()}")


def why_no_namespaces() -> str | None:
    """None when this machine lets us make namespaces, else the reason (for pytest.skip)."""
    if not sys.platform.startswith("linux"):
        return "network namespaces are Linux only"
    if os.geteuid() != 0:
        return "making network namespaces needs root (ip netns add)"
    probe = f"hxprobe{os.getpid()}"
    try:
        _ip("netns", "add", probe)
    except (RuntimeError, FileNotFoundError) as exc:
        return f"cannot make a network namespace here: {exc}"
    _ip("netns", "del", probe)
    return None


def lab_namespaces() -> list[str]:
    """The names of the network namespaces that exist now."""
    result = subprocess.run([IP, "netns", "list"], capture_output=True, text=True, check=False)
    return [line.split()[0] for line in result.stdout.splitlines() if line.strip()]


@dataclass
class Link:
    """One veth pair: ``a`` in namespace ``ns_a`` (None: the host), ``b`` in ``ns_b``."""

    dev_a: str
    ns_a: str | None
    addr_a: str
    dev_b: str
    ns_b: str
    addr_b: str


@dataclass
class NamespaceLab:
    prefix: str = field(default_factory=lambda: f"hx{os.getpid() % 100000}")
    namespaces: list[str] = field(default_factory=list)
    links: list[Link] = field(default_factory=list)

    def ns(self, name: str) -> str:
        return f"{self.prefix}-{name}"

    def add(self, name: str) -> str:
        ns = self.ns(name)
        _ip("netns", "add", ns)
        self.namespaces.append(ns)
        _ip("link", "set", "lo", "up", netns=ns)
        return ns

    def link(self, a: str | None, b: str, subnet: int) -> Link:
        """A veth pair between namespace ``a`` (None: the host) and ``b`` on 10.254.<subnet>.0/24
        (``a`` gets .1, ``b`` .2)."""
        dev_a, dev_b = f"{self.prefix}{subnet}a", f"{self.prefix}{subnet}b"
        _ip("link", "add", dev_a, "type", "veth", "peer", "name", dev_b)
        link = Link(dev_a, a and self.ns(a), f"10.254.{subnet}.1", dev_b, self.ns(b),
                    f"10.254.{subnet}.2")  # fmt: skip
        self.links.append(link)
        if link.ns_a is not None:
            _ip("link", "set", dev_a, "netns", link.ns_a)
        _ip("link", "set", dev_b, "netns", link.ns_b)
        for dev, ns, addr in ((dev_a, link.ns_a, link.addr_a), (dev_b, link.ns_b, link.addr_b)):
            _ip("addr", "add", f"{addr}/24", "dev", dev, netns=ns)
            _ip("link", "set", dev, "up", netns=ns)
        return link

    def set_link(self, link: Link, up: bool) -> None:
        """Bring the ``a`` end of ``link`` down or up (its ``b`` end sees no carrier)."""
        _ip("link", "set", link.dev_a, "up" if up else "down", netns=link.ns_a)

    def exec_prefix(self, name: str) -> list[str]:
        """Arguments that run a command in namespace ``name`` (``ip netns exec <ns>``)."""
        return ["netns", "exec", self.ns(name)]

    def close(self) -> None:
        for link in self.links:
            if link.ns_a is None:  # the host end; gone with its peer's namespace, usually
                subprocess.run([IP, "link", "del", link.dev_a], capture_output=True, check=False)
        for ns in reversed(self.namespaces):
            subprocess.run([IP, "netns", "del", ns], capture_output=True, check=False)
        self.namespaces.clear()
        self.links.clear()
