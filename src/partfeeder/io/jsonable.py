"""Plain JSON values from what the planners return (numpy scalars and arrays,
tuples, non-finite floats), as every ``--json`` output prints them."""

from __future__ import annotations

import math
from typing import Any

__all__ = ["jsonable"]


def jsonable(o: Any) -> Any:
    """``o`` with numpy arrays and scalars turned into lists and numbers, tuples
    into lists and NaN or infinite floats into ``None`` (JSON has no NaN).

    Examples
    --------
    >>> import numpy as np
    >>> jsonable({"a": np.array([1.5, np.nan]), "b": (np.int64(2), float("inf"))})
    {'a': [1.5, None], 'b': [2, None]}
    """
    t = type(o)
    # the common types first, by their exact type (subclasses, numpy's
    # float64 among them, take the general tests below)
    if t is float:
        return o if math.isfinite(o) else None
    if t in _PLAIN:
        return o
    if t is dict:
        return {k: jsonable(v) if type(v) not in _PLAIN else v for k, v in o.items()}
    if t is list or t is tuple:
        return _items(o)
    if isinstance(o, float):
        if math.isnan(o) or math.isinf(o):
            return None
        return o
    if isinstance(o, dict):
        return {k: jsonable(v) for k, v in o.items()}
    if isinstance(o, list | tuple):
        return [jsonable(v) for v in o]
    if hasattr(o, "tolist"):
        return jsonable(o.tolist())
    if hasattr(o, "item"):
        return jsonable(o.item())
    return o


#: types :func:`jsonable` returns as they are
_PLAIN = frozenset({int, str, bool, type(None)})


def _items(o: list[Any] | tuple[Any, ...]) -> list[Any]:
    """``[jsonable(v) for v in o]``, floats and plain values inline."""
    isfinite = math.isfinite
    out: list[Any] = []
    for v in o:
        t = type(v)
        if t is float:
            out.append(v if isfinite(v) else None)
        elif t in _PLAIN:
            out.append(v)
        elif t is list or t is tuple:
            if len(v) == 2:  # a point: two finite floats are copied as they are
                x, y = v
                if type(x) is float and type(y) is float and isfinite(x) and isfinite(y):
                    out.append([x, y])
                    continue
            out.append(_items(v))
        else:
            out.append(jsonable(v))
    return out
