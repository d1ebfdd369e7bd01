"""`onsite learn` and `onsite knowledge plot`: learn each robot's on-site knowledge, draw it."""

from __future__ import annotations

import json
import re
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from onsite.cli.app import JsonFlag, KnowledgeOpt, ScenarioOpt, app, knowledge_app, seed_option
from onsite.cli.bag_options import BagLog
from onsite.cli.groups import OptionGroup
from onsite.cli.output import Progress, err_console, note
from onsite.errors import UsageError

if TYPE_CHECKING:
    from onsite.knowledge import KnowledgeSet
    from onsite.occupancy import OccupancyMap
    from onsite.scenario import Scenario
    from onsite.spatial_concepts import Learned, Observation

SeedOpt = Annotated[int, seed_option("for the generated sessions and the learner")]
MapOpt = Annotated[Path | None, typer.Option(
    "--map", metavar="YAML", dir_okay=False, show_default=False,
    help="The robot's own map (map_server YAML with its PGM or PNG): places whose region or "
         "goal lies in a wall or unmapped space are named.")]
KnowledgeSeedOpt = Annotated[int, seed_option("the knowledge is learned with (for learned knowledge)")]


ROBOT_ID = re.compile(r"\w[\w.-]{0,63}")
STAGE_EVERY = 5_000
"""Sessions between the stage lines a long log's learning writes on stderr."""


@dataclass(frozen=True)
class RobotLog(OptionGroup):
    """One robot's observation log to learn from, instead of the scenario's generated sessions."""

    observations: Annotated[
        Path | None, typer.Option("--observations", help="A robot's JSONL log to learn from.")
    ] = None
    robot: Annotated[str | None, typer.Option("--robot", help="Robot id of the log.")] = None
    place_words: Annotated[
        str | None, typer.Option("--place-words", help="Comma-separated words that name places.")
    ] = None
    unit: Annotated[float, typer.Option(
        "--unit", min=1e-6, max=1e6, metavar="U",
        help="The log's map units per metre (100: centimetres): places' poses are in metres.")] = 1.0

    def read(self, bag: BagLog) -> tuple[str, list[Observation], list[str] | None]:
        """The robot id, its log or bag (read and checked in full before learning) and the place
        words."""
        from onsite.spatial_concepts import read_observations

        given = "--observations" if self.observations is not None else "--bag"
        if self.observations is not None and bag.bag is not None:
            raise UsageError("give --observations FILE or --bag PATH, not both")
        if self.robot is None:
            raise UsageError(f"{given} needs --robot ID: the robot whose log it is")
        if not ROBOT_ID.fullmatch(self.robot):
            raise UsageError(f"--robot {self.robot!r}: use letters, digits, '_', '-' and '.' (at most "
                             "64, not starting with '.' or '-')")
        words = _place_words(self.place_words)
        log = read_observations(self.observations) if self.observations is not None else bag.read()
        return self.robot, log, words


def _place_words(spec: str | None) -> list[str] | None:
    """The words of ``--place-words``, each free of control and format characters."""
    from onsite.limits import check_text

    words = [w.strip() for w in spec.split(",") if w.strip()] if spec else None
    if spec is not None and not words:
        raise UsageError("--place-words is empty; give words like kitchen,bedroom")
    try:
        return [check_text(w, "word") for w in words] if words else None
    except ValueError as err:
        raise UsageError(f"--place-words: {err}") from None


