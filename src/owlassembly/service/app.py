"""The HTTP/JSON API of the executive interface (FastAPI): tasks, actions, reports, perceptions,
strategy switches, the plan, belief-state queries and a Server-Sent-Events stream of the timeline.

Every endpoint except ``GET /health`` needs ``Authorization: Bearer <token>`` (401 otherwise),
``/openapi.json`` included; the token is checked before the request body is read. Errors are
``{"error": message}``: 400 bad input (:class:`~owlassembly.errors.OwlAssemblyError`, e.g. a file
outside the data roots), 404 unknown task, 409 a report or perception that conflicts with the
beliefs or names a term of the wrong kind (:class:`~owlassembly.errors.BeliefConflictError`) or a
task that cannot be resumed or is quarantined, 413 a body over the size limit, 422 a request body or
parameter of the wrong shape (unknown fields, NaN, nesting too deep), 500 an unexpected error (the
server stays up), 503 the journal cannot be written. A rejected request changes nothing.
"""

from __future__ import annotations

import asyncio
import inspect
import json
import logging
import os
import re
import secrets
from contextlib import asynccontextmanager
from types import ModuleType
from typing import Annotated, ClassVar, Literal

from fastapi import APIRouter, Depends, FastAPI, Header, HTTPException, Query, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse, StreamingResponse
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from pydantic import BaseModel, ConfigDict, Field, StrictBool, ValidationError, model_validator
from starlette.exceptions import HTTPException as StarletteHTTPException

from .. import limits
from ..assembly.actions import plan_actions
from ..errors import BeliefConflictError, OwlAssemblyError
from ..loop.executive import MAX_RETRIES
from ..models import PRODUCTS
from .journal import CorruptRecord, Journal, JournalError
from .shared import SharedTaskManager
from .tasks import ResumeError, TaskManager, TaskNotFound, engine_version, service_policy

log = logging.getLogger("owlassembly.service")

#: bounds on the fields of a request (a body is at most ``max_body`` bytes in any case)
MAX_TEXT = 4096          # an IRI, a path, an action id
MAX_ITEMS = 256          # files, package paths, affordances
Text = Annotated[str, Field(min_length=1, max_length=MAX_TEXT)]
Finite = Annotated[float, Field(allow_inf_nan=False)]

_queries: ModuleType | None
try:  # the belief-state queries (optional: exposed when the module is there)
    from ..assembly import queries as _queries
except ImportError:  # pragma: no cover
    _queries = None


# ====================================================================================== request bodies
class CreateTask(BaseModel):
    """Either a bundled ``product`` or ontology ``files`` (paths on the server) with a ``target``."""

    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [{"product": "car"}]})

    product: Literal[tuple(PRODUCTS)] | None = Field(None, description="a bundled product")  # type: ignore[valid-type]
    files: list[Text] | None = Field(None, min_length=1, max_length=MAX_ITEMS,
                                     description="ontology files on the server, inside its data roots")
    package_paths: list[Text] | None = Field(None, max_length=MAX_ITEMS,
                                             description="roots for package:// imports (inside the data roots)")
    catalog: Text | None = Field(None, description="a catalog file of 'IRI PATH' lines (inside the data roots)")
    target: Text | None = Field(None, description="the target class (default: the product's)")
    strategy: Text | None = Field(None, description="the strategy IRI")
    root: Text | None = Field(None, description="an existing partial assemblage to complete")
    max_retries: int = Field(MAX_RETRIES, ge=0, le=100)

    @model_validator(mode="after")
    def _one_source(self):
        if (self.product is None) == (self.files is None):
            raise ValueError("give exactly one of 'product' or 'files'")
        if self.files is not None and not self.target:
            raise ValueError("'target' is required with 'files'")
        return self


class FailureDetails(BaseModel):
    model_config = ConfigDict(extra="forbid")

    reason: Text | None = Field(None, description="grasp-slip, part-missing, wrong-variant, blocked, other")
    part: Text | None = Field(None, description="the part that failed (default: the mobile part)")
    actual_type: Text | None = Field(None, description="for wrong-variant: the class the part really has")


class Report(BaseModel):
    model_config = ConfigDict(extra="forbid")

    action_id: Text
    success: StrictBool
    details: FailureDetails | None = None


class PoseIn(BaseModel):
    model_config = ConfigDict(extra="forbid")

    translation: list[Finite] = Field(..., min_length=3, max_length=3)
    quaternion: list[Finite] | None = Field(None, min_length=4, max_length=4, description="x y z w")


