"""Decomposition with a language model: few-shot generation anchored to known labels, and
ranking of known labels by calibrated relevance (PMI) for ambiguous instructions."""

from __future__ import annotations

import statistics
from typing import Any

from onsite.language import ChatModel, ModelError
from onsite.language.types import Message
from onsite.planning.lexicon import Lexicon
from onsite.planning.llm_io import Events, ask_validated
from onsite.planning.types import Decomposition, DecompositionStatus, Subtask, make_subtasks
from onsite.planning.view import PlanningContext
from onsite.prompts import decompose_messages

MAX_OBJECTS = 4
CLEARLY_ABOVE = 1.5  # z-score over all labels' relevance
_ASK = 'The user says: "{}" What should the robot bring?'
_ANSWER = "The robot should bring the"

Proposal = list[tuple[str, str]]


def decomposition_schema(labels: list[str]) -> dict[str, Any]:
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
    """The few-shot decomposition prompt; the answer validated against the known labels."""
    schema = decomposition_schema(sorted(ctx.labels))
    return ask_validated(model, decompose_messages(instruction, ctx), schema,
                         _validator(Lexicon(ctx.labels)), stage="decompose", events=events)


def _names(label: str, aliases: list[str]) -> list[str]:
    return list(dict.fromkeys([label.replace("_", " "), *aliases]))


def rank_by_relevance(instruction: str, ctx: PlanningContext,
                      model: ChatModel) -> list[tuple[str, float]]:
    """Known labels by PMI relevance to the instruction (max over a label's names), best first."""
    names = {lb: _names(lb, al) for lb, al in ctx.labels.items()}
    flat = [(lb, n) for lb, ns in names.items() for n in ns]
    prompt: list[Message] = [{"role": "user", "content": _ASK.format(instruction)},
                             {"role": "assistant", "content": _ANSWER}]
    neutral: list[Message] = [{"role": "user", "content": _ASK.format("...")},
                              {"role": "assistant", "content": _ANSWER}]
    scores = model.score(prompt, [f" {n}" for _, n in flat], neutral=neutral)
    best: dict[str, float] = {}
    for (label, _), s in zip(flat, scores, strict=True):
        best[label] = max(best.get(label, -1e9), s)
    return sorted(best.items(), key=lambda kv: -kv[1])


def clearly_above(ranked: list[tuple[str, float]]) -> list[tuple[str, float, float]]:
    """The labels whose relevance stands out (z >= 1.5), at most four, at least the best."""
    values = [s for _, s in ranked]
    spread = statistics.pstdev(values) or 1.0
    mean = statistics.fmean(values)
    scored = [(lb, s, (s - mean) / spread) for lb, s in ranked]
    keep = [x for x in scored if x[2] >= CLEARLY_ABOVE][:MAX_OBJECTS]
    return keep or scored[:1]


def infer_objects(instruction: str, ctx: PlanningContext, model: ChatModel,
                  events: Events) -> list[Subtask]:
    """Objects an ambiguous instruction needs: generated (few-shot) and, where the model can
    score, ranked by relevance; generated items must also rank near the top to be kept."""
    generated = generate_objects(instruction, ctx, model, events) or []
    if not model.can_score:
        return _subtasks([(o, f"proposed by the model: {r}") for o, r in generated[:MAX_OBJECTS]])
    try:
        ranked = rank_by_relevance(instruction, ctx, model)
    except ModelError as err:
        events.append({"stage": "decompose", "event": "scoring failed", "problem": str(err)})
        return _subtasks([(o, f"proposed by the model: {r}") for o, r in generated[:MAX_OBJECTS]])
    rank = {lb: i for i, (lb, _) in enumerate(ranked)}
    chosen = [(lb, f"relevance {s:.2f} (z {z:.1f}, rank {rank[lb] + 1} of {len(ranked)})")
              for lb, s, z in clearly_above(ranked)]
    for obj, why in generated:
        if rank[obj] < MAX_OBJECTS + 1 and obj not in [c for c, _ in chosen]:
            chosen.append((obj, f"proposed by the model ({why}) and ranked {rank[obj] + 1}"))
    events.append({"stage": "decompose", "event": "ranked",
                   "top": [[lb, round(s, 2)] for lb, s in ranked[:6]]})
    return _subtasks(chosen[:MAX_OBJECTS])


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
