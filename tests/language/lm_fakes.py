"""Fake OpenAI-compatible servers for the backend tests: scripted answers, kept requests."""

from __future__ import annotations

import json
import socket
import threading
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any


def free_port() -> int:
    """A TCP port nobody listens on (right now)."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


@dataclass
class Canned:
    """One scripted HTTP answer of the fake server."""

    status: int = 200
    body: str | dict[str, Any] = field(default_factory=dict)
    content_type: str = "application/json"


def chat_body(text: str) -> dict[str, Any]:
    """A minimal OpenAI chat-completion body."""
    return {"id": "x", "object": "chat.completion", "created": 0, "model": "fake",
            "choices": [{"index": 0, "finish_reason": "stop",
                         "message": {"role": "assistant", "content": text}}],
            "usage": {"prompt_tokens": 3, "completion_tokens": 2, "total_tokens": 5}}


class FakeServer:
    """An HTTP server that answers from a script of canned replies and keeps the requests."""

    def __init__(self, answers: list[Canned]) -> None:
        self.answers = list(answers)
        self.requests: list[dict[str, Any]] = []
        self.headers: list[dict[str, str]] = []
        server = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self) -> None:
                length = int(self.headers.get("content-length", 0))
                server.requests.append(json.loads(self.rfile.read(length) or b"{}"))
                server.headers.append(dict(self.headers))
                answer = server.answers.pop(0) if server.answers else Canned(500, {})
                body = answer.body if isinstance(answer.body, str) else json.dumps(answer.body)
                self.send_response(answer.status)
                self.send_header("content-type", answer.content_type)
                self.send_header("content-length", str(len(body.encode())))
                self.end_headers()
                self.wfile.write(body.encode())

            def log_message(self, *args: Any) -> None:
                pass

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"
        threading.Thread(target=self.httpd.serve_forever, args=(0.05,), daemon=True).start()

    def close(self) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


class TricklingServer:
    """A server that sends its answer one byte at a time, every ``gap`` seconds, for ``limit``
    seconds at most; with ``headers_first`` the headers arrive at once and the body trickles.

    A per-read timeout longer than ``gap`` never fires against it; only a deadline on the
    whole call does. ``closed`` is set once the client has gone (a send failed).
    """

    def __init__(self, gap: float = 0.2, limit: float = 30.0, headers_first: bool = False) -> None:
        self.gap, self.limit, self.headers_first = gap, limit, headers_first
        self.closed = threading.Event()
        self.connections = 0
        self._listener = socket.socket()
        self._listener.bind(("127.0.0.1", 0))
        self._listener.listen(8)
        self._listener.settimeout(0.1)
        self._stop = threading.Event()
        self.url = f"http://127.0.0.1:{self._listener.getsockname()[1]}/v1"
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self) -> None:
        while not self._stop.is_set():
            try:
                conn, _ = self._listener.accept()
            except OSError:
                continue
            self.connections += 1
            threading.Thread(target=self._trickle, args=(conn,), daemon=True).start()

    def _trickle(self, conn: socket.socket) -> None:
        body = json.dumps(chat_body("x" * 2000)).encode()
        head = (b"HTTP/1.1 200 OK\r\ncontent-type: application/json\r\ncontent-length: "
                + str(len(body)).encode() + b"\r\n\r\n")
        conn.recv(65536)
        try:
            if self.headers_first:
                conn.sendall(head)
            for byte in (body if self.headers_first else head + body)[: int(self.limit / self.gap)]:
                if self._stop.wait(self.gap):
                    break
                conn.sendall(bytes([byte]))
        except OSError:
            self.closed.set()
        finally:
            conn.close()

    def close(self) -> None:
        self._stop.set()
        self._listener.close()
