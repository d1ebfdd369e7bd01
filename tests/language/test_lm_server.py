"""A real OpenAI-compatible server: llama.cpp's, on the embedded model, over 127.0.0.1."""

from __future__ import annotations

import pytest

from onsite.language import make_model

pytestmark = pytest.mark.slow


def test_plain_chat_through_the_openai_backend(llama_server: str) -> None:
    model = make_model("openai:smollm2", base_url=llama_server, cache=False)
    reply = model.complete([{"role": "user", "content": "Name one fruit."}], max_tokens=5)
    assert reply.text.strip() and 0 < reply.completion_tokens <= 5
    assert model.usage.calls == 1 and model.usage.prompt_tokens == reply.prompt_tokens
    model.close()


def test_json_output_through_the_openai_backend(llama_server: str) -> None:
    model = make_model("openai:smollm2", base_url=llama_server, cache=False)
    schema = {"type": "object", "properties": {"place": {"enum": ["kitchen", "bathroom"]}},
              "required": ["place"]}
    prompt = [{"role": "user", "content": "Where do you wash your hands? Reply in JSON."}]
    reply = model.complete(prompt, schema=schema, max_tokens=16)
    assert reply.parsed()["place"] in ("kitchen", "bathroom")
    model.close()
