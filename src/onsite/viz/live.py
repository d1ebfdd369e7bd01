"""A live view: the recording's channels served over Foxglove's WebSocket protocol as a run unfolds.

The messages are the same as in a recording (``run_messages``); only the sink differs. The
server listens on 127.0.0.1 unless told otherwise.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from types import TracebackType

from onsite.errors import UsageError
from onsite.viz.channels import run_messages
from onsite.viz.record import Channels, publish_scene
from onsite.viz.replay import Replay
from onsite.viz.sdk import foxglove, websocket

log = logging.getLogger(__name__)

DEFAULT_PORT = 8765  # Foxglove's default for a WebSocket connection
REFRESH = 2.0  # seconds between repeats of the scene, for clients that join late


class LiveServer:
    """A Foxglove WebSocket server and the channels it serves; ``open`` starts it."""

    def __init__(self, port: int = DEFAULT_PORT, host: str = "127.0.0.1"):
        self.port, self.host = port, host
        self.context = foxglove.Context()
        self.channels = Channels(self.context)
        self._server: websocket.WebSocketServer | None = None

    def open(self) -> int:
        """Start serving; returns the port (useful with port 0)."""
        try:
            self._server = foxglove.start_server(name="onsite", host=self.host, port=self.port,
                                                 context=self.context)
        except (RuntimeError, OSError) as err:
            raise UsageError(f"cannot serve Foxglove on {self.host}:{self.port} ({err}); "
                             "give another port") from err
        self.port = self._server.port
        log.info("serving Foxglove on ws://%s:%d", self.host, self.port)
        return self.port

    def subscribed(self) -> bool:
        """Whether a client listens to any channel."""
        return any(ch.has_sinks() for ch in self.channels.made.values())

    def close(self) -> None:
        if self._server is not None:
            self._server.stop()
            self._server = None

    def __enter__(self) -> LiveServer:
        self.open()
        return self

    def __exit__(self, kind: type[BaseException] | None, err: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()


def wait_for_client(server: LiveServer, timeout: float, poll: float = 0.05) -> bool:
    """Wait up to ``timeout`` seconds (real time) until a client subscribes (and a moment more,
    for the rest of the channels it asked for at once)."""
    end = time.monotonic() + timeout
    while not server.subscribed():
        if time.monotonic() >= end:
            return False
        time.sleep(poll)
    time.sleep(4 * poll)
    return True


def stream(replay: Replay, server: LiveServer, *, client_timeout: float = 0.0,
           clock: Callable[[], float] = time.time,
           sleep: Callable[[float], None] = time.sleep) -> dict[str, int]:
    """Play a replay to the server in real time from now; returns messages per topic.

    Channels are advertised first; with ``client_timeout`` the run starts once a client
    subscribes (or the timeout passes). The scene is repeated every few seconds.
    """
    for m in run_messages(replay):
        server.channels.declare(m)
    if client_timeout > 0 and not wait_for_client(server, client_timeout):
        log.info("no Foxglove client subscribed within %.0f s; playing anyway", client_timeout)
    origin = last_scene = clock()
    for m in run_messages(replay, origin):
        while (wait := m.time - clock()) > 0:
            sleep(min(wait, REFRESH))
            if clock() - last_scene >= REFRESH:
                last_scene = clock()
                publish_scene(replay, server.channels, last_scene)
        server.channels.log(m)
    return dict(server.channels.counts)
