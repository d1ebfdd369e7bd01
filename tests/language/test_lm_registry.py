"""Model specs: one string names a backend; misuse says what the known forms are."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from onsite.errors import UsageError
from onsite.language import (
    ChatModel,
    LocalModel,
    OpenAIModel,
    Reply,
    Request,
    ScriptedModel,
    backends,
    known_forms,
    make_model,
    register,
)
from onsite.language.openai_backend import LOCAL_KEY
from onsite.language.registry import model_forms, unregister


def test_the_default_is_the_embedded_local_model() -> None:
    model = make_model()
    assert isinstance(model, LocalModel)
    assert model.name == "local:SmolLM2-135M-Instruct.Q4_1.gguf"


def test_onsite_model_sets_the_default(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ONSITE_MODEL", "scripted")
    assert isinstance(make_model(), ScriptedModel)
    assert isinstance(make_model("local"), LocalModel)


def test_local_with_a_gguf_path(gguf: Path) -> None:
    model = make_model(f"local:{gguf}")
    assert isinstance(model, LocalModel) and model.weights() == gguf


@pytest.mark.parametrize("spec", ["local:missing.gguf", "local:model.bin"])
def test_a_bad_local_path_is_a_usage_error(spec: str) -> None:
    with pytest.raises(UsageError, match="GGUF"):
        make_model(spec)


def test_openai_specs_name_the_model_without_the_url() -> None:
    model = make_model("openai:gpt-4o", base_url="http://127.0.0.1:1/v1")
    assert isinstance(model, OpenAIModel) and model.name == "openai:gpt-4o"
    assert "127.0.0.1" not in model.cache_identity()


def test_openai_without_a_model_name_is_a_usage_error() -> None:
    with pytest.raises(UsageError, match="gpt-4o"):
        make_model("openai:")


def test_real_openai_needs_a_key_at_setup_not_at_construction() -> None:
    model = make_model("openai:gpt-4o")
    with pytest.raises(UsageError, match="OPENAI_API_KEY"):
        model.setup()


def test_a_local_server_needs_no_key(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    monkeypatch.setenv("OPENAI_BASE_URL", "http://127.0.0.1:1/v1")
    model = make_model("openai:anything")
    assert isinstance(model, OpenAIModel) and model.base_url() == "http://127.0.0.1:1/v1"
    model.setup()
    try:  # the client talks to the local server, with the placeholder key a local server takes
        assert str(model._client.base_url).rstrip("/") == "http://127.0.0.1:1/v1"
        assert model._client.api_key == LOCAL_KEY
    finally:
        model.close()
    assert model._client is None
    monkeypatch.delenv("OPENAI_BASE_URL")
    with pytest.raises(UsageError, match="OPENAI_API_KEY"):  # without the URL, a key is needed
        make_model("openai:anything").setup()


def test_base_url_is_only_for_openai_specs() -> None:
    with pytest.raises(UsageError, match="openai:MODEL"):
        make_model("local", base_url="http://127.0.0.1:1/v1")


@pytest.mark.parametrize(("spec", "hint"), [("lcoal", "did you mean 'local'"),
                                            ("gpt-4o", "known forms")])
def test_an_unknown_spec_lists_the_known_forms(spec: str, hint: str) -> None:
    with pytest.raises(UsageError, match=hint) as err:
        make_model(spec)
    assert err.value.param == "model"
    for form in ("local", "local:PATH.gguf", "openai:MODEL", "scripted"):
        assert form in str(err.value)


def test_scripted_replies_from_a_file(tmp_path: Path) -> None:
    path = tmp_path / "replies.json"
    path.write_text(json.dumps({"replies": ["one", "two"]}), encoding="utf-8")
    model = make_model(f"scripted:{path}")
    texts = [model.complete([{"role": "user", "content": "hi"}]).text for _ in range(2)]
    assert texts == ["one", "two"] and model.name == "scripted:replies.json"


@pytest.mark.parametrize("content", ["{oops", '{"replies": [1, 2]}'])
def test_a_bad_scripted_file_is_a_usage_error(tmp_path: Path, content: str) -> None:
    path = tmp_path / "bad.json"
    path.write_text(content, encoding="utf-8")
    with pytest.raises(UsageError):
        make_model(f"scripted:{path}")


def test_users_can_register_their_own_backend() -> None:
    class Echo(ChatModel):
        def _complete(self, request: Request) -> Reply:
            return Reply(request.messages[-1]["content"])

    register("echo", lambda arg, options: Echo(f"echo:{arg}"), forms=("echo:NAME",),
             summary="repeats the last message")
    try:
        model = make_model("echo:x")
        assert model.complete([{"role": "user", "content": "hi"}]).text == "hi"
        assert "echo:NAME" in known_forms()
    finally:
        unregister("echo")
    assert "echo:NAME" not in known_forms()


def test_backends_are_listed_in_order() -> None:
    assert [b.kind for b in backends()][:3] == ["local", "openai", "scripted"]


def test_listing_backends_imports_no_backend() -> None:
    code = ("import sys; from onsite.language.registry import backends, model_forms;"
            " backends(); model_forms();"
            " print(sorted(m for m in ('llama_cpp', 'openai', 'numpy', 'onsite.language.local',"
            " 'onsite.language.base') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
    assert model_forms() == ["local", "local:PATH.gguf", "openai:MODEL", "scripted",
                             "scripted:FILE.json"]
    assert backends()[0].target == "onsite.language.factories:make_local"


def test_a_base_url_for_another_backend_names_its_parameter() -> None:
    with pytest.raises(UsageError) as err:
        make_model("scripted", base_url="http://127.0.0.1:1/v1")
    assert err.value.param == "base_url" and "--" not in str(err.value)
