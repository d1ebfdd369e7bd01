"""Scorers for everyday requests side by side: per-request evidence computed once, rules chosen
by leave-one-set-out.

``features`` computes, for every request, the candidates the gate leaves and per label the
evidence of one scorer: the scoring model's calibrated relevance (``lm``) and its second
guess once the best label is said (``second``), the calibrated sentence similarity (``fit``),
the robots' place words and the label words; with the support between every two labels of
each home (seen together, a shared name word, and with an embedder their names'
similarity). ``infer_row`` then runs the library's own selection (``selection.select``) on
that evidence for a candidate rule, so the figures are those the planner would give, without
a model call per setting tried. ``ceiling`` says how far any set rule could go on that
evidence: the recall of a perfect choice among the first labels.
"""

from __future__ import annotations

import dataclasses
import itertools
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from onsite.bench.ambiguous import AmbiguousTask, part_name, read_ambiguous
from onsite.context import PlanningContext, planning_view
from onsite.knowledge_sets import resolve_knowledge
from onsite.language.base import ChatModel
from onsite.language.sentences import Embedder
from onsite.planning.decompose.fit import fit_scores, label_similarity
from onsite.planning.decompose.inference import candidates_for
from onsite.planning.decompose.relevance import PHRASINGS, baseline, logprobs, relevance, zscores
from onsite.planning.decompose.selection import (
    DEFAULT_SETTINGS,
    InferenceSettings,
    abstain_bar,
    name_words,
    seen_together,
    select,
)
from onsite.planning.decompose.words import (
    content_stems,
    label_forms,
    label_words,
    place_hits,
    place_support,
)
from onsite.scenario import load_scenario

Row = dict[str, Any]
Pairs = dict[str, dict[str, tuple[float, bool, float]]]


def lexical(instruction: str, ctx: PlanningContext) -> dict[str, tuple[float, bool]]:
    """Per label: the place-word evidence, and whether the request says a word of the label."""
    places = place_support(place_hits(instruction, ctx), ctx)
    said = set(content_stems(instruction))
    words = label_words(ctx)
    return {lb: (places[lb][0] if lb in places else 0.0, bool(words[lb] & said)) for lb in ctx.labels}


def pairs(ctx: PlanningContext, embedder: Embedder | None = None) -> Pairs:
    """Every ordered pair's support: how much they were seen together, a shared kind word, and
    with an embedder how close their names are (a standard score over the home's pairs)."""
    close = label_similarity(ctx, embedder) if embedder is not None else {}
    return {a: {b: (round(seen_together(ctx, a, b)[0], 4), bool(name_words(a) & name_words(b)),
                    round(close.get(a, {}).get(b, 0.0), 4))
                for b in ctx.labels if b != a} for a in ctx.labels}


def second_guess(instruction: str, best: str, ctx: PlanningContext, model: ChatModel) -> dict[str, float]:
    """Each other label's calibrated score as the next object once the best is said: the first
    phrasing's answer continued ("The robot should bring the BEST and the"), each form against
    its neutral baseline, z-normalised over the other labels. One more scoring call."""
    question, answer = PHRASINGS[0]
    forms = label_forms(ctx)
    flat = sorted({f for fs in forms.values() for f in fs})
    base = baseline(flat, model, PHRASINGS[0])
    then = f"{answer} {best.replace('_', ' ')} and the"
    mine = logprobs(instruction, flat, model, (question, then))
    return zscores({lb: sum((mine[f] - base[f][0]) / base[f][1] for f in fs) / len(fs)
                    for lb, fs in forms.items() if lb != best})


def features(files: list[Path], seed: int, model: ChatModel | None, embedder: Embedder | None,
             progress: Callable[[str], None] = lambda _: None) -> tuple[list[Row], dict[str, Pairs]]:
    """Every request's candidates and evidence for the scorers given (either may be None)."""
    worlds: dict[str, PlanningContext] = {}
    rows: list[Row] = []
    for f in files:
        for t in read_ambiguous(f):
            ctx = worlds.get(t.scenario) or _world(t.scenario, seed)
            worlds[t.scenario] = ctx
            rows.append(_row(t, part_name(f), ctx, model, embedder))
            progress(f"{rows[-1]['part']} {t.id} {rows[-1]['seconds']:.2f} s")
    return rows, {n: pairs(ctx, embedder) for n, ctx in worlds.items()}


