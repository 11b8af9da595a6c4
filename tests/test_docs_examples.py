"""Every example command of README.md and docs/*.md runs as written.

An *example* is a line of a code block (indented or fenced) that runs
``partfeeder``, with no placeholder in it: synopses such as ``partfeeder
pull PART.json`` or ``--trials N`` (an all-capitals word, ``[...]``, ``|``,
``<...>``) are skipped.  The examples of one page run in the page's order in
one temporary folder (so a later example reads the files an earlier one
wrote, e.g. ``> f.json`` then ``validate f.json``), with ``src`` linked to the
repository's source tree so that the embedded example parts are found where
the docs say, and with the files the docs themselves define (the ``pocket``
part of docs/pull.md, the ``options.toml`` of docs/batch.md, the ``parts/``
and ``catalogue/`` folders of the embedded examples).  Each must exit 0, or
the status the page shows: a ``$ partfeeder ...`` line followed by a
``partfeeder: ...`` message is a documented refusal, exit status 2.

Examples that do not terminate or are not examples of partfeeder's work
are listed in :data:`NOT_RUN` with the reason.  Examples running physics
engines or many trials are marked slow.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

#: example -> why it is not run here
NOT_RUN = {
    "partfeeder serve": "a server that runs until stopped (tests/web runs the app)",
    "partfeeder demo": "runs every feeder with its physics checks, minutes of CPU; each "
                       "section has its own tests",
}

#: examples of these commands or options run physics engines or many trials
#: (fences --out: pymunk traversals drawn and animated).  Every example runs:
#: the pages keep the commands a user copies cheap (``plates --no-physics``,
#: ``validate --trials 10``), and describe the checks of minutes in prose
_SLOW = re.compile(r"^partfeeder (plates|jaw3d|batch|validate)\b|--physics|fences .*--out")

_PLACEHOLDER = re.compile(r"(^|[\s=/,])[A-Z][A-Z_]*[A-Z](\.[a-z]+)?\b|\[|\||<[a-z]")


@dataclass(frozen=True)
class Example:
    page: str
    line: int
    command: str
    exit_code: int = 0

    @property
    def id(self) -> str:
        return f"{self.page}:{self.line}"


def _code_lines(text: str) -> list[tuple[int, str]]:
    """(line number, text) of the lines in code blocks; a line ending in a
    backslash is joined with the next."""
    out: list[tuple[int, str]] = []
    fenced = False
    pending: tuple[int, str] | None = None
    for i, ln in enumerate(text.splitlines(), 1):
        if ln.strip().startswith("```"):
            fenced = not fenced
            continue
        if not (fenced or (ln.startswith("    ") and ln.strip())):
            continue
        s = ln.strip()
        if pending is not None:
            pending = (pending[0], pending[1] + " " + s)
        else:
            pending = (i, s)
        if pending[1].endswith("\\"):
            pending = (pending[0], pending[1][:-1].rstrip())
            continue
        out.append(pending)
        pending = None
    return out


def _strip_comment(cmd: str) -> str:
    return re.sub(r"\s+#\s.*$", "", cmd).strip()


def examples(page: Path) -> list[Example]:
    """The runnable examples of one page, in order, with the variables the
    page sets (``P=...``) kept as lines of their own."""
    found: list[Example] = []
    lines = _code_lines(page.read_text(encoding="utf-8"))
    for k, (i, s) in enumerate(lines):
        shell = s.startswith("$ ")
        s = s[2:] if shell else s
        if re.match(r"^[A-Z]+=\S+(\s+#.*)?$", s):
            found.append(Example(page.name, i, _strip_comment(s)))
            continue
        if not s.startswith("partfeeder "):
            continue
        cmd = _strip_comment(s)
        if any(cmd.startswith(n) for n in NOT_RUN) or _PLACEHOLDER.search(cmd):
            continue
        refused = shell and k + 1 < len(lines) and lines[k + 1][1].startswith("partfeeder:")
        found.append(Example(page.name, i, cmd, 2 if refused else 0))
    return found


def _all() -> list[Example]:
    return [e for p in PAGES for e in examples(p)]


def _doc_files(d: Path) -> None:
    """The files the docs define or refer to, in the examples' folder."""
    (d / "src").symlink_to(ROOT / "src")
    data = ROOT / "src" / "partfeeder" / "data"
    for folder in ("parts", "catalogue"):
        shutil.copytree(data, d / folder)
    pull = (ROOT / "docs" / "pull.md").read_text(encoding="utf-8")
    m = re.search(r'\{"name": "pocket".*?\]\]\}', pull, re.S)
    if m:
        (d / "pocket.json").write_text(" ".join(m.group(0).split()))
    batch = (ROOT / "docs" / "batch.md").read_text(encoding="utf-8")
    m = re.search(r"```toml\n(.*?)```", batch, re.S)
    if m:
        (d / "options.toml").write_text(m.group(1))


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("docs-examples")


