"""Tasks of a batch: one (part, device) pair each, and the worker side that
turns a task into one row of results.

A task is a small picklable record (:class:`Task`); :func:`run_chunk` runs a
list of them and never raises: every failure, from an unreadable file to an
internal error of a planner, becomes the task's row with a one-line message.
The same function runs in-process, in local worker processes and on Dask
workers, so the rows do not depend on the executor.

Every design is made by :mod:`partfeeder.devices` (``design(name, part,
**options)``): planned, verified in its exact model and described by the
JSON of the single-part command.
"""

from __future__ import annotations

import atexit
import ctypes
import hashlib
import json
import math
import os
import shutil
import socket
import tempfile
import threading
import time
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from partfeeder import devices
from partfeeder.batch.catalogue import Entry
from partfeeder.errors import InvalidInput, NoDesignExists, PartfeederError

__all__ = [
    "DeviceSpec", "Task", "TaskResult", "parse_devices", "resolve_options", "check_options",
    "make_tasks", "run_chunk", "run_task", "design_file_name", "FEASIBLE", "INFEASIBLE",
    "ERROR", "NOT_APPLICABLE", "warm_up", "PRELOAD", "DEFAULT_TIME_LIMIT", "TimeLimit",
    "time_limit_message", "watchdog_thread", "BATCH_DEFAULTS",
]

#: row ``status`` values
FEASIBLE, INFEASIBLE, ERROR, NOT_APPLICABLE = "feasible", "infeasible", "error", "n/a"

#: seconds (wall clock) a task may run before it becomes an error row (``--time-limit``)
DEFAULT_TIME_LIMIT = 300.0

#: ``device:VARIANT`` sets this option of the device (``trap:gap`` is kind=gap)
VARIANT_OPTION = {"trap": "kind", "squeeze": "grasp"}

#: device options ``partfeeder batch`` sets before the options file's: the
#: fences device lays out only the candidate designs its choice needs (the
#: same design; the design JSON's trade-off table lists those candidates), as
#: a catalogue's rows and files hold the design, not the whole trade-off
#: (``--set fences.tradeoff_table=true`` for the table of the single-part command)
BATCH_DEFAULTS: dict[str, dict[str, Any]] = {"fences": {"tradeoff_table": False}}

_PLAN_LENGTH = {
    "partfeeder/push-plan@1": "pushes",
    "partfeeder/squeeze-plan@1": "squeezes",
    "partfeeder/fence-design@1": "n_fences",
    "partfeeder/pull-plan@1": "pulls",
    "partfeeder/jaw3d-plan@1": "pushes",
    "partfeeder/plate-design@1": "n_fences",
}


@dataclass(frozen=True)
class DeviceSpec:
    """One entry of ``--devices``: a device and optionally its variant.

    Examples
    --------
    >>> s = parse_devices("push,trap:gap")[1]
    >>> s.label, s.name, s.fixed
    ('trap:gap', 'trap', {'kind': 'gap'})
    """

    label: str
    name: str
    fixed: dict[str, Any] = field(default_factory=dict)

    @property
    def part_kind(self) -> str:
        return str(devices.get_device(self.name).part_kind)


def parse_devices(text: str) -> list[DeviceSpec]:
    """Device specs from ``"push,fences,trap:gap"`` (order kept, repeats dropped).

    Raises
    ------
    InvalidInput
        An unknown device, a variant of a device that has none, or a trap
        without its kind.

    Examples
    --------
    >>> [s.label for s in parse_devices("push, fences,push")]
    ['push', 'fences']
    >>> parse_devices("trap")
    Traceback (most recent call last):
    ...
    partfeeder.errors.InvalidInput: --devices: trap needs its kind, e.g. trap:gap or trap:balcony
    """
    out: list[DeviceSpec] = []
    for tok in (t.strip() for t in text.split(",")):
        if not tok:
            continue
        name, _, variant = tok.partition(":")
        devices.get_device(name)
        if variant:
            if name not in VARIANT_OPTION:
                raise InvalidInput(f"--devices: {name} has no variants (got {tok!r})")
            fixed = {VARIANT_OPTION[name]: variant}
        elif name == "trap":
            raise InvalidInput("--devices: trap needs its kind, e.g. trap:gap or trap:balcony")
        else:
            fixed = {}
        spec = DeviceSpec(tok, name, fixed)
        if spec.label not in {s.label for s in out}:
            out.append(spec)
    if not out:
        raise InvalidInput("--devices needs at least one device")
    return out


