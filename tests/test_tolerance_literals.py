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

#: files with small literals that are not tolerances, with the reason for each
#: (every tolerance is a field of ``Tolerance`` or a named constant of
#: ``partfeeder.tolerance``: ROUNDING, ORIENTATION, SINGLE_PRECISION)
KNOWN = {
    # limits on user input: the smallest part size that does not underflow
    # (``min_size``) and the smallest chord tolerance a user may ask for
    "limits.py": 2,
    # a deliberate offset ("a hair") that keeps a lifted maximum off the stable
    # directions, far below every margin: not a comparison
    "mechanics/push.py": 1,
    # a floor against division by zero (the finger's start point on the rim)
    "physics/planar.py": 1,
    # a unit conversion (micrometres to metres)
    "physics/plates.py": 1,
    # a floor against log10(0) when choosing the scale bar's step
    "render/fences.py": 1,
    # an offset into each basin for the verification's start orientations
    "simulation/push.py": 1,
    # the padding of a brute-force scan range (reference only)
    "traps/analysis.py": 2,
    # a zero-denominator guard for parallel lines
    "traps/polygonal.py": 1,
    # a floor against division by zero in a relative stop criterion
    "traps/tolerance.py": 1,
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
