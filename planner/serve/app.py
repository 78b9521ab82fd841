"""The playground's web application (Starlette): the page, its scripts, and
a JSON API over :mod:`planner.serve.actions` run in worker processes.

Routes::

    GET  /                          the page (static/index.html)
    GET  /static/...                its scripts and style
    GET  /api/examples              the menu: [{key, title}]
    GET  /api/examples/{key}        {domain, problem, plan}
    POST /api/check|ground|explain  {domain, problem[, plan]} -> the answer
    POST /api/chart?format=svg|png  {domain, problem, plan}   -> the picture
    POST /api/solve                 {domain, problem, time_limit, seed} -> {id, position}
    GET  /api/solve/{id}/events     Server-Sent Events: queued, started, progress, plan, done
    POST /api/solve/{id}/stop       stop it (it answers with its best plan)

Answers: 200 with ``ok: true``; bad input (PDDL, a plan, the request's
JSON) is 422 with ``error`` as the command line positions it; 413 for a
body over the size cap; 503 when the queue is full.  No input from a page
is ever a file name: the texts are parsed as they came.
"""

from __future__ import annotations

import asyncio
import base64
import json
from contextlib import asynccontextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from starlette.applications import Starlette
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, Response, StreamingResponse
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from planner.serve.examples import Example, load_examples
from planner.serve.workers import Job, Limits, Pool, QueueFull

STATIC = Path(__file__).parent / "static"
#: how far past the size cap a body is read before the answer (see _body)
DRAIN_FACTOR = 16


@dataclass(frozen=True)
class Settings:
    """The server's bounds: ``solvers`` solves at once (the rest queued,
    at most ``max_queue``), ``helpers`` processes for the quick buttons,
    each solve's time limit at most ``max_time`` seconds, request bodies at
    most ``max_bytes``, and every worker's :class:`Limits`."""

    solvers: int = 2
    helpers: int = 1
    max_queue: int = 100
    max_time: float = 60.0
    default_time: float = 10.0
    max_bytes: int = 1_000_000
    quick_seconds: float = 20.0
    memory_mb: int = 3072
    warm: bool = True
    examples: tuple[Example, ...] = field(default_factory=lambda: tuple(load_examples()))


class BadRequest(Exception):
    def __init__(self, status: int, message: str) -> None:
        super().__init__(message)
        self.status, self.message = status, message


def _error(status: int, message: str) -> JSONResponse:
    return JSONResponse({"ok": False, "error": {"text": message, "message": message,
                                                "span": None}}, status_code=status)


async def _body(request: Request, settings: Settings) -> dict[str, Any]:
    """The request's JSON object, at most ``max_bytes``.  A larger body is
    read on (not kept) up to :data:`DRAIN_FACTOR` times the cap, so that the
    browser reads the 413 answer rather than a broken connection."""
    data = bytearray()
    size = 0
    async for chunk in request.stream():
        size += len(chunk)
        if size <= settings.max_bytes:
            data += chunk
        elif size > settings.max_bytes * DRAIN_FACTOR:
            break
    if size > settings.max_bytes:
        raise BadRequest(413, f"the request is larger than the server accepts "
                              f"({settings.max_bytes // 1000} kB)")
    try:
        body = json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise BadRequest(400, f"the request is not JSON: {exc}") from None
    if not isinstance(body, dict):
        raise BadRequest(400, "the request must be a JSON object")
    return body


def _texts(body: dict[str, Any], *names: str) -> dict[str, str]:
    out = {}
    for name in names:
        value = body.get(name, "")
        if not isinstance(value, str):
            raise BadRequest(400, f"'{name}' must be a string")
        out[name] = value
    return out