class PerceptionEvent(BaseModel):
    """``kind``: part-appeared {part, type}, part-vanished {part}, retyped {part, type},
    pose-changed {part, pose}, connected {type, affordances, connection?}, detached {connection}."""

    model_config = ConfigDict(extra="forbid")

    kind: Text
    part: Text | None = None
    type: Text | None = None
    pose: PoseIn | None = None
    affordances: list[Text] | None = Field(None, max_length=MAX_ITEMS)
    connection: Text | None = None


class Perceive(BaseModel):
    model_config = ConfigDict(extra="forbid")

    event: PerceptionEvent


class StrategySwitch(BaseModel):
    model_config = ConfigDict(extra="forbid")

    iri: Text


#: the belief state a query runs against
State = Literal["beliefs", "planned"]


def _report_args(body: Report) -> dict:
    """The report operation's arguments from its request body (the route's and the guard's)."""
    return {"action_id": body.action_id, "success": body.success,
            "details": body.details.model_dump(exclude_none=True) if body.details else {}}


# ====================================================================================== the guard
#: the robot's two requests per cycle, answered without FastAPI's routing (:class:`RequestGuard`)
_HOT = re.compile(r"^/tasks/([^/]+)/(next-action|report)$")


class RequestGuard:
    """ASGI middleware in front of the routes: the bearer token is checked before any byte of the
    body is read (401), the body is read up to ``max_body`` bytes (413 beyond), and a JSON body
    with NaN/Infinity or nested too deeply for the parser is refused (422) before FastAPI parses it.

    With ``hot`` (``hot(operation, task_id, body) -> awaitable answer or None``) it answers the
    robot's cycle itself, after those checks: ``POST /tasks/{id}/next-action`` and a
    ``POST /tasks/{id}/report`` whose JSON body is a valid :class:`Report`, the same operation and
    the same answer as their routes, without FastAPI's routing, dependencies and encoding. Anything
    else, a report body that does not validate included, goes to the routes (which give the
    errors their usual shape); ``hot`` returns None for what it leaves to them."""

    OPEN: ClassVar[set[tuple[str, str]]] = {("GET", "/health"), ("HEAD", "/health")}

    def __init__(self, app, *, token: bytes, max_body: int, hot=None) -> None:
        self.app, self.token, self.max_body, self.hot = app, token, max_body, hot

    def _authorised(self, headers: dict) -> bool:
        value = headers.get(b"authorization", b"")
        scheme, _, cred = value.partition(b" ")
        return scheme.lower() == b"bearer" and secrets.compare_digest(cred.strip(), self.token)

    @staticmethod
    async def _answer(send, status: int, message: str, headers=()) -> None:
        body = json.dumps({"error": message}).encode()
        await send({"type": "http.response.start", "status": status,
                    "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode()),
                                *headers]})
        await send({"type": "http.response.body", "body": body})

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        headers = {k.lower(): v for k, v in scope.get("headers", [])}
        if (scope["method"], scope["path"]) not in self.OPEN and not self._authorised(headers):
            return await self._answer(send, 401, "missing or wrong bearer token",
                                      [(b"www-authenticate", b"Bearer"), (b"connection", b"close")])
        too_big = f"the request body is larger than {self.max_body:,} bytes (the service's --max-body)"
        length = headers.get(b"content-length")
        if length is not None:
            try:
                n = int(length)
            except ValueError:
                return await self._answer(send, 400, "malformed Content-Length header")
            if n > self.max_body:
                return await self._answer(send, 413, too_big, [(b"connection", b"close")])
        if scope["method"] in ("GET", "HEAD"):
            return await self.app(scope, receive, send)
        chunks, n = [], 0
        while True:
            msg = await receive()
            if msg["type"] == "http.disconnect":
                return
            b = msg.get("body", b"")
            n += len(b)
            if n > self.max_body:
                return await self._answer(send, 413, too_big, [(b"connection", b"close")])
            chunks.append(b)
            if not msg.get("more_body"):
                break
        body = b"".join(chunks)
        if body.strip():
            try:
                json.loads(body, parse_constant=limits.reject_constant)
            except RecursionError:
                return await self._answer(send, 422, "invalid request: the JSON body nests too deeply")
            except UnicodeDecodeError:
                return await self._answer(send, 422, "invalid request: the body is not UTF-8 JSON")
            except json.JSONDecodeError:
                pass  # FastAPI answers 422 with the position
            except ValueError as e:  # NaN, Infinity
                return await self._answer(send, 422, f"invalid request: {e}")
        if self.hot is not None and scope["method"] == "POST":
            m = _HOT.match(scope["path"])
            if m is not None and (m.group(2) == "next-action" or headers.get(b"content-type", b"").split(b";")[0]
                                  .strip().lower() == b"application/json"):
                response = await self.hot(scope, m.group(2), m.group(1), body)
                if response is not None:
                    return await response(scope, receive, send)
        sent = False

        async def replay():
            nonlocal sent
            if not sent:
                sent = True
                return {"type": "http.request", "body": body, "more_body": False}
            return await receive()

        return await self.app(scope, replay, send)


