"""The web app: a JSON API over the devices and a single-page UI.

Endpoints (all JSON unless said otherwise; errors are ``{"error": one line}``
with status 400 for bad input and infeasible requests, 404 for unknown ids,
413 for requests over the size limit):

``GET /``                         the page (static files under ``/static``)
``GET /api/health``               workers, running and queued jobs
``GET /api/devices``              every device with the JSON schema of its options
``GET /api/examples``             the embedded example parts
``POST /api/examples/{name}``     load an example part
``POST /api/parts``               upload a part (multipart field ``file``)
``POST /api/parts/polygon``       a drawn polygon ``{name, units, vertices, center_of_mass}``
``GET /api/parts/{id}``           what the page shows of a part
``POST /api/jobs``                start a job: ``{"type": "design", "part", "device",
                                  "options"}``, ``{"type": "validate", "design": job id,
                                  "trials", "physics", "tolerance", "seed"}`` or
                                  ``{"type": "files", "design": job id}``
``GET /api/jobs/{id}``            its state, progress and (when done) result
``GET /api/jobs/{id}/events``     server-sent events: state, progress, done/error
``DELETE /api/jobs/{id}``         cancel it (its worker process is killed)
``GET /api/jobs/{id}/design.json`` the design JSON, byte for byte the ``--json`` output
``GET /api/jobs/{id}/files/{name}`` one file a files job wrote (DXF, SVG, PNG, GIF, JSON)

Every computation runs in a worker process of a
:class:`partfeeder.web.jobs.JobPool` with a time limit; the event loop only
moves bytes.
"""

from __future__ import annotations

import asyncio
import json
import secrets
from collections import OrderedDict
from contextlib import asynccontextmanager
from importlib import resources
from typing import Any

from fastapi import FastAPI, File, Request, UploadFile
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, JSONResponse, Response, StreamingResponse
from fastapi.staticfiles import StaticFiles
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from partfeeder.errors import PartfeederError
from partfeeder.web import catalog
from partfeeder.web.jobs import (
    DEFAULT_PHYSICS_TIME_LIMIT,
    DEFAULT_TIME_LIMIT,
    Job,
    JobPool,
    TooManyJobs,
)
from partfeeder.web.work import FORMATS_TEXT, LIMITS, PART_EXTS, Limits, display_stem

__all__ = ["create_app", "EXAMPLES"]

#: the embedded example parts (file names in ``partfeeder/data``)
EXAMPLES = ("example_part.json", "example_wedge.json", "example_bracket.stl")

#: parts kept in memory (least recently used dropped first)
KEEP_PARTS = 256

_MEDIA = {".json": "application/json", ".dxf": "application/dxf", ".svg": "image/svg+xml",
          ".png": "image/png", ".gif": "image/gif", ".csv": "text/csv", ".md": "text/markdown"}


class ApiError(Exception):
    """An error the API reports as ``{"error": message}`` with ``status``."""

    def __init__(self, message: str, status: int = 400) -> None:
        super().__init__(message)
        self.status = status


class BodyLimit:
    """ASGI middleware: refuse request bodies over ``limit`` bytes (413), by
    their ``Content-Length`` or, when streamed, as they arrive."""

    def __init__(self, app: ASGIApp, limit: int) -> None:
        self.app = app
        self.limit = limit

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        headers = dict(scope.get("headers") or [])
        length = headers.get(b"content-length")
        if length is not None and (not length.isdigit() or int(length) > self.limit):
            await _too_large(self.limit)(scope, receive, send)
            return
        seen = 0

        async def limited() -> Message:
            nonlocal seen
            msg = await receive()
            if msg["type"] == "http.request":
                seen += len(msg.get("body", b""))
                if seen > self.limit:
                    raise ApiError(_too_large_text(self.limit), 413)
            return msg

        await self.app(scope, limited, send)


def _too_large_text(limit: int) -> str:
    return f"request too large: this server takes at most {limit / 1e6:g} MB"


def _too_large(limit: int) -> JSONResponse:
    return JSONResponse({"error": _too_large_text(limit)}, status_code=413)


def _static_dir() -> str:
    return str(resources.files("partfeeder.web").joinpath("static"))


