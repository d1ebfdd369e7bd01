"""One deadline per model call, retries within it, fail-fast during an outage, --timeout."""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from typer.testing import CliRunner

from language.lm_fakes import Canned, FakeServer, TricklingServer, chat_body, free_port
from onsite.errors import UsageError
from onsite.language import (
    LocalModel,
    ModelTimeout,
    ModelUnavailable,
    OpenAIModel,
    ScriptedModel,
    make_model,
)
from onsite.language.deadline import DeadlinePassed, check_timeout, run_within
from onsite.language.outage import NOT_ASKED
from onsite.planning.events import Fallback, PlannerEvent
from onsite.planning.llm_io import ask_validated

HI = [{"role": "user", "content": "hi"}]
ANSWER = {"type": "object", "properties": {"answer": {"enum": ["yes", "no"]}},
          "required": ["answer"]}


@pytest.fixture(params=[False, True], ids=["headers trickle", "body trickles"])
def trickling(request: pytest.FixtureRequest) -> Iterator[TricklingServer]:
    server = TricklingServer(gap=0.2, limit=30.0, headers_first=request.param)
    yield server
    server.close()


def test_a_server_that_trickles_bytes_hits_the_deadline(trickling: TricklingServer) -> None:
    model = OpenAIModel("fake", base_url=trickling.url, timeout=1.0, retries=2, backoff=0.05,
                        cache=False)
    with pytest.raises(ModelTimeout, match=r"within 1 s"):
        model.complete(HI)
    assert model.usage.failed_calls == 1
    assert trickling.connections == 1  # no time was left for a retry
    assert trickling.closed.wait(10), "the abandoned connection was not closed"


def test_the_model_works_again_after_a_deadline(fake_server: type[FakeServer]) -> None:
    trickler = TricklingServer(gap=0.2)
    model = OpenAIModel("fake", base_url=trickler.url, timeout=0.5, retries=0, cooldown=None,
                        cache=False)
    with pytest.raises(ModelTimeout):
        model.complete(HI)
    trickler.close()
    server = fake_server([Canned(body=chat_body("back"))])
    model._base_url = server.url
    model._client = None
    assert model.complete(HI).text == "back"


def test_retries_and_backoff_stay_within_the_deadline(fake_server: type[FakeServer]) -> None:
    server = fake_server([Canned(503, {})] * 20)
    model = OpenAIModel("fake", base_url=server.url, timeout=1.0, retries=10, backoff=0.3,
                        cache=False)
    with pytest.raises((ModelUnavailable, ModelTimeout)) as err:  # on a busy machine the
        model.complete(HI)                                        # deadline may come first
    assert "HTTP 503" in str(err.value) or "within 1 s" in str(err.value)
    assert 1 < len(server.requests) < 11  # backoff 0.3 + 0.6 + 1.2 s outgrows the 1 s deadline


def test_an_outage_fails_the_next_calls_at_once(fake_server: type[FakeServer]) -> None:
    server = fake_server([Canned(500, {})] * 3 + [Canned(body=chat_body("ok"))])
    model = OpenAIModel("fake", base_url=server.url, timeout=5.0, retries=2, backoff=0.01,
                        cooldown=60.0, cache=False)
    with pytest.raises(ModelUnavailable):
        model.complete(HI)
    with pytest.raises(ModelUnavailable, match="not asked again"):
        model.complete(HI, seed=1)
    assert len(server.requests) == 3 and model.usage.failed_calls == 2


def test_an_outage_is_forgotten_after_the_cooldown() -> None:
    url = f"http://127.0.0.1:{free_port()}/v1"
    model = OpenAIModel("fake", base_url=url, timeout=5.0, retries=0, cooldown=0.2, cache=False)
    with pytest.raises(ModelUnavailable):
        model.complete(HI)
    time.sleep(0.3)
    with pytest.raises(ModelUnavailable) as err:
        model.complete(HI)
    assert NOT_ASKED not in str(err.value)


def test_a_stage_does_not_repair_after_a_dead_server() -> None:
    url = f"http://127.0.0.1:{free_port()}/v1"
    model = OpenAIModel("fake", base_url=url, retries=0, cooldown=None, cache=False)
    events: list[PlannerEvent] = []
    value = ask_validated(model, HI, ANSWER, lambda data: (data, None), stage="allocate",
                          events=events)
    assert value is None and model.usage.failed_calls == 1
    assert [e.event for e in events] == ["fallback"]
    assert isinstance(events[0], Fallback) and "cannot reach" in events[0].problem


def test_a_bad_answer_is_still_repaired() -> None:
    model = ScriptedModel(['{"answer": "maybe"}', '{"answer": "yes"}'])
    events: list[PlannerEvent] = []

    def validate(data: object) -> tuple[object, str | None]:
        ok = isinstance(data, dict) and data.get("answer") in ("yes", "no")
        return (data, None) if ok else (None, "say yes or no")

    assert ask_validated(model, HI, ANSWER, validate, stage="plan", events=events) == {
        "answer": "yes"}
    assert [e.event for e in events] == ["invalid", "repaired"]


@pytest.mark.parametrize("bad", [0, -1, float("nan"), float("inf"), True, "5"])
def test_a_timeout_must_be_a_positive_number(bad: object) -> None:
    with pytest.raises(ValueError, match="timeout"):
        check_timeout(bad)  # type: ignore[arg-type]
    with pytest.raises(UsageError, match="timeout") as err:
        make_model("scripted", timeout=bad)  # type: ignore[arg-type]
    assert err.value.param == "timeout" and "--" not in str(err.value)


def test_each_backend_has_a_default_deadline_and_takes_another() -> None:
    assert make_model("local").timeout == LocalModel.default_timeout == 120.0
    assert make_model("openai:m", base_url="http://127.0.0.1:1/v1").timeout == 60.0
    assert make_model("openai:m", base_url="http://127.0.0.1:1/v1", timeout=7).timeout == 7.0
    assert make_model("local", timeout=2.5).timeout == 2.5


def test_run_within_returns_raises_and_gives_up() -> None:
    assert run_within(lambda: 42, 1.0) == 42
    with pytest.raises(KeyError):
        missing: dict[str, int] = {}
        run_within(lambda: missing["key"], 1.0)
    with pytest.raises(DeadlinePassed):
        run_within(lambda: time.sleep(2), 0.05)


def test_every_model_command_takes_timeout(tmp_path: Path) -> None:
    from onsite.cli.app import app, usage_message

    runner = CliRunner()
    for command in (["run", "x"], ["bench", "exp1"], ["bench", "exp2"], ["bench", "efficiency"]):
        result = runner.invoke(app, [*command, "--help"])
        assert result.exit_code == 0 and "--timeout" in result.output, command
    replies = tmp_path / "r.json"
    replies.write_text("[]", encoding="utf-8")
    result = runner.invoke(app, ["run", "Find the apple", "--planner", "grounded", "--model",
                                 f"scripted:{replies}", "--timeout", "-3"])
    assert isinstance(result.exception, UsageError)
    assert usage_message(result.exception).startswith("--timeout: a timeout must be a positive")


@pytest.mark.slow
def test_the_local_model_stops_generating_at_its_deadline() -> None:
    story = [{"role": "user", "content": "Tell a long story about a robot."}]
    with LocalModel(cache=False, timeout=0.2) as model:
        with pytest.raises(ModelTimeout, match=r"0\.2 s"):
            model.complete(story, max_tokens=400)
        assert model._llm.n_tokens < model.count_tokens(story) + 400  # stopped early
        model.timeout = 60.0
        assert model.complete(story, max_tokens=5).completion_tokens == 5
