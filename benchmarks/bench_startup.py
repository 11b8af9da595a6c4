"""Benchmark: the start-up of the ``partfeeder`` command.

What a user waits for before any work starts, measured as CPU time (the
process's user + system time, which a machine loaded by other processes
inflates far less than wall time; the wall time and the load are printed
too).  Each measurement runs in a fresh interpreter, ``--repeats`` times; the
table shows medians:

* ``python -c pass``: the interpreter alone (site, .pth files), the floor;
* ``import partfeeder.cli.main``: the CPU time of importing the command line
  (``time.process_time`` around the import, so without the interpreter);
* ``partfeeder --help``: the whole process;
* ``partfeeder push PART`` on the embedded 8-vertex bracket: the whole
  process, the work (loading the part and designing + verifying the plan
  once more in the same process, everything already imported) and their
  difference, the start-up: interpreter + imports + the first run's lazy
  imports (numpy, shapely, pydantic device options).

It also lists which heavy modules (networkx, scipy, matplotlib, trimesh,
ezdxf, pymunk, mujoco, fastapi, pydantic, numpy, shapely) each of
``--help`` and ``push`` imports: ``--help`` needs none of them, ``push``
only numpy, shapely and pydantic.

The children run with compiled bytecode, as an installed package does (pip
writes ``.pyc`` files; a checkout writes them on its first run): the
``PYTHONDONTWRITEBYTECODE`` of the caller is dropped, the bytecode goes to a
temporary ``PYTHONPYCACHEPREFIX`` (the tree stays clean) and one unmeasured
run of each child writes it.

Target: start-up (the process minus the work, less the interpreter floor)
under 0.3 s for ``--help`` and for ``push`` on a small part.

Run: ``nice -n 15 python benchmarks/bench_startup.py [--repeats 7] [--out FILE.json]``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PART = ROOT / "src" / "partfeeder" / "data" / "example_part.json"
HEAVY = ("networkx", "scipy", "matplotlib", "trimesh", "ezdxf", "pymunk", "mujoco", "fastapi",
         "pydantic", "numpy", "shapely")

#: run in a child: total CPU of the process so far, and of the work done again
_PUSH = r"""
import json, resource, sys, time
from partfeeder.cli.main import main
import contextlib, io
buf = io.StringIO()
with contextlib.redirect_stdout(buf):
    try:
        main(["push", sys.argv[1]])
    except SystemExit as e:
        assert not e.code, e.code
assert "verified" in buf.getvalue()
r = resource.getrusage(resource.RUSAGE_SELF)
total = r.ru_utime + r.ru_stime
from partfeeder.devices import get_device
from partfeeder.io.parts import load_part
t = time.process_time()
dev = get_device("push")
dev.design(load_part(sys.argv[1]), dev.parse_options())
work = time.process_time() - t
heavy = sorted(m for m in HEAVY if m in sys.modules)
print(json.dumps({"total": total, "work": work, "heavy": heavy}))
"""

_HELP = r"""
import json, resource, sys, contextlib, io
from partfeeder.cli.main import main
with contextlib.redirect_stdout(io.StringIO()):
    try:
        main(["--help"])
    except SystemExit:
        pass
r = resource.getrusage(resource.RUSAGE_SELF)
print(json.dumps({"total": r.ru_utime + r.ru_stime,
                  "heavy": sorted(m for m in HEAVY if m in sys.modules)}))
"""

_IMPORT = r"""
import json, time
t = time.process_time()
import partfeeder.cli.main
print(json.dumps({"import": time.process_time() - t}))
"""


#: the children's bytecode cache (see the module notes)
_PYCACHE = Path(tempfile.gettempdir()) / "partfeeder-bench-startup-pycache"


def _child(code: str, *args: str) -> tuple[dict[str, object], float]:
    """The JSON a child prints and its wall time."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env.update(PYTHONPATH=str(ROOT / "src"), MPLBACKEND="Agg",
               PYTHONPYCACHEPREFIX=str(_PYCACHE))
    t = time.perf_counter()
    r = subprocess.run([sys.executable, "-c", f"HEAVY = {HEAVY!r}\n" + code, *args],
                       capture_output=True, text=True, env=env, check=True)
    return json.loads(r.stdout.strip().splitlines()[-1]), time.perf_counter() - t


def _floor() -> tuple[float, float]:
    """CPU and wall time of ``python -c pass``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    subprocess.run([sys.executable, "-c", "pass"], check=True)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime), wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--out", type=Path, default=None, help="write the medians as JSON here")
    a = ap.parse_args()
    rows: dict[str, list[float]] = {k: [] for k in (
        "floor", "import", "help", "push", "push work", "floor wall", "help wall", "push wall")}
    heavy: dict[str, list[str]] = {}
    for code, args in ((_IMPORT, ()), (_HELP, ()), (_PUSH, (str(PART),))):
        _child(code, *args)  # writes the bytecode; not measured
    for _ in range(a.repeats):
        cpu, wall = _floor()
        rows["floor"].append(cpu)
        rows["floor wall"].append(wall)
        d, _w = _child(_IMPORT)
        rows["import"].append(float(d["import"]))  # type: ignore[arg-type]
        d, w = _child(_HELP)
        rows["help"].append(float(d["total"]))  # type: ignore[arg-type]
        rows["help wall"].append(w)
        heavy["--help"] = list(d["heavy"])  # type: ignore[call-overload]
        d, w = _child(_PUSH, str(PART))
        rows["push"].append(float(d["total"]))  # type: ignore[arg-type]
        rows["push work"].append(float(d["work"]))  # type: ignore[arg-type]
        rows["push wall"].append(w)
        heavy["push"] = list(d["heavy"])  # type: ignore[call-overload]
    med = {k: statistics.median(v) for k, v in rows.items()}
    med["push start-up"] = med["push"] - med["push work"]
    print(f"load average {os.getloadavg()[0]:.2f}; {a.repeats} repeats; medians of CPU time "
          "(user + system) unless marked wall")
    print(f"{'measurement':<44}{'CPU s':>8}{'minus floor':>13}")
    print(f"{'python -c pass (interpreter floor)':<44}{med['floor']:8.3f}{'':>13}")
    print(f"{'import partfeeder.cli.main':<44}{med['import']:8.3f}{'':>13}")
    for label, key in (("partfeeder --help (process)", "help"),
                       ("partfeeder push bracket (process)", "push"),
                       ("  of which the work (load + design + verify)", "push work"),
                       ("  start-up = process - work", "push start-up")):
        extra = "" if key == "push work" else f"{med[key] - med['floor']:13.3f}"
        print(f"{label:<44}{med[key]:8.3f}{extra}")
    print(f"wall: floor {med['floor wall']:.3f} s, --help {med['help wall']:.3f} s, push "
          f"{med['push wall']:.3f} s")
    for k, v in heavy.items():
        print(f"heavy modules imported by {k}: {', '.join(v) if v else 'none'}")
    if a.out is not None:
        a.out.parent.mkdir(parents=True, exist_ok=True)
        a.out.write_text(json.dumps({"medians": med, "heavy": heavy, "repeats": a.repeats,
                                     "load": os.getloadavg()[0]}, indent=2))


if __name__ == "__main__":
    main()
