"""`onsite view RUN.json`, and the --record / --html outputs of `onsite run` and `bench exp2`."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from onsite.cli.app import app
from onsite.errors import UsageError

if TYPE_CHECKING:
    from onsite.knowledge import KnowledgeSet
    from onsite.pipeline import RunResult
    from onsite.scenario import Scenario
    from onsite.site import Site

RecordOption = Annotated[
    Path | None,
    typer.Option("--record", help="Write an MCAP recording of the run (open it in Foxglove).",
                 dir_okay=False, show_default=False),
]
HtmlOption = Annotated[
    Path | None,
    typer.Option("--html", help="Write a one-file HTML replay page of the run.", dir_okay=False,
                 show_default=False),
]
ObjectOption = Annotated[
    str | None,
    typer.Option("--record-object", help="Object whose presence the knowledge heat layers show;"
                 " default the first subtask's.", show_default=False),
]


def check_object(obj: str | None, site: Site, knowledge: KnowledgeSet | None = None) -> None:
    """Fail early when --record-object names no object the site or the knowledge has."""
    known = set(site.labels) | {o for k in (knowledge or {}).values() for o in k.objects}
    if obj is not None and known and obj not in known:
        raise UsageError(f"unknown object {obj!r} for --record-object; use one of {', '.join(sorted(known))}")


def export_run(run: RunResult, site: Site, knowledge: KnowledgeSet, *, record: Path | None,
               html: Path | None, obj: str | None) -> None:
    """Write the recording and/or the replay page a command asked for, and say where."""
    if record is None and html is None:
        return
    from onsite.viz import build_replay, write_page

    check_object(obj, site, knowledge)
    replay = build_replay(run, site, knowledge, obj)
    if record is not None:
        from onsite.viz.record import write_mcap

        counts = write_mcap(replay, record)
        typer.echo(f"wrote {record} ({sum(counts.values())} messages on {len(counts)} channels)",
                   err=True)
    if html is not None:
        write_page(replay, html)
        typer.echo(f"wrote {html}", err=True)


def serve_live(run: RunResult, site: Site, knowledge: KnowledgeSet, obj: str | None, port: int) -> None:
    """Play the run to Foxglove over a WebSocket on 127.0.0.1, in real time, until Ctrl-C."""
    import time

    from onsite.viz import build_replay
    from onsite.viz.live import REFRESH, LiveServer, stream
    from onsite.viz.record import publish_scene

    check_object(obj, site, knowledge)
    replay = build_replay(run, site, knowledge, obj)
    with LiveServer(port) as server:
        typer.echo(f"serving the run on ws://127.0.0.1:{server.port}: in Foxglove, Open connection, "
                   "Foxglove WebSocket (the run starts when a client subscribes; Ctrl-C stops)", err=True)
        try:
            stream(replay, server, client_timeout=600.0)
            typer.echo(f"the run ended ({replay.end:.1f} s); still serving its scene", err=True)
            while True:
                time.sleep(REFRESH)
                publish_scene(replay, server.channels, time.time())
        except KeyboardInterrupt:
            typer.echo("stopped", err=True)


def read_run(path: Path) -> RunResult:
    """A run from ``onsite run --json`` output (or the ``result`` of ``bench exp2 --json``)."""
    from pydantic import ValidationError

    from onsite.errors import first_problem
    from onsite.pipeline import RunResult

    try:
        data: Any = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError as err:
        raise UsageError(f"{path}: no such file; give the JSON that onsite run --json printed") from err
    except json.JSONDecodeError as err:
        raise UsageError(f"{path}:{err.lineno}: not valid JSON ({err.msg})") from err
    if isinstance(data, dict) and isinstance(data.get("result"), dict):
        data = data["result"]
    try:
        return RunResult.model_validate(data)
    except ValidationError as err:
        where, msg = first_problem(err)
        raise UsageError(f"{path}: not a run ({where}: {msg}); save one with onsite run ... --json") from err


def _scenario_for(run: RunResult, override: str | None) -> Scenario:
    from onsite.scenario import load_scenario

    try:
        return load_scenario(override or run.scenario)
    except UsageError as err:
        if override:
            raise
        raise UsageError(f"the run's scenario {run.scenario!r} is not built in; give its file with "
                         "--scenario PATH") from err


@app.command("view")
def view_command(
    run_json: Annotated[Path, typer.Argument(help="A run saved with: onsite run ... --json > RUN.json",
                                             dir_okay=False)],
    html: HtmlOption = None,
    record: RecordOption = None,
    record_object: ObjectOption = None,
    scenario: Annotated[str | None, typer.Option(
        "--scenario", help="Scenario name or YAML path; default the run's.", show_default=False)] = None,
    knowledge: Annotated[str | None, typer.Option(
        "--knowledge", help="Knowledge set or path; default the run's.", show_default=False)] = None,
    foxglove: Annotated[int | None, typer.Option(
        "--foxglove", help="Play the run live to Foxglove on this port of 127.0.0.1 (8765 is"
        " Foxglove's default).", min=0, max=65535, show_default=False)] = None,
) -> None:
    """Turn a saved run into a replay page (--html), a Foxglove recording (--record) or a live view."""
    if html is None and record is None and foxglove is None:
        raise UsageError("say what to make: --html run.html, --record run.mcap or --foxglove 8765")
    from onsite.knowledge_sets import DEFAULT_KNOWLEDGE, resolve_knowledge

    run = read_run(run_json)
    sc = _scenario_for(run, scenario)
    ks = resolve_knowledge(knowledge or run.knowledge or DEFAULT_KNOWLEDGE, sc, seed=run.seed)
    export_run(run, sc.site, ks, record=record, html=html, obj=record_object)
    if foxglove is not None:
        serve_live(run, sc.site, ks, record_object, foxglove)
