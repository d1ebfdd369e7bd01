"""A robot's heartbeats carry the progress its backend says (Nav2's feedback), never a backend's
bad numbers or its bug; `fleet status` shows what is left."""

from __future__ import annotations

import asyncio
import json
import math
import time
from types import SimpleNamespace

import pytest

from onsite.core.skills import Skill, SkillCall
from onsite.execution.backend import MAX_REMAINING, Progress
from onsite.fleet.wire import step_events
from onsite.fleet.wire.discovery import _step
from onsite.fleet.wire.protocol import RobotStatus, StepEvent
from onsite.fleet.wire.step_events import StepPublisher

CALL = SkillCall(skill=Skill.NAVIGATION, argument="kitchen")


class Recorded:
    """A session that keeps what its one publisher puts."""

    def __init__(self) -> None:
        self.put: list[StepEvent] = []
        self.session = SimpleNamespace(declare_publisher=lambda key: SimpleNamespace(
            put=lambda text: self.put.append(StepEvent.model_validate(json.loads(text)))))


def heartbeats(said: object, monkeypatch: pytest.MonkeyPatch, beats: int = 3) -> list[StepEvent]:
    """The progress events of a navigation whose backend's ``progress()`` is ``said``."""
    monkeypatch.setattr(step_events, "PROGRESS_EVERY", 0.01)
    bridge = Recorded()
    info = SimpleNamespace(robot="robot1", expected={Skill.NAVIGATION: 100.0})
    publisher = StepPublisher(bridge, "onsite/f/robot/robot1/events", info)  # type: ignore[arg-type]
    publisher.declare()

    async def run() -> None:
        ticker = asyncio.create_task(publisher.tick("c1", CALL, time.time(), said))  # type: ignore[arg-type]
        while len(bridge.put) < beats:
            await asyncio.sleep(0.005)
        ticker.cancel()

    asyncio.run(run())
    return bridge.put


def test_heartbeats_carry_the_fraction_seconds_and_metres_the_backend_says(
        monkeypatch: pytest.MonkeyPatch) -> None:
    events = heartbeats(lambda: Progress(done=0.4, remaining=3.0, distance=1.5), monkeypatch)
    assert {(e.progress, e.remaining, e.distance) for e in events} == {(0.4, 3.0, 1.5)}


def fail() -> Progress:
    raise RuntimeError("driver bug")


@pytest.mark.parametrize("said", [fail, lambda: "halfway", Progress])
def test_a_backend_that_says_nothing_or_fails_still_beats_on_the_expected_time(
        said: object, monkeypatch: pytest.MonkeyPatch) -> None:
    events = heartbeats(said, monkeypatch)
    assert len(events) == 3 and all(e.phase == "progress" for e in events)
    assert all(e.remaining is None and e.distance is None for e in events)
    assert all(0 <= e.progress < 0.99 for e in events)  # the time since the start over 100 s


@pytest.mark.parametrize("bad", [math.nan, math.inf, -1.0, MAX_REMAINING * 2, True, "3"])
def test_a_robots_number_out_of_range_is_not_taken(bad: object) -> None:
    said = Progress.said(bad, bad, bad)  # type: ignore[arg-type]
    assert said == Progress()
    assert Progress.said(0.25, 12.0, 3.5) == Progress(0.25, 12.0, 3.5)


def test_fleet_status_shows_what_is_left_of_the_call_in_progress() -> None:
    busy = RobotStatus(robot="robot1", busy=True, call=CALL, remaining=12.4, distance=3.44)
    assert _step(busy) == f"{CALL} (12 s, 3.4 m left)"
    assert _step(RobotStatus(robot="robot1", busy=True, call=CALL, distance=2.0)) == f"{CALL} (2.0 m left)"
    assert _step(RobotStatus(robot="robot1", busy=True, call=CALL)) == str(CALL)
    assert _step(RobotStatus(robot="robot1")) == "idle"
