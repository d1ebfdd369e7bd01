"""The service's stream of events (tasks and robots): each subscriber has its own bounded queue;
a subscriber too slow to keep up loses its oldest events, never the service its memory."""

from __future__ import annotations

import asyncio
import contextlib
import time
from collections.abc import AsyncIterator
from typing import Any

QUEUE = 1000
"""Events kept per subscriber that has not read them yet."""


class Events:
    """Publish to every subscriber at once (on the service's event loop)."""

    def __init__(self) -> None:
        self._queues: set[asyncio.Queue[dict[str, Any]]] = set()
        self.published = 0

    def publish(self, kind: str, **data: Any) -> None:
        event = {"event": kind, "n": self.published, "time": round(time.time(), 3), **data}
        self.published += 1
        for q in self._queues:
            if q.full():
                with contextlib.suppress(asyncio.QueueEmpty):
                    q.get_nowait()
            q.put_nowait(event)

    @contextlib.asynccontextmanager
    async def subscribed(self) -> AsyncIterator[asyncio.Queue[dict[str, Any]]]:
        q: asyncio.Queue[dict[str, Any]] = asyncio.Queue(QUEUE)
        self._queues.add(q)
        try:
            yield q
        finally:
            self._queues.discard(q)

    @property
    def subscribers(self) -> int:
        return len(self._queues)
