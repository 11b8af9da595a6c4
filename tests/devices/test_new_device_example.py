"""examples/new_device.py: a device added with its own file and one
registration line plans through find_plan and is verified like the others."""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType

import pytest

import partfeeder
from partfeeder.devices import _REGISTRY, DEVICES
from partfeeder.errors import InvalidInput
from partfeeder.io.parts import example_part

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "new_device.py"


@pytest.fixture()
def example() -> Iterator[ModuleType]:
    spec = importlib.util.spec_from_file_location("new_device_example", EXAMPLE)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    try:
        yield mod
    finally:
        _REGISTRY.pop("tray", None)


def test_registered_device_designs_verified_plans(example: ModuleType) -> None:
    assert DEVICES["tray"] is example.DEVICE
    part = example_part()
    d = partfeeder.design("tray", part, min_turn=10, max_turn=40)
    data = d.to_json()
    assert data["schema"] == "example/tray-plan@1" and data["verified"] is True
    assert d.verification.verified and d.verification.starts > 1000
    # every reorientation is one the tray can make
    assert data["reorientations"] and all(
        math.radians(10) < a < math.radians(40) for a in data["reorientations"])
    # the restriction costs pushes: never fewer than the free jaw
    assert data["pushes"] >= partfeeder.design_push(part).to_json()["pushes"]
    with pytest.raises(InvalidInput, match="min_turn < max_turn"):
        partfeeder.design("tray", part, min_turn=50, max_turn=40)


def test_registration_is_undone() -> None:
    assert "tray" not in DEVICES
