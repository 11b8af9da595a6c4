"""json_part_from_bytes (the batch's reader of a part file it has read
already) against load_part on the same file: the same part, the same error,
or ``None`` where load_part must read the file itself."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from partfeeder.errors import PartfeederError
from partfeeder.io.parts import json_part_from_bytes, load_part

SQ = {"vertices": [[0, 0], [2, 0], [2, 2], [0, 2]]}
FILES: list[tuple[str, bytes]] = [
    ("plain", json.dumps(SQ).encode()),
    ("named", json.dumps({**SQ, "name": "sq", "units": "in", "center_of_mass": [1, 0.5]}).encode()),
    ("crlf", b'{\r\n "vertices": [[0, 0], [1, 0],\r [0, 1]]\r\n}\r\n'),
    ("unicode", json.dumps({**SQ, "name": "teil \u00e4\u00df"}, ensure_ascii=False).encode()),
    ("bom", b"\xef\xbb\xbf" + json.dumps(SQ).encode()),
    ("utf16", json.dumps(SQ).encode("utf-16")),
    ("latin1", b'{"name": "\xe4", "vertices": [[0, 0], [1, 0], [0, 1]]}'),
    ("nul", b'{"vertices": [[0, 0], [1, 0], [0, 1]]}\x00'),
    ("empty", b""),
    ("broken", b'{"vertices": [[0, 0], [1, 0]'),
    ("deep", b"[" * 100000 + b"]" * 100000),
    ("cr-in-string", b'{"name": "a\rb", "vertices": [[0, 0], [1, 0], [0, 1]]}'),
    ("design", json.dumps({"schema": "partfeeder/fence-design@1"}).encode()),
    ("mesh", json.dumps({"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
                         "faces": [[0, 1, 2]]}).encode()),
    ("list", b"[1, 2, 3]"),
    ("bow-tie", json.dumps({"vertices": [[0, 0], [1, 1], [1, 0], [0, 1]]}).encode()),
    ("two", json.dumps({"vertices": [[0, 0], [1, 0]]}).encode()),
    ("nan", b'{"vertices": [[0, 0], [NaN, 0], [0, 1]]}'),
    ("com-outside", json.dumps({**SQ, "center_of_mass": [5, 5]}).encode()),
]


def _outcome(f) -> object:  # type: ignore[no-untyped-def]
    try:
        p = f()
    except PartfeederError as exc:
        return type(exc).__name__, str(exc)
    if p is None:
        return None
    return (p.name, p.units, p.com_given, p.vertices.tobytes(), p.center_of_mass.tobytes(),
            p.hull.tobytes(), p.exact_com, np.asarray(p.source_vertices).tobytes())


@pytest.mark.parametrize(("stem", "raw"), FILES, ids=[s for s, _ in FILES])
def test_the_same_part_or_error_as_load_part(tmp_path: Path, stem: str, raw: bytes) -> None:
    f = tmp_path / f"{stem}.json"
    f.write_bytes(raw)
    want = _outcome(lambda: load_part(f))
    got = _outcome(lambda: json_part_from_bytes(f, raw))
    assert got is None or got == want
    try:
        parsed = json.loads(raw)
    except (ValueError, RecursionError):
        return
    got2 = _outcome(lambda: json_part_from_bytes(f, raw, parsed))
    assert got2 is None or got2 == want
    if stem in ("plain", "named", "crlf", "unicode", "bow-tie", "two", "com-outside"):
        assert got is not None and got2 is not None  # read from the bytes
