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
import functools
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
from onsite.planning.decompose.listing import votes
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
            ctx = worlds.get(t.scenario) or world(t.scenario, seed)
            worlds[t.scenario] = ctx
            rows.append(_row(t, part_name(f), ctx, model, embedder))
            progress(f"{rows[-1]['part']} {t.id} {rows[-1]['seconds']:.2f} s")
    return rows, {n: pairs(ctx, embedder) for n, ctx in worlds.items()}


@functools.cache
def world(scenario: str, seed: int) -> PlanningContext:
    """A built-in home as its robots learned it (``seed``), kept for the process."""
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
class ListUse:
    """How a rule uses the model's generated lists: which prompt, how many lists (the greedy
    one, or it and the samples), the grounding bar, and the mode: ``join`` adds ``weight`` x
    the share of lists naming a label to its join evidence, ``vote`` to its evidence (so it can
    also become the best), ``gate`` lets a grounded label pass the similarity check, ``only``
    lets only grounded labels join."""

    prompt: str = "two"
    samples: int = 1
    bar: float = 0.9
    mode: str = "join"
    weight: float = 1.0


def list_votes(row: Row, use: ListUse) -> dict[str, tuple[float, str]]:
    """Per label: the share of the row's lists (as ``use`` reads them) whose items ground to it."""
    memo = row.setdefault("_votes", {})
    key = (use.prompt, use.samples, use.bar)
    if key not in memo:
        lists = row.get("lists", {}).get(use.prompt, [])[:use.samples]
        memo[key] = votes([ls["similarity"] for ls in lists], use.bar) if lists else {}
    return memo[key]  # type: ignore[no-any-return]


def list_seconds(row: Row, use: ListUse | None) -> float:
    """The seconds of the lists a rule reads for one request."""
    if use is None:
        return 0.0
    return sum(ls["seconds"] for ls in row.get("lists", {}).get(use.prompt, [])[:use.samples])


@dataclass(frozen=True)
class Rule:
    """How a candidate combines evidence: weights of the model's relevance and of sentence
    similarity in the evidence, whether similarity gates the joins, the weights of the
    model's second guess and of the names' similarity to the best in a join, the set rule,
    and how the model's generated lists count (``lists``: ``ListUse``, or None)."""

    lm: float = 1.0
    fit: float = 0.0
    gate: bool = False
    settings: InferenceSettings = DEFAULT_SETTINGS
    second: float = 0.0
    similar: float = 0.0
    lists: ListUse | None = None


def infer_row(row: Row, support: Pairs, rule: Rule) -> list[str]:
    """The objects a rule infers for one request, by the library's selection."""
    if not row["candidates"]:
        return []
    st = rule.settings
    scored = evidence_of(row, rule)
    second = row.get("second", {})
    use = rule.lists
    named = list_votes(row, use) if use is not None else {}
    joins = use.weight if use is not None and use.mode == "join" else 0.0

    def sup(best: str, label: str) -> tuple[float, list[str]]:
        overlap, shared, close = (*support[best][label], 0.0)[:3]
        guess = second.get(label, 0.0) if best == row.get("second_best") else 0.0
        return (st.cooccurrence_weight * overlap + st.shared_word_weight * shared
                + rule.similar * max(close, 0.0) + rule.second * guess
                + joins * named.get(label, (0.0, ""))[0]), []

    chosen = select(scored, row["candidates"], st, sup, _gate(row, rule, named))
    return [o for o, _ in chosen]


def _gate(row: Row, rule: Rule, named: dict[str, tuple[float, str]]) -> dict[str, float] | None:
    """The similarity check a rule applies to joins, with grounded labels let through (``gate``)
    or as the only ones let through (``only``)."""
    mode = rule.lists.mode if rule.lists is not None else ""
    if rule.lists is not None and mode in ("gate", "only"):
        named = {lb: v for lb, v in named.items() if v[0] >= rule.lists.weight - 1e-9}
    if mode == "only":
        return {lb: 99.0 if lb in named else -99.0 for lb in row["lexical"]}
    if not rule.gate:
        return None
    if mode == "gate":
        return {**row["fit"], **dict.fromkeys(named, 99.0)}
    return row["fit"]  # type: ignore[no-any-return]


def evidence_of(row: Row, rule: Rule) -> dict[str, tuple[float, list[str]]]:
    """Each label's evidence under a rule (its weights of relevance, similarity and words)."""
    st, lm, fit = rule.settings, row["lm"], row["fit"]
    use = rule.lists
    voted = list_votes(row, use) if use is not None and use.mode == "vote" else {}
    weight = use.weight if use is not None else 0.0
    return {lb: (rule.lm * lm.get(lb, 0.0) + rule.fit * fit.get(lb, 0.0)
                 + st.place_weight * place + st.word_weight * said
                 + weight * voted.get(lb, (0.0, ""))[0], [])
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


# Raw e5 cosines between two short names are 0.85-0.93 for most pairs; 1.0 is the lexicon's.
LIST_BARS = (0.92, 0.94, 1.0)


def list_grid(mode: str, bars: tuple[float, ...] = LIST_BARS) -> Iterator[Rule]:
    """The rules tried for a generated-list candidate (with sentence similarity's join check,
    as the kept rule): the set rule (weak-evidence bar 0.5, every candidate's choice), the
    similarity bar, and the lists' prompt, count, grounding bar and weight (for ``gate`` and
    ``only``: the share of lists that must name a label)."""
    only = mode == "only"
    shares = [0.0, 0.3, 0.5, 0.7, 0.8] if only else [0.6, 0.7, 0.8, 0.9, 1.0]
    floors = [-9.0, 0.5, 1.0] if only else [0.5, 1.0, 1.5]
    weights = [0.2, 0.4, 0.6] if mode in ("gate", "only") else [0.5, 1.0, 2.0]
    for share, floor, most, fit_bar, prompt, samples, bar, weight in itertools.product(
            shares, floors, [3, 4], [1.5] if only else [1.0, 1.5, 2.0], ["two", "three"], [1, 5],
            bars, weights):
        if samples == 1 and weight != weights[0] and mode in ("gate", "only"):
            continue
        settings = dataclasses.replace(DEFAULT_SETTINGS, join_share=share, floor=floor,
                                       max_objects=most, abstain_below=0.5, fit_bar=fit_bar)
        yield Rule(gate=True, settings=settings,
                   lists=ListUse(prompt=prompt, samples=samples, bar=bar, mode=mode, weight=weight))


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
