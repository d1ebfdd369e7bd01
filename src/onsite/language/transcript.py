"""The transcript: every request and response as one JSON line, so a user sees what was said."""

from __future__ import annotations

import json
import threading
from datetime import UTC, datetime
from pathlib import Path

from onsite import files
from onsite.core.documents import JsonObject
from onsite.errors import UsageError


class Transcript:
    """Appends one JSON object per model call to a JSONL file (created with its folder)."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self._lock = threading.Lock()

    def write(self, record: JsonObject) -> None:
        """Append ``record`` stamped with the current UTC time (a symbolic link is refused;
        characters UTF-8 cannot hold, like lone surrogates, are written as ``?``)."""
        line = json.dumps({"time": _now(), **record}, ensure_ascii=False) + "\n"
        line = line.encode("utf-8", "replace").decode("utf-8")
        with self._lock:
            try:
                with files.open_append(self.path, "transcript", "transcript") as out:
                    out.write(line)
            except OSError as err:  # opening is a UsageError already; this is writing
                raise UsageError(f"cannot write the transcript {self.path}: "
                                 f"{err.strerror or err}; choose another file",
                                 param="transcript") from None


def read_transcript(path: Path) -> list[JsonObject]:
    """The records of a transcript file, in call order."""
    lines = Path(path).read_text(encoding="utf-8").splitlines()
    return [json.loads(line) for line in lines if line.strip()]


def _now() -> str:
    """The current time as an ISO-8601 UTC string."""
    return datetime.now(UTC).isoformat(timespec="milliseconds")
