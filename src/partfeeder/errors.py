"""The exception tree of partfeeder.

All errors raised on purpose derive from :class:`PartfeederError`; the CLI
turns each into a one-line message on stderr: exit status 2 for bad input and
infeasible requests, exit status 1 for :class:`InternalCheckFailed` (a design
that fails its own verification: a bug, never the user's fault).
"""

from __future__ import annotations

__all__ = [
    "PartfeederError",
    "InvalidPart",
    "InvalidInput",
    "InvalidDesign",
    "NoDesignExists",
    "InternalCheckFailed",
]


class PartfeederError(Exception):
    """Base class of every error partfeeder raises deliberately."""


class InvalidPart(PartfeederError, ValueError):
    """A part (polygon or mesh) that is malformed: too few vertices, zero area,
    self-intersecting, non-finite values, centre of mass outside, ..."""


class InvalidInput(PartfeederError, ValueError):
    """Any other malformed input: unreadable file, bad option value, bad JSON."""


class InvalidDesign(PartfeederError, ValueError):
    """A saved design that cannot be read or does not fit its part."""


class NoDesignExists(PartfeederError):
    """No design of the requested kind orients the part (for example fences with
    too much friction, or a modular fence set that cannot orient the part)."""


class InternalCheckFailed(PartfeederError, RuntimeError):
    """A design the planner produced failed its verification in the exact
    model (a planner bug): the design is never returned or printed.  The CLI
    exits with status 1 (not 2: the input was fine).

    Examples
    --------
    >>> err = InternalCheckFailed("internal check failed: the push plan did not verify")
    >>> isinstance(err, PartfeederError), isinstance(err, NoDesignExists)
    (True, False)
    """
