"""Regenerate the figures of docs/validation.md: python docs/figures/validation_figures.py

Seeded; the pymunk part takes a minute or two (60 runs of each fence design).
"""

from pathlib import Path

from partfeeder.feeders.fences.design import design_and_verify
from partfeeder.feeders.jaw import MODEL, plan_push, push_plan_json
from partfeeder.io import example_part
from partfeeder.validation.report import robust_design, validate_design, write_outputs
from partfeeder.validation.tolerance import ToleranceSpec

if __name__ == "__main__":
    here = Path(__file__).parent
    part = example_part()
    spec = ToleranceSpec.parse("none,angle=0.5deg,vertex=0.2%,com=0.2%")
    push = push_plan_json(plan_push(part), True, MODEL)
    rep = validate_design(push, trials=200, seed=0, spec=spec, robust=True, robust_extra=1)
    write_outputs(rep, here, "validation-push", push)
    _d, _s, fences = design_and_verify(part)
    rep = validate_design(fences, trials=60, seed=0, spec=None, physics=True)
    write_outputs(rep, here, "validation-fences", fences)
    for p in (here / "validation-fences-run.gif", here / "validation-fences-runs.svg"):
        p.unlink()  # one GIF (of the robust design) is enough
    robust = robust_design(fences, 1)
    rep = validate_design(robust, trials=60, seed=0, spec=None, physics=True)
    write_outputs(rep, here, "validation-fences-robust", robust)
    (here / "validation-fences-robust-runs.svg").unlink()
    for p in here.glob("validation-*.json"):
        p.unlink()  # the figures are the point; the JSON is printed by the CLI
