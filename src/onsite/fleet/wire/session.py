"""Zenoh sessions for the fleet: safe configuration and asyncio bridges over Zenoh's callbacks.

Defaults never leave the machine: explicit ``tcp/127.0.0.1:PORT`` endpoints, multicast scouting
off. A process that listens runs in Zenoh's router mode (the hub the others connect to); one
that connects runs in client mode: every message goes through the hub. A plain fleet whose
processes all reach each other (one machine) may link them directly instead (``links="direct"``:
Zenoh's peer mode, a clique the hub introduces by gossip): a call then costs one hop instead of
two, but the links grow as N squared. ``--zenoh-config FILE`` starts from the user's own file (TLS,
access control, routers); explicit ``--connect``/``--listen`` still override its endpoints, and
onsite's liveness settings (the 2 s lease, multicast scouting off) are applied on top of it.
Zenoh is imported lazily, so importing this module is cheap.
"""

from __future__ import annotations

import asyncio
import json
import logging
import re
import socket
import time
from collections.abc import Awaitable, Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from onsite.core.documents import JsonObject
from onsite.errors import UsageError

if TYPE_CHECKING:
    import zenoh

log = logging.getLogger(__name__)

DEFAULT_FLEET = "default"
DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"
_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")

LEASE_MS = 2000
"""Transport lease: a hung peer (SIGSTOP, cable cut) is dropped, its tokens lost, within it."""
LIVENESS: JsonObject = {"transport/link/tx/lease": LEASE_MS, "scouting/multicast/enabled": False}
"""onsite's settings, applied on top of any user's file: liveness you can rely on, no multicast."""

Links = Literal["hub", "direct"]
"""How a connecting process reaches the others: through the hub, or linked to each directly."""
DIRECT_MAX_ROBOTS = 16
"""The largest fleet ``fleet up`` links directly by default: a clique of N processes holds N^2 / 2
links (96 robots linked directly: 120 MB per robot, load average 150 on 2 cores as they started)."""


@dataclass(frozen=True)
class Endpoints:
    """Where a process connects or listens, and an optional Zenoh configuration file."""

    connect: tuple[str, ...] = ()
    listen: tuple[str, ...] = ()
    config_file: Path | None = None
    router: bool = False
    """Router mode even without ``listen`` (a router whose endpoints come from the file)."""
    links: Links = "hub"
    """``direct``: Zenoh's peer mode, linked to every other process of the fleet (which must all
    reach each other: Zenoh routes nothing between peers); only without a config file, whose
    own mode stands (a secure fleet's router must see every message for its access control)."""

    @property
    def peer(self) -> bool:
        """Whether the session is a peer linked directly to the others (Zenoh's peer mode)."""
        return self.links == "direct" and self.config_file is None and not (self.listen or self.router)


def is_name(name: str) -> bool:
    """Whether ``name`` is one key chunk (a fleet or robot name), no wildcard in it."""
    return bool(_NAME.match(name))


def check_name(name: str, what: str, param: str | None = None) -> str:
    """A fleet or robot name is one key chunk: letters, digits, ``_ . -`` (no ``/ * $ ? #``)."""
    if not _NAME.match(name):
        raise UsageError(f"bad {what} {name!r}: use letters, digits, '_', '.' or '-' only",
                         param=param)
    return name


def check_endpoint(endpoint: str) -> str:
    """A Zenoh locator such as ``tcp/127.0.0.1:7447``; anything else is a usage error."""
    proto, _, rest = endpoint.partition("/")
    if not proto or not rest or ":" not in rest:
        raise UsageError(f"bad endpoint {endpoint!r}: use PROTOCOL/HOST:PORT, e.g. tcp/127.0.0.1:7447")
    return endpoint


def split_endpoints(values: list[str] | tuple[str, ...] | None) -> tuple[str, ...]:
    """Endpoints given repeated or comma-separated (``E1,E2``), each checked, in order."""
    out = [e.strip() for v in values or () for e in v.split(",") if e.strip()]
    return tuple(dict.fromkeys(check_endpoint(e) for e in out))


def zenoh_config(where: Endpoints) -> zenoh.Config:
    """A Zenoh config: router mode when listening, client mode when only connecting."""
    import zenoh

    if where.config_file is not None:
        if not where.config_file.is_file():
            raise UsageError(f"Zenoh config {where.config_file}: no such file", param="zenoh_config")
        try:
            conf = zenoh.Config.from_file(str(where.config_file))
        except Exception as err:  # zenoh raises its own error type for a bad file
            raise UsageError(f"Zenoh config {where.config_file}: {err}", param="zenoh_config") from err
        _warn_overridden(conf, where.config_file)
    else:
        conf = zenoh.Config()
    for key, value in LIVENESS.items():
        conf.insert_json5(key, json.dumps(value))
    if where.listen or where.router:
        conf.insert_json5("mode", json.dumps("router"))
        if where.listen or where.config_file is None:  # else: the file's own endpoints
            conf.insert_json5("listen/endpoints", json.dumps(list(where.listen)))
    elif where.peer:
        conf.insert_json5("mode", json.dumps("peer"))
        conf.insert_json5("listen/endpoints", json.dumps(facing(where.connect)))
        conf.insert_json5("scouting/gossip/autoconnect", json.dumps({"peer": ["router", "peer"]}))
    elif where.connect or where.config_file is None:
        conf.insert_json5("mode", json.dumps("client"))
        conf.insert_json5("listen/endpoints", "[]")
    if where.connect:
        conf.insert_json5("connect/endpoints", json.dumps(list(where.connect)))
    return conf


