"""`onsite learn` and `onsite knowledge plot`: learn each robot's on-site knowledge, draw it."""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from onsite.cli.app import app, knowledge_app
from onsite.cli.render import console, print_knowledge
from onsite.errors import UsageError
from onsite.knowledge import KnowledgeSet, load_knowledge_path
from onsite.scenario import load_scenario
from onsite.spatial_concepts import learn_robot, learned_knowledge, read_observations

ScenarioOpt = Annotated[str, typer.Option("--scenario", help="Built-in scenario name or YAML path.")]
SeedOpt = Annotated[int, typer.Option("--seed", help="Seed for the sessions and the learner.")]


@app.command("learn")
def learn_command(
    scenario: ScenarioOpt = "paper_house",
    seed: SeedOpt = 0,
    visits: Annotated[
        int | None, typer.Option("--visits", min=1, help="Sessions per room (default: scenario's).")
    ] = None,
    out: Annotated[Path, typer.Option("--out", help="Folder for ROBOT.json files.")] = Path(
        "knowledge"
    ),
    as_json: Annotated[bool, typer.Option("--json", help="Print {robot: knowledge} JSON.")] = False,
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
    """Learn every robot's knowledge (or one robot's from a log), print and save it."""
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: is a file; give a folder for the ROBOT.json files")
    with _progress_bar() as tick:
        if observations is not None:
            knowledge = _learn_log(observations, robot, place_words, seed, tick)
        else:
            if robot is not None or place_words is not None:
                raise UsageError("--robot and --place-words go with --observations FILE")
            sc = load_scenario(scenario)
            knowledge = learned_knowledge(sc, seed=seed, visits=visits, use_cache=not no_cache,
                                          progress=tick)
    written = _write_atomically(knowledge, out)
    if as_json:
        typer.echo(json.dumps({r: k.model_dump(mode="json") for r, k in knowledge.items()},
                              indent=2))
    else:
        for k in knowledge.values():
            print_knowledge(k)
    Console(stderr=True).print(f"wrote {', '.join(str(p) for p in written)}")


def _learn_log(
    path: Path, robot: str | None, place_words: str | None, seed: int,
    tick: Callable[[int, int], None],
) -> KnowledgeSet:
    """Learn one robot from a JSONL log (read and checked in full before learning)."""
    if robot is None:
        raise UsageError("--observations needs --robot ID: the robot whose log it is")
    words = [w.strip() for w in place_words.split(",") if w.strip()] if place_words else None
    if place_words is not None and not words:
        raise UsageError("--place-words is empty; give words like kitchen,bedroom")
    obs = read_observations(path)
    return {robot: learn_robot(robot, obs, place_words=words, seed=seed, progress=tick)}


@contextmanager
def _progress_bar() -> Iterator[Callable[[int, int], None]]:
    """A rich progress bar on stderr; yields the ``progress(done, total)`` callback."""
    bar = Progress(TextColumn("learning sessions"), BarColumn(), MofNCompleteColumn(),
                   TimeElapsedColumn(), console=Console(stderr=True), transient=True)
    task = bar.add_task("learn", total=None)

    def tick(done: int, total: int) -> None:
        bar.update(task, completed=done, total=total)

    with bar:
        yield tick


def _write_atomically(knowledge: KnowledgeSet, folder: Path) -> list[Path]:
    """Write ROBOT.json files via temporary files and renames: never a partial file."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for robot, k in knowledge.items():
        path = folder / f"{robot}.json"
        tmp = folder / f".{robot}.json.{os.getpid()}.tmp"
        tmp.write_text(k.model_dump_json(indent=2))
        os.replace(tmp, path)
        paths.append(path)
    return paths


@knowledge_app.command("plot")
def knowledge_plot(
    scenario: ScenarioOpt = "paper_house",
    seed: SeedOpt = 0,
    out: Annotated[Path, typer.Option("--out", help="PNG file to write.")] = Path("knowledge.png"),
    knowledge: Annotated[
        Path | None, typer.Option("--knowledge", help="Knowledge JSON file/folder to draw.")
    ] = None,
) -> None:
    """Draw each robot's learned regions on the floor plan and its P(place | object) heatmap."""
    from onsite.spatial_concepts.plot import plot_knowledge

    if out.suffix.lower() != ".png":
        raise UsageError(f"--out {out}: give a file name ending in .png")
    sc = load_scenario(scenario)
    ks = load_knowledge_path(knowledge) if knowledge else learned_knowledge(sc, seed=seed)
    console.print(f"wrote {plot_knowledge(ks, out, sc)}")