def create_app(settings: Settings | None = None) -> Starlette:
    """The application; its worker pools start and stop with it."""
    settings = settings or Settings()
    limits = Limits(memory_mb=settings.memory_mb, cpu_seconds=settings.max_time * 2 + 30,
                    wall_seconds=30.0)
    quick_limits = Limits(memory_mb=settings.memory_mb, cpu_seconds=settings.quick_seconds,
                          wall_seconds=settings.quick_seconds)
    solvers = Pool("solve", settings.solvers, limits, max_queue=settings.max_queue,
                   warm=settings.warm)
    helpers = Pool("quick", settings.helpers, quick_limits, max_queue=settings.max_queue)
    jobs: dict[str, Job] = {}
    examples = {e.key: e for e in settings.examples}

    @asynccontextmanager
    async def lifespan(app):
        solvers.start()
        helpers.start()
        try:
            yield
        finally:
            await asyncio.to_thread(solvers.close)
            await asyncio.to_thread(helpers.close)

    def guarded(handler):
        async def run(request: Request) -> Response:
            try:
                return await handler(request)
            except BadRequest as exc:
                return _error(exc.status, exc.message)
            except QueueFull as exc:
                return _error(503, f"the server is busy ({exc}): try again in a minute")
        return run

    async def page(request: Request) -> Response:
        return FileResponse(STATIC / "index.html", headers={"Cache-Control": "no-cache"})

    async def example_list(request: Request) -> Response:
        return JSONResponse([{"key": e.key, "title": e.title} for e in settings.examples])

    async def example(request: Request) -> Response:
        e = examples.get(request.path_params["key"])
        if e is None:
            return _error(404, "no such example")
        return JSONResponse({"key": e.key, "domain": e.domain, "problem": e.problem,
                             "plan": e.plan})

    async def quick(kind: str, payload: dict[str, Any]) -> dict[str, Any]:
        job = helpers.submit(Job(kind, payload, asyncio.get_running_loop()))
        return await job.result(settings.quick_seconds * 2 + 10)

    def answer(event: dict[str, Any]) -> JSONResponse:
        if event["type"] == "done":
            return JSONResponse(event["result"])
        # bad input (and a job over its limits) is the page's to fix; a bug is ours
        status = 500 if event["error"].get("kind") == "InternalError" else 422
        return JSONResponse({"ok": False, "error": event["error"]}, status_code=status)

    def button(kind: str, names: tuple[str, ...]):
        async def run(request: Request) -> Response:
            body = await _body(request, settings)
            return answer(await quick(kind, _texts(body, *names)))
        return guarded(run)

    async def chart(request: Request) -> Response:
        body = await _body(request, settings)
        fmt = request.query_params.get("format", "svg")
        if fmt not in ("svg", "png"):
            raise BadRequest(400, "format must be svg or png")
        payload = {**_texts(body, "domain", "problem", "plan"), "format": fmt}
        event = await quick("chart", payload)
        if event["type"] != "done":
            return answer(event)
        data = event["result"]["bytes"]
        if request.query_params.get("encoding") == "base64":
            return JSONResponse({"ok": True, "data": base64.b64encode(data).decode("ascii")})
        return Response(data, media_type="image/svg+xml" if fmt == "svg" else "image/png")

    async def solve(request: Request) -> Response:
        body = await _body(request, settings)
        payload: dict[str, Any] = _texts(body, "domain", "problem")
        try:
            limit = float(body.get("time_limit", settings.default_time))
            seed = int(body.get("seed", 0))
        except (TypeError, ValueError):
            raise BadRequest(400, "time_limit and seed must be numbers") from None
        if not limit > 0:
            raise BadRequest(400, "time_limit must be positive")
        payload["time_limit"] = min(limit, settings.max_time)
        payload["seed"] = seed
        job = solvers.submit(Job("solve", payload, asyncio.get_running_loop()))
        jobs[job.id] = job
        _forget_old(jobs)
        return JSONResponse({"ok": True, "id": job.id, "position": job.position,
                             "time_limit": payload["time_limit"]})

    def _job(request: Request) -> Job:
        job = jobs.get(request.path_params["id"])
        if job is None:
            raise BadRequest(404, "no such solve (finished long ago, or never started)")
        return job

    async def events(request: Request) -> Response:
        job = _job(request)

        async def stream():
            i = 0
            try:
                while True:
                    if not await job.wait_event(i, 15.0):
                        yield ": keep-alive\n\n"
                        continue
                    while i < len(job.events):
                        event = job.events[i]
                        i += 1
                        yield f"event: {event['type']}\ndata: {json.dumps(event)}\n\n"
                    if job.finished and i >= len(job.events):
                        return
            finally:
                if not job.finished:    # the page went away: its solve frees the worker
                    solvers.stop(job)

        return StreamingResponse(stream(), media_type="text/event-stream",
                                 headers={"Cache-Control": "no-cache"})

    async def stop(request: Request) -> Response:
        job = _job(request)
        solvers.stop(job)
        return JSONResponse({"ok": True})

    async def status(request: Request) -> Response:
        return JSONResponse({"ok": True, "solvers": settings.solvers,
                             "queued": solvers.waiting, "max_time": settings.max_time,
                             "default_time": settings.default_time,
                             "max_bytes": settings.max_bytes,
                             "ready": all(s.ready.is_set() for s in solvers.slots)})

    routes = [
        Route("/", page),
        Route("/api/status", guarded(status)),
        Route("/api/examples", guarded(example_list)),
        Route("/api/examples/{key:path}", guarded(example)),
        Route("/api/check", button("check", ("domain", "problem")), methods=["POST"]),
        Route("/api/ground", button("ground", ("domain", "problem")), methods=["POST"]),
        Route("/api/explain", button("explain", ("domain", "problem", "plan")),
              methods=["POST"]),
        Route("/api/chart", guarded(chart), methods=["POST"]),
        Route("/api/solve", guarded(solve), methods=["POST"]),
        Route("/api/solve/{id}/events", guarded(events)),
        Route("/api/solve/{id}/stop", guarded(stop), methods=["POST"]),
        Mount("/static", StaticFiles(directory=STATIC), name="static"),
    ]
    app = Starlette(routes=routes, lifespan=lifespan)
    app.state.solvers, app.state.helpers, app.state.settings = solvers, helpers, settings
    return app


def _forget_old(jobs: dict[str, Job], keep: int = 500) -> None:
    """Keep the last ``keep`` finished solves (a page reads its own at once)."""
    if len(jobs) > keep:
        for key in [k for k, j in jobs.items() if j.finished][: len(jobs) - keep]:
            del jobs[key]
