"""The computations of the web app, run in worker processes
(:class:`partfeeder.web.jobs.JobPool`).

Each job is ``fn(payload, progress) -> result`` on plain data (dicts, lists,
strings, bytes), so that it crosses the process boundary by pickling.  A part
travels as ``{"name": display name, "ext": ".stl", "data": bytes}``; the worker
writes it into its own temporary directory under a name it chooses
(``part.stl``), so nothing a client sends becomes a path, and reads it with
the project's loaders (:func:`partfeeder.io.parts.load_part`,
:func:`partfeeder.io.mesh.load_polyhedron`).  Messages and JSON that name the
file name it by its display name, as the command line names the file it was
given.

Errors are :class:`partfeeder.errors.PartfeederError` with the one line the
command line prints (without its ``partfeeder:`` prefix).
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import os
import re
import tempfile
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

# imported here so that the fork server pre-loads them once for every worker
import partfeeder.cli.main  # noqa: F401
import partfeeder.devices  # noqa: F401
import partfeeder.io.mesh
import partfeeder.io.parts
from partfeeder.errors import InvalidInput, InvalidPart, PartfeederError
from partfeeder.web import catalog

__all__ = ["JOBS", "run_job", "part_info", "design", "validate", "files",
           "PLANAR_EXTS", "MESH_EXTS", "Limits", "LIMITS"]

PLANAR_EXTS = (".dxf", ".svg")
MESH_EXTS = (".stl", ".obj", ".ply")
#: STEP solids: a mesh for polyhedral devices, a footprint or face for planar ones
STEP_EXTS = (".step", ".stp")
#: every upload format (``.json`` holds a planar part or a mesh)
PART_EXTS = (".json", *PLANAR_EXTS, *MESH_EXTS, *STEP_EXTS)
#: the formats as the messages list them
FORMATS_TEXT = ".json, .dxf, .svg, .stl, .obj, .ply, .step or .stp"

#: environment variables that are settings of the computations (read by the
#: library, some at import): a job runs with the server's values of these,
#: so that its output is the command line's in the server's environment
SETTINGS_PREFIX = "PARTFEEDER_"

Progress = Callable[[dict[str, Any]], None]


@dataclasses.dataclass(frozen=True)
class Limits:
    """What the server accepts: upload size, polygon vertices, mesh size,
    validation trials."""

    max_upload_bytes: int = 4_000_000
    max_vertices: int = 2_000
    max_mesh_vertices: int = 20_000
    max_mesh_faces: int = 40_000
    max_trials: int = 5_000


LIMITS = Limits()


# ------------------------------------------------------------------ parts
def display_stem(name: str) -> str:
    """The stem of an uploaded file's name, as the command line would call the
    part (only used as a name, never as a path).

    Examples
    --------
    >>> display_stem("../../etc/bracket.stl")
    'bracket'
    >>> display_stem("")
    'part'
    """
    base = re.split(r"[\\/]", str(name))[-1]
    stem = base.rsplit(".", 1)[0] if "." in base.lstrip(".") else base
    stem = "".join(ch for ch in stem if ch.isprintable()).strip()[:100]
    return stem or "part"


def display_name(name: str, ext: str) -> str:
    """The uploaded file's base name (for messages and JSON)."""
    return display_stem(name) + ext


def guess_kind(ext: str, data: bytes) -> str:
    """``"planar"`` or ``"polyhedral"`` for an upload (a STEP solid is shown
    as ``"polyhedral"``; see :func:`part_kinds`)."""
    if ext in MESH_EXTS or ext in STEP_EXTS:
        return "polyhedral"
    if ext in PLANAR_EXTS:
        return "planar"
    try:
        obj = json.loads(data.decode("utf-8"))
        v = obj.get("vertices") if isinstance(obj, dict) else None
        if isinstance(v, list) and v and isinstance(v[0], list) and len(v[0]) == 3:
            return "polyhedral"
    except (UnicodeDecodeError, ValueError, AttributeError):
        pass
    return "planar"


def part_kinds(ext: str, data: bytes) -> tuple[str, ...]:
    """The part kinds an upload can be: a STEP solid is both (polyhedral
    devices take the solid, planar ones its footprint or a planar face)."""
    if ext in STEP_EXTS:
        return ("polyhedral", "planar")
    return (guess_kind(ext, data),)


