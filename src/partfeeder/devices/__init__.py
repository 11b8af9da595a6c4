"""Every device of partfeeder, listed in one place.

A *device* is a feeder a user builds: a pushing jaw, a parallel-jaw gripper,
fences over a conveyor belt, an inside-out pulling finger, a trap in a
vibratory bowl feeder's track, the generic 3D jaw, plates with fences
(R.-P. Berretty, *Geometric design of part feeders*, PhD thesis, Utrecht
University, 2000, ch. 2-6).  Each is one :class:`Device` record
(:mod:`partfeeder.devices.record`) in its own module of this package;
:data:`DEVICES` lists them, and :func:`design` plans and verifies a design of
any of them:

>>> from partfeeder.devices import DEVICES, design, get_device
>>> list(DEVICES)
['push', 'squeeze', 'fences', 'pull', 'trap', 'jaw3d', 'plates']
>>> get_device("fences").options.model_fields["friction"].default
0.0
>>> from partfeeder.geometry import Part
>>> d = design("push", Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]]))
>>> d.device, d.to_json()["pushes"], d.verification.verified
('push', 2, True)
>>> design("push", d.part, robust_extra=-1)
Traceback (most recent call last):
...
partfeeder.errors.InvalidInput: --robust-extra must be >= 0, not -1
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from importlib import import_module
from typing import Any

from partfeeder.devices.record import Design, Device, Options, Verification
from partfeeder.errors import InvalidInput

__all__ = ["DEVICES", "Device", "Design", "Options", "Verification", "get_device", "design",
           "register"]

#: The modules of this package holding one device each, in the CLI's order.
#: Adding a device: write its module (a :class:`Device` named ``DEVICE``) and
#: add its name here (or call :func:`register` from outside the package).
_MODULES = ("push", "squeeze", "fences", "pull", "trap", "jaw3d", "plates")

_REGISTRY: dict[str, Device] = {}


def _load(name: str) -> None:
    """Import the module of device ``name`` (one of ``_MODULES``) on first use,
    so that a command imports only the device it runs."""
    if name in _MODULES and name not in _REGISTRY:
        dev: Device = import_module(f"partfeeder.devices.{name}").DEVICE
        _REGISTRY[dev.name] = dev


class _Devices(Mapping[str, Device]):
    """Every device by name, read-only, in the order of ``_MODULES`` then of
    :func:`register`; a device's module is imported when it is first used."""

    def __getitem__(self, name: str) -> Device:
        _load(name)
        return _REGISTRY[name]

    def __iter__(self) -> Iterator[str]:
        for m in _MODULES:
            _load(m)
        return iter([*_MODULES, *(n for n in _REGISTRY if n not in _MODULES)])

    def __len__(self) -> int:
        return len(list(iter(self)))

    def __repr__(self) -> str:
        return f"DEVICES({list(self)})"


#: Every device by name (read-only).
DEVICES: Mapping[str, Device] = _Devices()


def register(device: Device) -> Device:
    """Add a device to :data:`DEVICES` (for a device defined outside this
    package; see ``examples/new_device.py``).

    Raises
    ------
    InvalidInput
        If a device of that name exists already.
    """
    if device.name in _REGISTRY or device.name in _MODULES:
        raise InvalidInput(f"a device named {device.name!r} exists already")
    _REGISTRY[device.name] = device
    return device


def get_device(name: str) -> Device:
    """The device called ``name``.

    Raises
    ------
    InvalidInput
        If there is none (one line naming the devices).

    Examples
    --------
    >>> get_device("trap").part_kind, get_device("plates").part_kind
    ('planar', 'polyhedral')
    """
    try:
        return DEVICES[name]
    except (KeyError, TypeError):
        raise InvalidInput(f"unknown device {name!r}; use one of "
                           f"{', '.join(DEVICES)}") from None


def design(name: str, part: Any, /, options: Options | Mapping[str, Any] | None = None, *,
           source: str | None = None, **kwargs: Any) -> Design:
    """Plan and verify a design of device ``name`` for ``part``: see
    :meth:`Device.design`.

    Raises
    ------
    InvalidInput
        Unknown device, bad options, or a part of the wrong kind.
    NoDesignExists
        If no design of this device orients the part.
    InternalCheckFailed
        If the design fails its exact model (a planner bug).
    """
    return get_device(name).design(part, options, source=source, **kwargs)
