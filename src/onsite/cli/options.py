"""The options every model-using command takes (--model, --base-url, --no-cache, --transcript,
--timeout) as one group, ``ModelChoice``; and the instruction check."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from onsite.cli.groups import OptionGroup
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
    typer.Option(  # checked by the library (make_model), finite and at most a day
        "--timeout",
        help="Seconds one model call may take in all (every retry and byte read included);"
        " default 120 for local models, 60 for servers.",
        show_default=False,
        metavar="SECONDS",
    ),
]


@dataclass(frozen=True)
class ModelChoice(OptionGroup):
    """The language model a command's options name; a command takes it as ``model: ModelChoice``."""

    model: ModelOption = None
    base_url: BaseUrlOption = None
    no_cache: NoCacheOption = False
    transcript: TranscriptOption = None
    timeout: TimeoutOption = None

    def make(self) -> ChatModel:
        """The model these options name (not yet set up)."""
        from onsite.language import make_model

        return make_model(self.model, base_url=self.base_url, cache=not self.no_cache,
                          transcript=self.transcript, timeout=self.timeout)

    def for_planners(self, planners: list[str], always: bool = False) -> ChatModel | None:
        """The model, made only when one of ``planners`` needs one (or ``always``)."""
        from onsite.bench.planners import needs_model

        return self.make() if always or any(needs_model(p) for p in planners) else None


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