def resolve_options(spec: DeviceSpec, *layers: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    """The options of ``spec`` for one part: :data:`BATCH_DEFAULTS`, then each
    layer (global options file, then the part's own options) by device name,
    then by label; the variant of the label last.

    Examples
    --------
    >>> s = parse_devices("trap:gap")[0]
    >>> resolve_options(s, {"trap": {"seed": 1}, "trap:gap": {"track_width": 9}})
    {'seed': 1, 'track_width': 9, 'kind': 'gap'}
    """
    opts: dict[str, Any] = {}
    for layer in (BATCH_DEFAULTS, *layers):
        opts.update(layer.get(spec.name, {}))
        if spec.label != spec.name:
            opts.update(layer.get(spec.label, {}))
    opts.update(spec.fixed)
    return opts


def check_options(spec: DeviceSpec, options: Mapping[str, Any]) -> Any:
    """Validate ``options`` with the device's option model
    (:meth:`partfeeder.devices.Device.parse_options`); the validated model.

    Raises
    ------
    InvalidInput
        One line naming the device and the option.
    """
    try:
        model = devices.get_device(spec.name).parse_options(dict(options))
        # the ranges every command checks by option name (--seed, --trials, ...)
        from partfeeder.limits import check_options as check_ranges

        check_ranges(dict(options))
        return model
    except InvalidInput as exc:
        msg = str(exc)
        raise InvalidInput(msg if spec.name in msg else f"{spec.label} options: {msg}") from None


@dataclass(frozen=True)
class Task:
    """One (part, device) pair and everything a worker needs to run it.

    ``data`` holds the part file's bytes when the workers may not see the
    catalogue's file system (Dask); ``key`` identifies the task's result
    (file content, manifest fields, device, options, physics trials).
    """

    entry: Entry
    device: DeviceSpec
    options: dict[str, Any]
    physics: int
    key: str
    design_file: str
    data: bytes | None = None
    time_limit: float | None = DEFAULT_TIME_LIMIT
    #: SHA-256 of the part file's bytes (``None``: unreadable); what the
    #: worker's cache of parsed parts is keyed by
    digest: str | None = None


@dataclass(frozen=True)
class TaskResult:
    """A row of results and the design's JSON text (``None`` without one):
    the object the single-part command prints, written compactly by the
    worker (the C encoder; the caller only writes the bytes)."""

    row: dict[str, Any]
    design: str | None


def _safe(text: str) -> str:
    s = "".join(c if c.isalnum() or c in "-_.~" else "_" for c in text.replace("/", "__"))
    return s.strip(".") or "_"


def design_file_name(part_id: str, label: str) -> str:
    """Where a design's JSON goes, relative to the results folder: one folder
    per part (``/`` in its id becomes ``__``; an id that needed other changes,
    or held ``__`` itself, gets a hash of itself so that no two parts share
    a folder).

    Examples
    --------
    >>> design_file_name("sub/a.json", "trap:gap")
    'designs/sub__a.json/trap-gap.json'
    >>> design_file_name("B 104", "push")
    'designs/B_104-31a3f562/push.json'
    """
    folder = _safe(part_id)
    if folder != part_id.replace("/", "__") or "__" in part_id:
        folder += "-" + hashlib.sha256(part_id.encode()).hexdigest()[:8]
    return f"designs/{folder}/{_safe(label.replace(':', '-'))}.json"


def _file_digest(path: Path) -> tuple[str | None, bytes | None]:
    try:
        data = path.read_bytes()
    except OSError:
        return None, None
    return hashlib.sha256(data).hexdigest(), data


def make_tasks(
    entries: Sequence[Entry],
    specs: Sequence[DeviceSpec],
    options: Mapping[str, Mapping[str, Any]] | None = None,
    *,
    physics: int = 0,
    ship_data: bool = False,
    time_limit: float | None = DEFAULT_TIME_LIMIT,
) -> list[Task]:
    """Every (part, device) task, sorted by part id then device order.

    Parameters
    ----------
    options : mapping
        Global device options by device name or label (the options file).
    physics : int
        Physics trials per design (0: none).
    ship_data : bool
        Put each part file's bytes into its tasks (for workers on other machines).
    time_limit : float or None
        Seconds each task may run (:func:`run_task`); ``None`` or 0: no limit.
        Not part of the task key: a row that ran into the limit is an error
        row, recomputed when the batch runs again with a larger limit.
    """
    from partfeeder import batch

    glob = options or {}
    tasks: list[Task] = []
    for e in entries:
        digest, data = _file_digest(e.path)
        for s in specs:
            opts = resolve_options(s, glob, e.options)
            key = hashlib.sha256(json.dumps(
                {"version": batch.RESULTS_VERSION, "id": e.id, "path": str(e.path),
                 "file": digest, "entry": e.overrides(),
                 "problem": e.problem, "device": s.label, "options": opts, "physics": physics},
                sort_keys=True, default=str).encode()).hexdigest()[:24]
            tasks.append(Task(e, s, opts, physics, key, design_file_name(e.id, s.label),
                              data if ship_data else None, time_limit or None, digest))
    return tasks


# ------------------------------------------------------------------ worker side
#: modules a worker imports before its first task (the planners and readers)
PRELOAD = (
    "partfeeder.batch.tasks",
    "partfeeder.feeders.fences.design",
    "partfeeder.feeders.finger",
    "partfeeder.feeders.gripper",
    "partfeeder.feeders.jaw",
    "partfeeder.io.mesh",
    "partfeeder.io.parts",
    "partfeeder.simulation.push",
    "partfeeder.traps.design",
)


def warm_up() -> None:
    """Import the planners once (worker initializer), so the first task of a
    worker does not pay them."""
    import importlib

    for m in PRELOAD:
        importlib.import_module(m)


_WORKER = f"{socket.gethostname()}:{os.getpid()}"


def _worker_after_fork() -> None:
    global _WORKER
    _WORKER = f"{socket.gethostname()}:{os.getpid()}"  # a forked worker is its own process


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_worker_after_fork)

