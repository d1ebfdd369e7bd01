"""``onsite serve``'s process: the task store, the scheduler on the household's fleet and the
HTTP API on uvicorn, in one event loop; SIGINT or SIGTERM stops it cleanly (each run in flight
stopped and its task queued again), SIGKILL leaves every task to be taken up at the next start.

It listens on 127.0.0.1 by default; any other address needs a TLS certificate and key.
"""

from __future__ import annotations

import asyncio
import contextlib
import ipaddress
import logging
import signal
import socket
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

from onsite.errors import UsageError
from onsite.service.events import Events
from onsite.service.household import Household, Lookout
from onsite.service.planning import Planners
from onsite.service.scheduler import Scheduler
from onsite.service.store import TaskStore
from onsite.service.token import service_token, token_path

log = logging.getLogger(__name__)
DEFAULT_PORT = 8737
DATABASE = "tasks.sqlite3"


@dataclass(frozen=True)
class Listen:
    """Where the API listens, and its TLS certificate and key (both or neither)."""

    host: str = "127.0.0.1"
    port: int = DEFAULT_PORT
    cert: Path | None = None
    key: Path | None = None

    def check(self) -> Listen:
        """Refuse another address than this machine's without TLS, or half a TLS pair."""
        if (self.cert is None) != (self.key is None):
            raise UsageError("TLS needs both a certificate and its key: give --tls-cert FILE and "
                             "--tls-key FILE", param="tls_cert")
        for path in (self.cert, self.key):
            if path is not None and not path.is_file():
                raise UsageError(f"{path}: no such file (a PEM certificate or key)", param="tls_cert")
        if not loopback(self.host) and self.cert is None:
            raise UsageError(f"listening on {self.host} lets other machines in: give a TLS "
                             "certificate and key (--tls-cert, --tls-key), or listen on 127.0.0.1",
                             param="host")
        self._bindable()
        return self

    def _bindable(self) -> None:
        """Refuse an address already in use (or not this machine's) before anything starts."""
        try:
            family = socket.AF_INET6 if ":" in self.host else socket.AF_INET
            with socket.socket(family, socket.SOCK_STREAM) as s:
                s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
                s.bind((self.host, self.port))
        except OSError as err:
            raise UsageError(f"cannot listen on {self.host}:{self.port} ({err.strerror or err}): "
                             "give another --port, or stop what listens there", param="port") from None

    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"{'https' if self.cert else 'http'}://{host}:{self.port}"


def loopback(host: str) -> bool:
    """Whether ``host`` is this machine only (``localhost`` or a loopback address)."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def open_store(data: Path) -> TaskStore:
    """The task database in ``data`` (refused in one line if it is not one this onsite reads)."""
    return TaskStore(data / DATABASE)


def serve(store: TaskStore, household: Household, planners: Planners, listen: Listen, data: Path,
          say: Callable[[str], None]) -> None:
    """Serve until SIGINT or SIGTERM; ``say`` gets the address (and the token, the first time)."""
    token, made = service_token(data)
    lines = [f"onsite serve: {listen.url}/ on fleet {household.name}; tasks in {store.path}"]
    if made:
        lines += [f"token (shown once; kept in {token_path(data)}, 0600): {token}",
                  f"page: {listen.url}/#token={token}"]
    else:
        lines.append(f"token: in {token_path(data)}")

    def started() -> None:
        for line in lines:
            say(line)

    asyncio.run(_serve(store, household, planners, listen, data, token, started))


async def _serve(store: TaskStore, household: Household, planners: Planners, listen: Listen,
                 data: Path, token: str, started: Callable[[], None]) -> None:
    import uvicorn

    from onsite.service.api import BodyLimit, Service, make_app

    events, lookout = Events(), Lookout(household)
    journals = data / "journals"
    journals.mkdir(parents=True, exist_ok=True)
    scheduler = Scheduler(store, household, lookout, planners, events, journals)
    app = make_app(Service(store, scheduler, lookout, events, token, household.name))
    config = uvicorn.Config(BodyLimit(app), host=listen.host, port=listen.port, log_level="warning",
                            ssl_certfile=listen.cert, ssl_keyfile=listen.key, lifespan="off",
                            timeout_graceful_shutdown=2, access_log=False)
    server = _Server(config)
    await scheduler.start()
    try:
        serving = asyncio.create_task(server.serve())
        while not server.started and not serving.done():
            await asyncio.sleep(0.02)
        if server.started:
            started()
        with contextlib.suppress(SystemExit):  # uvicorn exits when it cannot bind
            await serving
        if not server.started:
            raise UsageError(f"cannot listen on {listen.host}:{listen.port} (in use, or not an "
                             "address of this machine): give another --port or --host", param="port")
    finally:
        await scheduler.close()
        lookout.close()


class _Server:
    """uvicorn's server, its signals taken on the running loop and not raised again after the
    clean stop (so the service's own cleanup runs)."""

    def __init__(self, config: object) -> None:
        import uvicorn

        class Server(uvicorn.Server):
            @contextlib.contextmanager
            def capture_signals(self) -> Iterator[None]:
                loop = asyncio.get_running_loop()
                for sig in (signal.SIGINT, signal.SIGTERM):
                    loop.add_signal_handler(sig, self.handle_exit, sig, None)
                try:
                    yield
                finally:
                    for sig in (signal.SIGINT, signal.SIGTERM):
                        loop.remove_signal_handler(sig)

        self.server = Server(config)  # type: ignore[arg-type]

    @property
    def started(self) -> bool:
        return bool(self.server.started)

    async def serve(self) -> None:
        await self.server.serve()
