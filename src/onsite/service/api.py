"""The service's HTTP API (FastAPI), versioned under ``/v1``: tasks (submit, list, show,
cancel), robots, an event stream (server-sent events), health; the OpenAPI schema at
``/v1/openapi.json``; the page at ``/``.

Every request but health and the page needs the bearer token. Every bad request is a 4xx JSON
``{"error": "..."}`` saying what to fix; no traceback reaches a client.
"""

from __future__ import annotations

import asyncio
import json
import logging
import secrets
from collections.abc import AsyncIterator, Awaitable, Callable
from dataclasses import dataclass
from typing import Annotated, Any

from fastapi import Depends, FastAPI, Path, Query, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import HTMLResponse, JSONResponse, StreamingResponse
from pydantic import BaseModel
from starlette.exceptions import HTTPException
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from onsite import __version__
from onsite.core.documents import JsonObject
from onsite.errors import UsageError
from onsite.limits import one_line
from onsite.service.events import Events
from onsite.service.household import Lookout
from onsite.service.page import PAGE
from onsite.service.scheduler import Conflict, Scheduler
from onsite.service.store import TaskStore
from onsite.service.tasks import Task, TaskRequest, TaskState, TaskSummary

log = logging.getLogger(__name__)
MAX_BODY = 16_384
"""Bytes a request body may hold (an instruction is at most 2,000 characters)."""
TaskId = Annotated[int, Path(ge=1, le=2**63 - 1, description="The task's id.")]
KEEPALIVE = 15.0
"""Seconds between comments on an idle event stream (proxies close silent ones)."""


@dataclass
class Service:
    """What the API serves from: the store, the scheduler, the fleet's lookout, the events."""

    store: TaskStore
    scheduler: Scheduler
    lookout: Lookout
    events: Events
    token: str
    fleet: str


class Problem(HTTPException):
    """A request refused with a status and one line saying what to fix."""


class Health(BaseModel):
    status: str
    version: str
    fleet: str
    tasks: dict[str, int]


class RobotState(BaseModel):
    """A live robot: where it is, what it holds, its current call and the task it runs for."""

    robot: str
    live: bool = True
    incarnation: str = "-"
    room: str = "-"
    holding: str = "-"
    call: str = "-"
    busy: bool = False
    task: int | None = None


def make_app(service: Service) -> FastAPI:
    """The API over ``service``."""
    app = FastAPI(title="onsite service", version=__version__, openapi_url="/v1/openapi.json",
                  docs_url=None, redoc_url=None)  # their pages fetch scripts from the internet
    _errors(app)
    auth = Depends(_authorized(service.token))

    @app.get("/", response_class=HTMLResponse, include_in_schema=False)
    async def page() -> str:
        return PAGE

    @app.get("/v1/health")
    async def health() -> Health:
        return Health(status="ok", version=__version__, fleet=service.fleet,
                      tasks=service.store.counts())

    @app.post("/v1/tasks", status_code=201, dependencies=[auth])
    async def submit(request: TaskRequest) -> TaskSummary:
        try:
            return service.scheduler.submit(request.instruction, request.planner,
                                            request.priority).summary()
        except UsageError as err:
            raise Problem(422, str(err)) from None

    @app.get("/v1/tasks", dependencies=[auth])
    async def tasks(state: Annotated[list[str] | None, Query()] = None,
                    limit: Annotated[int, Query(ge=1, le=10_000)] = 1000) -> list[TaskSummary]:
        return [t.summary() for t in service.store.tasks(_states(state), limit)]

    @app.get("/v1/tasks/{task_id}", dependencies=[auth])
    async def show(task_id: TaskId) -> Task:
        return _task(service, task_id)

    @app.get("/v1/tasks/{task_id}/replay", dependencies=[auth], response_class=HTMLResponse)
    async def replay(task_id: TaskId) -> str:
        """The task on the replay page (its plan and timeline): as it ended, or so far."""
        from onsite.service.replay import task_page

        task = _task(service, task_id)
        if task.plan is None or not task.robots:
            raise Problem(409, f"task {task_id} has no plan on robots to show ({task.state.value})")
        site, knowledge = await service.lookout.knowledge()
        try:
            return task_page(task, site, knowledge)
        except UsageError as err:  # a robot of the task is no longer live, say
            raise Problem(409, f"task {task_id} cannot be shown now: {err}") from None

    @app.post("/v1/tasks/{task_id}/cancel", dependencies=[auth])
    async def cancel(task_id: TaskId) -> TaskSummary:
        _task(service, task_id)
        try:
            return service.scheduler.cancel(task_id).summary()
        except Conflict as err:
            raise Problem(409, str(err)) from None

    @app.get("/v1/robots", dependencies=[auth])
    async def robots() -> list[RobotState]:
        busy = service.scheduler.busy
        live = [RobotState(robot=r.robot, incarnation=r.incarnation, room=r.room, holding=r.holding,
                           call=r.step, busy=r.step != "idle" or r.robot in busy, task=busy.get(r.robot))
                for r in await service.lookout.robots()]
        seen = {r.robot for r in live}
        gone = [RobotState(robot=r, live=False, task=busy.get(r))
                for r in service.lookout.household.members if r not in seen]
        return sorted([*live, *gone], key=lambda r: r.robot)

    @app.get("/v1/world", dependencies=[auth])
    async def world() -> JsonObject:
        """The simulated world as it is now (where each object is, what was delivered, the
        calls begun and applied per robot); a 404 on a fleet of real robots."""
        state = await service.lookout.world()
        if state is None:
            raise Problem(404, f"no simulated world answers on fleet {service.fleet}")
        return state.model_dump(mode="json")

    @app.get("/v1/events", dependencies=[auth])
    async def events() -> StreamingResponse:
        return StreamingResponse(_stream(service.events), media_type="text/event-stream",
                                 headers={"Cache-Control": "no-store"})

    return app