#: this worker's parsed part files (:func:`_part_slot`), the most recent ones
_CACHE: OrderedDict[tuple[Any, ...], Any] = OrderedDict()
_CACHE_SIZE = 32


def part_kind_of(path: Path, data: bytes | None = None) -> str | None:
    """``"planar"`` or ``"polyhedral"`` from a part file's suffix (JSON: from
    its vertices), ``None`` when the file does not say (unreadable, broken)
    or is both (a STEP solid: the device's kind of part is read from it)."""
    ext = path.suffix.lower()
    if ext in (".dxf", ".svg"):
        return "planar"
    if ext in (".stl", ".obj", ".ply"):
        return "polyhedral"
    if ext != ".json":
        return None
    return _json_kind_of(path, data, {})


def _json_kind_of(path: Path, data: bytes | None, slot: dict[str, Any]) -> str | None:
    """:func:`part_kind_of` of a ``.json`` file; puts the bytes read and
    their JSON into ``slot`` (``"raw"``, ``"json"``) for the part reader."""
    try:
        raw = data if data is not None else path.read_bytes()
        slot["raw"] = raw
        obj = json.loads(raw)
        slot["json"] = obj
        v = obj["vertices"][0]
        kind = {2: "planar", 3: "polyhedral"}.get(len(v))
    except (OSError, ValueError, KeyError, IndexError, TypeError):
        kind = None
    if kind == "polyhedral":  # a mesh: its reader reads the file (no need to keep it)
        slot.pop("raw", None)
        slot.pop("json", None)
    return kind


