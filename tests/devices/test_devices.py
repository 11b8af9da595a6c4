"""The device records: one per device, library designs equal to the CLI's
``--json`` output byte for byte, options validated, verification carried."""

from __future__ import annotations

import json
from functools import cache
from importlib.resources import files
from pathlib import Path
from typing import Any

import pytest
import typer
from typer.testing import CliRunner

from partfeeder.cli.main import app
from partfeeder.devices import DEVICES, Design, design, get_device, register
from partfeeder.devices.record import Device, Options
from partfeeder.errors import InternalCheckFailed, InvalidInput, PartfeederError
from partfeeder.geometry import Part
from partfeeder.geometry.polyhedron import box
from partfeeder.io.mesh import load_polyhedron
from partfeeder.io.parts import load_part

runner = CliRunner()
DATA = files("partfeeder") / "data"
PLANAR = str(DATA / "example_part.json")
MESH = str(DATA / "example_bracket.stl")

#: (device, CLI arguments, library options) on the embedded example parts
CASES: list[Any] = [
    ("push", [], {}),
    ("push", ["--robust-extra", "1"], {"robust_extra": 1}),
    ("squeeze", [], {}),
    ("squeeze", ["--grasp", "push-grasp"], {"grasp": "push-grasp"}),
    ("fences", [], {}),
    ("fences", ["--friction", "0.3", "--alternate"], {"friction": 0.3, "alternate": True}),
    ("fences", ["--angles=-45,30,60", "--belt-width", "2000"],
     {"angles": (-45, 30, 60), "belt_width": 2000.0}),
    ("fences", ["--exit-angle", "measured"], {"exit_angle": "measured"}),
    ("pull", ["--trials", "200"], {"trials": 200}),
    ("trap", ["--kind", "balcony"], {"kind": "balcony"}),
    ("trap", ["--kind", "gap"], {"kind": "gap"}),
    pytest.param("jaw3d", [], {}, marks=pytest.mark.slow),
    pytest.param("plates", ["--no-physics"], {"physics": False}, marks=pytest.mark.slow),
]


@cache
def _balcony() -> Design:
    return design("trap", load_part(PLANAR), kind="balcony")


def _cli(args: list[str]) -> str:
    res = runner.invoke(app, [*args, "--json"])
    assert res.exit_code == 0, (res.exit_code, res.stderr)
    assert res.stderr == ""
    return res.stdout


def _part(dev: Device) -> Any:
    return load_part(PLANAR) if dev.part_kind == "planar" else load_polyhedron(MESH)


def test_every_device_is_listed_once_with_its_record() -> None:
    assert list(DEVICES) == ["push", "squeeze", "fences", "pull", "trap", "jaw3d", "plates"]
    schemas = {d.schema for d in DEVICES.values()}
    assert len(schemas) == len(DEVICES)
    for name, dev in DEVICES.items():
        assert dev.name == name and get_device(name) is dev
        assert dev.part_kind in ("planar", "polyhedral")
        assert dev.summary and "\n" not in dev.summary
        assert dev.schema.startswith("partfeeder/") and dev.schema.endswith("@1")
        assert issubclass(dev.options, Options)
        mod, fn = dev.resimulate.split(":")
        assert callable(getattr(__import__(mod, fromlist=[fn]), fn))


def test_the_simulate_table_matches_the_records() -> None:
    from partfeeder.simulation.designs import SIMULATORS

    assert {d.schema: d.resimulate for d in DEVICES.values()} == SIMULATORS


#: option fields whose command-line name differs (one name for fence-angle
#: bounds on every command; the JSON keeps the field's name)
CLI_NAMES = {("plates", "min_fence"): "min_angle", ("plates", "max_fence"): "max_angle"}


def test_options_have_the_cli_defaults_and_a_description() -> None:
    """Every option of a device is an option of its command, with its default."""
    commands = {c.name: c for c in typer.main.get_command(app).commands.values()}
    for name, dev in DEVICES.items():
        params = {p.name: p for p in commands[name].params}
        for field, info in dev.options.model_fields.items():
            assert info.description, (name, field)
            opt = CLI_NAMES.get((name, field), field)
            assert opt in params, (name, field)
            if info.is_required():
                continue
            assert params[opt].default == info.default, (name, field)


@pytest.mark.slow
@pytest.mark.parametrize(("name", "args", "options"), CASES)
def test_library_design_is_the_cli_json_byte_for_byte(
    name: str, args: list[str], options: dict[str, Any]
) -> None:
    dev = get_device(name)
    source = MESH if dev.part_kind == "polyhedral" else PLANAR
    d = (_balcony() if options == {"kind": "balcony"} else
         design(name, _part(dev), source=source, **options))
    out = _cli([name, source, *args])
    assert json.dumps(d.to_json(), indent=2) + "\n" == out
    assert d.dumps() + "\n" == out
    data = json.loads(out)
    assert data["schema"] == dev.schema and data["verified"] is True
    assert d.device == name and d.raw is not None
    v = d.verification
    assert v.verified and v.success_rate == 1.0 and v.model == data["model"]
    # the exact model tried every basin plus random starts (traps: every orientation)
    # (every basin holds one stable orientation; 3D designs start from at least 1000
    # random orientations, planar ones from 32 besides the basins)
    floor = {"trap": 0, "jaw3d": 1000, "plates": 1000}.get(name, 32)
    assert v.starts >= len(data["stable_orientations"]) + floor
    # a fresh copy: changing it does not change the design
    d.to_json()["schema"] = "x"
    assert d.to_json()["schema"] == dev.schema