@contextlib.contextmanager
def materialised(part: dict[str, Any]) -> Iterator[tuple[Path, str]]:
    """Write the uploaded part into a fresh temporary directory as
    ``part<ext>``; yields (path, display name).  The directory goes away
    afterwards.  Messages naming the temporary path are rewritten to name the
    display name, and loaders name the part after the upload."""
    ext = str(part["ext"])
    if ext not in PART_EXTS:
        raise InvalidInput(f"unknown part format {ext!r}: use {FORMATS_TEXT}")
    shown = display_name(part.get("name", "part"), ext)
    with tempfile.TemporaryDirectory(prefix="partfeeder-web-") as tmp:
        path = Path(tmp) / f"part{ext}"
        path.write_bytes(part["data"])
        old = os.getcwd()
        os.chdir(tmp)
        try:
            with _named_loaders(path, shown):
                yield path, shown
        except PartfeederError as exc:
            raise type(exc)(_rename(str(exc), path, shown)) from None
        finally:
            os.chdir(old)


def _rename(text: str, path: Path, shown: str) -> str:
    """``text`` naming the upload as the command line names the file ``shown``."""
    text = text.replace(str(path), shown).replace(path.name, shown)
    if not (path.suffix == ".json" and _json_has_name(path)):
        text = text.replace(repr(path.stem), repr(display_stem(shown)))
    return text


@contextlib.contextmanager
def _named_loaders(path: Path, shown: str) -> Iterator[None]:
    """Make the project's loaders name a part read from ``path`` as the
    command line names it when given the file ``shown`` (the file's stem,
    unless a JSON part names itself)."""
    stem = display_stem(shown)
    own_name = path.suffix == ".json" and _json_has_name(path)

    def renamed(obj: Any) -> Any:
        if own_name or getattr(obj, "name", None) != "part":
            return obj
        return dataclasses.replace(obj, name=stem)

    orig_part, orig_mesh = partfeeder.io.parts.load_part, partfeeder.io.mesh.load_polyhedron

    def load_part(p: Any, *a: Any, **k: Any) -> Any:
        return renamed(orig_part(p, *a, **k)) if Path(p).resolve() == path.resolve() \
            else orig_part(p, *a, **k)

    def load_polyhedron(p: Any, *a: Any, **k: Any) -> Any:
        return renamed(orig_mesh(p, *a, **k)) if Path(p).resolve() == path.resolve() \
            else orig_mesh(p, *a, **k)

    partfeeder.io.parts.load_part = load_part  # type: ignore[assignment]
    partfeeder.io.mesh.load_polyhedron = load_polyhedron  # type: ignore[assignment]
    try:
        yield
    finally:
        partfeeder.io.parts.load_part = orig_part  # type: ignore[assignment]
        partfeeder.io.mesh.load_polyhedron = orig_mesh  # type: ignore[assignment]


def _json_has_name(path: Path) -> bool:
    try:
        obj = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return False
    return isinstance(obj, dict) and "name" in obj


def _floats(a: Any) -> list[Any]:
    return np.asarray(a, dtype=np.float64).tolist()


def _step_map(f: Any, name: str) -> dict[str, Any]:
    value = getattr(f, "value", None)
    if value is None:
        value = f.stable
    return {"name": name, "lower": _floats(f.lower), "upper": _floats(f.upper),
            "value": _floats(value), "circumference": float(f.circumference)}


def load(path: Path, kind: str, **options: Any) -> Any:
    """The part in ``path`` through the project's loaders, with the options of
    reading it (:data:`partfeeder.web.catalog.LOAD_OPTIONS` of ``kind``: as
    the command line passes ``--chord-tolerance``, ``--units``, ``--solid``,
    ``--face``, ``--plane``)."""
    opts = {k: d for k, (d, _) in catalog.LOAD_OPTIONS[kind].items()}
    opts.update(options)
    if kind == "polyhedral":
        return partfeeder.io.mesh.load_polyhedron(path, **opts)
    return partfeeder.io.parts.load_part(path, **opts)


def _check_limits(part: Any, kind: str, limits: Limits = LIMITS) -> None:
    if kind == "planar":
        if part.n > limits.max_vertices:
            raise InvalidPart(f"part {part.name!r} has {part.n} vertices; this server takes at "
                              f"most {limits.max_vertices}")
    else:
        if len(part.vertices) > limits.max_mesh_vertices or \
                len(part.faces) > limits.max_mesh_faces:
            raise InvalidPart(
                f"mesh {part.name!r} has {len(part.vertices)} vertices and {len(part.faces)} "
                f"triangles; this server takes at most {limits.max_mesh_vertices} and "
                f"{limits.max_mesh_faces}")


