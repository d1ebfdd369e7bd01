"""The service's bearer token: made on the first start, kept 0600 beside its task database."""

from __future__ import annotations

import os
import secrets
from pathlib import Path

from onsite.cache_dirs import cache_dir
from onsite.errors import UsageError
from onsite.files import create_once

TOKEN_ENV = "ONSITE_SERVE_TOKEN"
"""A client's token when none is given (else the default token file is read)."""


def default_data() -> Path:
    """The service's folder: its task database, token and run journals (in the cache)."""
    return cache_dir("serve")


def token_path(data: Path) -> Path:
    return data / "token"


def service_token(data: Path) -> tuple[str, bool]:
    """The token (made when absent, 0600) and whether this call made it."""
    path = token_path(data)
    made = create_once(path, secrets.token_urlsafe(32) + "\n", "service token")
    return _read(path), made


def client_token(given: str | None, data: Path | None = None) -> str:
    """The token a client sends: given, else ``ONSITE_SERVE_TOKEN``, else the service's file."""
    token = (given or os.environ.get(TOKEN_ENV, "")).strip()
    if token:
        return token
    path = token_path(data or default_data())
    if not path.is_file():
        raise UsageError(f"no service token: give --token (printed when onsite serve first "
                         f"started), set {TOKEN_ENV}, or run where {path} is", param="token")
    return _read(path)


def _read(path: Path) -> str:
    try:
        token = path.read_text(encoding="utf-8").strip()
    except (OSError, UnicodeDecodeError) as err:
        raise UsageError(f"{path}: cannot read the service token ({err})", param="token") from None
    if not token:
        raise UsageError(f"{path}: the service token file is empty: remove it and start onsite "
                         "serve again to make a new one", param="token")
    return token
