"""A secure fleet's folder: the CA, one certificate per process and one Zenoh config each.

``make_fleet_keys`` writes, in one folder::

    ca.crt, ca.key                 the fleet's CA (ca.key never leaves this machine)
    <name>.crt, <name>.key         coordinator, world, router, robot-<id> (keys 0600)
    router.json5                   mutual TLS on the router's endpoints + the ACL (``acl``)
    coordinator.json5, world.json5, robot-<id>.json5
                                   a client each: the router's endpoints, its own certificate

Each config embeds its certificates (base64), so one file is all a machine needs: copy
``robot-<id>.json5`` to robot ``id``'s computer and start it with ``--zenoh-config``. A config
holds a private key: it is written 0600 too. Existing certificates are kept (the CA too), the
configs are written anew (new robots, new endpoints).
"""

from __future__ import annotations

import base64
import json
from pathlib import Path

from onsite.core.documents import JsonObject
from onsite.errors import UsageError
from onsite.extras import require
from onsite.fleet.security.acl import access_control
from onsite.fleet.security.keys import (
    ROLES,
    Pem,
    common_name,
    load_pem,
    new_ca,
    new_leaf,
    robot_name,
    save_pem,
    write_private,
)
from onsite.fleet.wire.session import LEASE_MS, check_endpoint, check_name, split_endpoints


def config_path(folder: Path, name: str) -> Path:
    """The Zenoh config of ``name`` (``router``, ``coordinator``, ``world``, ``robot-<id>``)."""
    return folder / f"{name}.json5"


def robot_config(folder: Path, robot: str) -> Path:
    return config_path(folder, robot_name(robot))


def tls_endpoints(endpoints: list[str]) -> list[str]:
    """The endpoints as TLS locators (``tcp/H:P`` becomes ``tls/H:P``); others are refused."""
    out = []
    for e in endpoints:
        proto, _, rest = check_endpoint(e).partition("/")
        if proto not in ("tcp", "tls"):
            raise UsageError(f"a secure fleet's router listens on TLS: give tls/HOST:PORT, not {e}",
                             param="endpoint")
        out.append(f"tls/{rest}")
    return out


def _b64(data: bytes) -> str:
    return base64.b64encode(data).decode()


def _tls(ca: Pem, own: Pem, listen: bool, connect: bool) -> JsonObject:
    tls: JsonObject = {"root_ca_certificate_base64": _b64(ca.cert), "enable_mtls": True,
                           "verify_name_on_connect": True}
    for side, used in (("listen", listen), ("connect", connect)):
        if used:
            tls[f"{side}_certificate_base64"] = _b64(own.cert)
            tls[f"{side}_private_key_base64"] = _b64(own.key)
    return tls


def _base(mode: str, tls: JsonObject) -> JsonObject:
    """What every config of the fleet shares: onsite's lease, no multicast, its TLS."""
    return {"mode": mode, "scouting": {"multicast": {"enabled": False}},
            "transport": {"link": {"tx": {"lease": LEASE_MS}, "tls": tls}}}


def router_config(fleet: str, robots: list[str], endpoints: list[str], ca: Pem,
                  router: Pem) -> JsonObject:
    """The router: listens on ``endpoints`` (mutual TLS only), enforces the fleet's ACL."""
    conf = _base("router", _tls(ca, router, listen=True, connect=True))
    conf["listen"] = {"endpoints": endpoints}
    conf["access_control"] = access_control(fleet, robots)
    return conf


def client_config(endpoints: list[str], ca: Pem, own: Pem) -> JsonObject:
    """A client of the fleet's router(s), presenting its own certificate."""
    conf = _base("client", _tls(ca, own, listen=False, connect=True))
    conf["connect"] = {"endpoints": endpoints}
    conf["listen"] = {"endpoints": []}
    return conf


def _certificate(folder: Path, ca: Pem, name: str, hosts: list[str]) -> Pem:
    """``name``'s certificate, kept when it exists and names ``name``, else made anew."""
    pem = load_pem(folder, name)
    if pem is None or common_name(pem.cert) != name:
        pem = new_leaf(ca, name, hosts)
        save_pem(folder, name, pem)
    return pem


def make_fleet_keys(folder: Path, fleet: str, robots: list[str], endpoints: list[str],
                    hosts: list[str] | None = None) -> dict[str, Path]:
    """Write the fleet's CA, certificates and configs in ``folder``; returns each config by name.

    ``hosts`` are the names or addresses the router is reached by (127.0.0.1 and localhost are
    always in its certificate); ``endpoints`` are the router's, ``tls/HOST:PORT``.
    """
    require("cryptography", "secure", "making a fleet's keys")
    check_name(fleet, "fleet name", param="fleet")
    for r in robots:
        check_name(r, "robot id", param="robots")
    where = tls_endpoints(endpoints)
    folder.mkdir(parents=True, exist_ok=True)
    folder.chmod(0o700)
    ca = load_pem(folder, "ca")
    if ca is None:
        ca = new_ca(fleet)
        save_pem(folder, "ca", ca)
    router_hosts = [*(hosts or []), *(e.split("/", 1)[1].rsplit(":", 1)[0].strip("[]") for e in where)]
    pems = {name: _certificate(folder, ca, name, router_hosts if name == "router" else [])
            for name in [*ROLES, *(robot_name(r) for r in robots)]}
    configs = {name: (router_config(fleet, robots, where, ca, pem) if name == "router"
                      else client_config(where, ca, pem)) for name, pem in pems.items()}
    out = {}
    for name, conf in configs.items():
        write_private(config_path(folder, name), json.dumps(conf, indent=2).encode())
        out[name] = config_path(folder, name)
    return out


def default_keys(fleet: str) -> Path:
    """Where ``fleet up --secure`` keeps a fleet's keys: ``<cache>/fleet/<name>/keys``."""
    from onsite.cache_dirs import cache_dir

    return cache_dir("fleet") / fleet / "keys"


def secure_endpoint(endpoint: str) -> str:
    """The router endpoint(s) as TLS locators (the default loopback one on TLS)."""
    return ",".join(tls_endpoints(list(split_endpoints([endpoint]))))


def make_keys(folder: Path, fleet: str, robots: list[str], endpoint: str,
              hosts: list[str] | None = None) -> dict[str, Path]:
    """Write (or complete) the fleet's keys folder for these robots and router endpoint(s)."""
    return make_fleet_keys(folder, fleet, robots, secure_endpoint(endpoint).split(","), hosts)