def _clean_errors(errors) -> list[dict]:
    """Validation errors without the offending input (it may be huge, NaN or someone's secret)."""
    out = []
    for e in errors[:20]:
        loc = [x if isinstance(x, int) else str(x)[:100] for x in e.get("loc", ())]
        out.append({"type": str(e.get("type", ""))[:100], "loc": loc, "msg": str(e.get("msg", ""))[:300]})
    return out


# ====================================================================================== the app
def create_app(db_path: str | os.PathLike, token: str, *, poll_interval: float = 0.05,
               heartbeat: float = 15.0, verify_each: bool = True, data_roots=None,
               max_body: int = limits.MAX_BODY_BYTES, read_timeout: float | None = limits.READ_TIMEOUT_S,
               max_file_bytes: int = limits.MAX_ONTOLOGY_BYTES, max_live_tasks: int = limits.MAX_LIVE_TASKS,
               init: bool = False, watcher=None, store: tuple | None = None, fast_cycle: bool = True) -> FastAPI:
    """The service over the journal at ``db_path``; requests must carry ``Bearer token``.

    ``data_roots``: the directories task files may come from (default: the package roots);
    ``max_body``: the largest request body in bytes; ``read_timeout``: seconds to read one file;
    ``max_live_tasks``: tasks kept in memory (the least recently used beyond it is evicted and
    resumed from the journal when used again); ``init``: accept an empty or emptied journal file;
    ``watcher``: told of every task (:class:`~owlassembly.service.TaskManager`), closed when the
    service stops (``serve --record/--foxglove``: :class:`owlassembly.ros.service.ServiceRos`).
    ``store``: ``(make_endpoint, graph)`` — the tasks are executives on that shared cell
    (:mod:`owlassembly.service.shared`). ``fast_cycle``: the guard answers next-action and report
    itself (:class:`RequestGuard`; False: the routes do, the same answers)."""
    if not token:
        raise ValueError("the service needs a non-empty token")
    if max_body < 1:
        raise ValueError("max_body must be at least 1 byte")
    journal = Journal(db_path, init=init)
    policy = service_policy(data_roots, read_timeout=read_timeout, max_bytes=max_file_bytes)
    if store is None:
        manager = TaskManager(journal, verify_each=verify_each, policy=policy, max_live=max_live_tasks, watcher=watcher)
    else:
        manager = SharedTaskManager(journal, make_endpoint=store[0], graph=store[1], verify_each=verify_each,
                                    policy=policy, max_live=max_live_tasks)
    expected = token.encode("utf-8")

    @asynccontextmanager
    async def lifespan(_app):
        try:
            yield
        finally:
            try:
                if watcher is not None:
                    watcher.close()
            finally:
                journal.close()

    app = FastAPI(title="owlassembly executive service", version=engine_version(), lifespan=lifespan,
                  description=(__doc__ or "").strip(), openapi_url=None, docs_url=None, redoc_url=None)
    app.state.manager = manager
    app.state.journal = journal
    app.state.policy = policy
    async def hot(scope, which: str, task_id: str, body: bytes) -> JSONResponse | None:
        """The cycle's two operations (see :class:`RequestGuard`): the response, or None to let
        the routes answer."""
        if which == "next-action":
            op, args = "next_action", {}
        else:
            try:
                rep = Report.model_validate_json(body)
            except ValidationError:
                return None       # the route gives the 422 with its usual locations and texts
            op, args = "report", _report_args(rep)
        try:
            answer = await run_in_threadpool(manager.perform, task_id, op, args)
        except Exception as exc:   # the app's own handler for it, as the routes would use
            handler = next((app.exception_handlers[c] for c in type(exc).__mro__ if c in app.exception_handlers),
                           None)
            if handler is None:  # pragma: no cover - Exception has a handler
                raise
            got = handler(Request(scope), exc)   # every handler of this app is a coroutine
            return await got if inspect.isawaitable(got) else got  # type: ignore[return-value]
        return JSONResponse(answer)

    app.add_middleware(RequestGuard, token=expected, max_body=max_body, hot=hot if fast_cycle else None)

    bearer = HTTPBearer(auto_error=False, description="the service token (`owlassembly serve` prints it)")

    def require_token(cred: HTTPAuthorizationCredentials | None = Depends(bearer)) -> None:
        if cred is None or not secrets.compare_digest(cred.credentials.encode("utf-8"), expected):
            raise HTTPException(401, "missing or wrong bearer token", headers={"WWW-Authenticate": "Bearer"})

    # ------------------------------------------------------------------ errors
    def _error(status: int, msg: str, headers=None) -> JSONResponse:
        return JSONResponse({"error": msg}, status_code=status, headers=headers)

    @app.exception_handler(StarletteHTTPException)
    async def _http(_req, exc: StarletteHTTPException):
        return _error(exc.status_code, str(exc.detail), getattr(exc, "headers", None))

    @app.exception_handler(RequestValidationError)
    async def _validation(_req, exc: RequestValidationError):
        errs = _clean_errors(exc.errors())
        first = "; ".join(f"{'.'.join(str(x) for x in e['loc'])}: {e['msg']}" for e in errs[:3])
        return JSONResponse({"error": f"invalid request: {first}", "detail": errs}, status_code=422)

    @app.exception_handler(TaskNotFound)
    async def _not_found(_req, exc):
        return _error(404, str(exc))

    @app.exception_handler(BeliefConflictError)
    async def _conflict(_req, exc):
        return _error(409, str(exc))

    @app.exception_handler(ResumeError)
    async def _resume(_req, exc):
        return _error(409, f"cannot resume: {exc}")

    @app.exception_handler(JournalError)
    async def _journal(_req, exc):
        return _error(503, f"journal: {exc}")

    @app.exception_handler(CorruptRecord)
    async def _corrupt(_req, exc):
        return _error(409, f"cannot resume: task {exc.task_id} is quarantined: "
                           f"{str(exc).removeprefix(f'task {exc.task_id}: ')}")

    @app.exception_handler(Exception)
    async def _unexpected(req, exc):  # the server stays up; the client gets JSON, not a traceback
        log.exception("unexpected error in %s %s", req.method, req.url.path)
        return _error(500, f"internal error ({type(exc).__name__}); nothing was changed, the server log has the details")

    @app.exception_handler(OwlAssemblyError)
    async def _bad(_req, exc):
        return _error(400, str(exc))

    # ------------------------------------------------------------------ public
    @app.get("/health", tags=["service"], summary="liveness (no token needed)")
    def health() -> dict:
        return {"status": "ok", "version": engine_version()}

    api = APIRouter(dependencies=[Depends(require_token)])

    @api.get("/openapi.json", include_in_schema=False)
    def openapi() -> JSONResponse:
        return JSONResponse(app.openapi())

    # ------------------------------------------------------------------ tasks
    @api.post("/tasks", status_code=201, tags=["tasks"], summary="start an assembly task")
    def create_task(body: CreateTask) -> dict:
        live = manager.create(body.model_dump(exclude_none=True))
        with live.lock:
            st = live.state()
        return {"id": live.id, **{k: st[k] for k in ("target", "root", "strategy", "done", "pending", "digest")}}

    @api.get("/tasks", tags=["tasks"], summary="the journalled tasks")
    def list_tasks() -> dict:
        return {"tasks": manager.list()}

    @api.delete("/tasks/{task_id}", tags=["tasks"], summary="delete a task and its journal rows")
    def delete_task(task_id: str) -> dict:
        manager.delete(task_id)
        return {"deleted": task_id}

    @api.get("/tasks/{task_id}", tags=["tasks"], summary="task state: done, account, pending, timeline")
    def get_task(task_id: str) -> dict:
        return manager.read(task_id, lambda live: live.state())

    @api.get("/tasks/{task_id}/plan", tags=["tasks"], summary="the current plan")
    def get_plan(task_id: str) -> dict:
        return manager.read(task_id, lambda live: live.task.plan.to_json())

    @api.get("/tasks/{task_id}/journal", tags=["tasks"], summary="the journalled operations (audit)")
    def get_journal(task_id: str, changes: bool = Query(False, description="include the changed triples")) -> dict:
        if journal.task(task_id) is None:
            raise TaskNotFound(task_id)
        return {"operations": [{"seq": o.seq, "op": o.op, "args": o.args, "result": o.result,
                                "store_size": o.store_size, "digest": o.digest, "at": o.at,
                                **({"changes": o.changes} if changes else {})}
                               for o in journal.operations(task_id, with_changes=changes)]}

    # ------------------------------------------------------------------ executive operations
    @api.post("/tasks/{task_id}/next-action", tags=["executive"],
              summary="the next action designator, or why none is possible")
    def next_action(task_id: str) -> dict:
        # answered as JSON directly: the answer is plain JSON already (it is journalled as such),
        # so FastAPI's generic encoding of the returned value (jsonable_encoder, response model)
        # is skipped — the same bytes, less work on the robot's two requests per cycle
        return JSONResponse(manager.perform(task_id, "next_action", {}))  # type: ignore[return-value]

    @api.post("/tasks/{task_id}/report", tags=["executive"], summary="report an action's success or failure")
    def report(task_id: str, body: Report) -> dict:
        return JSONResponse(manager.perform(task_id, "report", _report_args(body)))  # type: ignore[return-value]

    @api.post("/tasks/{task_id}/perceive", tags=["executive"], summary="a perception changes the beliefs")
    def perceive(task_id: str, body: Perceive) -> dict:
        return manager.perform(task_id, "perceive", {"event": body.event.model_dump(exclude_none=True)})

    @api.post("/tasks/{task_id}/strategy", tags=["executive"], summary="switch the strategy mid-task")
    def strategy(task_id: str, body: StrategySwitch) -> dict:
        return manager.perform(task_id, "switch_strategy", {"iri": body.iri})

    # ------------------------------------------------------------------ events
    @api.get("/tasks/{task_id}/events", tags=["events"], summary="Server-Sent Events: the task's timeline",
             response_class=StreamingResponse,
             responses={200: {"content": {"text/event-stream": {}},
                              "description": "`event: timeline` entries (plan, replan, action, success, "
                                             "failure, perceive incl. pose changes, strategy, blocked), "
                                             "then `event: end` when a limit or timeout is reached"}})
    async def events(task_id: str, request: Request,
                     since: int = Query(0, ge=0, description="first timeline index to send"),
                     limit: int | None = Query(None, ge=1, description="stop after this many events"),
                     timeout: float | None = Query(None, gt=0, le=86400, description="stop after this many seconds"),
                     kinds: str | None = Query(None, description="comma-separated kinds to send"),
                     last_event_id: str | None = Header(None)):
        live = await run_in_threadpool(manager.get, task_id)
        start = since
        if last_event_id and last_event_id.strip().isdigit():
            start = max(start, int(last_event_id) + 1)
        wanted = {k.strip() for k in kinds.split(",") if k.strip()} if kinds else None
        loop = asyncio.get_running_loop()

        async def stream():
            nonlocal live
            sent, cursor = 0, start
            deadline = loop.time() + timeout if timeout else None
            beat = loop.time()
            yield "retry: 1000\n\n"
            while True:
                current = manager.peek(task_id)
                if current is None and live.evicted:  # evicted (resume it) or deleted (end the stream)
                    try:
                        current = await run_in_threadpool(manager.get, task_id)
                    except OwlAssemblyError as e:
                        yield f"event: end\ndata: {json.dumps({'reason': 'gone', 'sent': sent, 'error': str(e)})}\n\n"
                        return
                live = current or live
                evs = live.events
                while cursor < len(evs):
                    ev = evs[cursor]
                    cursor += 1
                    if wanted and ev["kind"] not in wanted:
                        continue
                    yield f"id: {ev['index']}\nevent: timeline\ndata: {json.dumps(ev)}\n\n"
                    sent += 1
                    if limit and sent >= limit:
                        yield f"event: end\ndata: {json.dumps({'reason': 'limit', 'sent': sent})}\n\n"
                        return
                t = loop.time()
                if deadline is not None and t >= deadline:
                    yield f"event: end\ndata: {json.dumps({'reason': 'timeout', 'sent': sent})}\n\n"
                    return
                if await request.is_disconnected():
                    return
                if t - beat >= heartbeat:
                    beat = t
                    yield ": keep-alive\n\n"
                await asyncio.sleep(poll_interval)

        return StreamingResponse(stream(), media_type="text/event-stream",
                                 headers={"Cache-Control": "no-cache", "X-Accel-Buffering": "no"})

    # ------------------------------------------------------------------ queries
    if _queries is not None:
        _add_queries(api, manager)

    app.include_router(api)
    return app


