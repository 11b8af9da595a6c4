"""``import partfeeder``: the chosen API, cheap to import, and ``--version``."""

from __future__ import annotations

import subprocess
import sys
from importlib.metadata import version
from pathlib import Path

from typer.testing import CliRunner

import partfeeder
from partfeeder.cli.main import app


def test_every_exported_name_resolves() -> None:
    assert set(partfeeder._LAZY) <= set(partfeeder.__all__)
    for name in partfeeder.__all__:
        assert getattr(partfeeder, name) is not None, name
    assert "design_plates" in dir(partfeeder) and "import_module" not in dir(partfeeder)
    assert partfeeder.design_fences is __import__(
        "partfeeder.devices.fences", fromlist=["x"]).design_fences


def test_import_is_cheap() -> None:
    """``import partfeeder`` loads neither numpy nor the planners."""
    env_path = str(Path(partfeeder.__file__).parents[1])
    code = ("import sys, partfeeder; "
            "print(sorted(m for m in ('numpy', 'pydantic', 'partfeeder.devices') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={"PYTHONPATH": env_path}, check=True, timeout=60).stdout
    assert out.strip() == "[]"


def test_version() -> None:
    assert partfeeder.__version__ == version("partfeeder")
    res = CliRunner().invoke(app, ["--version"])
    assert res.exit_code == 0 and res.stdout == f"partfeeder {partfeeder.__version__}\n"
