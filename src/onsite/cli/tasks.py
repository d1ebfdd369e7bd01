"""`onsite tasks submit|list|show|cancel|watch`: the household service's client (onsite serve)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any

import typer

from onsite.cli.app import JsonFlag, sub_app
from onsite.limits import one_line as shown

if TYPE_CHECKING:
    from onsite.service.client import Client

tasks_app = sub_app("tasks", "Send tasks to the household service (onsite serve) and follow them.")

UrlOpt = Annotated[str | None, typer.Option(
    "--url", metavar="URL", envvar="ONSITE_SERVE_URL", show_default=False,
    help="The service's address (default http://127.0.0.1:8737).")]
TokenOpt = Annotated[str | None, typer.Option(
    "--token", metavar="TOKEN", show_default=False,
    help="The service's bearer token (default: $ONSITE_SERVE_TOKEN, else the token file of a "
         "service on this machine).")]
CaOpt = Annotated[str | None, typer.Option(
    "--cafile", metavar="FILE", show_default=False,
    help="Trust this CA (or self-signed) certificate for an https service.")]
TaskId = Annotated[int, typer.Argument(min=1, metavar="ID", help="The task's id.")]
ENDED = ("succeeded", "partly", "failed", "cancelled", "refused")


def _client(url: str | None, token: str | None, cafile: str | None) -> Client:
    from onsite.service.client import DEFAULT_URL, Client
    from onsite.service.token import client_token

    return Client(url or DEFAULT_URL, client_token(token), cafile)


@tasks_app.command("submit")
def submit_command(
    instruction: Annotated[str, typer.Argument(help="What the robots should do, in plain words.")],
    planner: Annotated[str | None, typer.Option("--planner", metavar="NAME", show_default=False,
                                                help="The planner (default: the service's).")] = None,
    priority: Annotated[int, typer.Option("--priority", min=-100, max=100, metavar="N",
                                          help="Higher runs first among waiting tasks.")] = 0,
    url: UrlOpt = None, token: TokenOpt = None, cafile: CaOpt = None, as_json: JsonFlag = False,
) -> None:
    """Submit a task; prints its id."""
    from onsite.cli.options import instruction_text

    body: dict[str, Any] = {"instruction": instruction_text(instruction), "priority": priority}
    if planner:
        body["planner"] = planner
    task = _client(url, token, cafile).call("POST", "/v1/tasks", body)
    typer.echo(_json(task) if as_json else f"task {task['id']}: {task['state']}")


@tasks_app.command("list")
def list_command(
    state: Annotated[list[str] | None, typer.Option(
        "--state", metavar="STATE", show_default=False,
        help="Only tasks in this state (repeatable): queued, planning, running, succeeded, partly, "
             "failed, cancelled, refused.")] = None,
    url: UrlOpt = None, token: TokenOpt = None, cafile: CaOpt = None, as_json: JsonFlag = False,
) -> None:
    """List the tasks, oldest first."""
    from urllib.parse import urlencode

    query = ("?" + urlencode([("state", s) for s in state])) if state else ""
    tasks = _client(url, token, cafile).call("GET", "/v1/tasks" + query)
    if as_json:
        typer.echo(_json(tasks))
        return
    for t in tasks:
        robots = ",".join(t["robots"]) or "-"
        typer.echo(shown(f"{t['id']:>5}  {t['state']:<9}  {robots:<15}  {t['instruction']}  {t['reason']}"))


@tasks_app.command("show")
def show_command(task_id: TaskId, url: UrlOpt = None, token: TokenOpt = None, cafile: CaOpt = None,
                 as_json: JsonFlag = False) -> None:
    """One task: its state, plan with reasons, every step and every object's fate."""
    task = _client(url, token, cafile).call("GET", f"/v1/tasks/{task_id}")
    typer.echo(_json(task) if as_json else _shown(task))


@tasks_app.command("cancel")
def cancel_command(task_id: TaskId, url: UrlOpt = None, token: TokenOpt = None, cafile: CaOpt = None,
                   as_json: JsonFlag = False) -> None:
    """Cancel a task (a running one stops: every call in flight is cancelled)."""
    task = _client(url, token, cafile).call("POST", f"/v1/tasks/{task_id}/cancel")
    typer.echo(_json(task) if as_json else f"task {task['id']}: {task['state']}")


@tasks_app.command("watch")
def watch_command(
    task_id: Annotated[int | None, typer.Argument(min=1, metavar="[ID]", show_default=False,
                                                  help="Follow this task until it ends.")] = None,
    url: UrlOpt = None, token: TokenOpt = None, cafile: CaOpt = None, as_json: JsonFlag = False,
) -> None:
    """Print the service's events as they come (one task's, until it ends, when an id is given)."""
    client = _client(url, token, cafile)
    if task_id is not None:
        task = client.call("GET", f"/v1/tasks/{task_id}")
        if task["state"] in ENDED:
            typer.echo(_json(task) if as_json else _event({"event": "task", **task}))
            return
    for event in client.events():
        if task_id is not None and task_id not in (event.get("id"), event.get("task")):
            continue
        typer.echo(_json(event) if as_json else _event(event))
        if task_id is not None and event["event"] == "task" and event["state"] in ENDED:
            return


def _event(event: dict[str, Any]) -> str:
    if event["event"] == "task":
        return shown(f"task {event['id']}: {event['state']}" + (f": {event['reason']}" if event.get("reason")
                                                                else ""))
    if event["event"] == "step":
        step = event["step"]
        end = f": {step['outcome']}" if event.get("phase") == "finished" else " ..."
        return shown(f"task {event['task']} {event['robot']} {step['skill']} {step['argument']}{end}")
    return shown(f"task {event.get('task')}: {event['event']}")


def _shown(task: dict[str, Any]) -> str:
    lines = [f"task {task['id']}: {task['state']}" + (f": {task['reason']}" if task["reason"] else ""),
             f"instruction: {task['instruction']}  (planner {task['planner']})"]
    for sid, a in (task.get("plan") or {}).get("allocation", {}).items():
        lines.append(f"  {sid} -> {a['robot']}: {a['reason']}")
    for s in task["steps"]:
        step = s["step"]
        why = f" ({step['reason']})" if step.get("reason") else ""
        lines.append(f"  {s['robot']} {step['step']:>3} {step['skill']} {step['argument']}: "
                     f"{step['outcome']}{why}")
    for f in task["fates"]:
        holder = f" by {f['holder']}" if f.get("holder") else ""
        lines.append(f"  {f['object']}: {f['fate']}{holder}")
    return "\n".join(shown(line) for line in lines)


def _json(value: Any) -> str:
    import json

    return json.dumps(value, indent=2)
