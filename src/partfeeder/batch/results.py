"""The results folder of a batch: rows, tables, design files, resuming.

Layout of ``RESULTS_DIR``::

    rows.jsonl          every finished row, appended as it arrives (the resume log)
    results.parquet     the rows of the last run, sorted by part id then device
    results.csv         the same table as CSV
    designs/<part>/<device>.json   every design's JSON (the object ``--json`` prints)
    report.md, figures/ the report (:mod:`partfeeder.batch.report`)
    batch.json          what was run: catalogue, devices, options, executor, timings

A row is finished when it is in ``rows.jsonl``; re-running a batch on the
same folder keeps every finished row whose task key (part file content,
manifest fields, device, options, physics trials) is unchanged, and
computes only the others.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from partfeeder.errors import InvalidInput

__all__ = ["COLUMNS", "TIMING_COLUMNS", "ResultStore", "sort_rows", "write_tables",
           "read_table", "comparable"]

#: column -> (pyarrow type name, meaning); the order of the tables
COLUMNS: dict[str, tuple[str, str]] = {
    "part_id": ("string", "catalogue id of the part (relative path or manifest id)"),
    "device": ("string", "device as given to --devices (trap:gap, ...)"),
    "part_name": ("string", "name of the part"),
    "part_kind": ("string", "planar or polyhedral (empty when unreadable)"),
    "source": ("string", "the part file"),
    "status": ("string", "feasible | infeasible | error | n/a"),
    "feasible": ("bool", "a verified design exists (empty for errors and n/a)"),
    "reason": ("string", "why no design exists (infeasible) or why n/a"),
    "error": ("string", "one-line error message (status error)"),
    "plan_length": ("int64", "actions: pushes, squeezes, fences, pulls; plates: fences"),
    "min_margin": ("float64", "smallest margin of the design (margin_units)"),
    "margin_units": ("string", "rad for plans and fences; part units for traps"),
    "period": ("float64", "period of the transfer function, radians (2 pi: no symmetry)"),
    "symmetry": ("int64", "rotational symmetry order the part is oriented up to"),
    "feeder_width": ("float64", "belt width (fences), widest plate (plates), track width (traps)"),
    "feeder_length": ("float64", "belt length (fences), total plate length (plates)"),
    "feeder_length_diameters": ("float64", "feeder_length in part diameters"),
    "units": ("string", "length units of the part"),
    "part_diameter": ("float64", "largest distance between two points of the part"),
    "verified_starts": ("int64", "initial orientations simulated in the exact model"),
    "verified_success_rate": ("float64", "share of them that ended as designed (1.0)"),
    "model": ("string", "the exact model the design is verified in"),
    "physics_trials": ("int64", "physics runs asked for (--physics)"),
    "physics_success_rate": ("float64", "share of physics runs that ended as designed"),
    "physics_engine": ("string", "engine of the physics runs"),
    "physics_note": ("string", "why physics did not run"),
    "design_file": ("string", "the design's JSON, relative to the results folder"),
    "task_key": ("string", "hash of what the row depends on (resuming)"),
    "seconds": ("float64", "wall time of the task on its worker"),
    "cpu_seconds": ("float64", "CPU time of the task on its worker"),
    "worker": ("string", "host:pid of the worker"),
}

#: columns that depend on where and when a row was computed, not on the part
TIMING_COLUMNS = ("seconds", "cpu_seconds", "worker")

ROWS = "rows.jsonl"


def sort_rows(rows: Iterable[Mapping[str, Any]],
              device_order: Sequence[str] | None = None) -> list[dict[str, Any]]:
    """Rows sorted by part id, then device (in ``device_order`` when given)."""
    rank = {d: i for i, d in enumerate(device_order or ())}
    return sorted((dict(r) for r in rows),
                  key=lambda r: (str(r["part_id"]), rank.get(r["device"], len(rank)),
                                 str(r["device"])))


def comparable(rows: Iterable[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Rows without the timing columns, sorted: equal for every executor."""
    return [{k: v for k, v in r.items() if k not in TIMING_COLUMNS} for r in sort_rows(rows)]


class ResultStore:
    """The finished rows of a results folder, by task key (``rows.jsonl``).

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     s = ResultStore(Path(d))
    ...     s.add({"task_key": "k1", "part_id": "a", "device": "push"})
    ...     s.close()
    ...     sorted(ResultStore(Path(d)).rows)
    ['k1']
    """

    def __init__(self, out: Path) -> None:
        self.out = Path(out)
        self.out.mkdir(parents=True, exist_ok=True)
        self.path = self.out / ROWS
        self.rows: dict[str, dict[str, Any]] = {}
        if self.path.exists():
            with self.path.open(encoding="utf-8") as fh:
                for line in fh:
                    try:
                        r = json.loads(line)
                    except json.JSONDecodeError:
                        continue  # a line cut short by an interrupted run
                    if isinstance(r, dict) and "task_key" in r:
                        self.rows[str(r["task_key"])] = r
        self._fh = self.path.open("a", encoding="utf-8")
        if self.path.stat().st_size:
            with self.path.open("rb") as fh:
                fh.seek(-1, 2)
                if fh.read(1) != b"\n":
                    self._fh.write("\n")  # end the line an interrupted run cut short

    def finished(self, key: str) -> dict[str, Any] | None:
        """The finished row of a task, if any (a feasible row whose design
        file went missing does not count)."""
        r = self.rows.get(key)
        if r is None:
            return None
        if r.get("design_file") and not (self.out / r["design_file"]).is_file():
            return None
        return r

    def add(self, row: Mapping[str, Any], design: str | None = None) -> None:
        """Record a finished row (and write its design's JSON text first)."""
        if design is not None and row.get("design_file"):
            p = self.out / str(row["design_file"])
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_text(design, encoding="utf-8")
        self.rows[str(row["task_key"])] = dict(row)
        self._fh.write(json.dumps(_plain(row), sort_keys=True) + "\n")
        self._fh.flush()

    def close(self) -> None:
        self._fh.close()


def _plain(row: Mapping[str, Any]) -> dict[str, Any]:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in row.items()}


def write_tables(rows: Sequence[Mapping[str, Any]], out: Path) -> list[Path]:
    """``results.csv`` and, with pyarrow installed (the ``batch`` extra),
    ``results.parquet`` of ``rows`` (already sorted)."""
    written = [_write_csv(rows, out)]
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:  # pragma: no cover - the batch extra is not installed
        return written
    types = {"string": pa.string(), "bool": pa.bool_(), "int64": pa.int64(),
             "float64": pa.float64()}
    schema = pa.schema([pa.field(c, types[t]) for c, (t, _) in COLUMNS.items()])
    plain = [_plain(r) for r in rows]
    cols = {c: [r.get(c) for r in plain] for c in COLUMNS}
    table = pa.table(cols, schema=schema)
    pq.write_table(table, out / "results.parquet")
    return [out / "results.parquet", *written]


def _write_csv(rows: Sequence[Mapping[str, Any]], out: Path) -> Path:
    with (out / "results.csv").open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow(["" if r.get(c) is None else r.get(c) for c in COLUMNS])
    return out / "results.csv"


def read_table(out: Path) -> list[dict[str, Any]]:
    """The rows of ``results.parquet`` in a results folder."""
    import pyarrow.parquet as pq

    p = Path(out) / "results.parquet"
    if not p.is_file():
        raise InvalidInput(f"no results table in {str(out)!r}")
    return pq.read_table(p).to_pylist()