def test_front_doors_are_design() -> None:
    from partfeeder.devices.fences import design_fences
    from partfeeder.devices.pull import design_pull
    from partfeeder.devices.push import design_push
    from partfeeder.devices.squeeze import design_squeeze

    part = load_part(PLANAR)
    for d, name, opts in [
        (design_push(part, robust=True), "push", {"robust": True}),
        (design_squeeze(part, grasp="push-grasp"), "squeeze", {"grasp": "push-grasp"}),
        (design_fences(part, friction=0.2), "fences", {"friction": 0.2}),
        (design_pull(part, trials=50), "pull", {"trials": 50}),
    ]:
        assert isinstance(d, Design) and d.device == name
        assert d.to_json() == design(name, part, opts).to_json()
        assert d.options == get_device(name).parse_options(opts)


@pytest.mark.parametrize(("name", "options", "message"), [
    ("push", {"robust_extra": -1}, "--robust-extra must be >= 0"),
    ("push", {"robust_extra": "many"}, "robust_extra"),
    ("push", {"pushes": 3}, "unknown option 'pushes' for device 'push'"),
    ("squeeze", {"grasp": "pinch"}, "unknown --grasp 'pinch'"),
    ("fences", {"friction": -0.1}, "--friction must be a number >= 0"),
    ("fences", {"friction": float("nan")}, "--friction"),
    ("fences", {"min_angle": 95}, "--min-angle must be in [0°, 90°]"),
    ("fences", {"angles": "-45,abc"}, "is not a number"),
    ("fences", {"angles": (0, 45)}, "is not in (-90°, 0) or (0, 90°)"),
    ("fences", {"exit_angle": "sideways"}, "--exit-angle"),
    ("fences", {"exit_angle": 95.0}, "--exit-angle must be in (-90°, 90°)"),
    ("fences", {"max_same_side": 0}, "--max-same-side must be at least 1"),
    ("fences", {"belt_width": -3}, "--belt-width must be a positive number"),
    ("pull", {"max_nodes": 0}, "--max-nodes must be at least 1"),
    ("pull", {"trials": -1}, "--trials must be non-negative"),
    ("trap", {}, "kind"),
    ("trap", {"kind": "blah"}, "unknown trap kind 'blah'"),
    ("jaw3d", {"trials": 999}, "--trials must be at least 1000"),
    ("plates", {"min_slope": float("inf")}, "finite numbers of degrees"),
    ("plates", {"trials": 10}, "--trials must be at least 1000"),
])
def test_bad_options_are_invalid_input(name: str, options: dict[str, Any], message: str) -> None:
    dev = get_device(name)
    with pytest.raises(InvalidInput) as info:
        dev.parse_options(**options)
    assert message in str(info.value)
    assert "\n" not in str(info.value)
    # design(...) refuses them before planning anything (the part is not even looked at)
    with pytest.raises(InvalidInput, match="."):
        design(name, None, **options)


def test_unknown_device_and_wrong_part_kind_are_invalid_input() -> None:
    with pytest.raises(InvalidInput, match="unknown device 'belt'; use one of push, squeeze"):
        get_device("belt")
    with pytest.raises(InvalidInput, match="needs a planar part"):
        design("push", box(3, 2, 1))
    with pytest.raises(InvalidInput, match="needs a polyhedral part"):
        design("plates", load_part(PLANAR))
    with pytest.raises(InvalidInput, match="exists already"):
        register(get_device("push"))


def test_options_instances_and_overrides() -> None:
    dev = get_device("fences")
    opts = dev.parse_options(friction=0.2)
    assert dev.parse_options(opts) is opts
    assert dev.parse_options(opts, alternate=True).alternate is True
    assert dev.parse_options({"friction": 0.2}) == opts
    with pytest.raises(InvalidInput, match="--friction"):
        dev.parse_options(opts, friction=-1.0)


def _failing_simulation(*args: Any, **kwargs: Any) -> Any:
    class Sim:
        verified = False
        success_rate = 0.75
        initial: list[float] = []

    return Sim()


def test_a_design_that_fails_its_model_is_internal_check_failed_exit_1(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    import partfeeder.simulation.push as sim

    monkeypatch.setattr(sim, "simulate_push_plan", _failing_simulation)
    part = load_part(PLANAR)
    with pytest.raises(InternalCheckFailed, match=r"did not verify \(75.0%"):
        design("push", part)
    res = runner.invoke(app, ["push", PLANAR, "--json"])
    assert res.exit_code == 1 and res.stdout == ""
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("partfeeder: internal check failed")


def test_internal_check_failed_is_not_bad_input() -> None:
    assert issubclass(InternalCheckFailed, PartfeederError)
    assert not issubclass(InternalCheckFailed, InvalidInput | ValueError)


def test_trap_analysis_is_a_design_record(tmp_path: Path) -> None:
    from partfeeder.devices.trap import analyse_trap

    part = load_part(PLANAR)
    d = _balcony()
    f = tmp_path / "trap.json"
    f.write_text(d.dumps())
    a = analyse_trap(part, f)
    assert a.verification.verified and a.raw.kind == "balcony"
    assert a.to_json()["fed_orientation"] == d.to_json()["fed_orientation"]
    res = runner.invoke(app, ["trap", PLANAR, "--analyse", str(f), "--json"])
    assert res.exit_code == 0 and res.stdout == a.dumps() + "\n"
    wide = analyse_trap(part, {"kind": "balcony", "parameters": {"width": 1e-6}})
    assert not wide.verification.verified  # nothing falls: every orientation is fed


def test_planar_part_from_vertices_designs_with_every_plan_device() -> None:
    part = Part.from_vertices([[0, 0], [60, 0], [60, 12], [24, 12], [24, 40], [8, 40], [0, 28]])
    for name, dev in DEVICES.items():
        if dev.part_kind != "planar" or name == "trap":
            continue
        d = dev.design(part)
        assert d.verification.verified and d.to_json()["verified"] is True