def _load(entry: Entry, kind: str, data: bytes | None,
          read: Mapping[str, Any] | None = None) -> Any:
    """The entry's part (planar :class:`~partfeeder.geometry.Part` or
    :class:`~partfeeder.geometry.polyhedron.Polyhedron`), manifest overrides
    applied; part files shipped as ``data`` are read from a temporary copy
    with the same file name (messages name the original path).  ``read``
    holds the bytes of a planar JSON part file read already (and their JSON,
    :func:`_json_kind_of`): parsed into the part without reading the file
    again, when :func:`partfeeder.io.parts.json_part_from_bytes` can."""
    if read is not None and "raw" in read and kind == "planar" \
            and entry.path.suffix.lower() == ".json" \
            and (data is not None or entry.path.is_file()):
        from partfeeder.io.parts import _UNDECIDED, json_part_from_bytes

        q = json_part_from_bytes(entry.path, read["raw"], read.get("json", _UNDECIDED))
        if q is not None:
            return _overridden(entry, q)
    if data is None:
        return _load_path(entry, kind, entry.path)
    p = _scratch() / entry.path.name
    p.write_bytes(data)
    try:
        return _load_path(entry, kind, p)
    except PartfeederError as exc:
        raise type(exc)(str(exc).replace(str(p), str(entry.path))) from None
    finally:
        p.unlink(missing_ok=True)


#: per (process, thread): the folder shipped part files are copied to
_SCRATCH: dict[tuple[int, int], Path] = {}


def _scratch() -> Path:
    """This thread's folder for copies of shipped part files: made once
    (removed when the process exits), not once per part."""
    key = (os.getpid(), threading.get_ident())
    d = _SCRATCH.get(key)
    if d is None or not d.is_dir():
        d = Path(tempfile.mkdtemp(prefix="partfeeder-batch-"))
        _SCRATCH[key] = d
        atexit.register(shutil.rmtree, d, True)
    return d


def _load_path(entry: Entry, kind: str, path: Path) -> Any:
    from partfeeder.io.parts import DEFAULT_CHORD_TOLERANCE

    changed = entry.name is not None or entry.center_of_mass is not None or \
        entry.units is not None
    if kind == "polyhedral":
        from partfeeder.geometry.polyhedron import Polyhedron
        from partfeeder.io.mesh import load_polyhedron

        p = load_polyhedron(path, units=entry.units or "mm", solid=entry.solid,
                            chord_tolerance=entry.chord_tolerance)
        if not changed:
            return p
        return Polyhedron.from_mesh(
            p.vertices, p.faces, name=entry.name or p.name, units=entry.units or p.units,
            center_of_mass=entry.center_of_mass if entry.center_of_mass is not None
            else (p.center_of_mass if p.com_given else None))
    from partfeeder.io.parts import load_part

    q = load_part(path, chord_tolerance=entry.chord_tolerance or DEFAULT_CHORD_TOLERANCE,
                  solid=entry.solid, face=entry.face, plane=entry.plane or "xy")
    return _overridden(entry, q)


def _overridden(entry: Entry, q: Any) -> Any:
    """The planar part ``q`` with the entry's manifest overrides applied."""
    from partfeeder.geometry import Part

    changed = entry.name is not None or entry.center_of_mass is not None or \
        entry.units is not None
    if not changed:
        return q
    return Part.from_vertices(
        q.vertices, name=entry.name or q.name, units=entry.units or q.units,
        center_of_mass=entry.center_of_mass if entry.center_of_mass is not None
        else (q.center_of_mass if q.com_given else None))


def _part_slot(task: Task) -> dict[str, Any]:
    """This worker's cache slot of the task's part file (its kind, and the
    part as each kind of device reads it, or the error reading it gave), so
    that a part's devices parse its file once: keyed by the file's path,
    content and manifest overrides."""
    e = task.entry
    digest = task.digest
    if digest is None and task.data is not None:
        digest = hashlib.sha256(task.data).hexdigest()
    key = (str(e.path), digest, e.name, e.units, e.center_of_mass, e.chord_tolerance,
           e.solid, e.face, e.plane)
    hit = _CACHE.get(key)
    if hit is not None:
        _CACHE.move_to_end(key)
        return hit
    slot: dict[str, Any] = {}
    ext = e.path.suffix.lower()
    slot["kind"] = _json_kind_of(e.path, task.data, slot) if ext == ".json" else \
        part_kind_of(e.path, task.data)
    _CACHE[key] = slot
    if len(_CACHE) > _CACHE_SIZE:
        _CACHE.popitem(last=False)
    return slot


