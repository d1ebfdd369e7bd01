"""The typer application and its sub-apps; command modules register on these."""

import typer

app = typer.Typer(
    name="onsite",
    help="Multi-robot task planning with distributed on-site knowledge.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
knowledge_app = typer.Typer(help="Show and plot the robots' on-site knowledge.", no_args_is_help=True)
app.add_typer(knowledge_app, name="knowledge")
