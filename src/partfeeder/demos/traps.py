"""Demo section: Bowl-feeder traps (spec ch. 6)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from partfeeder.demo import Section
from partfeeder.traps import trap_json
from partfeeder.traps.design import design_trap

__all__ = ["demo_section"]


def demo_section(out: Path) -> Any:
    """Demo: a gap and a canyon for the example bracket, with figures and DXF."""
    import json

    from partfeeder.io.parts import example_part
    from partfeeder.traps.tolerance import trap_tolerance

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    part = example_part()
    lines, files, datas, ok = [], [], {}, True
    for kind in ("gap", "canyon"):
        d = design_trap(part, kind)
        i = [v.fed for v in d.verdicts].index(True)
        tt = trap_tolerance(d.trap, d.placements, i, rel_tol=1e-2)
        data = trap_json(d, tt.to_dict())
        name = f"trap-{kind}"
        (out / f"{name}.json").write_text(json.dumps(data, indent=2))
        files.append(f"{name}.json")
        try:
            from partfeeder.io.trap_dxf import write_trap_dxf
            from partfeeder.render.traps import plot_trap_design

            files += [p.name for p in plot_trap_design(d, out / name)]
            files.append(write_trap_dxf(d.trap, out / f"{name}.dxf", units=part.units).name)
        except ImportError:
            pass
        par = ", ".join(f"{k} {v:.2f}" for k, v in d.parameters.items())
        lines.append(
            f"{kind} ({par} {part.units}, track width {d.track_width:.1f}): feeds "
            f"{math.degrees(d.fed_orientation or 0):.1f}° only; rejects "
            + ", ".join(f"{math.degrees(v.orientation):.1f}° at x={v.falls_at:.2f}"
                        for v in d.verdicts if not v.fed)
            + f"; verified by the exact analysis: {d.verified}; may grow {tt.grow:.2f}, "
            f"shrink {tt.shrink:.2f}; yield {100 * data['feed_rate']['yield']:.1f} %, "
            f"{data['feed_rate']['parts_per_minute']:.1f} parts/min at "
            f"{data['feed_rate']['speed']:g} {part.units}/s and spacing "
            f"{data['feed_rate']['spacing']:.3g} {part.units}")
        ok &= d.verified
        datas[name] = data
    return Section("Bowl-feeder traps (spec ch. 6)", lines, files, datas, ok)
