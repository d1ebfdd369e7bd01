"""`onsite prompts show`: exactly what a planner would send to the language model."""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated

import typer

from onsite.cli.app import KnowledgeOpt, ScenarioOpt, seed_option, sub_app
from onsite.errors import UsageError

if TYPE_CHECKING:
    from onsite.context import PlanningContext
    from onsite.language.types import Message

SeedOpt = Annotated[int, seed_option("the knowledge is learned with (for learned knowledge)")]
prompts_app = sub_app("prompts", "Show the prompts sent to the language model.")
STAGES = ("decompose", "allocate", "commonsense", "plan")


@prompts_app.command("show")
def show(
    instruction: Annotated[str, typer.Argument(help="The user's instruction.")],
    scenario: ScenarioOpt,
    knowledge: KnowledgeOpt,
    stage: Annotated[str, typer.Option("--stage", help="decompose, allocate, commonsense or plan.")] = (
        "allocate"
    ),
    tables: Annotated[str, typer.Option("--tables", help="lean (rows of the objects allocated) "
                                                         "or full (every row, as in the paper).")] = "lean",
    seed: SeedOpt = 0,
) -> None:
    """Print the messages of one stage for INSTRUCTION (objects found by the lexicon)."""
    from onsite.context import planning_view
    from onsite.knowledge_sets import resolve_knowledge
    from onsite.scenario import load_scenario

    if stage not in STAGES:
        raise UsageError(f"unknown stage {stage!r}: use decompose, allocate, commonsense or plan")
    if tables not in ("lean", "full"):
        raise UsageError(f"unknown tables {tables!r}: use lean or full")
    sc = load_scenario(scenario)
    ctx = planning_view(sc.site, resolve_knowledge(knowledge, sc, seed=seed))
    _print(_messages(stage, instruction, ctx, tables))


def _messages(stage: str, instruction: str, ctx: PlanningContext, tables: str) -> list[Message]:
    """The messages the planner's ``stage`` would send for ``instruction``."""
    from onsite.planning.allocate.grounded import allocate_grounded
    from onsite.planning.decompose.lexicon import Lexicon, decompose_by_lexicon
    from onsite.prompts import allocate_messages, commonsense_messages, decompose_messages, plan_messages

    if stage == "decompose":
        return decompose_messages(instruction, ctx)
    subtasks = decompose_by_lexicon(instruction, Lexicon(ctx.labels)).subtasks
    if not subtasks:
        raise UsageError("the instruction names no known object; use --stage decompose for it")
    if stage == "allocate":
        return allocate_messages(subtasks, ctx, tables)  # type: ignore[arg-type]
    if stage == "commonsense":
        return commonsense_messages(subtasks, ctx)
    first = subtasks[0]
    view = ctx.robots[allocate_grounded(subtasks, ctx)[first.id].robot]
    return plan_messages(view, first, tables)  # type: ignore[arg-type]


def _print(messages: list[Message]) -> None:
    for m in messages:
        typer.echo(f"--- {m['role']} ---")
        typer.echo(m["content"].rstrip())
    chars = sum(len(m["content"]) for m in messages)
    typer.echo(f"--- {len(messages)} messages, {chars} characters ---")
