"""jsonable's exact-type fast paths against the general rules they stand in
for (numpy scalars and arrays, float subclasses, tuples, points, non-finite
floats, bools), value and type alike."""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from partfeeder.io.jsonable import jsonable


def _reference(o: Any) -> Any:
    if isinstance(o, float):
        return None if math.isnan(o) or math.isinf(o) else o
    if isinstance(o, dict):
        return {k: _reference(v) for k, v in o.items()}
    if isinstance(o, list | tuple):
        return [_reference(v) for v in o]
    if hasattr(o, "tolist"):
        return _reference(o.tolist())
    if hasattr(o, "item"):
        return _reference(o.item())
    return o


def _typed(o: Any) -> Any:
    """``o`` with the type of every value beside it."""
    if isinstance(o, dict):
        return {k: _typed(v) for k, v in o.items()}
    if isinstance(o, list):
        return [_typed(v) for v in o]
    return (type(o).__name__, repr(o))


class _F(float):
    pass


def test_jsonable_matches_the_general_rules() -> None:
    rng = np.random.default_rng(3)
    pts = rng.normal(size=(5, 2))
    o = {
        "a": [1.5, math.inf, -math.inf, math.nan, -0.0, 2, True, None, "s"],
        "pts": pts.tolist() + [[1.0, math.nan], [math.inf, 1.0], [1, 2.0], (3.0, 4.0),
                               [np.float64(1.0), 2.0], [_F(1.0), 2.0], [1.0, 2.0, 3.0]],
        "np": [np.float64(1.25), np.float64(np.nan), np.int64(3), np.bool_(True), pts,
               np.array([1.0, np.inf])],
        "t": (1, (2.0, (math.nan,)), {"x": (np.float32(0.5),)}),
        "sub": _F(2.5),
        "nested": {"d": {"e": [[[1.0, 2.0]]]}},
        "empty": [[], {}, ()],
    }
    got, want = jsonable(o), _reference(o)
    assert _typed(got) == _typed(want)
    assert json.dumps(got, allow_nan=False) == json.dumps(want, allow_nan=False)
    # points are copies, not the input's lists
    src = [[1.0, 2.0]]
    assert jsonable(src)[0] is not src[0]
