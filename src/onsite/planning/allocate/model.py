"""Allocation with a language model: the paper's (probability lists in the prompt), the
commonsense baseline (places only), and the hybrid's check against the grounded posterior."""

from __future__ import annotations

from typing import Any

from onsite.context import PlanningContext
from onsite.core.documents import JsonObject
from onsite.language import ChatModel, EmptyChoice, ModelError
from onsite.language.types import Message
from onsite.planning.allocate.grounded import allocate_grounded, knowledge_score
from onsite.planning.allocate.optimal import check_costs
from onsite.planning.events import Events, GroundedFallback, Override, ScoringFailed
from onsite.planning.llm_io import ask_validated, failure_of
from onsite.planning.types import Allocation, Assignment, Subtask
from onsite.prompts import Tables, allocate_messages, commonsense_messages

CONTRADICTS = 2.0  # override when the best robot's marginal is at least this many times larger
_WHERE = "Where in a house is {} usually found?"
_ANSWER = "It is usually found in the"


def allocation_schema(subtasks: list[Subtask], robots: list[str]) -> JsonObject:
    """JSON schema: one assignment per subtask, robot ids from the closed set."""
    item = {"type": "object", "properties": {"subtask": {"enum": [s.id for s in subtasks]},
                                             "robot": {"enum": robots}},
            "required": ["subtask", "robot"]}
    n = len(subtasks)
    return {"type": "object", "properties": {"assignments": {"type": "array", "items": item,
                                                             "minItems": n, "maxItems": n}},
            "required": ["assignments"]}


def _validator(subtasks: list[Subtask], robots: list[str]) -> Any:
    ids = [s.id for s in subtasks]

    def validate(data: Any) -> tuple[dict[str, str] | None, str | None]:
        items = data.get("assignments") if isinstance(data, dict) else None
        if not isinstance(items, list):
            return None, 'expected {"assignments": [{"subtask": ID, "robot": ROBOT}, ...]}'
        chosen: dict[str, str] = {}
        for item in items:
            sid, robot = (item.get("subtask"), item.get("robot")) if isinstance(item, dict) \
                else (None, None)
            if sid not in ids or robot not in robots:
                return None, f"unknown subtask {sid!r} or robot {robot!r}; use {ids} and {robots}"
            chosen.setdefault(str(sid), str(robot))
        missing = [i for i in ids if i not in chosen]
        return (None, f"subtasks {missing} have no robot") if missing else (chosen, None)

    return validate


def ask_allocation(subtasks: list[Subtask], ctx: PlanningContext, model: ChatModel,
                   messages: list[Message], events: Events) -> dict[str, str] | None:
    """Ask the model for {subtask_id: robot}; validated, repaired once, else None."""
    robots = sorted(ctx.active())
    if not subtasks or not robots:
        return {}
    return ask_validated(model, messages, allocation_schema(subtasks, robots),
                         _validator(subtasks, robots), stage="allocate", events=events)


def allocate_paper(subtasks: list[Subtask], ctx: PlanningContext, model: ChatModel,
                   events: Events, tables: Tables = "lean") -> Allocation:
    """The paper's allocation: the LLM reads every robot's probability list and decides."""
    chosen = ask_allocation(subtasks, ctx, model, allocate_messages(subtasks, ctx, tables), events)
    if chosen is None:
        events.append(GroundedFallback())
        return allocate_grounded(subtasks, ctx)
    return {sid: Assignment(robot=r, reason="chosen by the language model from the probability "
                                            "lists") for sid, r in chosen.items()}


def verify(proposed: Allocation, subtasks: list[Subtask], ctx: PlanningContext,
           events: Events) -> Allocation:
    """Keep the model's choice unless the knowledge clearly contradicts it; record overrides."""
    grounded = allocate_grounded(subtasks, ctx)
    out: Allocation = {}
    for st in subtasks:
        mine, best = proposed[st.id], grounded[st.id]
        scores = {r: (s[0] if (s := knowledge_score(v, st.object)) else 0.0)
                  for r, v in ctx.active().items()}
        if best.unknown or best.robot == mine.robot or \
                scores[best.robot] < CONTRADICTS * scores[mine.robot]:
            numbers = ", ".join(f"{r} {m:.3f}" for r, m in scores.items())
            out[st.id] = mine.model_copy(update={"scores": scores, "reason": f"{mine.reason}; "
                                                 f"knowledge does not contradict ({numbers})"})
            continue
        reason = (f"override: the model chose {mine.robot} (marginal {scores[mine.robot]:.3f}) "
                  f"but {best.robot} has marginal {scores[best.robot]:.3f} for {st.object}")
        events.append(Override(subtask=st.id, object=st.object, proposed=mine.robot, chosen=best.robot,
                               scores=scores))
        out[st.id] = Assignment(robot=best.robot, reason=reason, scores=scores)
    return check_costs(out, subtasks, ctx, events)


def place_likelihoods(obj: str, ctx: PlanningContext, model: ChatModel) -> dict[str, tuple[str, float]]:
    """Per robot, its place where ``obj`` is most likely by commonsense (calibrated PMI)."""
    name = obj.replace("_", " ")
    places = [(r, p) for r, v in ctx.active().items() for p in v.places]
    if not places:
        return {}
    prompt: list[Message] = [{"role": "user", "content": _WHERE.format(f"a {name}")},
                             {"role": "assistant", "content": _ANSWER}]
    neutral: list[Message] = [{"role": "user", "content": _WHERE.format("it")},
                              {"role": "assistant", "content": _ANSWER}]
    scores = model.score(prompt, [" " + p.replace("_", " ") for _, p in places], neutral=neutral)
    best: dict[str, tuple[str, float]] = {}
    for (robot, place), s in zip(places, scores, strict=True):
        if robot not in best or s > best[robot][1]:
            best[robot] = (place, s)
    return best


def allocate_by_places(subtasks: list[Subtask], ctx: PlanningContext,
                       model: ChatModel) -> Allocation:
    """Commonsense by scoring: the robot owning the place where the object usually is."""
    out: Allocation = {}
    for st in subtasks:
        best = place_likelihoods(st.object, ctx, model)
        if not best:
            raise EmptyChoice("no robot has a place to score")
        robot = max(best, key=lambda r: best[r][1])
        place, score = best[robot]
        out[st.id] = Assignment(robot=robot, reason=f"commonsense: a {st.object} is usually in "
                                f"the {place} ({robot}, PMI {score:.2f})",
                                scores={r: round(s, 3) for r, (_, s) in best.items()})
    return out


def allocate_commonsense(subtasks: list[Subtask], ctx: PlanningContext, model: ChatModel,
                         events: Events) -> Allocation | None:
    """The paper's commonsense baseline; None if the model gives no usable answer."""
    if model.can_score:
        try:
            return allocate_by_places(subtasks, ctx, model)
        except ModelError as err:
            events.append(ScoringFailed(stage="allocate", failure=failure_of(err), problem=str(err)))
    chosen = ask_allocation(subtasks, ctx, model, commonsense_messages(subtasks, ctx), events)
    if chosen is None:
        return None
    return {sid: Assignment(robot=r, reason="chosen by the language model by common sense")
            for sid, r in chosen.items()}
