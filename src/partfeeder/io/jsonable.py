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
