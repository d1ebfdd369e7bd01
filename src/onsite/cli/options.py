"""The options every model-using command takes: --model, --base-url, --no-cache, --transcript,
--timeout."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from onsite.errors import UsageError

if TYPE_CHECKING:
    from onsite.language import ChatModel

ModelOption = Annotated[
    str | None,
    typer.Option(
        "--model",
        help="Language model: local (default, the embedded SmolLM2), local:PATH.gguf,"
        " openai:MODEL, scripted or scripted:FILE.json.",
        envvar="ONSITE_MODEL",
        show_envvar=True,
    ),
]
BaseUrlOption = Annotated[
    str | None,
    typer.Option(
        "--base-url",
        help="URL of an OpenAI-compatible server (vLLM, Ollama, LM Studio, llama.cpp) for"
        " openai:MODEL; default $OPENAI_BASE_URL, else OpenAI.",
        show_default=False,
    ),
]
NoCacheOption = Annotated[
    bool,
    typer.Option("--no-cache", help="Ask the model every time instead of reusing cached answers."),
]
TranscriptOption = Annotated[
    Path | None,
    typer.Option(
        "--transcript",
        help="Append every model request and response to this JSONL file.",
        dir_okay=False,
        show_default=False,
    ),
]
TimeoutOption = Annotated[
    float | None,
    typer.Option(
        "--timeout",
        help="Seconds one model call may take in all (every retry and byte read included);"
        " default 120 for local models, 60 for servers.",
        show_default=False,
        metavar="SECONDS",
    ),
]


def model_from_options(
    model: str | None,
    base_url: str | None,
    no_cache: bool,
    transcript: Path | None,
    timeout: float | None = None,
) -> ChatModel:
    """The model the shared options name (not yet set up)."""
    from onsite.language import make_model

    return make_model(model, base_url=base_url, cache=not no_cache, transcript=transcript,
                      timeout=timeout)


def instruction_text(text: str) -> str:
    """The instruction, checked: UsageError if empty or if it holds bytes that are not UTF-8
    (the shell passes them through as lone surrogates, which no JSON or model can take)."""
    if not text.strip():
        raise UsageError("the instruction is empty: say what the robots should do, in quotes")
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        raise UsageError("the instruction has bytes that are not UTF-8 text; type it again in"
                         " a UTF-8 terminal (check LANG / LC_ALL)") from None
    return text
