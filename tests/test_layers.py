"""The layers of docs/ARCHITECTURE.md: the import contracts of ``.importlinter``
hold, and no import goes up a layer except those listed in ``KNOWN_UPWARD``
(which may only shrink: each one closes a package-level import cycle)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

grimp = pytest.importorskip("grimp")

ROOT = Path(__file__).resolve().parents[1]

#: layer of each subpackage (higher layers may import lower ones)
RANK = {
    "web": 9, "cli": 9, "batch": 8.5, "demo": 8, "demos": 8, "devices": 7, "validation": 6,
    "cad": 5.5, "render": 5, "physics": 4, "throughput": 0.8, "limits": 0.2,
    "simulation": 3, "feeders": 2, "traps": 2, "io": 1.5, "planning": 1, "mechanics": 1,
    "geometry": 0.5, "errors": 0, "tolerance": 0, "arrays": 0, "stats": 0,
}

#: imports that still go up a layer: (importer package, imported package)
KNOWN_UPWARD = {
    ("feeders", "physics"), ("feeders", "simulation"), ("feeders", "validation"),
    ("io", "feeders"), ("io", "traps"),
    ("simulation", "feeders"),
    # the physical margin limit and track warnings a trap design reports
    ("traps", "physics"), ("traps", "validation"),
    ("validation", "demo"),
}


def _edges() -> set[tuple[str, str]]:
    graph = grimp.build_graph("partfeeder", cache_dir=None)
    out = set()
    for m in graph.modules:
        a = m.split(".")[1] if "." in m else None
        for i in graph.find_modules_directly_imported_by(m):
            b = i.split(".")[1] if "." in i else None
            if a and b and a != b:
                out.add((a, b))
    return out


def test_import_contracts_hold() -> None:
    code = "from importlinter.cli import lint_imports_command; lint_imports_command()"
    res = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                         timeout=300, check=False)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-2000:]
    assert "0 broken" in res.stdout


def test_no_new_upward_imports() -> None:
    edges = _edges()
    assert len(edges) > 20
    unknown = {a for e in edges for a in e} - set(RANK)
    assert not unknown, f"new subpackage(s) {unknown}: give them a layer in RANK"
    upward = {(a, b) for a, b in edges if RANK[a] < RANK[b]}
    new = upward - KNOWN_UPWARD
    assert not new, f"imports up a layer (docs/ARCHITECTURE.md): {sorted(new)}"


def test_the_known_upward_imports_only_shrink() -> None:
    gone = KNOWN_UPWARD - _edges()
    assert not gone, f"these upward imports are gone (good): remove them from KNOWN_UPWARD {gone}"
