"""Waiting for robots: the message names who is missing and whoever answered during the wait."""

from __future__ import annotations

import asyncio
from typing import Any

import pytest

from onsite.errors import UsageError
from onsite.fleet.wire.discovery import wait_for_robots
from onsite.fleet.wire.protocol import robot_key


class Flaky:
    """A bridge whose liveliness looks answer robot1, then nothing (a look that timed out)."""

    def __init__(self, answers: list[list[str]]) -> None:
        self.answers, self.looks = answers, 0

    async def get(self, key: str, *, liveliness: bool = False, timeout: float = 1.0) -> list[Any]:
        live = self.answers[min(self.looks, len(self.answers) - 1)]
        self.looks += 1
        return [(robot_key("f", r, "alive/i1"), b"") for r in live]


def test_a_robot_seen_in_an_earlier_look_is_named_live() -> None:
    bridge = Flaky([["robot1"], []])
    with pytest.raises(UsageError) as err:
        asyncio.run(wait_for_robots(bridge, "f", ["robot1", "robot9"], timeout=0.5))  # type: ignore[arg-type]
    # robot1 did not answer the last look, so it is still waited for, and named as seen
    assert "for robot(s) robot1, robot9; live during the wait: robot1;" in str(err.value)
    assert bridge.looks >= 2


def test_nobody_answering_says_none() -> None:
    with pytest.raises(UsageError, match="live during the wait: none;"):
        asyncio.run(wait_for_robots(Flaky([[]]), "f", 2, timeout=0.3))  # type: ignore[arg-type]
