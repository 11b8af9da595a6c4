"""Add a device: a transfer system for the generic planner (spec Theorem 3.5)
plus one :class:`~partfeeder.devices.Device` record, registered in one line.

The device is a "tilted tray" that can only turn the part by reorientations
in (``min_turn``, ``max_turn``) before each push: a jaw with a restricted set
of admissible reorientations.  Everything it needs is in this file:

1. its transfer system (``tray_system``): every planner of
   :mod:`partfeeder.planning` then works on it, and they agree on the length;
2. its options (a pydantic model: defaults, units, validation);
3. its ``build`` function: plan with :func:`partfeeder.planning.find_plan`,
   verify by the exact push simulation, build the JSON;
4. one registration line, ``register(DEVICE)``; after it
   ``partfeeder.design("tray", part, ...)`` and ``partfeeder.DEVICES`` know it.

A device inside the package is the same module under
``src/partfeeder/devices/`` with its name added to ``_MODULES`` in
``src/partfeeder/devices/__init__.py`` (the one registration line there),
and a CLI command in ``src/partfeeder/cli/`` if it should have one.

Run:  python examples/new_device.py
"""

from __future__ import annotations

import math
from typing import Any

from pydantic import Field, model_validator

import partfeeder
from partfeeder.devices import Design, Device, Options, Verification, register
from partfeeder.devices.record import unverified
from partfeeder.errors import InvalidInput
from partfeeder.feeders.jaw import MODEL as JAW_MODEL
from partfeeder.feeders.jaw import PushPlan, push_plan_json, quotient
from partfeeder.io.jsonable import jsonable
from partfeeder.mechanics.push import push_function
from partfeeder.planning import ShiftResponse, TransferSystem, Transition, exhaustive_plan
from partfeeder.simulation.push import simulate_push_plan

MODEL = f"{JAW_MODEL}, reorientations limited by a tilted tray"


def tray_system(part: Any, lo: float, hi: float) -> TransferSystem:
    """The tray as a transfer system: the push function of ``part`` and one
    transition whose admissible reorientations are ``(lo, hi)`` radians."""
    f, q = quotient(push_function(part))
    return TransferSystem(
        positions=f.stable,
        circumference=f.circumference,
        modes=("push",),
        responses={"push": ShiftResponse.of(f, f.stable)},
        transitions=(Transition("push", "push", lo, hi),),
        symmetry=q,
        name="tilted tray",
    )


class TrayOptions(Options):
    """Options of the tilted tray (angles in degrees)."""

    min_turn: float = Field(10.0, description="Smallest reorientation the tray makes, degrees.")
    max_turn: float = Field(40.0, description="Largest reorientation the tray makes, degrees.")

    @model_validator(mode="after")
    def _check(self) -> TrayOptions:
        if not 0 <= self.min_turn < self.max_turn <= 360:
            raise InvalidInput(f"need 0 <= min_turn < max_turn <= 360 degrees, not "
                               f"{self.min_turn:g}, {self.max_turn:g}")
        return self


def _build(part: Any, opts: Any, source: str | None) -> Design:
    system = tray_system(part, math.radians(opts.min_turn), math.radians(opts.max_turn))
    plan = partfeeder.find_plan(system)
    pp = PushPlan(part, push_function(part), plan)
    # verify in the exact model, never from the planner's own data
    sim = simulate_push_plan(part, pp.reorientations, pp.period, pp.final_orientation,
                             unstable=pp.function.unstable)
    if not sim.verified:
        raise unverified("tray plan", part.name, sim.success_rate)
    data = jsonable({**push_plan_json(pp, True, MODEL), "schema": "example/tray-plan@1"})
    return Design("tray", part, opts, Verification(len(sim.initial), sim.success_rate, MODEL),
                  pp, data, {"simulation": sim})


DEVICE = Device(
    name="tray",
    part_kind="planar",
    summary="Push plan for a jaw behind a tray that turns the part by a limited angle.",
    schema="example/tray-plan@1",
    options=TrayOptions,
    build=_build,
    section="§2.2, Theorem 3.5",
)

register(DEVICE)  # the one registration line


def main() -> None:
    from importlib.resources import files

    part = partfeeder.load_part(files("partfeeder") / "data" / "example_part.json")
    d = partfeeder.design("tray", part, min_turn=10, max_turn=40)
    print(f"{d.device}: {d.to_json()['pushes']} pushes, reorientations "
          f"{[round(math.degrees(a), 2) for a in d.to_json()['reorientations']]} deg; "
          f"verified from {d.verification.starts} starts in the model: {d.verification.model}")
    system = tray_system(part, math.radians(10), math.radians(40))
    for method in ("output-sensitive", "graph", "bfs"):
        plan = partfeeder.find_plan(system, method)
        print(f"{method:>16}: {plan.length} actions, smallest margin "
              f"{math.degrees(plan.min_margin):.2f} deg")
    print(f"      exhaustive: {exhaustive_plan(system).length} actions")
    try:
        partfeeder.design("tray", part, min_turn=50, max_turn=40)
    except InvalidInput as exc:
        print(f"bad options: {exc}")


if __name__ == "__main__":
    main()
