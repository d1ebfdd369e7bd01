"""Decomposition with a language model: few-shot generation anchored to known labels, and
inference of the objects of ambiguous instructions (``onsite.planning.decompose.inference``)."""

from __future__ import annotations

from typing import Any

from onsite.context import PlanningContext
from onsite.core.documents import JsonObject
from onsite.language import ChatModel, ModelError
from onsite.planning.decompose.inference import Inference, candidates_for, infer_scored
from onsite.planning.decompose.lexicon import Lexicon
from onsite.planning.events import Events, NoKnownObjects, ScoringFailed, UnknownObject
from onsite.planning.llm_io import ask_validated, failure_of
from onsite.planning.types import Decomposition, DecompositionStatus, Subtask, make_subtasks
from onsite.prompts import decompose_messages

MAX_OBJECTS = 4
INFERRED_NOTE = "inferred from an instruction that names no object"

Proposal = list[tuple[str, str]]


def decomposition_schema(labels: list[str]) -> JsonObject:
    """JSON schema: subtasks with an object label from the closed set, and a reason."""
    item = {"type": "object", "properties": {"object": {"enum": labels},
                                             "reason": {"type": "string"}},
            "required": ["object", "reason"]}
    return {"type": "object", "properties": {"subtasks": {"type": "array", "items": item,
                                                          "minItems": 1,
                                                          "maxItems": MAX_OBJECTS + 2}},
            "required": ["subtasks"]}


def _validator(lexicon: Lexicon) -> Any:
    def validate(data: Any) -> tuple[Proposal | None, str | None]:
        items = data.get("subtasks") if isinstance(data, dict) else None
        if not isinstance(items, list) or not items:
            return None, 'expected {"subtasks": [{"object": LABEL, "reason": WHY}, ...]}, non-empty'
        out: Proposal = []
        for item in items:
            name = item.get("object") if isinstance(item, dict) else item
            label = lexicon.resolve(str(name)) if name is not None else None
            if label is None:
                return None, f"unknown object {name!r}; use labels from (b) only"
            if label not in [o for o, _ in out]:
                reason = item.get("reason", "") if isinstance(item, dict) else ""
                out.append((label, str(reason)[:120]))
        return out, None

    return validate


def generate_objects(instruction: str, ctx: PlanningContext, model: ChatModel,
                     events: Events) -> Proposal | None:
    """The few-shot decomposition prompt; the answer validated against the known labels.

    No known label means nothing to choose from: nothing is asked and nothing proposed."""
    if not ctx.labels:
        events.append(NoKnownObjects())
        return []
    schema = decomposition_schema(sorted(ctx.labels))
    return ask_validated(model, decompose_messages(instruction, ctx), schema,
                         _validator(Lexicon(ctx.labels)), stage="decompose", events=events)


def _generated(instruction: str, ctx: PlanningContext, model: ChatModel,
               events: Events) -> Inference:
    """The few-shot path (models that cannot score): the same gate, then generation."""
    candidates, note = candidates_for(instruction, ctx)
    if note is not None:
        events.append(UnknownObject(note=note))
        return Inference([], note)
    generated = generate_objects(instruction, ctx, model, events) or []
    kept = [(o, f"proposed by the model: {r}" if r else "proposed by the model")
            for o, r in generated if o in candidates]
    return Inference(kept[:MAX_OBJECTS])


def infer_decomposition(instruction: str, ctx: PlanningContext, model: ChatModel,
                        events: Events) -> Decomposition:
    """The subtasks of a request that names no known object: scored where the model can
    score, else generated (few-shot); nothing, with the reason, for an unknown thing."""
    if not ctx.labels:
        events.append(NoKnownObjects())
        return decomposition_of([], "no robot knows any object, so none can be inferred")
    if model.can_score:
        try:
            found = infer_scored(instruction, ctx, model, events, embedder=model.sentence_embedder())
        except ModelError as err:
            events.append(ScoringFailed(stage="decompose", failure=failure_of(err), problem=str(err)))
            found = _generated(instruction, ctx, model, events)
    else:
        found = _generated(instruction, ctx, model, events)
    if not found.objects:
        return decomposition_of([], found.note)
    return decomposition_of(_subtasks(found.objects), INFERRED_NOTE)


def infer_objects(instruction: str, ctx: PlanningContext, model: ChatModel,
                  events: Events) -> list[Subtask]:
    """The objects an ambiguous instruction needs (see ``infer_decomposition``)."""
    return infer_decomposition(instruction, ctx, model, events).subtasks


def _subtasks(items: list[tuple[str, str]]) -> list[Subtask]:
    subtasks = make_subtasks([o for o, _ in items], inferred=True)
    for st, (_, reason) in zip(subtasks, items, strict=True):
        st.reason = reason
    return subtasks


def decomposition_of(subtasks: list[Subtask], note: str | None = None) -> Decomposition:
    """Wrap subtasks in a Decomposition, saying clearly when there are none."""
    if not subtasks:
        return Decomposition(subtasks=[], status=DecompositionStatus.NO_KNOWN_OBJECTS,
                             notes=[note or "no known object could be inferred"])
    return Decomposition(subtasks=subtasks, status=DecompositionStatus.OK,
                         notes=[note] if note else [])
