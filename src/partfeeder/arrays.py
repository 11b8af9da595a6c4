"""Small array helpers shared by the immutable geometry and mechanics objects."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["readonly"]


def readonly(a: ArrayLike, dtype: type = np.float64) -> NDArray:  # type: ignore[type-arg]
    """A read-only copy of ``a`` as an array of ``dtype`` (for the fields of
    frozen dataclasses: the caller's array can change, the copy cannot).

    Examples
    --------
    >>> src = [1, 2]
    >>> x = readonly(src)
    >>> x.dtype.name, x.flags.writeable
    ('float64', False)
    >>> readonly([3, 1], dtype=np.int64).tolist()
    [3, 1]
    """
    x: NDArray = np.array(a, dtype=dtype)  # type: ignore[type-arg]
    x.setflags(write=False)
    return x