def _cached_part(slot: dict[str, Any], task: Task, kind: str) -> Any:
    hit = slot.get(kind)
    if hit is None:
        try:
            hit = _load(task.entry, kind, task.data, slot)
        except PartfeederError as exc:
            hit = exc
        if kind == "planar":  # the file's bytes were for this reader only
            slot.pop("raw", None)
            slot.pop("json", None)
        slot[kind] = hit
    if isinstance(hit, Exception):
        raise hit
    return hit


#: options validated in this worker: (label, options) -> the device's option model
_OPTIONS: dict[tuple[str, str], Any] = {}


def _checked_options(task: Task) -> Any:
    """:func:`check_options` of the task's options, once per worker and set
    of options (a part's own options are checked where they are used)."""
    key = (task.device.label, repr(sorted(task.options.items())))
    hit = _OPTIONS.get(key)
    if hit is None:
        hit = check_options(task.device, task.options)
        if len(_OPTIONS) < 256:
            _OPTIONS[key] = hit
    return hit


def one_line(exc: BaseException) -> str:
    """The one-line message of an error (an unexpected one names its type)."""
    msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    if isinstance(exc, PartfeederError):
        return msg
    return f"internal error: {type(exc).__name__}: {msg}"


def _diameter(part: Any) -> float:
    """Largest distance between two hull vertices (in blocks: meshes may have
    thousands)."""
    pts = np.asarray(part.hull_vertices if hasattr(part, "hull_vertices") else part.hull,
                     dtype=np.float64)
    best = 0.0
    for i in range(0, len(pts), 512):
        d = pts[i:i + 512, None, :] - pts[None, :, :]
        best = max(best, float(np.max(np.einsum("ijk,ijk->ij", d, d))))
    return math.sqrt(best)


def _margin(data: Mapping[str, Any]) -> float | None:
    if data.get("min_margin") is not None:
        return float(data["min_margin"])
    raw = [s.get("margin") for s in data.get("steps") or () if isinstance(s, dict)]
    raw += [f.get("margin") for p in data.get("plates") or () for f in p.get("fences", ())]
    ms = [float(m) for m in raw if m is not None]
    return min(ms) if ms else None


def _size(data: Mapping[str, Any]) -> tuple[float | None, float | None]:
    schema = data.get("schema")
    if schema == "partfeeder/fence-design@1":
        return data.get("belt_width"), data.get("belt_length")
    if schema == "partfeeder/plate-design@1":
        plates = data.get("plates") or []
        return (max((float(p["width"]) for p in plates), default=None),
                sum(float(p["length"]) for p in plates) if plates else None)
    if schema == "partfeeder/trap-design@1":
        return data.get("track_width"), None
    return None, None


def empty_row(task: Task) -> dict[str, Any]:
    """A row with the task's identity and every result column empty."""
    from partfeeder.batch.results import COLUMNS

    row: dict[str, Any] = dict.fromkeys(COLUMNS)
    row.update(part_id=task.entry.id, device=task.device.label, source=str(task.entry.path),
               part_name=task.entry.name or task.entry.path.stem, task_key=task.key,
               physics_trials=task.physics or None)
    return row


def _failed(task: Task, row: dict[str, Any], **what: Any) -> dict[str, Any]:
    """A fresh row for a task that failed: what is known of the part, and ``what``."""
    out = empty_row(task)
    out.update({k: row[k] for k in ("part_kind", "part_name", "units", "part_diameter")})
    out.update(what)
    return out


class TimeLimit(BaseException):
    """Raised in a task's thread when it runs past its time limit (a
    ``BaseException``, so that no ``except Exception`` of a planner swallows it)."""


def time_limit_message(seconds: float) -> str:
    """The one-line error of a task that ran past ``seconds``.

    Examples
    --------
    >>> time_limit_message(300.0)
    'time limit of 300 s exceeded'
    """
    return f"time limit of {seconds:g} s exceeded"


