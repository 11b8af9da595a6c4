"""JSON part files and the format dispatch (io.parts)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from partfeeder.errors import InvalidInput, InvalidPart
from partfeeder.io.parts import example_part, load_part


def test_json_part(tmp_path: Path) -> None:
    f = tmp_path / "tri.json"
    f.write_text(json.dumps({"vertices": [[0, 0], [4, 0], [0, 3]], "units": "in",
                             "center_of_mass": [1, 1]}))
    p = load_part(f)
    assert (p.name, p.units, p.n, p.area, p.com_given) == ("tri", "in", 3, 6.0, True)


@pytest.mark.parametrize(
    ("text", "error", "message"),
    [
        ("{not json", InvalidInput, "is not valid JSON"),
        ("[1, 2, 3]", InvalidPart, "must hold a JSON object"),
        ('{"name": "x"}', InvalidPart, "no 'vertices' list"),
        ('{"vertices": [[0, 0], [1, 0]]}', InvalidPart, "needs at least 3"),
        ('{"vertices": [[0, 0], [1, NaN], [0, 1]]}', InvalidPart, "NaN or infinite"),
        ('{"vertices": [[0, 0], [1, 1], [1, 0], [0, 1]]}', InvalidPart, "self-intersecting"),
    ],
)
def test_bad_json_parts(tmp_path: Path, text: str, error: type, message: str) -> None:
    f = tmp_path / "p.json"
    f.write_text(text)
    with pytest.raises(error, match=message):
        load_part(f)


def test_unknown_extension_and_missing_file(tmp_path: Path) -> None:
    f = tmp_path / "part.txt"
    f.write_text("0 0\n1 0\n0 1\n")
    with pytest.raises(InvalidInput, match="unknown part format '.txt'"):
        load_part(f)
    with pytest.raises(InvalidInput, match="no such file"):
        load_part(tmp_path / "nope.json")
    with pytest.raises(InvalidInput, match="is a folder"):
        load_part(tmp_path)  # a directory


def test_example_part() -> None:
    p = example_part()
    assert p.name == "bracket" and p.n == 7 and len(p.hull) == 6
