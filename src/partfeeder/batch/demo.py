"""Demo section: ``partfeeder batch`` over the embedded example parts."""

from __future__ import annotations

import json
import math
import shutil
from importlib import resources
from pathlib import Path
from typing import Any

__all__ = ["demo_section", "DEMO_DEVICES"]

#: the devices of the demo batch (plates have their own demo section)
DEMO_DEVICES = "push,squeeze,fences,pull,trap:balcony,trap:gap,jaw3d"

_PARTS = ("example_part.json", "example_wedge.json", "example_bracket.stl")


def demo_section(out: Path, devices: str = DEMO_DEVICES) -> Any:
    """Copy the embedded example parts (the L-bracket outline, the wedge and
    the bracket mesh) into a catalogue folder, run every device of
    ``devices`` on it with local worker processes, then run it again on the
    same results folder to show that finished rows are kept."""
    from partfeeder.batch.executors import ProcessExecutor, SerialExecutor, default_jobs
    from partfeeder.batch.report import device_summary
    from partfeeder.batch.run import run_batch
    from partfeeder.demo import Section

    base = Path(out) / "batch"
    cat, results = base / "catalogue", base / "results"
    shutil.rmtree(base, ignore_errors=True)
    cat.mkdir(parents=True)
    for name in _PARTS:
        with resources.as_file(resources.files("partfeeder").joinpath(f"data/{name}")) as p:
            shutil.copyfile(p, cat / name)
    jobs = default_jobs()
    with (ProcessExecutor(jobs) if jobs > 1 else SerialExecutor()) as ex:
        res = run_batch(cat, devices, results, executor=ex)
        again = run_batch(cat, devices, results, executor=ex, report=False)
    lines = [f"{len(_PARTS)} embedded example parts × {len(res.devices)} devices: "
             f"{len(res.rows)} rows in {res.seconds:.1f} s ({res.executor})"]
    for s in device_summary(res.rows, res.devices):
        judged = s["feasible"] + s["infeasible"]
        ml = s["median_length"]
        lines.append(f"{s['device']}: feeds {s['feasible']} of {judged} parts it applies to"
                     + ("" if ml is None else f", plan length {ml:g}")
                     + (f", {s['errors']} errors" if s["errors"] else ""))
    margins = [r["min_margin"] for r in res.rows if r["status"] == "feasible"
               and r.get("margin_units") == "rad" and r.get("min_margin") is not None]
    if margins:
        lines.append(f"smallest margin over the catalogue {math.degrees(min(margins)):.2f}°")
    lines.append(f"re-run on the same results folder: {again.computed} rows recomputed, "
                 f"{again.reused} kept")
    files = [p.relative_to(out).as_posix() for p in res.files if p.suffix != ".svg"]
    ok = again.computed == 0 and not any(r["status"] == "error" for r in res.rows) and all(
        json.loads((results / r["design_file"]).read_text())["verified"] is True
        for r in res.rows if r["status"] == "feasible")
    return Section("batch: every device over a catalogue", lines, files,
                   {"rows": len(res.rows), "computed_on_rerun": again.computed}, ok)
