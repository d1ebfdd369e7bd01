"""`onsite view RUN.json`, and the --record / --html / --foxglove outputs of `onsite run` and
`bench exp2`."""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from onsite.cli.app import app
from onsite.cli.view_options import ExportChoice, LiveChoice, LiveOptions
from onsite.errors import UsageError

if TYPE_CHECKING:
    from onsite.knowledge import KnowledgeSet
    from onsite.runs import RunResult
    from onsite.scenario import Scenario
    from onsite.site import Site
    from onsite.viz.watch import FleetWatch

def export_run(run: RunResult, site: Site, knowledge: KnowledgeSet, files: ExportChoice) -> None:
    """Write the recording and/or the replay page a command asked for, and say where."""
    if not files.wanted:
        return
    from onsite.viz import build_replay, write_page

    files.check(site, knowledge)
    replay = build_replay(run, site, knowledge, files.record_object, files.grid())
    if files.record is not None:
        from onsite.viz.record import write_mcap

        counts = write_mcap(replay, files.record)
        typer.echo(f"wrote {files.record} ({sum(counts.values())} messages on {len(counts)} "
                   "channels)", err=True)
    if files.html is not None:
        write_page(replay, files.html)
        typer.echo(f"wrote {files.html}", err=True)


def serve_live(run: RunResult, site: Site, knowledge: KnowledgeSet, files: ExportChoice,
               live: LiveOptions) -> None:
    """Play the run to Foxglove over a WebSocket on 127.0.0.1, in real time, until Ctrl-C."""
    import time

    from onsite.viz import build_replay
    from onsite.viz.live import LiveServer, stream
    from onsite.viz.record import publish_scene

    files.check(site, knowledge)
    replay = build_replay(run, site, knowledge, files.record_object, files.grid())
    wait = 600.0 if live.wait is None else live.wait
    sys.stdout.flush()  # what the command printed, before waiting for a client
    with LiveServer(live.port) as server:
        typer.echo(f"serving the run on ws://127.0.0.1:{server.port}: in Foxglove, Open connection, "
                   f"Foxglove WebSocket (the run starts when a client subscribes, at most {wait:g} s; "
                   "Ctrl-C stops)", err=True)
        try:
            stream(replay, server, client_timeout=wait)
            typer.echo(f"the run ended ({replay.end:.1f} s); still serving its scene", err=True)
            _serve_on(lambda: publish_scene(replay, server.channels, time.time()))
        except KeyboardInterrupt:
            typer.echo("stopped", err=True)


def _serve_on(refresh: Callable[[], None] | None) -> None:
    """Keep serving (refreshing the scene, if asked) until Ctrl-C."""
    import time

    from onsite.viz.live import REFRESH

    sys.stdout.flush()
    while True:
        time.sleep(REFRESH)
        if refresh is not None:
            refresh()


@contextlib.contextmanager
def watching(files: ExportChoice, live: LiveOptions | None, seed: int = 0
             ) -> Iterator[FleetWatch]:
    """A fleet run's watch (the robots and plan hooks): live while it runs when asked; once the
    block ends, the recording and page it asked for, and the live view kept up until Ctrl-C."""
    from onsite.viz.live import LiveServer
    from onsite.viz.watch import FleetWatch

    with contextlib.ExitStack() as stack:
        server = stack.enter_context(LiveServer(live.port)) if live is not None else None
        wait = (live.wait or 0.0) if live is not None else 0.0
        if server is not None:
            typer.echo(f"serving the fleet run on ws://127.0.0.1:{server.port}: in Foxglove, Open "
                       "connection, Foxglove WebSocket" + (f" (the robots start when a client "
                       f"subscribes, at most {wait:g} s)" if wait else ""), err=True)
        watch = stack.enter_context(FleetWatch(server, obj=files.record_object, seed=seed,
                                               client_timeout=wait, grid=files.grid()))
        yield watch
        if watch.result is not None and watch.site is not None:
            export_run(watch.result, watch.site, watch.knowledge, files)
        if server is not None:
            try:
                typer.echo("the run ended; still serving its last state (Ctrl-C stops)", err=True)
                _serve_on(None)
            except KeyboardInterrupt:
                typer.echo("stopped", err=True)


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
    files: ExportChoice,
    live: LiveChoice,
    scenario: Annotated[str | None, typer.Option(
        "--scenario", help="Scenario name or YAML path; default the run's.", show_default=False)] = None,
    knowledge: Annotated[str | None, typer.Option(
        "--knowledge", help="Knowledge set or path; default the run's.", show_default=False)] = None,
) -> None:
    """Turn a saved run into a replay page (--html), a Foxglove recording (--record) or a live view."""
    serve = live.options()
    if not files.wanted and serve is None:
        raise UsageError("say what to make: --html run.html, --record run.mcap or --foxglove")
    from onsite.knowledge_sets import DEFAULT_KNOWLEDGE, resolve_knowledge
    from onsite.viz.runfile import read_run

    run = read_run(run_json)
    sc = _scenario_for(run, scenario)
    ks = resolve_knowledge(knowledge or run.knowledge or DEFAULT_KNOWLEDGE, sc, seed=run.seed)
    export_run(run, sc.site, ks, files)
    if serve is not None:
        serve_live(run, sc.site, ks, files, serve)
