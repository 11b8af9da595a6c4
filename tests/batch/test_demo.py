"""The batch section of ``partfeeder demo``."""

from __future__ import annotations

import json
from pathlib import Path

from partfeeder.batch.demo import demo_section
from partfeeder.demo import SECTIONS


def test_demo_section_runs_the_embedded_parts_and_resumes(tmp_path: Path) -> None:
    assert "partfeeder.batch:demo_section" in SECTIONS
    s = demo_section(tmp_path, devices="push,squeeze")
    assert s.verified and s.data["rows"] == 6 and s.data["computed_on_rerun"] == 0
    assert "batch/results/report.md" in s.files and "batch/results/results.csv" in s.files
    assert any("re-run" in line and "0 rows recomputed" in line for line in s.lines)
    rows = {(r["part_id"], r["device"]): r for r in
            (json.loads(line) for line in
             (tmp_path / "batch/results/rows.jsonl").read_text().splitlines())}
    assert rows[("example_part.json", "push")]["status"] == "feasible"
    assert rows[("example_part.json", "squeeze")]["status"] == "feasible"
    assert rows[("example_wedge.json", "push")]["status"] == "n/a"