def _run(folder: Path, ex: Example, before: list[Example]) -> subprocess.CompletedProcess[str]:
    """Run ``ex`` with bash in the page's folder, after the page's variable
    settings that come before it; ``partfeeder`` is this source tree's."""
    page_dir = folder / ex.page.removesuffix(".md")
    if not page_dir.exists():
        page_dir.mkdir()
        _doc_files(page_dir)
    env_lines = [e.command for e in before
                 if e.page == ex.page and re.match(r"^[A-Z]+=", e.command)]
    script = "\n".join([
        f'partfeeder() {{ "{sys.executable}" -m partfeeder.cli.main "$@"; }}',
        "set -o pipefail",
        *env_lines,
        ex.command,
    ])
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "MPLBACKEND": "Agg",
           "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    return subprocess.run(["bash", "-c", script], cwd=page_dir, env=env, capture_output=True,
                          text=True, timeout=900)


ALL = _all()
RUNNABLE = [e for e in ALL if not re.match(r"^[A-Z]+=", e.command)]


def test_examples_are_found():
    """The extraction finds the README's examples and skips synopses."""
    cmds = [e.command for e in RUNNABLE]
    assert "partfeeder push $P --out out/" in cmds
    assert not any("PART" in c for c in cmds)
    assert any(e.exit_code == 2 for e in RUNNABLE)  # docs/pull.md's unfeedable pocket


def _slow(examples: list[Example]) -> set[Example]:
    """The slow examples: by :data:`_SLOW`, or reading a file a slow one
    writes (``> f.json``)."""
    slow: set[Example] = set()
    written: set[str] = set()
    for e in examples:
        if _SLOW.search(e.command) or any(w in e.command.split() for w in written):
            slow.add(e)
            written |= set(re.findall(r">\s*(\S+)", e.command))
    return slow


SLOW = _slow(RUNNABLE)


def test_no_example_runs_minutes_of_physics():
    """The examples a user copies run in seconds: a plate design dropped in
    MuJoCo before printing takes minutes, so the pages show it with
    ``--no-physics`` and say so; a MuJoCo or pymunk validation runs few
    trials."""
    for e in RUNNABLE:
        for cmd in e.command.split("&&"):
            if re.search(r"^\s*partfeeder plates\b", cmd):
                assert "--no-physics" in cmd, e.id
            if re.search(r"validate .*--physics", cmd):
                m = re.search(r"--trials[ =](\d+)", cmd)
                assert m is not None and int(m.group(1)) <= 50, e.id


@pytest.mark.parametrize(
    "ex", [pytest.param(e, id=e.id, marks=[pytest.mark.slow] if e in SLOW else [])
           for e in RUNNABLE])
def test_example_runs_as_written(folder: Path, ex: Example) -> None:
    r = _run(folder, ex, ALL[: ALL.index(ex)])
    assert r.returncode == ex.exit_code, (
        f"{ex.id}: `{ex.command}` exited {r.returncode}, the docs show {ex.exit_code}:\n"
        f"{r.stderr[-2000:]}")
    assert "Traceback" not in r.stderr
    if ex.exit_code == 2:
        assert len(r.stderr.strip().splitlines()) == 1
