"""The layers of docs/ARCHITECTURE.md: the import contracts of ``.importlinter``
hold, no import goes up a layer, and no two packages import each other.

Imports under ``if TYPE_CHECKING:`` (annotations only, never run) do not
count; every other import does, lazy ones inside functions included."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

grimp = pytest.importorskip("grimp")

ROOT = Path(__file__).resolve().parents[1]

#: layer of each subpackage (higher layers may import lower ones)
RANK = {
    "web": 9.5, "cli": 9, "batch": 8.5, "demo": 8, "demos": 8, "devices": 7, "validation": 6,
    "cad": 5.5, "render": 5, "throughput": 1.2, "limits": 0.2,
    "feeders": 2, "traps": 2, "physics": 1.8, "simulation": 1.7, "io": 1.5, "planning": 1.1,
    "mechanics": 1,
    "geometry": 0.5, "fragile": 0.1, "errors": 0, "tolerance": 0, "angles": 0, "arrays": 0,
    "stats": 0,
}

def _edges() -> set[tuple[str, str]]:
    graph = grimp.build_graph("partfeeder", cache_dir=None, exclude_type_checking_imports=True)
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


def test_no_import_goes_up_a_layer() -> None:
    edges = _edges()
    assert len(edges) > 20
    unknown = {a for e in edges for a in e} - set(RANK)
    assert not unknown, f"new subpackage(s) {unknown}: give them a layer in RANK"
    upward = {(a, b) for a, b in edges if RANK[a] < RANK[b]}
    assert not upward, f"imports up a layer (docs/ARCHITECTURE.md): {sorted(upward)}"


def test_no_package_level_import_cycle() -> None:
    import networkx as nx

    g = nx.DiGraph(_edges())
    cycles = [c for c in nx.strongly_connected_components(g) if len(c) > 1]
    assert not cycles, f"packages that import each other: {cycles}"
