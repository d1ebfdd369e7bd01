"""The OpenAI-compatible backend against fake servers: retries, deadlines, typed errors."""

from __future__ import annotations

import logging
import time

import pytest

from language.lm_fakes import Canned, FakeServer, chat_body, free_port
from onsite.errors import UsageError
from onsite.language import (
    ModelResponseError,
    ModelTimeout,
    ModelUnavailable,
    OpenAIModel,
    ScoringUnsupported,
)

HI = [{"role": "user", "content": "hi"}]
YES_NO = {"type": "object", "properties": {"answer": {"enum": ["yes", "no"]}},
          "required": ["answer"]}


def fast_model(url: str, **options: object) -> OpenAIModel:
    """A model with a short deadline and quick backoff, so failures arrive in seconds."""
    settings: dict[str, object] = {"timeout": 1.0, "retries": 1, "backoff": 0.05,
                                   "cache": False, **options}
    return OpenAIModel("fake", base_url=url, **settings)  # type: ignore[arg-type]


def test_a_chat_completion_is_read(fake_server: type[FakeServer]) -> None:
    server = fake_server([Canned(body=chat_body("hello"))])
    reply = fast_model(server.url).complete(HI, max_tokens=5, seed=7)
    assert (reply.text, reply.prompt_tokens, reply.completion_tokens) == ("hello", 3, 2)
    sent = server.requests[0]
    assert sent["model"] == "fake" and sent["max_tokens"] == 5 and sent["seed"] == 7
    assert "response_format" not in sent


def test_structured_output_asks_for_json_schema_first(fake_server: type[FakeServer]) -> None:
    server = fake_server([Canned(body=chat_body('{"answer": "no"}'))])
    assert fast_model(server.url).complete(HI, schema=YES_NO).parsed() == {"answer": "no"}
    sent = server.requests[0]["response_format"]
    assert sent["type"] == "json_schema" and sent["json_schema"]["schema"] == YES_NO


def test_a_server_without_json_schema_gets_json_mode(fake_server: type[FakeServer]) -> None:
    rejected = Canned(400, {"error": {"message": "response_format json_schema unsupported"}})
    server = fake_server([rejected, rejected, Canned(body=chat_body('{"answer": "yes"}'))])
    model = fast_model(server.url)
    assert model.complete(HI, schema=YES_NO).parsed() == {"answer": "yes"}
    forms = [r["response_format"]["type"] for r in server.requests]
    assert forms == ["json_schema", "json_object", "json_object"]
    assert "JSON schema" in server.requests[2]["messages"][-1]["content"]
    server.answers.append(Canned(body=chat_body('{"answer": "no"}')))
    model.complete(HI, schema=YES_NO, seed=1)  # the working form is remembered
    assert server.requests[3]["response_format"] == {"type": "json_object"}


def test_json_off_schema_is_a_response_error(fake_server: type[FakeServer]) -> None:
    server = fake_server([Canned(body=chat_body('{"answer": "maybe"}'))])
    with pytest.raises(ModelResponseError, match="maybe"):
        fast_model(server.url).complete(HI, schema=YES_NO)


def test_429_and_5xx_are_retried_with_backoff(fake_server: type[FakeServer]) -> None:
    server = fake_server([Canned(429, {}), Canned(503, {}), Canned(body=chat_body("ok"))])
    model = fast_model(server.url, retries=2)
    assert model.complete(HI).text == "ok" and len(server.requests) == 3


def test_retries_are_bounded_and_end_in_a_typed_error(fake_server: type[FakeServer]) -> None:
    server = fake_server([Canned(500, {})] * 5)
    started = time.monotonic()
    with pytest.raises(ModelUnavailable, match="HTTP 500"):
        fast_model(server.url, retries=2).complete(HI)
    assert len(server.requests) == 3 and time.monotonic() - started < 5


def test_a_server_that_is_down_fails_quickly() -> None:
    url = f"http://127.0.0.1:{free_port()}/v1"
    started = time.monotonic()
    with pytest.raises(ModelUnavailable, match="cannot reach"):
        fast_model(url).complete(HI)
    assert time.monotonic() - started < 5


def test_a_server_that_hangs_hits_the_deadline(hanging_server: str) -> None:
    model = fast_model(hanging_server, timeout=0.5, retries=1)
    started = time.monotonic()
    with pytest.raises(ModelTimeout, match=r"0\.5 s"):
        model.complete(HI)
    assert time.monotonic() - started < 5
    assert model.usage.failed_calls == 1


@pytest.mark.parametrize("garbage", [
    Canned(body="<html>not an API</html>", content_type="text/html"),
    Canned(body="{truncated", content_type="application/json"),
    Canned(body={"unexpected": "shape"}),
])
def test_a_server_that_returns_garbage_is_a_response_error(
    fake_server: type[FakeServer], garbage: Canned
) -> None:
    server = fake_server([garbage])
    started = time.monotonic()
    with pytest.raises(ModelResponseError, match="not an OpenAI chat completion"):
        fast_model(server.url).complete(HI)
    assert time.monotonic() - started < 5


@pytest.mark.parametrize(("status", "hint"), [(401, "OPENAI_API_KEY"), (404, "model name")])
def test_client_errors_are_usage_errors_without_retries(
    fake_server: type[FakeServer], status: int, hint: str
) -> None:
    server = fake_server([Canned(status, {"error": {"message": "nope"}})] * 3)
    with pytest.raises(UsageError, match=hint):
        fast_model(server.url, retries=2).complete(HI)
    assert len(server.requests) == 1


def test_neither_key_nor_url_is_logged_or_in_errors(
    fake_server: type[FakeServer], caplog: pytest.LogCaptureFixture
) -> None:
    server = fake_server([Canned(503, {})] * 2)
    secret = "sk-test-secret-123"
    model = fast_model(server.url, api_key=secret)
    with caplog.at_level(logging.DEBUG), pytest.raises(ModelUnavailable) as err:
        model.complete(HI)
    sent = {k.lower(): v for k, v in server.headers[0].items()}
    assert sent["authorization"] == f"Bearer {secret}"
    port = server.url.split(":")[2].split("/")[0]
    for text in (caplog.text, str(err.value), model.name):
        assert secret not in text and port not in text and "127.0.0.1" not in text
    assert "retrying" in caplog.text


def test_openai_cannot_score() -> None:
    model = fast_model("http://127.0.0.1:1/v1")
    assert not model.can_score
    with pytest.raises(ScoringUnsupported):
        model.score(HI, ["a"])
