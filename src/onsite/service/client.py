"""A client of the service's API (the standard library's urllib): JSON in, JSON out; an error
answer becomes one line (a usage error for a 4xx, an ``OnsiteError`` when the service cannot
be reached or fails)."""

from __future__ import annotations

import json
import ssl
import urllib.error
import urllib.request
from collections.abc import Iterator
from typing import Any

from onsite.errors import OnsiteError, UsageError

DEFAULT_URL = "http://127.0.0.1:8737"


class Client:
    """The API at ``url`` with ``token``; ``cafile`` trusts a service's own certificate."""

    def __init__(self, url: str, token: str, cafile: str | None = None, timeout: float = 30.0) -> None:
        if not url.startswith(("http://", "https://")):
            raise UsageError(f"{url}: give the service's address as http://HOST:PORT or "
                             "https://HOST:PORT", param="url")
        self.url, self.token, self.timeout = url.rstrip("/"), token, timeout
        self.context = ssl.create_default_context(cafile=cafile) if cafile else None

    def call(self, method: str, path: str, body: dict[str, Any] | None = None) -> Any:
        """One request; its JSON answer."""
        with self._open(method, path, body) as answer:
            return json.loads(answer.read() or b"null")

    def events(self) -> Iterator[dict[str, Any]]:
        """The event stream, subscribed at once, one event at a time (until the service closes it)."""
        return _events(self._open("GET", "/v1/events", None, timeout=None))

    def _open(self, method: str, path: str, body: dict[str, Any] | None,
              timeout: float | None = -1.0) -> Any:
        data = json.dumps(body).encode() if body is not None else None
        request = urllib.request.Request(self.url + path, data=data, method=method, headers={
            "Authorization": f"Bearer {self.token}", "Content-Type": "application/json"})
        try:
            return urllib.request.urlopen(request, timeout=self.timeout if timeout == -1.0 else timeout,
                                          context=self.context)
        except urllib.error.HTTPError as err:
            raise _refused(err) from None
        except (urllib.error.URLError, OSError) as err:
            why = getattr(err, "reason", err)
            raise OnsiteError(f"cannot reach the service at {self.url} ({why}): is onsite serve "
                              "running there?") from None


def _events(answer: Any) -> Iterator[dict[str, Any]]:
    with answer:
        for raw in answer:
            line = raw.decode("utf-8").rstrip("\n")
            if line.startswith("data: "):
                yield json.loads(line[6:])


def _refused(err: urllib.error.HTTPError) -> OnsiteError:
    try:
        said = json.loads(err.read()).get("error", "")
    except (ValueError, AttributeError, OSError):
        said = ""
    message = f"the service answered {err.code}: {said or err.reason}"
    return UsageError(message) if 400 <= err.code < 500 else OnsiteError(message)
