"""The fleet's hub as its own process: a Zenoh session in router mode and nothing else.

No standalone Zenoh router installs from PyPI (``zenohd`` ships as a native binary only), so
``onsite fleet router`` opens a router-mode session with the ``eclipse-zenoh`` package: it
routes every key, holds no state of the fleet, and so the world or any robot can die without
taking the others down. Routers given each other's endpoints (``--connect``) form a mesh, and
processes given several routers fail over between them.
"""

from __future__ import annotations

import asyncio
import logging
from pathlib import Path

from onsite.errors import UsageError
from onsite.fleet.wire.session import Endpoints, close_session, open_session

log = logging.getLogger(__name__)


def router_endpoints(listen: tuple[str, ...], peers: tuple[str, ...],
                     config_file: Path | None = None) -> Endpoints:
    """A router listens on ``listen`` and connects to its peer routers ``peers``."""
    if not listen and config_file is None:
        raise UsageError("a router needs an endpoint to listen on, e.g. tcp/127.0.0.1:7447",
                         param="listen")
    return Endpoints(connect=peers, listen=listen, config_file=config_file, router=True)


async def run_router(where: Endpoints, stop: asyncio.Event | None = None) -> None:
    """Route the fleet's traffic until ``stop`` is set (or SIGTERM/SIGINT)."""
    from onsite.execution.stop import stop_on_signals

    session = open_session(where)
    log.info("router listening on %s", ", ".join(where.listen) or "the configured endpoints")
    try:
        await (stop or stop_on_signals()).wait()
    finally:
        close_session(session)