@app.command("learn")
def learn_command(
    scenario: ScenarioOpt,
    log: RobotLog,
    bag: BagLog,
    seed: SeedOpt = 0,
    visits: Annotated[
        int | None, typer.Option("--visits", min=1, max=10_000,
                                 help="Sessions per room (default: scenario's).")
    ] = None,
    out: Annotated[Path | None, typer.Option(
        "--out", metavar="DIR", help="Folder for ROBOT.json files [default: ./knowledge; with --json: none].",
    )] = None,
    as_json: JsonFlag = False,
    no_cache: Annotated[bool, typer.Option("--no-cache", help="Learn again, ignore the cache.")]
    = False,
    map_file: MapOpt = None,
) -> None:
    """Learn every robot's knowledge (or one robot's from a log or a rosbag), print and save it.

    Files are written to --out; without --out, to ./knowledge unless --json is given. The JSON
    also lists every session's concept, region and place ("sessions").
    """
    from onsite.cli.progress import progress_bar
    from onsite.cli.render import print_knowledge
    from onsite.knowledge import save_knowledge

    folder = out if out is not None or as_json else Path("knowledge")
    if folder is not None and folder.exists() and not folder.is_dir():
        raise UsageError(f"--out {folder}: is a file; give a folder for the ROBOT.json files")
    bag.check_unused()
    grid = _grid(map_file)
    own = log.observations is not None or bag.bag is not None
    with progress_bar("learning sessions") as bar:
        tick = _with_stage_lines(bar)
        if own:
            sessions, knowledge = _learn_log(log, bag, seed, tick)
        else:
            sessions, knowledge = _learn_scenario(scenario, log, seed, visits, sessions=as_json,
                                                  use_cache=not no_cache, tick=tick)
    written = save_knowledge(knowledge, folder) if folder is not None else []
    if own:  # after the outputs: an error stays the first line
        for k in knowledge.values():
            _report_place_names(k.source)
    _report_on_map(knowledge, grid)
    if as_json:
        typer.echo(json.dumps({r: x.to_data() for r, x in sessions.items()}, indent=2, allow_nan=False))
    else:
        for k in knowledge.values():
            print_knowledge(k)
    if written:
        note(f"wrote {', '.join(str(p) for p in written)}")


def _with_stage_lines(bar: Progress) -> Progress:
    """``bar``, which draws on a terminal only, plus a stage line on stderr every
    ``STAGE_EVERY`` sessions and when the online pass ends (refining the whole log follows):
    a long log says how far it is wherever stderr goes."""
    start = time.perf_counter()
    say = _stage_printer()

    def tick(done: int, total: int) -> None:
        bar(done, total)
        if total < STAGE_EVERY or (done % STAGE_EVERY and done != total):
            return
        spent = time.perf_counter() - start
        if done == total:
            say(f"learned {total:,} sessions online in {spent:.0f} s; refining over the whole log")
        else:
            say(f"learning: {done:,} of {total:,} sessions, {spent:.0f} s")
    return tick


def _stage_printer() -> Callable[[str], None]:
    """Print one plain line on stderr."""
    console = err_console()
    return lambda text: console.print(text, highlight=False, markup=False, soft_wrap=True)


def _report_place_names(source: dict[str, object]) -> None:
    """Say on stderr which words the learner took as place names (``source.place_names``),
    escaped: the words come from a log or a bag."""
    from onsite.limits import one_line

    names = source.get("place_names")
    if isinstance(names, dict):
        said = one_line(", ".join(f"{w} ({v:.2f})" for w, v in names.items()) or "none")
        err_console().print(f"place names (information about the place): {said}", highlight=False,
                            markup=False, soft_wrap=True)


def _learn_log(log: RobotLog, bag: BagLog, seed: int, tick: Progress
               ) -> tuple[dict[str, Learned], KnowledgeSet]:
    """One robot's sessions and knowledge, learned from its log or its bag."""
    from onsite.spatial_concepts import learn

    rid, obs, words = log.read(bag)
    sessions = {rid: learn(rid, obs, place_words=words, seed=seed, progress=tick, unit=log.unit)}
    return sessions, {r: x.knowledge for r, x in sessions.items()}


