"""`onsite bench learning`: score spatial concepts learned from a log against its true labels."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from onsite.cli import output
from onsite.cli.app import JsonFlag, seed_option
from onsite.cli.bench_options import OutJsonOpt, bench_app
from onsite.cli.groups import OptionGroup, number_option
from onsite.core.documents import JsonObject
from onsite.errors import UsageError

if TYPE_CHECKING:
    from onsite.bench.learning import LearningScore
    from onsite.spatial_concepts import SpatialConceptConfig

HEADERS = ["seed", "concept ARI", "region ARI", "places (true)", "concepts", "regions (true)",
           "P(true place | object)"]


@dataclass(frozen=True)
class LearningLog(OptionGroup):
    """The log to learn from: a file and its truth, or a generated log."""

    observations: Annotated[Path | None, typer.Option(
        "--observations", metavar="JSONL", help="The log to learn from (with --truth).")] = None
    truth: Annotated[Path | None, typer.Option(
        "--truth", metavar="JSON", help='True labels: {"sessions": [{"place", "region"}], '
        '"objects": {label: place}}.')] = None
    log: Annotated[str | None, typer.Option(
        "--log", metavar="NAME", help="A generated log instead: office_floor, building, "
        "shared_names_home, teaching_home or lab_floor.")] = None
    features: Annotated[int, typer.Option(
        "--features", min=0, max=4096, metavar="F", help="With --log: image features per session.")] = 0
    unit: Annotated[float, number_option(
        "--unit", low=1e-3, high=1e3, metavar="U", help="With --log: map units per metre (100: centimetres).")
    ] = 1.0

    def load(self, seed: int) -> tuple[list[Any], Any, JsonObject]:
        """The log, its truth and a record of where they came from."""
        from onsite.bench.learning import read_truth, synthetic_log
        from onsite.spatial_concepts import read_observations

        if self.log is not None:
            if self.observations is not None or self.truth is not None:
                raise UsageError("--log NAME replaces --observations and --truth; give one or the other")
            obs, labels = synthetic_log(self.log, seed, features=self.features, unit=self.unit)
            return obs, labels, {"log": self.log, "seed": seed, "features": self.features,
                                 "unit": self.unit}
        if self.observations is None or self.truth is None:
            raise UsageError("give --observations FILE and --truth FILE, or --log NAME")
        return (read_observations(self.observations), read_truth(self.truth),
                {"observations": str(self.observations), "truth": str(self.truth)})


@bench_app.command("learning")
def learning_command(
    inputs: LearningLog,
    seed: Annotated[int, seed_option("of the learner (and of --log): the first of --seeds")] = 0,
    seeds: Annotated[int, typer.Option("--seeds", min=1, max=100, metavar="K",
                                       help="Learn with seeds N..N+K-1.")] = 3,
    place_words: Annotated[str | None, typer.Option(
        "--place-words", metavar="A,B,...",
        help="Comma-separated place words [default: the true place labels].")]
    = None,
    hyper: Annotated[str, typer.Option(
        "--config", metavar="NAME", help="Hyperparameters: logs (adaptive) or paper.")] = "logs",
    plot: Annotated[Path | None, typer.Option(
        "--plot", metavar="PNG", help="Draw the first seed's regions over the sessions.")] = None,
    out: OutJsonOpt = None,
    as_json: JsonFlag = False,
) -> None:
    """Learn a log over several seeds; ARI of concepts and regions, places vs the truth."""
    from onsite.bench.learning import evaluate, summary

    cfg = _hyperparameters(hyper)
    if plot is not None and plot.suffix.lower() != ".png":
        raise UsageError(f"--plot {plot}: give a file name ending in .png")
    obs, labels, source = inputs.load(seed)
    words = [w.strip() for w in place_words.split(",") if w.strip()] if place_words else None
    runs = list(range(seed, seed + seeds))
    with output.progress("learning") as tick:
        scores, first = evaluate(obs, labels, runs, place_words=words, config=cfg, progress=tick)
    mean = summary(scores)
    if plot is not None:
        from onsite.spatial_concepts.plot import plot_sessions

        plot_sessions(obs, first, plot, [t.place for t in labels.sessions])
        output.wrote(plot)
    output.write_json(out, {"source": source, "seeds": runs, "config": cfg.record(),
                            "sessions": len(obs), "summary": mean,
                            "runs": [s.model_dump() for s in scores]}, stdout=as_json)
    if not as_json:
        _print(scores, runs, mean, source)
        names = first.knowledge.source.get("place_names")
        if isinstance(names, dict):
            output.err_console().print(f"words taken as place names (seed {runs[0]}): "
                              f"{', '.join(names) or 'none'}", highlight=False, markup=False)


def _hyperparameters(name: str) -> SpatialConceptConfig:
    """The learner's hyperparameters ``--config`` names."""
    from onsite.spatial_concepts import SpatialConceptConfig

    if name not in ("logs", "paper"):
        raise UsageError(f"--config {name!r}: use logs or paper")
    return SpatialConceptConfig.for_logs() if name == "logs" else SpatialConceptConfig()


def _print(scores: list[LearningScore], runs: list[int], mean: JsonObject,
           source: JsonObject) -> None:
    from onsite.cli.render import console

    def row(name: str, s: JsonObject) -> list[str]:
        p = s["presence_of_true_place"]
        return [name, f"{s['concept_ari']:.3f}", f"{s['region_ari']:.3f}",
                f"{s['places']:g} ({s['true_places']:g})", f"{s['concepts']:g}",
                f"{s['regions']:g} ({s['true_regions']:g})", "-" if p is None else f"{p:.3f}"]

    body = [row(str(r), s.model_dump()) for r, s in zip(runs, scores, strict=True)]
    body.append(row("mean", mean))
    title = "Spatial concepts against the truth: " + ", ".join(f"{k} {v}" for k, v in source.items())
    console.print(output.table((HEADERS, body), title))