def _add_queries(api: APIRouter, manager: TaskManager) -> None:
    """Belief-state queries (paper §3, §7) over a task's current beliefs (``state=beliefs``) or the
    state after executing the current plan (``state=planned``)."""
    Q = _queries
    assert Q is not None, "added only when the module is there"

    STATE = Query("beliefs", description="beliefs: what is established now; planned: after the plan's actions")

    def _ctx(live, state: str):
        task = live.task
        m = task.model
        if state == "planned":
            actions = list(plan_actions(task.plan))
            return m, actions, set(Q.final_state_established(actions))
        done = [a for a in task.issued.values() if m.established(a.assemblage)]
        return m, done, set()

    def _ind(live, name: str | None, default: int | None = None) -> int:
        if not name:
            if default is None:
                raise OwlAssemblyError("an individual is required")
            return default
        return live.kb.iri(name)

    def run(task_id: str, fn) -> dict:
        return manager.read(task_id, lambda live: fn(live).to_json(live.kb))

    @api.get("/tasks/{task_id}/queries/parts", tags=["queries"], summary="parts of an assemblage")
    def q_parts(task_id: str, assemblage: str | None = Query(None, description="default: the task's root"),
                recursive: bool = False) -> dict:
        return run(task_id, lambda lv: Q.parts(lv.task.model, _ind(lv, assemblage, lv.task.root), recursive))

    @api.get("/tasks/{task_id}/queries/connected", tags=["queries"], summary="parts connected to a part")
    def q_connected(task_id: str, part: str, through_fixtures: bool = False, state: State = STATE) -> dict:
        def f(lv):
            m, _acts, est = _ctx(lv, state)
            return Q.connected_parts(m, _ind(lv, part), through_fixtures=through_fixtures, established=est)
        return run(task_id, f)

    @api.get("/tasks/{task_id}/queries/transform", tags=["queries"], summary="transform between two parts")
    def q_transform(task_id: str, a: str = Query(..., description="reference part"),
                    b: str = Query(..., description="the part whose pose is wanted"),
                    through_fixtures: bool = False, state: State = STATE) -> dict:
        def f(lv):
            m, acts, est = _ctx(lv, state)
            return Q.part_transform(m, _ind(lv, a), _ind(lv, b), established=est, actions=acts,
                                    through_fixtures=through_fixtures)
        return run(task_id, f)

    @api.get("/tasks/{task_id}/queries/affordances", tags=["queries"], summary="affordances used in an assemblage")
    def q_affordances(task_id: str, assemblage: str | None = None, recursive: bool = False) -> dict:
        return run(task_id, lambda lv: Q.used_affordances(lv.task.model, _ind(lv, assemblage, lv.task.root), recursive))

    @api.get("/tasks/{task_id}/queries/incomplete", tags=["queries"], summary="incomplete sub-assemblages")
    def q_incomplete(task_id: str, assemblage: str | None = None) -> dict:
        return run(task_id, lambda lv: Q.incomplete_subassemblages(lv.task.model, _ind(lv, assemblage, lv.task.root)))

    @api.get("/tasks/{task_id}/queries/why", tags=["queries"], summary="why an assemblage is incomplete")
    def q_why(task_id: str, assemblage: str | None = None, recursive: bool = True) -> dict:
        return run(task_id, lambda lv: Q.why_incomplete(lv.task.model, _ind(lv, assemblage, lv.task.root), recursive))

    @api.get("/tasks/{task_id}/queries/grasp", tags=["queries"], summary="how a part can be grasped for a connection")
    def q_grasp(task_id: str, part: str, connection: str = Query(..., description="connection, assemblage or "
                                                                                   "connection class"),
                state: State = STATE) -> dict:
        def f(lv):
            m, _acts, est = _ctx(lv, state)
            p = _ind(lv, part)
            c = Q.resolve_connection(m, p, _ind(lv, connection))
            return Q.grasp_options(m, p, c, established=est)
        return run(task_id, f)


__all__ = ["CreateTask", "Perceive", "PerceptionEvent", "Report", "StrategySwitch", "create_app"]
