"""The transcript: every request and response as one JSON line, so a user sees what was said."""

from __future__ import annotations

import json
import threading
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from onsite.errors import UsageError


class Transcript:
    """Appends one JSON object per model call to a JSONL file (created with its folder)."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self._lock = threading.Lock()

    def write(self, record: dict[str, Any]) -> None:
        """Append ``record`` stamped with the current UTC time."""
        line = json.dumps({"time": _now(), **record}, ensure_ascii=False)
        with self._lock:
            try:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                with self.path.open("a", encoding="utf-8", errors="replace") as out:
                    out.write(line + "\n")
            except OSError as err:
                raise UsageError(
                    f"cannot write the transcript {self.path}: {err.strerror}; choose another"
                    " file", param="transcript"
                ) from None


def read_transcript(path: Path) -> list[dict[str, Any]]:
    """The records of a transcript file, in call order."""
    lines = Path(path).read_text(encoding="utf-8").splitlines()
    return [json.loads(line) for line in lines if line.strip()]


def _now() -> str:
    """The current time as an ISO-8601 UTC string."""
    return datetime.now(UTC).isoformat(timespec="milliseconds")