class _Alarm:
    """The one timer thread of a process that every :class:`Watchdog` arms
    (a thread started per task cost a fifth of a millisecond of a push row:
    its start-up handshake and its exit).  It sleeps until the earliest
    deadline armed (with deadlines minutes away and tasks of milliseconds:
    about once per time limit) and fires the watchdogs whose deadline passed."""

    def __init__(self) -> None:
        self._cond = threading.Condition()
        self._armed: dict[int, Watchdog] = {}
        self._wake = math.inf  # when the thread wakes next (inf: when notified)
        self.thread: threading.Thread | None = None

    def arm(self, dog: Watchdog) -> None:
        with self._cond:
            self._armed[id(dog)] = dog
            if self.thread is None:
                self.thread = threading.Thread(target=self._loop, name="partfeeder-watchdog",
                                               daemon=True)
                self.thread.start()
            elif dog.deadline < self._wake:
                self._cond.notify()

    def disarm(self, dog: Watchdog) -> None:
        with self._cond:
            self._armed.pop(id(dog), None)

    def _loop(self) -> None:
        while True:
            with self._cond:
                now = time.monotonic()
                due = [d for d in self._armed.values() if d.deadline <= now]
                for d in due:
                    del self._armed[id(d)]
                if not due:
                    self._wake = min((d.deadline for d in self._armed.values()),
                                     default=math.inf)
                    self._cond.wait(None if self._wake == math.inf else self._wake - now)
                    self._wake = -math.inf  # awake: arm() need not notify
                    continue
            for d in due:  # outside the alarm's lock (a watchdog's disarm holds its own)
                d._fire()


_ALARM = _Alarm()


def _alarm_after_fork() -> None:
    # the child has no timer thread (and the lock may have been held at the fork)
    global _ALARM
    _ALARM = _Alarm()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_alarm_after_fork)


def watchdog_thread() -> threading.Thread | None:
    """This process's timer thread of :class:`Watchdog` (``None`` before the
    first one was armed); forking with it alive is safe (the child starts its
    own), so executors that fork only when this process has no other thread
    may leave it out."""
    return _ALARM.thread


class Watchdog:
    """Interrupts the calling thread after ``seconds`` of wall time: a timer
    thread raises :class:`TimeLimit` in it (``PyThreadState_SetAsyncExc``),
    which works in any thread (a Dask worker runs tasks in a thread pool, where
    signals cannot reach).  Python code is interrupted between two bytecodes;
    a long call into a C library (one numpy or shapely call, one MuJoCo step)
    finishes first.  One timer thread per process serves every watchdog
    (:class:`_Alarm`).

    Examples
    --------
    >>> import pytest
    >>> with pytest.raises(TimeLimit):
    ...     with Watchdog(0.05):
    ...         while True:
    ...             pass
    """

    def __init__(self, seconds: float) -> None:
        self.seconds = float(seconds)
        self._tid = threading.get_ident()
        self._lock = threading.Lock()
        self._armed = False
        self.fired = False
        self.deadline = math.inf

    def _fire(self) -> None:
        with self._lock:
            if self._armed:
                self.fired = True
                ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(self._tid),
                                                           ctypes.py_object(TimeLimit))

    def disarm(self) -> bool:
        """Stop the timer; whether it fired (a pending interruption that was
        not raised yet is withdrawn)."""
        _ALARM.disarm(self)
        with self._lock:
            self._armed = False
            if self.fired:
                ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(self._tid), None)
        return self.fired

    def __enter__(self) -> Watchdog:
        self._armed = True
        self.deadline = time.monotonic() + self.seconds
        _ALARM.arm(self)
        return self

    def __exit__(self, exc_type: object, *exc: object) -> None:
        if self.disarm() and exc_type is None:
            raise TimeLimit  # it fired as the work finished: over the limit all the same