def create_app(*, workers: int | None = None, time_limit: float = DEFAULT_TIME_LIMIT,
               physics_time_limit: float | None = None,
               limits: Limits = LIMITS, test_jobs: bool = False) -> FastAPI:
    """The web app (an ASGI application; ``partfeeder serve`` runs it on uvicorn).

    Parameters
    ----------
    workers : int, optional
        Worker processes for computations (default: the CPU cores).
    time_limit : float
        Seconds a computation may run before it is stopped.
    physics_time_limit : float, optional
        Seconds a physics-checked design may run (plates dropped in MuJoCo,
        fences run in pymunk: :func:`partfeeder.web.catalog.physics_checked`);
        default :data:`~partfeeder.web.jobs.DEFAULT_PHYSICS_TIME_LIMIT`, and
        never less than ``time_limit``.
    limits : Limits
        Upload size, vertex and trial limits.
    test_jobs : bool
        Also accept ``{"type": "sleep", "seconds": S}`` jobs (for tests of
        time limits and cancellation).
    """
    parts: OrderedDict[str, dict[str, Any]] = OrderedDict()
    state: dict[str, Any] = {}
    long_limit = max(float(time_limit), DEFAULT_PHYSICS_TIME_LIMIT
                     if physics_time_limit is None else float(physics_time_limit))

    @asynccontextmanager
    async def lifespan(_: FastAPI):  # type: ignore[no-untyped-def]
        state["pool"] = JobPool(workers, time_limit)
        try:
            yield
        finally:
            await state["pool"].close()

    app = FastAPI(title="partfeeder", lifespan=lifespan, docs_url=None, redoc_url=None,
                  openapi_url="/api/openapi.json")
    app.add_middleware(BodyLimit, limit=limits.max_upload_bytes + 64_000)
    app.mount("/static", StaticFiles(directory=_static_dir()), name="static")

    def pool() -> JobPool:
        return state["pool"]  # type: ignore[no-any-return]

    # ------------------------------------------------------------ errors
    @app.exception_handler(ApiError)
    async def api_error(_: Request, exc: ApiError) -> JSONResponse:
        return JSONResponse({"error": str(exc)}, status_code=exc.status)

    @app.exception_handler(RequestValidationError)
    async def bad_request(_: Request, exc: RequestValidationError) -> JSONResponse:
        errs = exc.errors()
        first = errs[0] if errs else {}
        where = ".".join(str(x) for x in first.get("loc", ()) if x != "body") or "request"
        return JSONResponse({"error": f"bad request: {where}: {first.get('msg', 'invalid')}"},
                            status_code=400)

    @app.exception_handler(StarletteHTTPException)
    async def http_error(_: Request, exc: StarletteHTTPException) -> JSONResponse:
        return JSONResponse({"error": str(exc.detail)}, status_code=exc.status_code)

    # ------------------------------------------------------------- parts
    def store_part(name: str, ext: str, data: bytes) -> str:
        pid = secrets.token_hex(8)
        parts[pid] = {"name": name, "ext": ext, "data": data, "info": None}
        while len(parts) > KEEP_PARTS:
            parts.popitem(last=False)
        return pid

    def get_part(pid: Any) -> dict[str, Any]:
        if not isinstance(pid, str) or pid not in parts:
            raise ApiError("no such part (upload it again)", 404)
        parts.move_to_end(pid)
        return parts[pid]

    async def read_part(name: str, ext: str, data: bytes) -> dict[str, Any]:
        if len(data) > limits.max_upload_bytes:
            raise ApiError(_too_large_text(limits.max_upload_bytes), 413)
        payload = {"part": {"name": name, "ext": ext, "data": data}}
        try:
            job = await pool().submit("part_info", payload, owner="uploads").wait()
        except TooManyJobs as exc:
            raise ApiError(str(exc), 429) from None
        if job.state != "done":
            raise ApiError(job.error or "error")
        pid = store_part(name, ext, data)
        parts[pid]["info"] = job.result
        return {"id": pid, "info": job.result}

    @app.get("/", include_in_schema=False)
    async def index() -> FileResponse:
        return FileResponse(f"{_static_dir()}/index.html", media_type="text/html")

    @app.get("/api/health")
    async def health() -> dict[str, Any]:
        p = pool()
        return {"ok": True, "workers": p.max_workers, "running": p.running,
                "queued": p.queued, "time_limit": p.time_limit,
                "physics_time_limit": long_limit}

    @app.get("/api/devices")
    async def devices() -> list[dict[str, Any]]:
        return catalog.devices()

    @app.get("/api/limits")
    async def get_limits() -> dict[str, Any]:
        return {"max_upload_bytes": limits.max_upload_bytes, "max_vertices": limits.max_vertices,
                "max_mesh_vertices": limits.max_mesh_vertices,
                "max_mesh_faces": limits.max_mesh_faces, "max_trials": limits.max_trials,
                "formats": list(PART_EXTS)}

    @app.get("/api/examples")
    async def examples() -> list[dict[str, str]]:
        return [{"name": n, "kind": "polyhedral" if n.endswith(".stl") or "wedge" in n
                 else "planar"} for n in EXAMPLES]

    @app.post("/api/examples/{name}")
    async def load_example(name: str) -> dict[str, Any]:
        if name not in EXAMPLES:
            raise ApiError(f"no example {name!r}; choose from {', '.join(EXAMPLES)}", 404)
        data = resources.files("partfeeder").joinpath(f"data/{name}").read_bytes()
        return await read_part(name, "." + name.rsplit(".", 1)[1], data)

    @app.post("/api/parts")
    async def upload(file: UploadFile = File(...)) -> dict[str, Any]:  # noqa: B008
        name = file.filename or "part"
        ext = ("." + name.rsplit(".", 1)[1].lower()) if "." in name else ""
        if ext not in PART_EXTS:
            raise ApiError(f"unknown part format {ext or name!r} for {name!r}: use "
                           f"{FORMATS_TEXT}")
        data = await file.read(limits.max_upload_bytes + 1)
        if not data:
            raise ApiError(f"cannot read part file {name!r}: the file is empty")
        return await read_part(name, ext, data)

    @app.post("/api/parts/polygon")
    async def polygon(body: dict[str, Any]) -> dict[str, Any]:
        verts = body.get("vertices")
        if not isinstance(verts, list):
            raise ApiError("part file has no 'vertices' list")
        if len(verts) > limits.max_vertices:
            raise ApiError(f"part has {len(verts)} vertices; this server takes at most "
                           f"{limits.max_vertices}")
        name = display_stem(str(body.get("name") or "drawn"))
        obj: dict[str, Any] = {"name": name, "units": str(body.get("units") or "mm"),
                               "vertices": verts}
        if body.get("center_of_mass") is not None:
            obj["center_of_mass"] = body["center_of_mass"]
        return await read_part(f"{name}.json", ".json", json.dumps(obj, indent=2).encode())

    @app.get("/api/parts/{pid}")
    async def part(pid: str) -> dict[str, Any]:
        return {"id": pid, "info": get_part(pid)["info"]}

    # -------------------------------------------------------------- jobs
    def get_job(jid: str) -> Job:
        job = pool().get(jid)
        if job is None:
            raise ApiError("no such job (it finished long ago or never existed)", 404)
        return job

    def done_design(jid: Any) -> Job:
        job = get_job(str(jid))
        if job.kind != "design":
            raise ApiError("that job is not a design")
        if job.state != "done":
            raise ApiError("that design has not finished" if not job.finished
                           else f"that design failed: {job.error}")
        return job

    def public_result(job: Job) -> Any:
        if job.state != "done":
            return None
        if job.kind == "files":
            return {"files": [{"name": n, "size": len(b), "url": f"/api/jobs/{job.id}/files/{n}"}
                              for n, b in job.result["files"].items()]}
        if job.kind == "design":
            return {**job.result, "download": f"/api/jobs/{job.id}/design.json"}
        return job.result

    def submit(http: Request, kind: str, payload: dict[str, Any], **meta: Any) -> Job:
        owner = http.headers.get("x-partfeeder-client") or \
            (http.client.host if http.client else "")
        try:
            return pool().submit(kind, payload, owner=owner[:64], **meta)
        except TooManyJobs as exc:
            raise ApiError(str(exc), 429) from None

    @app.post("/api/jobs")
    async def start_job(body: dict[str, Any], request: Request) -> dict[str, Any]:
        kind = body.get("type")
        if kind == "design":
            device = body.get("device")
            if device not in catalog.DEVICE_NAMES:
                raise ApiError(f"unknown device {device!r}; use one of "
                               f"{', '.join(catalog.DEVICE_NAMES)}")
            options = body.get("options") or {}
            if not isinstance(options, dict):
                raise ApiError("options must be an object")
            try:
                req = catalog.parse(device, options)
            except PartfeederError as exc:  # bad options: one line, before any work
                raise ApiError(str(exc)) from None
            p = get_part(body.get("part"))
            payload = {"device": device, "options": options,
                       "part": {k: p[k] for k in ("name", "ext", "data")}}
            job = submit(request, "design", payload, part=body.get("part"), request=payload,
                         time_limit=long_limit if catalog.physics_checked(req) else None)
        elif kind == "validate":
            d = done_design(body.get("design"))
            try:
                trials = int(body.get("trials", 200))
                seed = int(body.get("seed", 0))
            except (TypeError, ValueError):
                raise ApiError("trials and seed must be integers") from None
            if not 1 <= trials <= limits.max_trials:
                raise ApiError(f"--trials must be between 1 and {limits.max_trials}, "
                               f"not {trials}")
            payload = {"design": d.result["json"], "trials": trials, "seed": seed,
                       "physics": bool(body.get("physics", False)),
                       "robust": bool(body.get("robust", False)),
                       "tolerance": str(body.get("tolerance") or "default")}
            job = submit(request, "validate", payload, design=d.id,
                         time_limit=long_limit if payload["physics"] else None)
        elif kind == "files":
            d = done_design(body.get("design"))
            job = submit(request, "files", d.meta["request"], design=d.id,
                         time_limit=d.time_limit)
        elif kind == "sleep" and test_jobs:
            job = submit(request, "sleep", {"seconds": float(body.get("seconds", 1.0))})
        else:
            raise ApiError("type must be 'design', 'validate' or 'files'")
        return {"id": job.id, "events": f"/api/jobs/{job.id}/events", **job.public()}

    @app.get("/api/jobs/{jid}")
    async def job_status(jid: str, wait: float = 0.0) -> dict[str, Any]:
        job = get_job(jid)
        if wait > 0 and not job.finished:
            try:
                await asyncio.wait_for(job.wait(), timeout=min(wait, 60.0))
            except TimeoutError:
                pass
        return {**job.public(), "result": public_result(job)}

    @app.delete("/api/jobs/{jid}")
    async def cancel_job(jid: str) -> dict[str, Any]:
        job = get_job(jid)
        cancelled = pool().cancel(job)
        return {"cancelled": cancelled, **job.public()}

    @app.get("/api/jobs/{jid}/events")
    async def job_events(jid: str, request: Request) -> StreamingResponse:
        job = get_job(jid)

        async def stream():  # type: ignore[no-untyped-def]
            i = 0
            while True:
                try:
                    events = await asyncio.wait_for(job.wait_event(i), timeout=15.0)
                except TimeoutError:
                    yield ": keep-alive\n\n"
                    if await request.is_disconnected():
                        return
                    continue
                for ev in events:
                    i += 1
                    body = dict(ev)
                    if ev["type"] == "done":
                        body["result"] = public_result(job)
                    yield f"event: {ev['type']}\ndata: {json.dumps(body)}\n\n"
                if job.finished and i >= len(job.events):
                    return

        return StreamingResponse(stream(), media_type="text/event-stream",
                                 headers={"Cache-Control": "no-cache",
                                          "X-Accel-Buffering": "no"})

    @app.get("/api/jobs/{jid}/design.json")
    async def design_json(jid: str) -> Response:
        job = done_design(jid)
        text: str = job.result["json"]
        try:
            name = json.loads(text).get("schema", "design").split("/")[-1].split("@")[0]
        except (ValueError, AttributeError):  # pragma: no cover - always JSON
            name = "design"
        return Response(text.encode("utf-8"), media_type="application/json",
                        headers={"Content-Disposition": f'attachment; filename="{name}.json"'})

    @app.get("/api/jobs/{jid}/files/{name}")
    async def job_file(jid: str, name: str) -> Response:
        job = get_job(jid)
        if job.kind != "files" or job.state != "done":
            raise ApiError("that job has no files", 404)
        files: dict[str, bytes] = job.result["files"]
        if name not in files:
            raise ApiError(f"no file {name!r} in that job", 404)
        ext = "." + name.rsplit(".", 1)[-1] if "." in name else ""
        return Response(files[name], media_type=_MEDIA.get(ext, "application/octet-stream"),
                        headers={"Content-Disposition": f'attachment; filename="{name}"'})

    return app
