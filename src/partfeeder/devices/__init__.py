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

from collections.abc import Mapping
from importlib import import_module
from types import MappingProxyType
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
for _m in _MODULES:
    _dev: Device = import_module(f"partfeeder.devices.{_m}").DEVICE
    _REGISTRY[_dev.name] = _dev

#: Every device by name (read-only).
DEVICES: Mapping[str, Device] = MappingProxyType(_REGISTRY)


def register(device: Device) -> Device:
    """Add a device to :data:`DEVICES` (for a device defined outside this
    package; see ``examples/new_device.py``).

    Raises
    ------
    InvalidInput
        If a device of that name exists already.
    """
    if device.name in _REGISTRY:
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
        return _REGISTRY[name]
    except (KeyError, TypeError):
        raise InvalidInput(f"unknown device {name!r}; use one of "
                           f"{', '.join(_REGISTRY)}") from None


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
