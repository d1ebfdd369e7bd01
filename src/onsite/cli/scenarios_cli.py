"""`onsite scenarios` (list the built-ins) and `onsite scenarios generate` (a large site)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from onsite.cli.app import seed_option, sub_app

scenarios_app = sub_app("scenarios", "Built-in scenarios, and generated sites for scale tests.",
                        invoke_without_command=True, no_args_is_help=False)


def scenarios_command() -> None:
    """List the built-in scenarios."""
    from onsite.cli.output import shown
    from onsite.cli.render import console
    from onsite.scenario import builtin_scenarios, load_scenario

    for name in builtin_scenarios():
        sc = load_scenario(name)
        robots = shown(", ".join(f"{r.id}@{r.zone}" for r in sc.robots.values()))
        console.print(f"[bold]{name}[/]: {shown(sc.description)} ({len(sc.rooms)} rooms, "
                      f"{len(sc.objects)} objects; robots {robots})")


@scenarios_app.callback()
def scenarios_default(ctx: typer.Context) -> None:
    """List the built-in scenarios (the default), or generate a site."""
    if ctx.invoked_subcommand is None:
        scenarios_command()


@scenarios_app.command("list")
def scenarios_list() -> None:
    """List the built-in scenarios."""
    scenarios_command()


@scenarios_app.command("generate")
def scenarios_generate(
    out: Annotated[Path, typer.Option("--out", metavar="FILE", dir_okay=False,
                                      help="Write the scenario YAML here.")],
    rooms: Annotated[int, typer.Option("--rooms", metavar="R", help="Rooms in all.")] = 24,
    robots: Annotated[int, typer.Option("--robots", metavar="N", help="Robots (every fourth "
                                        "is a scout).")] = 4,
    objects: Annotated[int, typer.Option("--objects", metavar="M", help="Objects.")] = 50,
    seed: Annotated[int, seed_option("the generator")] = 0,
) -> None:
    """Write a generated site (rooms on a grid, shared zones, robots that differ) as a scenario."""
    import yaml

    from onsite.bench.fleet_sites import generate_site
    from onsite.cli.output import write_text
    from onsite.scenario import load_scenario

    data = generate_site(rooms, robots, objects, seed)
    write_text(out, yaml.safe_dump(data, sort_keys=False, width=120))
    sc = load_scenario(out)
    typer.echo(f"wrote {out}: {len(sc.rooms)} rooms in {len(sc.zones)} zones, "
               f"{len(sc.robots)} robots, {len(sc.objects)} objects")