def _learn_scenario(scenario: str, log: RobotLog, seed: int, visits: int | None, *, sessions: bool,
                    use_cache: bool, tick: Progress) -> tuple[dict[str, Learned], KnowledgeSet]:
    """Every robot's knowledge from the scenario's generated sessions; with ``sessions`` learned
    again (the sessions' assignments are not cached), to report them too."""
    from onsite.scenario import load_scenario
    from onsite.spatial_concepts import learn_scenario_sessions, learned_knowledge

    if log.robot is not None or log.place_words is not None or log.unit != 1.0:
        raise UsageError("--robot, --place-words and --unit go with --observations FILE or "
                         "--bag PATH")
    sc = load_scenario(scenario)
    if sessions:
        learned = learn_scenario_sessions(sc, seed=seed, visits=visits, progress=tick)
        return learned, {r: x.knowledge for r, x in learned.items()}
    return {}, learned_knowledge(sc, seed=seed, visits=visits, use_cache=use_cache, progress=tick)


def _grid(map_file: Path | None) -> OccupancyMap | None:
    """The robot's map, read (one line if it cannot be)."""
    from onsite.occupancy import load_map

    return None if map_file is None else load_map(map_file)


def _report_on_map(knowledge: KnowledgeSet, grid: OccupancyMap | None) -> None:
    """Name each learned place that lies in a wall or in unmapped space of the map."""
    if grid is None:
        return
    from onsite.spatial_concepts.on_map import place_notes

    lines = [line for k in knowledge.values() for line in place_notes(k, grid)]
    for line in lines:
        note(line)
    if not lines:
        note(f"every learned place is on free space of the map {grid.source}")


@knowledge_app.command("plot")
def knowledge_plot(
    scenario: ScenarioOpt,
    knowledge: KnowledgeOpt,
    seed: KnowledgeSeedOpt = 0,
    out: Annotated[Path, typer.Option("--out", metavar="PNG", help="PNG file to write.")] = Path(
        "knowledge.png"),
    map_file: MapOpt = None,
) -> None:
    """Draw each robot's learned regions on the floor plan and its P(place | object) heatmap."""
    from onsite.cli.render import console
    from onsite.spatial_concepts.plot import plot_knowledge

    if out.suffix.lower() != ".png" or out.is_dir():
        raise UsageError(f"--out {out}: give a file name ending in .png")
    grid = _grid(map_file)
    sc, ks = _knowledge_of(scenario, knowledge, seed)
    console.print(f"wrote {plot_knowledge(ks, out, sc, grid)}")


@knowledge_app.command("show")
def knowledge_show(scenario: ScenarioOpt, knowledge: KnowledgeOpt, seed: KnowledgeSeedOpt = 0) -> None:
    """Print each robot's object-presence table, like the paper's probability tables."""
    from onsite.cli.render import print_knowledge

    for k in _knowledge_of(scenario, knowledge, seed)[1].values():
        print_knowledge(k)


@knowledge_app.command("check")
def knowledge_check(
    scenario: ScenarioOpt,
    knowledge: KnowledgeOpt,
    files: Annotated[list[Path] | None, typer.Argument(
        metavar="[FILE]...", show_default=False,
        help="Knowledge JSON files or folders (a robot's own); else --knowledge's set.")] = None,
    seed: KnowledgeSeedOpt = 0,
    as_json: JsonFlag = False,
) -> None:
    """Say what each robot's knowledge is unsure of (a name shared by two places, two places in
    one, one place in two) and which place to teach again next."""
    from onsite.cli.render import print_findings
    from onsite.knowledge import load_knowledge_path
    from onsite.spatial_concepts.diagnose import diagnose

    ks = ({r: k for f in files for r, k in load_knowledge_path(f).items()} if files
          else _knowledge_of(scenario, knowledge, seed)[1])
    print_findings({r: diagnose(k) for r, k in ks.items()}, as_json)


def _knowledge_of(scenario: str, knowledge: str, seed: int) -> tuple[Scenario, KnowledgeSet]:
    """The scenario and the knowledge set its options name."""
    from onsite.knowledge_sets import resolve_knowledge
    from onsite.scenario import load_scenario

    sc = load_scenario(scenario)
    return sc, resolve_knowledge(knowledge, sc, seed=seed)