def part_info(payload: dict[str, Any], progress: Progress) -> dict[str, Any]:
    """Read and validate an uploaded part; what the page shows of it.

    Planar parts: polygon, hull, centre of mass, units, stable orientations
    and the push function (spec 2.2.1) with the squeeze function (Goldberg
    1993).  Polyhedral parts: mesh, hull, centre of mass, units and the stable
    resting facets (spec 5.1.1).
    """
    part = payload["part"]
    kind = guess_kind(part["ext"], part["data"])
    with materialised(part) as (path, shown):
        p = load(path, kind)
        _check_limits(p, kind)
        kinds = list(part_kinds(part["ext"], part["data"]))
        info: dict[str, Any] = {"kind": kind, "kinds": kinds, "file": shown, "name": p.name,
                                "units": p.units}
        info.update(_shape_info(p, kind))
    return info


def _shape_info(p: Any, kind: str) -> dict[str, Any]:
    """What the page draws of a part (see :func:`part_info`)."""
    if kind == "planar":
        from partfeeder.mechanics.push import push_function
        from partfeeder.mechanics.squeeze import squeeze_function

        f = push_function(p)
        return {
            "vertices": _floats(p.vertices), "hull": _floats(p.hull),
            "center_of_mass": _floats(p.center_of_mass), "n": int(p.n),
            "area": float(p.area), "convex": bool(p.is_convex),
            "stable_orientations": _floats(f.stable),
            "transfer": [_step_map(f, "push function"),
                         _step_map(squeeze_function(p), "squeeze function")],
        }
    from partfeeder.feeders.jaw3d import stable_faces_json
    from partfeeder.mechanics.push3d import JawModel

    m = JawModel(p)
    return {
        "vertices": _floats(p.vertices), "faces": np.asarray(p.faces).tolist(),
        "hull_vertices": _floats(p.hull_vertices),
        "center_of_mass": _floats(p.center_of_mass), "volume": float(p.volume),
        "n_hull_facets": len(p.facets), "stable_faces": stable_faces_json(m),
        "n_stable_orientations": len(m.states),
    }


# ---------------------------------------------------------------- designs
def _transfer(device: str, p: Any, options: dict[str, Any]) -> list[dict[str, Any]]:
    """The transfer functions drawn next to a planar design."""
    from partfeeder.mechanics.push import push_function
    from partfeeder.mechanics.squeeze import push_grasp_function, squeeze_function

    if device == "squeeze":
        if options.get("grasp") == "push-grasp":
            return [_step_map(push_grasp_function(p), "push-grasp function")]
        return [_step_map(squeeze_function(p), "squeeze function")]
    if device == "pull":
        return _pull_maps(p)
    return [_step_map(push_function(p), "push function")]


def _pull_maps(p: Any) -> list[dict[str, Any]]:
    """The pull functions of every stable vertex (spec 4.1.2, Fig. 4.5): on
    ``[lower[j], upper[j])`` of the pull direction (relative to the current
    one) the finger ends at stable vertex ``value[j]`` (an index of
    ``states``, sorted by rim coordinate)."""
    from partfeeder.mechanics.pull import pull_functions, pull_model

    m = pull_model(p)
    pts = _floats(m.vertices[np.asarray(m.stable)])
    out = []
    for k, f in enumerate(pull_functions(m)):
        out.append({"name": f"pull function of stable vertex {k}", "kind": "pull",
                    "state": k, "states": pts, "lower": _floats(f.cuts[:-1]),
                    "upper": _floats(f.cuts[1:]), "value": np.asarray(f.image).tolist(),
                    "circumference": float(2 * math.pi)})
    return out


