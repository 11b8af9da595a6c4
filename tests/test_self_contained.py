"""The repository is enough on its own: its documents refer to nothing outside
it, and every file they name exists."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from partfeeder.cli.main import app

ROOT = Path(__file__).resolve().parents[1]
FORBIDDEN = re.compile(
    r"\.\./shared|CONVENTIONS|/work/|\bissues? \d|\bround[- ]\d|\bsession\b|the spec's path"
)


def _documents() -> list[Path]:
    files = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    for sub in ("src", "examples", "benchmarks"):
        files += sorted((ROOT / sub).rglob("*.py"))
    return files


def test_documents_exist() -> None:
    docs = _documents()
    assert len(docs) > 50 and (ROOT / "docs" / "formats.md") in docs


@pytest.mark.parametrize("path", _documents(), ids=lambda p: str(p.relative_to(ROOT)))
def test_no_reference_outside_the_repository(path: Path) -> None:
    bad = [f"{i}: {line.strip()}" for i, line in
           enumerate(path.read_text(encoding="utf-8").splitlines(), 1) if FORBIDDEN.search(line)]
    assert not bad, bad


def test_every_file_the_docs_name_exists() -> None:
    named = re.compile(
        r"((?:docs|examples|benchmarks|src/partfeeder)/[\w./-]+\.(?:md|py|json|stl))")
    missing = []
    for doc in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for m in named.finditer(doc.read_text(encoding="utf-8")):
            if not (ROOT / m.group(1)).exists():
                missing.append(f"{doc.name}: {m.group(1)}")
    assert not missing, missing


def test_help_texts_refer_to_nothing_outside() -> None:
    runner = CliRunner()
    texts = [runner.invoke(app, ["--help"]).stdout]
    for name in typer.main.get_command(app).commands:  # type: ignore[attr-defined]
        texts.append(runner.invoke(app, [name, "--help"]).stdout)
    assert len(texts) >= 10
    for t in texts:
        assert t and not FORBIDDEN.search(t), t
