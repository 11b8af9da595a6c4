"""``partfeeder demo``: the main job on embedded example parts.

Each feature contributes a *section*: a function ``(out_dir) -> Section``
that computes, verifies and draws its design in ``out_dir``.  The demo runs
them in order and writes ``summary.md`` and ``summary.json``.
"""

from __future__ import annotations

import importlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["Section", "SECTIONS", "run_demo", "section_title"]


@dataclass
class Section:
    """What a demo section produced."""

    title: str
    lines: list[str]
    files: list[str] = field(default_factory=list)
    data: dict[str, Any] = field(default_factory=dict)
    verified: bool = True


#: "module:function" of every demo section, in the spec's chapter order (the
#: gripper with the jaw it builds on)
SECTIONS: list[str] = [
    "partfeeder.demos.push:demo_section",
    "partfeeder.demos.squeeze:demo_section",
    "partfeeder.demos.fences:demo_section",
    "partfeeder.demos.pull:demo_section",
    "partfeeder.demos.plates:demo_section",
    "partfeeder.demos.traps:demo_section",
    "partfeeder.demos.validation:demo_section",
    "partfeeder.demos.cad:demo_section",
    "partfeeder.demos.planar:demo_section",
    "partfeeder.batch:demo_section",
]


#: what a person reads while a section runs
_TITLES = {
    "push": "push plan for a jaw (ch. 2)",
    "squeeze": "squeeze and push-grasp plans for a gripper",
    "fences": "fences over a conveyor belt (ch. 3)",
    "pull": "pull plans for an inside-out finger (ch. 4)",
    "traps": "bowl-feeder traps (ch. 6)",
    "plates": "plates with fences for a polyhedral part (ch. 5)",
    "validation": "validation in physics and under tolerances",
    "cad": "STEP solids and drawings",
    "planar": "planar plans in physics (pymunk)",
    "batch": "batch run over the example parts",
}


def section_title(target: str) -> str:
    """A person's name for the demo section ``"module:function"``.

    >>> section_title("partfeeder.demos.fences:demo_section")
    'fences over a conveyor belt (ch. 3)'
    >>> [section_title(t) for t in SECTIONS][:2]
    ['push plan for a jaw (ch. 2)', 'squeeze and push-grasp plans for a gripper']
    """
    key = target.split(":")[0].rsplit(".", 1)[-1]
    return _TITLES.get(key, key.replace("_", " "))


def run_demo(out: Path, progress: Any = None) -> list[Section]:
    """Run every section into ``out``; returns the sections."""
    out.mkdir(parents=True, exist_ok=True)
    done: list[Section] = []
    for target in SECTIONS:
        mod, fn = target.split(":")
        func = getattr(importlib.import_module(mod), fn)
        if progress is not None:
            progress(target)
        done.append(func(out))
    md = ["# partfeeder demo", ""]
    for s in done:
        md.append(f"## {s.title}")
        md.append("")
        md.extend(f"- {line}" for line in s.lines)
        if s.files:
            md.append("")
            md.extend(f"- file: `{f}`" for f in s.files)
        md.append("")
    (out / "summary.md").write_text("\n".join(md))
    (out / "summary.json").write_text(
        json.dumps([{"title": s.title, "lines": s.lines, "files": s.files, "verified": s.verified,
                     **s.data} for s in done], indent=2)
    )
    return done
