"""Property tests: whatever a process on the network answers, and whatever is in a fleet's state
file, the coordinator gets a value or one line, never a traceback."""

from __future__ import annotations

import asyncio
import json
import logging
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from onsite.fleet.manage.state_file import StateFileError, load_state, read_state, state_path
from onsite.fleet.wire.protocol import ExecuteReply, RobotInfo, RobotStatus, robot_key
from onsite.fleet.wire.responders import _fencing, checked_answers, judge, parse_reply
from onsite.fleet.world.world_process import world_state

JSON = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=True) | st.text(max_size=20),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=12)
ANSWERS = st.one_of(
    st.text(max_size=200),
    JSON.map(json.dumps),
    st.builds(lambda d: json.dumps({"id": "c1", "outcome": d, "started": 0, "ended": 1}), JSON),
)
DEEP = "[" * 5000 + "]" * 5000


def _one_line(caplog: pytest.LogCaptureFixture) -> None:
    for record in caplog.records:
        assert "\n" not in record.getMessage() and record.exc_info is None


@settings(max_examples=150, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(ANSWERS)
@example(DEEP)
@example('{"id": "c1", "outcome": {"status": "succeeded"}, "started": "NaN", "ended": 1e400}')
def test_any_reply_to_a_call_is_a_reply_or_a_failed_call(caplog: pytest.LogCaptureFixture,
                                                         answer: str) -> None:
    caplog.clear()
    reply = parse_reply("robot1", "c1", answer)
    assert isinstance(reply, ExecuteReply) and reply.id == "c1"
    if not reply.outcome.ok:  # a bad answer halts the robot with its reason
        assert reply.outcome.reason
    _one_line(caplog)


@settings(max_examples=100, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(ANSWERS, min_size=2, max_size=3))
def test_two_real_answers_to_one_call_are_never_a_success(caplog: pytest.LogCaptureFixture,
                                                          answers: list[str]) -> None:
    caplog.clear()
    ok = ExecuteReply(id="c1", outcome={"status": "succeeded"}, started=0.0, ended=1.0)
    chosen = judge("robot1", "c1", [ok.model_dump_json(), *answers])
    assert chosen is not None
    reply = parse_reply("robot1", "c1", chosen)
    if not all(_fencing(a) for a in answers):  # a fenced incarnation's refusal is no responder
        assert not reply.outcome.ok and "ALARM" in (reply.outcome.reason or "")
    _one_line(caplog)


@settings(max_examples=100, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.tuples(st.sampled_from(["robot1", "robot2", "*", "../x"]), ANSWERS), max_size=4))
def test_any_answers_to_info_and_status_keep_only_well_formed_robots(
        caplog: pytest.LogCaptureFixture, replies: list[tuple[str, str]]) -> None:
    caplog.clear()
    keyed = [(robot_key("default", r, "info"), a) for r, a in replies]
    for model in (RobotInfo, RobotStatus):
        out = checked_answers(keyed, model.model_validate_json)
        assert all(isinstance(v, model) for v in out.values())
        assert all(sum(robot_key("default", r, "info") == k for k, _ in keyed) == 1 for r in out)
    _one_line(caplog)


class _Replies:
    """A bridge whose every query gets the given replies."""

    def __init__(self, replies: list[tuple[str, str]]) -> None:
        self.replies = replies

    async def get(self, key: str, **_: Any) -> list[tuple[str, str]]:
        return self.replies


@pytest.mark.parametrize(("replies", "said"), [
    ([("k", "not json")], "malformed world state"),
    ([("k", DEEP)], "malformed world state"),
    ([("k", "{}"), ("k", "{}")], "ALARM: 2 responders answered for the world"),
])
def test_a_world_state_that_cannot_be_trusted_is_not_used(
        caplog: pytest.LogCaptureFixture, replies: list[tuple[str, str]], said: str) -> None:
    with caplog.at_level(logging.WARNING):
        state = asyncio.run(world_state(_Replies(replies), "default"))  # type: ignore[arg-type]
    assert state is None
    assert [r.getMessage() for r in caplog.records if said in r.getMessage()]
    _one_line(caplog)


@settings(max_examples=100, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.one_of(st.binary(max_size=300), JSON.map(lambda v: json.dumps(v).encode()),
                 st.just(DEEP.encode()), st.just(b'{"fleet": "f", "endpoint": "e", "scenario": "s",'
                                                 b' "processes": [')))
def test_any_state_file_loads_or_is_reported_in_one_line(
        tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch,
        caplog: pytest.LogCaptureFixture, content: bytes) -> None:
    monkeypatch.setenv("ONSITE_CACHE_DIR", str(tmp_path_factory.mktemp("cache")))
    path: Path = state_path("f")
    path.write_bytes(content)
    try:
        state = load_state("f")
    except StateFileError as err:
        assert "\n" not in str(err) and "state file" in str(err)
        caplog.clear()
        assert read_state("f") is None
        _one_line(caplog)
    else:
        assert state is not None and isinstance(state.processes, list)