def _world(scenario: str, seed: int) -> PlanningContext:
    sc = load_scenario(scenario)
    return planning_view(sc.site, resolve_knowledge("learned", sc, seed=seed))


def _row(t: AmbiguousTask, part: str, ctx: PlanningContext, model: ChatModel | None,
         embedder: Embedder | None) -> Row:
    candidates, note = candidates_for(t.instruction, ctx)
    started = time.perf_counter()
    lm = relevance(t.instruction, ctx, model) if model is not None and candidates else {}
    fit = fit_scores(t.instruction, ctx, embedder) if embedder is not None and candidates else {}
    words = lexical(t.instruction, ctx)
    seconds = time.perf_counter() - started
    best = max(candidates, key=lambda lb: lm.get(lb, 0.0) + _plain(words[lb])) if lm else None
    then = time.perf_counter()
    second = second_guess(t.instruction, best, ctx, model) if model is not None and best else {}
    return {"part": part, "id": t.id, "scenario": t.scenario, "instruction": t.instruction,
            "acceptable": t.acceptable, "candidates": candidates, "unknown": note is not None,
            "lexical": words, "lm": lm, "fit": fit, "seconds": round(seconds, 4),
            "second_best": best, "second": second,
            "second_seconds": round(time.perf_counter() - then, 4)}


def _plain(words: tuple[float, bool]) -> float:
    """A label's evidence from place and label words, at the library's default weights."""
    return DEFAULT_SETTINGS.place_weight * words[0] + DEFAULT_SETTINGS.word_weight * words[1]


@dataclass(frozen=True)
class Rule:
    """How a candidate combines evidence: weights of the model's relevance and of sentence
    similarity in the evidence, whether similarity gates the joins, the weights of the
    model's second guess and of the names' similarity to the best in a join, and the set
    rule."""

    lm: float = 1.0
    fit: float = 0.0
    gate: bool = False
    settings: InferenceSettings = DEFAULT_SETTINGS
    second: float = 0.0
    similar: float = 0.0


def infer_row(row: Row, support: Pairs, rule: Rule) -> list[str]:
    """The objects a rule infers for one request, by the library's selection."""
    if not row["candidates"]:
        return []
    st = rule.settings
    scored = evidence_of(row, rule)
    second = row.get("second", {})

    def sup(best: str, label: str) -> tuple[float, list[str]]:
        overlap, shared, close = (*support[best][label], 0.0)[:3]
        guess = second.get(label, 0.0) if best == row.get("second_best") else 0.0
        return (st.cooccurrence_weight * overlap + st.shared_word_weight * shared
                + rule.similar * max(close, 0.0) + rule.second * guess), []

    chosen = select(scored, row["candidates"], st, sup, row["fit"] if rule.gate else None)
    return [o for o, _ in chosen]


def evidence_of(row: Row, rule: Rule) -> dict[str, tuple[float, list[str]]]:
    """Each label's evidence under a rule (its weights of relevance, similarity and words)."""
    st, lm, fit = rule.settings, row["lm"], row["fit"]
    return {lb: (rule.lm * lm.get(lb, 0.0) + rule.fit * fit.get(lb, 0.0)
                 + st.place_weight * place + st.word_weight * said, [])
            for lb, (place, said) in row["lexical"].items()}


def ceiling(rows: list[Row], rule: Rule, first: int) -> dict[str, float]:
    """The figures of a perfect set rule on a rule's evidence: its best label (when inferred),
    with every acceptable label among the ``first`` labels of the evidence and nothing else (a
    wrong best label's set stays unacceptable, but the acceptable labels still add recall)."""
    inferred: list[list[str]] = []
    for row in rows:
        scored = evidence_of(row, rule)
        ranked = sorted((lb for lb in row["candidates"] if lb in scored), key=lambda lb: -scored[lb][0])
        if not ranked or scored[ranked[0]][0] < abstain_bar(len(scored), rule.settings):
            inferred.append([])
            continue
        inferred.append(ranked[:1] + [lb for lb in ranked[1:first] if lb in row["acceptable"]])
    return figures(rows, inferred)


