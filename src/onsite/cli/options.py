"""The options every model-using command takes: --model, --base-url, --no-cache, --transcript."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from onsite.language import ChatModel, make_model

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


def model_from_options(
    model: str | None, base_url: str | None, no_cache: bool, transcript: Path | None
) -> ChatModel:
    """The model the four shared options name (not yet set up)."""
    return make_model(model, base_url=base_url, cache=not no_cache, transcript=transcript)
