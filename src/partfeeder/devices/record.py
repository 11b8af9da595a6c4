"""The records every device shares: :class:`Device`, :class:`Options`,
:class:`Design` and :class:`Verification`.

A device (a pushing jaw, a parallel-jaw gripper, fences over a conveyor belt,
a pulling finger, a bowl-feeder trap, the 3D jaw, plates with fences) is one
:class:`Device` record: its name, the kind of part it takes, the schema of the
design it prints, a pydantic model of its options and the function that plans
*and verifies* a design.  The records are listed in one place,
:data:`partfeeder.devices.DEVICES`.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, ValidationError

from partfeeder.errors import InternalCheckFailed, InvalidInput, PartfeederError

__all__ = ["Device", "Design", "Options", "Verification", "unverified", "PartKind"]

PartKind = Literal["planar", "polyhedral"]


class Options(BaseModel):
    """Base class of a device's options: frozen, unknown names refused.

    Every field has the default of the matching CLI option and says its unit
    in its description.  Checks that go beyond a field's type raise
    :class:`~partfeeder.errors.InvalidInput` with the message the CLI prints.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)


@dataclass(frozen=True)
class Verification:
    """How a design was verified in its exact (idealised) model.

    Attributes
    ----------
    starts
        Initial orientations (or configurations) simulated: every basin of the
        first action plus random ones; for traps, every stable orientation
        analysed exactly.
    success_rate
        Fraction of the starts that ended in the design's final orientation
        (up to its period); a returned design always has 1.0.
    model
        The name of the model simulated (the ``model`` field of the JSON).
    """

    starts: int
    success_rate: float
    model: str

    @property
    def verified(self) -> bool:
        """Whether every start ended in the final orientation."""
        return self.success_rate == 1.0


@dataclass(frozen=True)
class Design:
    """A verified design of one device for one part.

    Attributes
    ----------
    device
        The device's name (a key of :data:`partfeeder.devices.DEVICES`).
    part
        The part (a :class:`~partfeeder.geometry.Part` or a
        :class:`~partfeeder.geometry.polyhedron.Polyhedron`).
    options
        The validated options (an instance of the device's options model).
    verification
        How it was verified.
    raw
        The device's own plan or design object (for renderers and the CLI's
        tables), e.g. a ``PushPlan`` or a ``FenceDesign``.
    extras
        Further by-products the CLI prints (the simulation, a belt layout, ...).
    """

    device: str
    part: Any
    options: Options
    verification: Verification
    raw: Any
    data: Mapping[str, Any] = field(repr=False)
    extras: Mapping[str, Any] = field(default_factory=dict, repr=False)

    def to_json(self) -> dict[str, Any]:
        """The design as the JSON object ``partfeeder <command> PART --json``
        prints (a fresh copy: plain lists, numbers, strings and ``None``)."""
        return copy.deepcopy(dict(self.data))

    def dumps(self) -> str:
        """:meth:`to_json` as the text the CLI prints (without the final newline)."""
        return json.dumps(self.data, indent=2)


Builder = Callable[[Any, Any, "str | None"], Design]


@dataclass(frozen=True)
class Device:
    """One device: everything the library, the CLI and the tools need to know.

    Attributes
    ----------
    name
        Its name, also the CLI command (``partfeeder NAME PART``).
    part_kind
        ``"planar"`` (a :class:`~partfeeder.geometry.Part`, loaded by
        :func:`partfeeder.io.parts.load_part`) or ``"polyhedral"`` (a
        :class:`~partfeeder.geometry.polyhedron.Polyhedron`, loaded by
        :func:`partfeeder.io.mesh.load_polyhedron`).
    summary
        One line for people.
    schema
        The ``schema`` string of its JSON output.
    options
        The pydantic model of its options.
    build
        ``build(part, options, source) -> Design``: plans, verifies in the
        exact model (raising :class:`~partfeeder.errors.InternalCheckFailed`
        if the design fails) and builds the JSON.  ``source`` is the file the
        part was read from, for designs that record it.
    resimulate
        ``"module:function"`` re-running a saved design of this schema in the
        exact model (``partfeeder simulate``).
    section
        Chapter or section of the thesis the device implements.
    """

    name: str
    part_kind: PartKind
    summary: str
    schema: str
    options: type[Options]
    build: Builder = field(repr=False)
    resimulate: str = ""
    section: str = ""

    def parse_options(self, options: Options | Mapping[str, Any] | None = None,
                      /, **kwargs: Any) -> Options:
        """Validate options (a model instance, a mapping, or keywords).

        Raises
        ------
        InvalidInput
            On an unknown option name or a bad value (one line).
        """
        if isinstance(options, self.options):
            if kwargs:
                options = options.model_copy(update=kwargs)
                return self.parse_options(options.model_dump())
            return options
        values = {**dict(options or {}), **kwargs}
        try:
            return self.options(**values)
        except ValidationError as exc:
            raise _invalid(self.name, exc) from None

    def design(self, part: Any, /, options: Options | Mapping[str, Any] | None = None, *,
               source: str | None = None, **kwargs: Any) -> Design:
        """Plan and verify a design of this device for ``part``.

        Raises
        ------
        InvalidInput
            Bad options, or a part of the wrong kind.
        NoDesignExists
            If no design of this device orients the part.
        InternalCheckFailed
            If the design fails the exact model (a planner bug).
        """
        opts = self.parse_options(options, **kwargs)
        _check_part(self, part)
        return self.build(part, opts, source)


def _check_part(dev: Device, part: Any) -> None:
    from partfeeder.geometry.part import Part

    planar = isinstance(part, Part)
    if dev.part_kind == "planar" and not planar:
        raise InvalidInput(f"device {dev.name!r} needs a planar part (partfeeder.geometry.Part),"
                           f" not {type(part).__name__}")
    if dev.part_kind == "polyhedral":
        from partfeeder.geometry.polyhedron import Polyhedron

        if not isinstance(part, Polyhedron):
            raise InvalidInput(f"device {dev.name!r} needs a polyhedral part "
                               f"(partfeeder.geometry.polyhedron.Polyhedron), not "
                               f"{type(part).__name__}")


def _invalid(device: str, exc: ValidationError) -> PartfeederError:
    """The one-line error of the first problem pydantic found."""
    err = exc.errors()[0]
    original = (err.get("ctx") or {}).get("error")
    if isinstance(original, PartfeederError):
        return original
    loc = ".".join(str(x) for x in err.get("loc", ()))
    if err.get("type") == "extra_forbidden":
        return InvalidInput(f"unknown option {loc!r} for device {device!r}")
    msg = str(err.get("msg", "bad value"))
    return InvalidInput(f"{device} option {loc!r}: {msg} (got {err.get('input')!r})")


def unverified(what: str, name: str, rate: float,
               starts: str = "initial orientations") -> InternalCheckFailed:
    """The error raised when a design fails the exact simulation (which would
    be a planner bug: the design is not returned).

    Examples
    --------
    >>> print(unverified("pull plan", "tri", 0.5, "initial configurations"))
    internal check failed: the pull plan for 'tri' did not verify (50.0% of initial configurations) — please report this part
    """  # noqa: E501
    return InternalCheckFailed(
        f"internal check failed: the {what} for {name!r} did not verify "
        f"({rate:.1%} of {starts}) — please report this part"
    )