def locator(endpoint: str) -> tuple[str, str, str]:
    """``PROTOCOL/HOST:PORT`` as its protocol, host (no IPv6 brackets) and port."""
    proto, _, rest = endpoint.partition("/")
    host, _, port = rest.rpartition(":")
    return proto, host.strip("[]"), port


def on_loopback(endpoints: tuple[str, ...]) -> bool:
    """Whether every endpoint is on this machine's loopback (127.0.0.0/8, ::1, localhost)."""
    import ipaddress

    def local(e: str) -> bool:
        host = locator(e)[1]
        try:
            return host == "localhost" or ipaddress.ip_address(host).is_loopback
        except ValueError:
            return False
    return bool(endpoints) and all(local(e) for e in endpoints)


def facing(hubs: tuple[str, ...]) -> list[str]:
    """A free port on each local address the hubs are reached from (loopback for a hub on
    loopback): a peer listens only where the fleet's other processes can reach it."""
    out: list[str] = []
    for hub in hubs:
        proto, host, port = locator(hub)
        try:
            with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET,
                               socket.SOCK_DGRAM) as probe:
                probe.connect((host, int(port or 0)))  # UDP: no packet sent, only a route
                local = probe.getsockname()[0]
        except (OSError, ValueError):
            continue  # an unresolvable hub: no direct links toward it
        out.append(f"{proto}/{f'[{local}]' if ':' in local else local}:0")
    return list(dict.fromkeys(out))


def _warn_overridden(conf: zenoh.Config, source: Path) -> None:
    """One warning line naming the settings of the user's file that onsite's replace.

    A setting counts as the file's when it differs from Zenoh's default (Zenoh cannot tell an
    explicit default from an absent key).
    """
    import zenoh

    default = zenoh.Config()
    changed = [f"{key} {conf.get_json(key)} -> {json.dumps(ours)}" for key, ours in LIVENESS.items()
               if json.loads(conf.get_json(key)) not in (json.loads(default.get_json(key)), ours)]
    if changed:
        log.warning("Zenoh config %s: onsite's liveness settings replace yours: %s", source,
                    "; ".join(changed))


def open_session(where: Endpoints) -> zenoh.Session:
    """Open a Zenoh session; a hub that cannot be reached or bound is a usage error."""
    import zenoh

    try:
        return zenoh.open(zenoh_config(where))
    except zenoh.ZError as err:
        target = ", ".join(where.listen or where.connect) or "the configured endpoints"
        if where.listen:
            raise UsageError(f"cannot listen on {target} ({_reason(err)}): is another fleet's hub "
                             "there? give another endpoint", param="listen") from err
        raise UsageError(f"cannot connect to {target} ({_reason(err)}): start the fleet (onsite "
                         "fleet up) or give the endpoint its hub listens on", param="connect") from err


def _reason(err: Exception) -> str:
    """Zenoh's error message without its source location."""
    return str(err).split(" at /", 1)[0].strip().rstrip("!. ") or type(err).__name__


async def open_session_waiting(where: Endpoints, timeout: float = 30.0) -> zenoh.Session:
    """Open a session, retrying while the hub is not up yet (for up to ``timeout`` seconds)."""
    until = time.monotonic() + timeout
    while True:
        try:
            return open_session(where)
        except UsageError:
            if where.listen or time.monotonic() > until:
                raise
            await asyncio.sleep(0.25)


def close_session(session: Any) -> None:
    """Close a Zenoh session (its liveliness tokens drop at once for every peer)."""
    session.close()


def text(payload: Any) -> str:
    """A Zenoh payload (ZBytes or None) as text."""
    return payload.to_string() if payload is not None else ""


def _direct(fn: Callable[[Any], None]) -> Any:
    """A Zenoh callback run on Zenoh's own thread (no extra thread hop: ours only schedule)."""
    import zenoh

    return zenoh.handlers.Callback(fn, indirect=False)


