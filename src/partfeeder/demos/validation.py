"""Demo section: tolerance analysis and physics runs of the demo's designs
(:mod:`partfeeder.validation.report`)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from partfeeder.demo import Section
from partfeeder.feeders.jaw import MODEL, plan_push, push_plan_json
from partfeeder.io.parts import example_part
from partfeeder.validation.report import summary_lines, validate_design, write_outputs
from partfeeder.validation.tolerance import ToleranceSpec


def demo_section(out: Path) -> Section:
    """Demo: tolerance analysis of the demo's push plan (and the most robust
    shortest plan), and pymunk validation of the fence design when present."""

    data = push_plan_json(plan_push(example_part()), True, MODEL)
    spec = ToleranceSpec.parse("none,angle=0.5deg,vertex=0.2%,com=0.2%")
    rep = validate_design(data, trials=100, seed=0, spec=spec, robust=True, robust_extra=1)
    files = [p.name for p in write_outputs(rep, out, "validation-push", data)]
    lines = summary_lines(rep)
    section_data: dict[str, Any] = {"validation_push": rep}
    verified = bool(rep["verified"])
    fence_file = out / "fence-design.json"
    if fence_file.is_file():
        try:
            fd = json.loads(fence_file.read_text())
            frep = validate_design(fd, trials=20, seed=0, spec=spec, physics=True,
                                   robust_extra=1, robust=True)
            files += [p.name for p in write_outputs(frep, out, "validation-fences", fd)]
            lines += summary_lines(frep)
            section_data["validation_fences"] = frep
            rd = frep["robust"]["design"]
            rrep = validate_design(rd, trials=20, seed=0, spec=None, physics=True)
            files += [p.name for p in write_outputs(rrep, out, "validation-fences-robust", rd)]
            lines += [f"robust fence design (+1 fence): {x}" for x in summary_lines(rrep)]
            section_data["validation_fences_robust"] = rrep
        except Exception as exc:  # noqa: BLE001 - the demo reports, it does not crash
            lines.append(f"fence design validation skipped: {type(exc).__name__}: {exc}")
    return Section("Validation: tolerances and physics", lines, files, section_data,
                   verified)