def figures(rows: list[Row], inferred: list[list[str]]) -> dict[str, float]:
    """Acceptable sets, precision, recall and objects per request (requests with acceptable
    objects), and the share of unknown-thing requests that inferred nothing."""
    amb = [(r, inf) for r, inf in zip(rows, inferred, strict=True) if r["acceptable"]]
    unknown = [inf for r, inf in zip(rows, inferred, strict=True) if not r["acceptable"]]
    n, total = max(len(amb), 1), sum(len(inf) for _, inf in amb)
    hits = [len(set(inf) & set(r["acceptable"])) for r, inf in amb]
    return {"requests": len(amb),
            "acceptable": sum(bool(inf) and set(inf) <= set(r["acceptable"]) for r, inf in amb) / n,
            "precision": sum(hits) / max(total, 1),
            "recall": sum(h / len(r["acceptable"]) for h, (r, _) in zip(hits, amb, strict=True)) / n,
            "objects": total / n,
            "unknown_rejected": sum(not inf for inf in unknown) / max(len(unknown), 1)}


def by_part(rows: list[Row], support: dict[str, Pairs], rule: Rule) -> dict[str, dict[str, float]]:
    """A rule's figures on each part."""
    out: dict[str, dict[str, float]] = {}
    for part in dict.fromkeys(r["part"] for r in rows):
        mine = [r for r in rows if r["part"] == part]
        out[part] = figures(mine, [infer_row(r, support[r["scenario"]], rule) for r in mine])
    return out


def objective(fig: dict[str, dict[str, float]], parts: list[str], recall: float = 1.0) -> float:
    """What the choice maximises: acceptable sets plus ``recall`` x recall, each part weighed
    alike."""
    return sum(fig[p]["acceptable"] + recall * fig[p]["recall"] for p in parts) / len(parts)


def grid(lm: float, fits: list[float], gate: bool, seconds: tuple[float, ...] = (0.0,),
         similars: tuple[float, ...] = (0.0,), together: tuple[float, ...] = (0.25,)) -> Iterator[Rule]:
    """The rules tried for one candidate: the set rule's share, floor, maximum and
    weak-evidence bar, the similarity weight, with a gate its bar, and the weights of the
    second guess, of the names' similarity and of being seen together."""
    bars: list[float | None] = [0.0, 0.5, 1.0, 1.5, 2.0] if gate else [None]
    for fit, share, floor, most, abstain, bar, second, similar, seen in itertools.product(
            fits, [0.6, 0.7, 0.8, 0.9, 1.0], [0.5, 1.0, 1.5], [3, 4], [0.5, 1.0, 1.4, 1.8], bars,
            seconds, similars, together):
        settings = dataclasses.replace(DEFAULT_SETTINGS, join_share=share, floor=floor,
                                       max_objects=most, abstain_below=abstain, fit_bar=bar,
                                       cooccurrence_weight=seen)
        yield Rule(lm=lm, fit=fit, gate=gate, settings=settings, second=second, similar=similar)


@dataclass
class Choice:
    """A candidate's rule chosen on all development parts, and each part's figures with the
    rule chosen without it."""

    rule: Rule
    loso: dict[str, dict[str, float]]
    loso_rules: dict[str, Rule]


def choose(rows: list[Row], support: dict[str, Pairs], rules: list[Rule],
           recall: float = 1.0) -> Choice:
    """Leave-one-set-out: for each part, the best rule on the others; and the best on all
    (``recall``: the weight of recall against acceptable sets)."""
    parts = list(dict.fromkeys(r["part"] for r in rows))
    scored = [(rule, by_part(rows, support, rule)) for rule in rules]
    loso, picked = {}, {}
    for p in parts:
        rule, fig = max(scored, key=lambda s: objective(s[1], [q for q in parts if q != p], recall))
        loso[p], picked[p] = fig[p], rule
    best = max(scored, key=lambda s: objective(s[1], parts, recall))[0]
    return Choice(best, loso, picked)