def run_task(task: Task) -> TaskResult:
    """Load the task's part, design and verify, optionally run physics: one row.

    Never raises (except ``KeyboardInterrupt``): failures are rows with
    ``status`` ``"error"`` and a one-line ``error``; a part the device cannot
    orient is ``"infeasible"`` with the reason; a part of the other kind
    (planar vs polyhedral) is ``"n/a"``; a task that runs longer than
    ``task.time_limit`` seconds (wall clock) is stopped (:class:`Watchdog`)
    and is an error row ``"time limit of N s exceeded"``.
    """
    t0, c0 = time.perf_counter(), time.thread_time()
    row = empty_row(task)
    design = None
    try:
        try:
            if task.time_limit:
                with Watchdog(task.time_limit):
                    data = _run(task, row)
                    design = None if data is None else json.dumps(data, allow_nan=False)
            else:
                data = _run(task, row)
                design = None if data is None else json.dumps(data, allow_nan=False)
        except TimeLimit:
            design = None
            row = _failed(task, row, status=ERROR, feasible=None,
                          error=time_limit_message(float(task.time_limit or 0)))
    except NoDesignExists as exc:
        row = _failed(task, row, status=INFEASIBLE, feasible=False, reason=one_line(exc))
    except Exception as exc:  # noqa: BLE001 - one part never stops the batch
        row = _failed(task, row, status=ERROR, feasible=None, error=one_line(exc))
    row["seconds"] = time.perf_counter() - t0
    row["cpu_seconds"] = time.thread_time() - c0
    row["worker"] = _WORKER
    return TaskResult(row, design)


def _run(task: Task, row: dict[str, Any]) -> dict[str, Any] | None:
    if task.entry.problem is not None:
        raise InvalidInput(task.entry.problem)
    opts = _checked_options(task)  # a part's own options may be bad
    want = task.device.part_kind
    slot = _part_slot(task)
    kind = slot["kind"]
    row["part_kind"] = kind
    if kind is not None and kind != want:
        row.update(status=NOT_APPLICABLE, feasible=None,
                   reason=f"{task.device.name} designs {want} parts; this part is {kind}")
        return None
    part = _cached_part(slot, task, want)
    row.update(part_kind=want, part_name=part.name, units=part.units,
               part_diameter=_diameter(part))
    d = devices.design(task.device.name, part, opts, source=str(task.entry.path))
    # the design's JSON object, read and serialised here but never changed: the
    # record's own (plain) data rather than to_json()'s deep copy of it
    data = d.data if isinstance(getattr(d, "data", None), dict) else d.to_json()
    ver = d.verification
    starts = getattr(ver, "starts", None)
    width, length = _size(data)
    period = data.get("period")
    sym = data.get("symmetry_order")
    if sym is None and isinstance(period, float) and period > 0:
        sym = round(2 * math.pi / period)
    trap = data.get("schema") == "partfeeder/trap-design@1"
    key = _PLAN_LENGTH.get(str(data.get("schema")))
    row.update(
        status=FEASIBLE, feasible=True,
        plan_length=None if key is None or data.get(key) is None else int(data[key]),
        min_margin=data.get("margin") if trap else _margin(data),
        margin_units=part.units if trap else "rad",
        period=period, symmetry=None if sym is None else int(sym),
        feeder_width=None if width is None else float(width),
        feeder_length=None if length is None else float(length),
        verified_starts=None if starts is None else int(
            starts if isinstance(starts, int | np.integer) else len(starts)),
        verified_success_rate=float(getattr(ver, "success_rate", 1.0)),
        model=str(data.get("model") or getattr(ver, "model", "")),
        design_file=task.design_file,
    )
    if row["feeder_length"] is not None and row["part_diameter"]:
        row["feeder_length_diameters"] = row["feeder_length"] / row["part_diameter"]
    if task.physics > 0:
        _physics(task, data, row)  # type: ignore[arg-type]
    return data  # type: ignore[return-value]


def _physics(task: Task, data: dict[str, Any], row: dict[str, Any]) -> None:
    from partfeeder.validation.physics import ENGINES, run_physics

    if data.get("schema") not in ENGINES:
        row["physics_note"] = (f"no physics engine for {task.device.name} designs (physics "
                               f"covers {', '.join(ENGINES)})")
        return
    try:
        res = run_physics(data, task.physics, seed=0)
    except Exception as exc:  # noqa: BLE001 - physics trouble is a note, not a lost design
        row["physics_note"] = one_line(exc)
        return
    row["physics_success_rate"] = float(res.success_rate)
    row["physics_engine"] = str(res.engine)


def run_chunk(tasks: Sequence[Task]) -> list[TaskResult]:
    """Run tasks one after the other in this process (one unit of work of an
    executor); never raises."""
    return [run_task(t) for t in tasks]
