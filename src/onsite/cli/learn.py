"""`onsite learn` and `onsite knowledge plot`: learn each robot's on-site knowledge, draw it."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from onsite.cli.app import (
    DEFAULT_KNOWLEDGE,
    JsonFlag,
    KnowledgeOpt,
    ScenarioOpt,
    app,
    knowledge_app,
    seed_option,
)
from onsite.errors import UsageError

if TYPE_CHECKING:
    from onsite.spatial_concepts import Learned, Observation

SeedOpt = Annotated[int, seed_option("for the generated sessions and the learner")]


ROBOT_ID = re.compile(r"\w[\w.-]{0,63}")


@app.command("learn")
def learn_command(
    scenario: ScenarioOpt = "paper_house",
    seed: SeedOpt = 0,
    visits: Annotated[
        int | None, typer.Option("--visits", min=1, max=10_000,
                                 help="Sessions per room (default: scenario's).")
    ] = None,
    out: Annotated[Path | None, typer.Option(
        "--out", metavar="DIR", help="Folder for ROBOT.json files [default: ./knowledge; with --json: none].",
    )] = None,
    as_json: JsonFlag = False,
    observations: Annotated[
        Path | None, typer.Option("--observations", help="A robot's JSONL log to learn from.")
    ] = None,
    robot: Annotated[str | None, typer.Option("--robot", help="Robot id of the log.")] = None,
    place_words: Annotated[
        str | None, typer.Option("--place-words", help="Comma-separated words that name places.")
    ] = None,
    no_cache: Annotated[bool, typer.Option("--no-cache", help="Learn again, ignore the cache.")]
    = False,
) -> None:
    """Learn every robot's knowledge (or one robot's from a log), print and save it.

    Files are written to --out; without --out, to ./knowledge unless --json is given. The JSON
    also lists every session's concept, region and place ("sessions").
    """
    from onsite.cli.progress import progress_bar
    from onsite.cli.render import print_knowledge
    from onsite.knowledge import save_knowledge
    from onsite.scenario import load_scenario
    from onsite.spatial_concepts import learn, learn_scenario_sessions, learned_knowledge

    folder = out if out is not None or as_json else Path("knowledge")
    if folder is not None and folder.exists() and not folder.is_dir():
        raise UsageError(f"--out {folder}: is a file; give a folder for the ROBOT.json files")
    sessions: dict[str, Learned] = {}
    if observations is not None:
        rid, obs, words = _read_log(observations, robot, place_words)
        with progress_bar("learning sessions") as tick:
            sessions = {rid: learn(rid, obs, place_words=words, seed=seed, progress=tick)}
        knowledge = {r: x.knowledge for r, x in sessions.items()}
    else:
        if robot is not None or place_words is not None:
            raise UsageError("--robot and --place-words go with --observations FILE")
        sc = load_scenario(scenario)
        with progress_bar("learning sessions") as tick:
            if as_json:  # the sessions' assignments are not cached: learn them again
                sessions = learn_scenario_sessions(sc, seed=seed, visits=visits, progress=tick)
                knowledge = {r: x.knowledge for r, x in sessions.items()}
            else:
                knowledge = learned_knowledge(sc, seed=seed, visits=visits,
                                              use_cache=not no_cache, progress=tick)
    written = save_knowledge(knowledge, folder) if folder is not None else []
    if observations is not None:  # after the outputs: an error stays the first line
        for k in knowledge.values():
            _report_place_names(k.source)
    if as_json:
        data = {r: x.to_data() for r, x in sessions.items()}
        typer.echo(json.dumps(data, indent=2, allow_nan=False))
    else:
        for k in knowledge.values():
            print_knowledge(k)
    if written:
        from rich.console import Console

        Console(stderr=True).print(f"wrote {', '.join(str(p) for p in written)}")


def _report_place_names(source: dict[str, object]) -> None:
    """Say on stderr which words the learner took as place names (``source.place_names``)."""
    names = source.get("place_names")
    if isinstance(names, dict):
        from rich.console import Console

        said = ", ".join(f"{w} ({v:.2f})" for w, v in names.items()) or "none"
        Console(stderr=True).print(f"place names (information about the place): {said}",
                                   highlight=False, markup=False)


def _read_log(
    path: Path, robot: str | None, place_words: str | None
) -> tuple[str, list[Observation], list[str] | None]:
    """The robot id, its log (read and checked in full before learning) and the place words."""
    from onsite.spatial_concepts import read_observations

    if robot is None:
        raise UsageError("--observations needs --robot ID: the robot whose log it is")
    if not ROBOT_ID.fullmatch(robot):
        raise UsageError(f"--robot {robot!r}: use letters, digits, '_', '-' and '.' (at most 64, "
                         "not starting with '.' or '-')")
    words = [w.strip() for w in place_words.split(",") if w.strip()] if place_words else None
    if place_words is not None and not words:
        raise UsageError("--place-words is empty; give words like kitchen,bedroom")
    return robot, read_observations(path), words


@knowledge_app.command("plot")
def knowledge_plot(
    scenario: ScenarioOpt = "paper_house",
    seed: Annotated[int, seed_option("the knowledge is learned with (for learned knowledge)")] = 0,
    out: Annotated[Path, typer.Option("--out", metavar="PNG", help="PNG file to write.")] = Path(
        "knowledge.png"),
    knowledge: KnowledgeOpt = DEFAULT_KNOWLEDGE,
) -> None:
    """Draw each robot's learned regions on the floor plan and its P(place | object) heatmap."""
    from onsite.cli.render import console
    from onsite.knowledge_sets import resolve_knowledge
    from onsite.scenario import load_scenario
    from onsite.spatial_concepts.plot import plot_knowledge

    if out.suffix.lower() != ".png" or out.is_dir():
        raise UsageError(f"--out {out}: give a file name ending in .png")
    sc = load_scenario(scenario)
    ks = resolve_knowledge(knowledge, sc, seed=seed)
    console.print(f"wrote {plot_knowledge(ks, out, sc)}")
