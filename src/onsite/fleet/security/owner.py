"""The fleet's owner: whoever holds its token may reset the simulated world, nobody else.

The token is a random secret in ``<cache>/fleet/<name>.owner`` (0600, made by ``fleet up`` or by
the world when absent), or given as ``ONSITE_FLEET_OWNER`` (a world and a coordinator on two
machines share it that way). A reset carries it; the world refuses one without it, in one line.
A secure fleet's ACL adds that only the coordinator's certificate may ask at all.
"""

from __future__ import annotations

import hmac
import os
import secrets
from pathlib import Path

from onsite.cache_dirs import cache_dir
from onsite.errors import UsageError
from onsite.files import PRIVATE, create_once, write_atomic
from onsite.fleet.wire.protocol import WorldState, world_key
from onsite.fleet.wire.session import Bridge

OWNER_ENV = "ONSITE_FLEET_OWNER"
NOT_OWNER = "refused: only the fleet's owner may reset the world (its token is not in the request)"


def owner_path(fleet: str) -> Path:
    return cache_dir("fleet") / f"{fleet}.owner"


def owner_token(fleet: str) -> str:
    """The fleet's token as this machine knows it ("" when it knows none)."""
    given = os.environ.get(OWNER_ENV, "").strip()
    if given:
        return given
    try:
        return owner_path(fleet).read_text().strip()
    except OSError:
        return ""


def _write_new(path: Path, token: str, replace: bool) -> None:
    """Write ``token`` at ``path`` (0600) in one step; without ``replace``, only if it is absent
    (a concurrent maker's token wins)."""
    if replace:
        write_atomic(path, token, "fleet's owner token", mode=PRIVATE)
    else:
        create_once(path, token, "fleet's owner token")


def new_owner_token(fleet: str) -> str:
    """A fresh token for a fleet being started (``fleet up``); the older one no longer counts."""
    token = os.environ.get(OWNER_ENV, "").strip() or secrets.token_hex(16)
    _write_new(owner_path(fleet), token, replace=True)
    return token


def ensure_owner_token(fleet: str) -> str:
    """The fleet's token, made when this machine has none yet (the world's side)."""
    token = owner_token(fleet)
    if not token:
        _write_new(owner_path(fleet), secrets.token_hex(16), replace=False)
        token = owner_token(fleet)
    return token


def remove_owner_token(fleet: str) -> None:
    owner_path(fleet).unlink(missing_ok=True)


def check_owner(expected: str, given: str) -> None:
    """Raise PermissionError unless ``given`` is the owner's token (compared in constant time)."""
    if not expected or not hmac.compare_digest(expected.encode(), given.strip().encode()):
        raise PermissionError(NOT_OWNER)


async def reset_world(bridge: Bridge, fleet: str, timeout: float = 5.0) -> WorldState | None:
    """Put the simulated world back to its start, as its owner; None when no world answers,
    a usage error when the world refuses (not the owner)."""
    refusals: list[str] = []
    replies = await bridge.get(world_key(fleet, "reset"), payload=owner_token(fleet),
                               timeout=timeout, errors=refusals)
    if not replies and refusals:
        raise UsageError(f"fleet {fleet}: the world refused the reset ({refusals[0]}); run it where "
                         f"the fleet was started, or set {OWNER_ENV} to the fleet's token")
    if not replies:
        return None
    try:
        return WorldState.model_validate_json(replies[0][1])
    except ValueError as err:  # pydantic's ValidationError: a rogue's or another version's answer
        raise UsageError(f"fleet {fleet}: the world's answer to the reset is malformed "
                         f"({str(err).splitlines()[0]})") from err
