"""No bare tolerance literals in the package: numbers like ``1e-9`` belong in
:mod:`partfeeder.tolerance` (the one tolerance object), not in the code that
uses them.

Literals ``d.ddde-N`` with ``N >= 6`` in code (docstrings and comments do not
count) are found with :mod:`tokenize`.  ``KNOWN`` lists the files that still
have some, with their number: the test fails on any new one, and on a count
that went down without the list being updated (so the list only shrinks).
"""

from __future__ import annotations

import io
import re
import tokenize
from collections import Counter
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "partfeeder"
LITERAL = re.compile(r"^\d+(\.\d*)?[eE]-(\d+)$")

#: files with tolerance literals not yet moved to partfeeder.tolerance
KNOWN = {
    # (STEP reading, schemas, limits, the exact judge, the track and planar
    # physics, the fence trade-off still carry their own; to move into Tolerance)
    "cad/solids.py": 2,
    "cli/common.py": 1,
    "cli/trap.py": 1,
    "feeders/fences/layout.py": 3,
    "feeders/fences/tradeoff.py": 1,
    "mechanics/construct.py": 1,
    "geometry/fuzz.py": 1,
    "io/schemas.py": 7,
    "io/step.py": 4,
    "limits.py": 2,
    "mechanics/push.py": 2,
    "physics/conveyor.py": 3,
    "physics/planar.py": 1,
    "physics/plates.py": 1,
    "physics/track.py": 2,
    "render/fences.py": 2,
    "simulation/exact.py": 2,
    "simulation/push.py": 2,
    "traps/analysis.py": 2,
    "traps/design.py": 4,
    "traps/polygonal.py": 1,
    "traps/tolerance.py": 2,
    "validation/conveyor.py": 1,
    "validation/physics.py": 1,
}


def tolerance_literals(text: str) -> list[tuple[int, str]]:
    """(line, literal) of every number ``xe-N`` with ``N >= 6`` in code.

    Examples
    --------
    >>> tolerance_literals("x = 1e-9  # 1e-12 in a comment\\ns = '1e-7'\\ny = 2.5e-3\\n")
    [(1, '1e-9')]
    """
    out = []
    for tok in tokenize.generate_tokens(io.StringIO(text).readline):
        if tok.type == tokenize.NUMBER:
            m = LITERAL.match(tok.string)
            if m and int(m.group(2)) >= 6:
                out.append((tok.start[0], tok.string))
    return out


def test_the_finder_finds_literals_in_code_only() -> None:
    assert tolerance_literals("a = abs(x) < 1e-12 or y > 3E-7\n") == [(1, "1e-12"), (1, "3E-7")]
    assert tolerance_literals("# 1e-9\ns = '1e-9'\nt = 1e-3\n") == []


def _counts() -> Counter[str]:
    c: Counter[str] = Counter()
    for f in sorted(PACKAGE.rglob("*.py")):
        if f == PACKAGE / "tolerance.py":
            continue
        n = len(tolerance_literals(f.read_text(encoding="utf-8")))
        if n:
            c[f.relative_to(PACKAGE).as_posix()] = n
    return c


def test_no_new_bare_tolerance_literals() -> None:
    found = _counts()
    new = {f: n for f, n in found.items() if n > KNOWN.get(f, 0)}
    assert not new, (f"bare tolerance literals (use partfeeder.tolerance): {new}; "
                     + "; ".join(f"{f}: {tolerance_literals((PACKAGE / f).read_text())}"
                                 for f in new))


def test_the_known_list_only_shrinks() -> None:
    found = _counts()
    fixed = {f: (n, found.get(f, 0)) for f, n in KNOWN.items() if found.get(f, 0) < n}
    if fixed:
        pytest.fail(f"fewer tolerance literals than KNOWN lists (good): lower KNOWN to {fixed}")