def _task(service: Service, task_id: int) -> Task:
    try:
        return service.store.get(task_id)
    except KeyError:
        raise Problem(404, f"no task {task_id}: list the tasks with GET /v1/tasks") from None


def _states(given: list[str] | None) -> list[TaskState] | None:
    """``?state=queued&state=running`` or ``?state=queued,running``; an unknown one is a 422."""
    if not given:
        return None
    names = [s.strip() for g in given for s in g.split(",") if s.strip()]
    known = [s.value for s in TaskState]
    wrong = [s for s in names if s not in known]
    if wrong:
        raise Problem(422, f"unknown state {wrong[0]!r}: use one of {', '.join(known)}")
    return [TaskState(s) for s in names]


def _authorized(token: str) -> Callable[[Request], Awaitable[None]]:
    async def check(request: Request) -> None:
        scheme, _, given = request.headers.get("authorization", "").partition(" ")
        if scheme.lower() != "bearer" or not secrets.compare_digest(given.strip().encode(),
                                                                    token.encode()):
            raise Problem(401, "a bearer token is needed: send Authorization: Bearer TOKEN (the "
                          "token onsite serve printed when it first started)",
                          headers={"WWW-Authenticate": "Bearer"})
    return check


async def _stream(events: Events) -> AsyncIterator[str]:
    """Server-sent events: ``event: KIND`` and its JSON, a comment when idle."""
    async with events.subscribed() as q:
        yield ": onsite events\n\n"
        while True:
            try:
                event = await asyncio.wait_for(q.get(), KEEPALIVE)
            except TimeoutError:
                yield ": keepalive\n\n"
                continue
            yield f"event: {event['event']}\ndata: {json.dumps(event)}\n\n"


def _errors(app: FastAPI) -> None:
    """Every error as ``{"error": "..."}``: validation problems naming the field, others their
    line; an unexpected failure is logged, its client told only that it happened."""

    @app.exception_handler(RequestValidationError)
    async def invalid(request: Request, err: RequestValidationError) -> JSONResponse:
        first: dict[str, Any] = err.errors()[0] if err.errors() else {}
        where = ".".join(str(p) for p in first.get("loc", ()) if p != "body") or "body"
        what = one_line(str(first.get("msg", "invalid request")))
        if where == "body":
            what = ('send a JSON object (Content-Type: application/json), e.g. {"instruction": '
                    f'"find an apple"}} ({what})')
        return JSONResponse({"error": f"{where}: {what}", "field": where}, status_code=422)

    @app.exception_handler(HTTPException)
    async def refused(request: Request, err: HTTPException) -> JSONResponse:
        said = one_line(str(err.detail))
        where = f"{request.method} {request.url.path}"
        if not isinstance(err, Problem) and err.status_code in (404, 405):  # routing's own words
            said = f"{where}: {said.lower()}; the API's paths and methods are in /v1/openapi.json"
        return JSONResponse({"error": said}, status_code=err.status_code, headers=err.headers)

    @app.exception_handler(Exception)
    async def failed(request: Request, err: Exception) -> JSONResponse:
        log.exception("request %s %s failed", request.method, request.url.path)
        return JSONResponse({"error": "the service failed on this request (its log says why); "
                             "try again"}, status_code=500)


class BodyLimit:
    """An ASGI wrapper refusing a request body over ``limit`` bytes with a 413, whether it says
    its length or streams it."""

    def __init__(self, app: ASGIApp, limit: int = MAX_BODY) -> None:
        self.app, self.limit = app, limit

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        length = dict(scope.get("headers", [])).get(b"content-length", b"0")
        if not length.isdigit() or int(length) > self.limit:
            await _too_large(send, self.limit)
            return
        chunks, size = [], 0
        while True:  # at most ``limit`` bytes held, then handed on whole
            message = await receive()
            if message["type"] != "http.request":
                return
            size += len(message.get("body", b""))
            if size > self.limit:
                await _too_large(send, self.limit)
                return
            chunks.append(message.get("body", b""))
            if not message.get("more_body"):
                break
        whole: list[Message] = [{"type": "http.request", "body": b"".join(chunks), "more_body": False}]

        async def replayed() -> Message:
            return whole.pop() if whole else await receive()

        await self.app(scope, replayed, send)


async def _too_large(send: Send, limit: int) -> None:
    body = json.dumps({"error": f"the request body is over {limit} bytes: send a shorter "
                                "instruction (at most 2000 characters)"}).encode()
    await send({"type": "http.response.start", "status": 413,
                "headers": [(b"content-type", b"application/json"),
                            (b"content-length", str(len(body)).encode())]})
    await send({"type": "http.response.body", "body": body})
