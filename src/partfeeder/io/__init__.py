"""Reading and writing parts and designs, one module per format."""

from __future__ import annotations

from typing import Any

__all__ = ["load_part", "example_part"]


def __getattr__(name: str) -> Any:
    """``load_part`` and ``example_part`` on first use (importing a reader
    such as :mod:`partfeeder.io.jsonable` does not import numpy)."""
    if name in __all__:
        from partfeeder.io import parts

        return getattr(parts, name)
    raise AttributeError(f"module 'partfeeder.io' has no attribute {name!r}")