class Bridge:
    """Runs Zenoh callbacks (Zenoh's threads) on one asyncio loop; ``direct``: its session is a
    peer linked directly to the fleet's other processes (``links="direct"``)."""

    def __init__(self, session: zenoh.Session, loop: asyncio.AbstractEventLoop,
                 direct: bool = False) -> None:
        self.session, self.loop, self.direct = session, loop, direct
        self._keep: list[Any] = []
        self._serving: set[asyncio.Task[None]] = set()

    def call(self, fn: Callable[..., Any], *args: Any) -> None:
        """Schedule ``fn(*args)`` on the loop from any thread (ignored once the loop closed)."""
        if not self.loop.is_closed():
            self.loop.call_soon_threadsafe(fn, *args)

    def queryable(self, key: str, handler: Callable[[Any], Awaitable[None]]) -> None:
        """Serve ``key``: each query is handed to ``handler`` on the loop, then finalized."""
        async def serve(query: Any) -> None:
            try:
                await handler(query)
            except Exception as err:
                log.warning("query on %s failed: %s", key, err)
                query.reply_err(str(err))
            finally:
                query.drop()

        def start(query: Any) -> None:  # on the loop: a task, kept until it ends
            task = self.loop.create_task(serve(query))
            self._serving.add(task)
            task.add_done_callback(self._serving.discard)

        def on_query(query: Any) -> None:  # no cross-thread future to resolve, unlike
            self.call(start, query)        # run_coroutine_threadsafe

        self._keep.append(self.session.declare_queryable(key, _direct(on_query)))

    def subscribe(self, key: str, fn: Callable[[Any], None], liveliness: bool = False) -> Any:
        """Call ``fn(sample)`` on the loop for every sample (or liveliness change) on ``key``."""
        def on_sample(sample: Any) -> None:
            self.call(fn, sample)

        if liveliness:
            sub = self.session.liveliness().declare_subscriber(key, _direct(on_sample), history=True)
        else:
            sub = self.session.declare_subscriber(key, _direct(on_sample))
        self._keep.append(sub)
        return sub

    def querier(self, key: str, timeout: float = 5.0) -> Any:
        """A declared querier for ``key`` (its routes kept: cheaper repeated queries, ``get(via=)``)."""
        import zenoh

        querier = self.session.declare_querier(key, timeout=timeout,
                                               consolidation=zenoh.ConsolidationMode.NONE)
        self._keep.append(querier)
        return querier

    def first_reply(self, querier: Any, payload: str) -> asyncio.Future[str | None]:
        """The first answer to a query ``via`` a querier of one replier, as soon as it arrives
        (not at the query's end: once answered, the end wakes nobody); None when the query ends
        unanswered (its replier's session ended or it restarted)."""
        import zenoh

        future: asyncio.Future[str | None] = self.loop.create_future()
        answered = False

        def settle(answer: str | None) -> None:
            if not future.done():
                future.set_result(answer)

        def on_reply(reply: Any) -> None:  # on Zenoh's thread
            nonlocal answered
            if reply.ok is not None and not answered:
                answered = True
                self.call(settle, text(reply.ok.payload))

        def on_done() -> None:
            if not answered:
                self.call(settle, None)

        querier.get(zenoh.handlers.Callback(on_reply, on_done, indirect=False), payload=payload)
        return future

    async def get(self, key: str, payload: str | None = None, timeout: float = 5.0,
                  liveliness: bool = False, via: Any = None, errors: list[str] | None = None,
                  repliers: set[str] | None = None) -> list[tuple[str, str]]:
        """Query ``key`` (or ``via`` a querier of it) and gather every reply as (key, text);
        error replies are skipped (their texts appended to ``errors`` when given); ``repliers``
        gathers the Zenoh ids of the sessions that answered."""
        import zenoh

        done: asyncio.Future[None] = self.loop.create_future()
        replies: list[tuple[str, str]] = []

        def on_reply(reply: Any) -> None:  # on Zenoh's thread: a list append needs no loop wakeup
            if repliers is not None and reply.replier_id is not None:
                repliers.add(str(reply.replier_id))
            if reply.ok is not None:
                replies.append((str(reply.ok.key_expr), text(reply.ok.payload)))
            else:
                if errors is not None:
                    errors.append(text(reply.err.payload))
                self.call(log.debug, "error reply on %s: %s", key, text(reply.err.payload))

        def finish() -> None:
            if not done.done():
                done.set_result(None)

        def on_done() -> None:
            self.call(finish)

        handler = zenoh.handlers.Callback(on_reply, on_done, indirect=False)
        if via is not None:
            via.get(handler, payload=payload)
        elif liveliness:
            self.session.liveliness().get(key, handler, timeout=timeout)
        else:
            self.session.get(key, handler, payload=payload, timeout=timeout,
                             consolidation=zenoh.ConsolidationMode.NONE)
        await done  # every reply was appended before Zenoh called on_done
        return replies

    async def linked(self, zids: set[str], timeout: float = 5.0) -> set[str]:
        """Wait until a direct session links to each of ``zids`` (peers meet by the hub's gossip,
        a moment after they join), for up to ``timeout`` s; the ones still reached only through
        a router. A session through the hub has no direct link to wait for."""
        if not self.direct:
            return set()
        until = time.monotonic() + timeout
        while True:
            info = self.session.info
            missing = zids - {str(z) for z in info.peers_zid()} - {str(z) for z in info.routers_zid()}
            if not missing or time.monotonic() > until:
                return missing
            await asyncio.sleep(0.05)

    def close(self) -> None:
        """Undeclare everything declared through the bridge."""
        for item in self._keep:
            try:
                item.undeclare()
            except Exception as err:
                log.debug("undeclare failed: %s", err)
        self._keep.clear()