@contextlib.contextmanager
def _progress_hooks(progress: Progress, totals: dict[str, int] | None = None) \
        -> Iterator[None]:
    """Report the long parts of a design as they run: the MuJoCo hand-over
    measurements and drops of a physics-checked plate design
    (:func:`partfeeder.feeders.plates.physical_design`) and the pymunk checks
    of a fence design.  The worker process is the job's own, so the counting
    wrappers are put around the library's functions for this design only.
    ``totals`` gives the expected count of a task where it is known."""
    import importlib

    counts: dict[str, int] = {}
    last = [0.0]

    def counted(task: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        def wrapper(*a: Any, **k: Any) -> Any:
            result = fn(*a, **k)
            counts[task] = counts.get(task, 0) + 1
            now = time.monotonic()
            if now - last[0] > 0.2:
                last[0] = now
                progress({"task": task, "done": counts[task],
                          "total": (totals or {}).get(task)})
            return result
        return wrapper

    hooks = [("partfeeder.physics.plates", "drop_once", "MuJoCo drops"),
             ("partfeeder.physics.plates", "measure_handovers", "MuJoCo hand-over measurements"),
             ("partfeeder.feeders.fences.tradeoff", "physics_check",
              "pymunk check of a fence design")]
    saved = []
    for modname, attr, task in hooks:
        try:
            mod = importlib.import_module(modname)
        except ImportError:  # pragma: no cover - optional engines
            continue
        fn = getattr(mod, attr, None)
        if fn is None:
            continue
        saved.append((mod, attr, fn))
        setattr(mod, attr, counted(task, fn))
    try:
        yield
    finally:
        for mod, attr, fn in saved:
            setattr(mod, attr, fn)


def _kind_check(device: str, kinds: tuple[str, ...]) -> str:
    """The kind the upload is read as for ``device`` (or one line why not)."""
    want = catalog.part_kind(device)
    if want not in kinds:
        need = "a polygon (.json, .dxf, .svg, .step)" if want == "planar" \
            else "a mesh (.stl, .obj, .ply, .step or a 3D .json)"
        raise InvalidInput(f"{device} designs need {need}; this part is {kinds[0]}")
    return want


def design(payload: dict[str, Any], progress: Progress) -> dict[str, Any]:
    """Design with one device (:func:`partfeeder.devices.design`): the
    ``--json`` text (exactly as the command line prints it) and the transfer
    functions to plot."""
    device = payload["device"]
    req = catalog.parse(device, payload.get("options") or {})
    part = payload["part"]
    kind = _kind_check(device, part_kinds(part["ext"], part["data"]))
    progress({"task": "design", "done": 0, "total": 1})
    with materialised(part) as (path, shown):
        p = load(path, kind, **req.load)
        _check_limits(p, kind)
        drops = getattr(req.options, "drops", None)
        hooks = _progress_hooks(progress, {"MuJoCo drops": drops} if drops else None) \
            if catalog.physics_checked(req) else contextlib.nullcontext()
        with hooks:
            text = catalog.design_text(req, p, shown)
        transfer = _transfer(device, p, payload.get("options") or {}) \
            if kind == "planar" else []
        # a STEP solid read as a footprint (or a face): the part the page draws
        shape = {"kind": kind, "name": p.name, "units": p.units, **_shape_info(p, kind)} \
            if part["ext"] in STEP_EXTS else None
    progress({"task": "design", "done": 1, "total": 1})
    return {"device": device, "options": payload.get("options") or {}, "json": text,
            "transfer": transfer, "file": shown, "part": shape}


# ------------------------------------------------------------- validation
def validate(payload: dict[str, Any], progress: Progress) -> dict[str, Any]:
    """Validate a design (``partfeeder validate``): tolerance Monte Carlo and
    optionally physics, with progress; the ``partfeeder/validation@1``
    report."""
    from partfeeder.validation.report import jsonable, summary_lines, validate_design
    from partfeeder.validation.tolerance import ToleranceSpec

    trials = int(payload.get("trials", 200))
    if not 1 <= trials <= LIMITS.max_trials:
        raise InvalidInput(f"--trials must be between 1 and {LIMITS.max_trials}, not {trials}")
    tol = str(payload.get("tolerance") or "default")
    spec = None if tol.strip().lower() == "none" else ToleranceSpec.parse(tol)
    physics = bool(payload.get("physics", False))
    robust = bool(payload.get("robust", False))
    if spec is None and not physics and not robust:
        raise InvalidInput("nothing to do: --tolerance none without --physics or --robust")
    data = json.loads(payload["design"])
    if not isinstance(data, dict) or not isinstance(data.get("schema"), str):
        raise InvalidInput("the design has no 'schema' field")
    counts: dict[str, list[int]] = {}
    last = [0.0]

    def step(task: str, advance: int, total: int) -> None:
        c = counts.setdefault(task, [0, total])
        c[0] += advance
        c[1] = total
        now = time.monotonic()
        if now - last[0] > 0.1 or c[0] >= c[1]:
            last[0] = now
            progress({"task": task, "done": c[0], "total": c[1]})

    rep = validate_design(data, trials=trials, seed=int(payload.get("seed", 0)), spec=spec,
                          physics=physics, robust=robust, progress=step)
    rep = jsonable(rep)
    return {"report": rep, "summary": summary_lines(rep)}


# ------------------------------------------------------------------ files
def files(payload: dict[str, Any], progress: Progress) -> dict[str, Any]:
    """What ``partfeeder DEVICE PART ... --out DIR`` writes for this design
    (JSON, DXF, SVG, PNG, GIF), as ``{file name: bytes}``."""
    device = payload["device"]
    req = catalog.parse(device, payload.get("options") or {})
    part = payload["part"]
    progress({"task": "render", "done": 0, "total": 1})
    with tempfile.TemporaryDirectory(prefix="partfeeder-out-") as out, \
            tempfile.TemporaryDirectory(prefix="partfeeder-aux-") as aux, \
            materialised(part) as (path, shown):
        catalog.run_cli(catalog.cli_args(req, Path(path.name), Path(aux)) + ["--out", out])
        result: dict[str, bytes] = {}
        for f in sorted(Path(out).rglob("*")):
            if f.is_file():
                data = f.read_bytes()
                if f.suffix == ".json":
                    data = data.replace(json.dumps(path.name).encode(),
                                        json.dumps(shown).encode())
                result[f.relative_to(out).as_posix().replace("/", "-")] = data
    progress({"task": "render", "done": 1, "total": 1})
    return {"files": result}


def sleep(payload: dict[str, Any], progress: Progress) -> dict[str, Any]:
    """A job that waits ``seconds`` (tests of time limits and cancellation)."""
    total = float(payload.get("seconds", 1.0))
    t0 = time.monotonic()
    while time.monotonic() - t0 < total:
        progress({"task": "sleep", "done": int(time.monotonic() - t0), "total": math.ceil(total)})
        time.sleep(min(0.05, total))
    return {"slept": total}


#: the jobs a worker runs, by name
JOBS: dict[str, Callable[[dict[str, Any], Progress], Any]] = {
    "part_info": part_info, "design": design, "validate": validate, "files": files,
    "sleep": sleep,
}


def settings(environ: Any = None) -> dict[str, str]:
    """The settings a job inherits from the server: the environment variables
    named ``PARTFEEDER_*`` (e.g. ``PARTFEEDER_FENCE_PHYSICS_TRIALS``, the
    default number of pymunk traversals of a fence design, and
    ``PARTFEEDER_CACHE``)."""
    env = os.environ if environ is None else environ
    return {k: str(v) for k, v in env.items() if k.startswith(SETTINGS_PREFIX)}


def apply_settings(env: dict[str, str]) -> None:
    """Make this worker's settings exactly ``env`` (:func:`settings` of the
    server), whatever environment the fork server was started in.

    Settings read when a module is imported are read again: no module that
    reads one is pre-loaded by the fork server, except those patched here."""
    for k in list(os.environ):
        if k.startswith(SETTINGS_PREFIX) and k not in env:
            del os.environ[k]
    os.environ.update(env)
    import sys

    tradeoff = sys.modules.get("partfeeder.feeders.fences.tradeoff")
    key = "PARTFEEDER_FENCE_PHYSICS_TRIALS"
    if tradeoff is not None and key in env:
        tradeoff.PHYSICS_TRIALS = int(env[key])  # type: ignore[attr-defined]


def run_job(kind: str, payload: dict[str, Any], conn: Any,
            env: dict[str, str] | None = None) -> None:
    """Entry point of a worker process: run ``JOBS[kind]`` with the server's
    settings ``env`` (:func:`apply_settings`), sending ``("progress", dict)``
    messages and finally ``("done", result)`` or ``("error", one line)``
    through ``conn``."""
    import matplotlib

    matplotlib.use("Agg")
    if env is not None:
        apply_settings(env)

    def progress(body: dict[str, Any]) -> None:
        conn.send(("progress", body))

    try:
        result = JOBS[kind](payload, progress)
    except PartfeederError as exc:
        conn.send(("error", (str(exc).splitlines() or ["error"])[0]))
    except Exception as exc:  # noqa: BLE001 - reported as one line, the server keeps serving
        conn.send(("error", f"internal error: {type(exc).__name__}: {exc}".splitlines()[0]))
    else:
        conn.send(("done", result))
    finally:
        conn.close()
