"""API tests of the web app: every endpoint with good and bad input.

Designs are compared byte for byte with what ``partfeeder <command> --json``
prints for the same file and options; error messages with the line the
command line prints.
"""

from __future__ import annotations

import json
import math
import time
import warnings
from pathlib import Path
from typing import Any

import pytest

from partfeeder.web.work import Limits
from tests.web.conftest import DATA, cli, have_occ

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    from fastapi.testclient import TestClient


@pytest.fixture(scope="module")
def client():  # type: ignore[no-untyped-def]
    from partfeeder.web.app import create_app

    limits = Limits(max_upload_bytes=200_000, max_vertices=50, max_trials=400)
    with TestClient(create_app(workers=2, time_limit=60, limits=limits, test_jobs=True)) as c:
        yield c


def upload(client: TestClient, path: Path, name: str | None = None) -> Any:
    return client.post("/api/parts", files={"file": (name or path.name, path.read_bytes())})


def finish(client: TestClient, job_id: str) -> dict[str, Any]:
    for _ in range(10):
        r = client.get(f"/api/jobs/{job_id}", params={"wait": 30})
        assert r.status_code == 200
        if r.json()["state"] in ("done", "error", "cancelled"):
            return r.json()  # type: ignore[no-any-return]
    raise AssertionError("job did not finish")


def design(client: TestClient, part_id: str, device: str, **options: Any) -> dict[str, Any]:
    r = client.post("/api/jobs", json={"type": "design", "part": part_id, "device": device,
                                       "options": options})
    assert r.status_code == 200, r.text
    return finish(client, r.json()["id"])


@pytest.fixture(scope="module")
def bracket(client: TestClient) -> str:
    r = client.post("/api/examples/example_part.json")
    assert r.status_code == 200, r.text
    return r.json()["id"]  # type: ignore[no-any-return]


# ------------------------------------------------------------------ basics
def test_page_and_static_files(client: TestClient) -> None:
    r = client.get("/")
    assert r.status_code == 200 and "text/html" in r.headers["content-type"]
    assert 'id="design"' in r.text
    for f in ("app.js", "geometry.js", "scenes.js", "style.css", "vendor/gifenc/gifenc.esm.js",
              "vendor/gifenc/LICENSE.md"):
        assert client.get(f"/static/{f}").status_code == 200, f
    assert client.get("/static/../app.py").status_code == 404


def test_health_devices_limits_examples(client: TestClient) -> None:
    h = client.get("/api/health").json()
    assert h["ok"] and h["workers"] == 2
    devs = client.get("/api/devices").json()
    assert [d["name"] for d in devs] == ["push", "squeeze", "fences", "pull", "trap", "jaw3d",
                                        "plates"]
    for d in devs:
        assert d["part_kind"] in ("planar", "polyhedral")
        assert d["options"]["type"] == "object" and d["options"]["properties"]
    from partfeeder.devices import DEVICES

    for d in devs:  # the forms are the devices' option models (plus reading the file)
        props = d["options"]["properties"]
        assert set(DEVICES[d["name"]].options.model_fields) <= set(props)
        assert ("chord_tolerance" if d["part_kind"] == "planar" else "units") in props
    trap = next(d for d in devs if d["name"] == "trap")["options"]["properties"]
    assert "analyse" in trap["kind"]["enum"] and "polygon" in trap["kind"]["enum"]
    fences = next(d for d in devs if d["name"] == "fences")["options"]["properties"]
    for opt in ("friction", "angles", "alternate", "min_angle", "max_angle", "belt_width",
                "robust"):
        assert opt in fences
    lim = client.get("/api/limits").json()
    assert lim["max_vertices"] == 50 and ".stl" in lim["formats"]
    ex = client.get("/api/examples").json()
    assert {e["name"] for e in ex} == {"example_part.json", "example_wedge.json",
                                       "example_bracket.stl"}


def test_examples_load(client: TestClient) -> None:
    from partfeeder.io.parts import load_part
    from partfeeder.mechanics.push import push_function

    info = client.post("/api/examples/example_part.json").json()["info"]
    part = load_part(DATA / "example_part.json")
    assert info["kind"] == "planar" and info["name"] == part.name
    assert info["stable_orientations"] == pytest.approx(push_function(part).stable.tolist())
    assert info["center_of_mass"] == pytest.approx(part.center_of_mass.tolist())
    assert len(info["hull"]) == len(part.hull)
    mesh = client.post("/api/examples/example_bracket.stl").json()["info"]
    assert mesh["kind"] == "polyhedral" and mesh["name"] == "example_bracket"
    assert mesh["stable_faces"] and mesh["n_stable_orientations"] > 0
    r = client.post("/api/examples/passwd")
    assert r.status_code == 404 and "no example" in r.json()["error"]


# ------------------------------------------------------------------- parts
@pytest.mark.parametrize("fmt,kind,name", [
    ("json", "planar", "bracket"), ("dxf", "planar", "plate"), ("svg", "planar", "tab"),
    ("stl", "polyhedral", "tet"), ("obj", "polyhedral", "tet"), ("ply", "polyhedral", "tet"),
    ("mesh-json", "polyhedral", "tet")])
def test_upload_every_format(client: TestClient, part_files: dict[str, Path], fmt: str,
                             kind: str, name: str) -> None:
    r = upload(client, part_files[fmt])
    assert r.status_code == 200, r.text
    info = r.json()["info"]
    assert info["kind"] == kind and info["name"] == name
    assert info["kinds"] == [kind]
    if kind == "planar":
        assert info["n"] >= 5 and len(info["stable_orientations"]) >= 1
    else:
        assert len(info["hull_vertices"]) == 4 and info["n_hull_facets"] == 4
    got = client.get(f"/api/parts/{r.json()['id']}").json()
    assert got["info"] == info


@pytest.mark.slow
@pytest.mark.skipif(not have_occ(), reason="needs Open CASCADE (cadquery-ocp)")
def test_step_uploads(client: TestClient, part_files: dict[str, Path]) -> None:
    f = part_files["step"]
    r = upload(client, f)
    assert r.status_code == 200, r.text
    info = r.json()["info"]
    assert info["kind"] == "polyhedral" and info["kinds"] == ["polyhedral", "planar"]
    assert info["name"] == "block" and info["n_hull_facets"] == 7
    # planar devices take its footprint, polyhedral ones the solid: the CLI's JSON
    for device, options, args in [("push", {}, []), ("push", {"plane": "yz"}, ["--plane=yz"]),
                                  ("jaw3d", {}, [])]:
        job = design(client, r.json()["id"], device, **options)
        assert job["state"] == "done", job["error"]
        code, out, _ = cli([device, f.name, *args, "--json"], f.parent)
        assert code == 0 and job["result"]["json"] == out, (device, options)
    job = design(client, r.json()["id"], "push", face=99)
    code, _, err = cli(["push", f.name, "--face=99", "--json"], f.parent)
    assert code == 2 and job["error"] == err.strip().removeprefix("partfeeder: ")
    # a broken STEP file: the CLI's one line
    b = part_files["broken-step"]
    code, _, err = cli(["jaw3d", b.name], b.parent)
    assert code == 2
    r = upload(client, b)
    assert r.status_code == 400 and r.json()["error"] == err.strip().removeprefix("partfeeder: ")
    r = client.post("/api/jobs", json={"type": "design", "part": "x", "device": "push",
                                       "options": {"plane": "q"}})
    assert r.status_code == 400 and r.json()["error"].startswith("push option 'plane'")


def test_upload_errors_match_the_cli(client: TestClient, part_files: dict[str, Path]) -> None:
    broken = part_files["broken"]
    code, _, err = cli(["push", broken.name], broken.parent)
    assert code == 2
    r = upload(client, broken)
    assert r.status_code == 400
    assert r.json()["error"] == err.strip().removeprefix("partfeeder: ")
    # a self-intersecting polygon, through the upload and the drawing endpoints
    bow = {"name": "bow", "vertices": [[0, 0], [4, 4], [4, 0], [0, 4]]}
    f = broken.parent / "bow.json"
    f.write_text(json.dumps(bow))
    code, _, err = cli(["push", f.name], f.parent)
    assert code == 2
    assert upload(client, f).json()["error"] == err.strip().removeprefix("partfeeder: ")
    r = client.post("/api/parts/polygon", json=bow)
    assert r.status_code == 400 and r.json()["error"] == err.strip().removeprefix("partfeeder: ")
    # not a watertight mesh
    g = broken.parent / "open.obj"
    g.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\n")
    code, _, err = cli(["jaw3d", g.name], g.parent)
    assert code == 2
    assert upload(client, g).json()["error"] == err.strip().removeprefix("partfeeder: ")
    # the server keeps serving
    assert client.get("/api/health").json()["ok"]


def test_upload_refusals(client: TestClient, part_files: dict[str, Path]) -> None:
    r = client.post("/api/parts", files={"file": ("part.exe", b"MZ")})
    assert r.status_code == 400 and "unknown part format" in r.json()["error"]
    r = client.post("/api/parts", files={"file": ("part.json", b"")})
    assert r.status_code == 400 and "empty" in r.json()["error"]
    r = client.post("/api/parts", files={"file": ("big.stl", b"x" * 300_000)})
    assert r.status_code == 413 and "too large" in r.json()["error"]
    r = client.post("/api/parts", data={"nothing": "here"})
    assert r.status_code == 400 and r.json()["error"].startswith("bad request")
    many = [[10 * math.cos(k / 60 * 6.283), 10 * math.sin(k / 60 * 6.283)] for k in range(60)]
    r = client.post("/api/parts/polygon", json={"vertices": many})
    assert r.status_code == 400 and "at most 50" in r.json()["error"]
    # client file names are names, never paths
    r = upload(client, part_files["json"], name="../../../etc/evil.json")
    assert r.status_code == 200 and r.json()["info"]["file"] == "evil.json"
    assert client.get("/api/parts/nonexistent").status_code == 404


def test_drawn_polygon_and_centre_of_mass(client: TestClient) -> None:
    sq = [[0, 0], [20, 0], [20, 10], [0, 10]]
    r = client.post("/api/parts/polygon", json={"name": "slab", "units": "cm", "vertices": sq,
                                                "center_of_mass": [6, 4]})
    assert r.status_code == 200, r.text
    info = r.json()["info"]
    assert info["name"] == "slab" and info["units"] == "cm"
    assert info["center_of_mass"] == [6, 4]
    r = client.post("/api/parts/polygon", json={"vertices": sq, "center_of_mass": [50, 50]})
    assert r.status_code == 400
    assert r.json()["error"].startswith(
        "part 'drawn': center_of_mass (50, 50) is not inside the part")
    assert client.post("/api/parts/polygon", json={"name": "x"}).status_code == 400


# ----------------------------------------------------------------- designs
@pytest.mark.slow
@pytest.mark.parametrize("device,options,args", [
    ("push", {}, []),
    ("squeeze", {"grasp": "push-grasp"}, ["--grasp", "push-grasp"]),
    ("fences", {"friction": 0.3, "alternate": True}, ["--friction", "0.3", "--alternate"]),
    ("fences", {}, []),  # the physics check at the default count of the environment
    ("pull", {}, []),
    ("trap", {"kind": "gap"}, ["--kind", "gap"]),
])
def test_design_json_is_the_cli_json(client: TestClient, bracket: str, device: str,
                                     options: dict[str, Any], args: list[str]) -> None:
    job = design(client, bracket, device, **options)
    assert job["state"] == "done", job["error"]
    res = job["result"]
    text = client.get(res["download"])
    assert text.status_code == 200 and text.headers["content-type"] == "application/json"
    code, out, _ = cli([device, "example_part.json", *args, "--json"], DATA)
    assert code == 0
    assert text.content == out.encode()
    assert res["json"] == out
    data = json.loads(out)
    assert data["verified"] is True
    for tf in res["transfer"]:
        assert len(tf["lower"]) == len(tf["upper"]) == len(tf["value"]) >= 1
    assert res["transfer"]


@pytest.mark.slow
@pytest.mark.parametrize("device,options,args", [
    ("jaw3d", {}, []),
    ("plates", {"physics": False}, ["--no-physics"]),
])
def test_polyhedral_design_json_is_the_cli_json(client: TestClient, part_files: dict[str, Path],
                                                device: str, options: dict[str, Any],
                                                args: list[str]) -> None:
    f = part_files["mesh-json"]
    pid = upload(client, f).json()["id"]
    job = design(client, pid, device, **options)
    assert job["state"] == "done", job["error"]
    code, out, _ = cli([device, f.name, *args, "--json"], f.parent)
    assert code == 0
    assert client.get(job["result"]["download"]).content == out.encode()


def test_pull_transfer_functions_are_the_pull_functions(client: TestClient, bracket: str) -> None:
    from partfeeder.io.parts import load_part
    from partfeeder.mechanics.pull import pull_functions, pull_model

    res = design(client, bracket, "pull")["result"]
    m = pull_model(load_part(DATA / "example_part.json"))
    fs = pull_functions(m)
    assert len(res["transfer"]) == m.m == len(fs)
    for k, (tf, f) in enumerate(zip(res["transfer"], fs, strict=True)):
        assert tf["kind"] == "pull" and tf["state"] == k and len(tf["states"]) == m.m
        assert tf["lower"][0] == 0 and tf["upper"][-1] == pytest.approx(2 * math.pi)
        # the plotted step function is the pull function, sampled inside every step
        for lo, hi, v in zip(tf["lower"], tf["upper"], tf["value"], strict=True):
            assert int(f(0.5 * (lo + hi))) == v


def test_forms_take_their_defaults_from_the_option_models(client: TestClient) -> None:
    """The page fills every field with the schema's default: those values are
    the option model's defaults, so the page's design is the bare command's."""
    from partfeeder.devices import DEVICES
    from partfeeder.web import catalog

    for d in client.get("/api/devices").json():
        name, props = d["name"], d["options"]["properties"]
        model = DEVICES[name].options
        form = {k: p.get("default", p.get("x-default")) for k, p in props.items()}
        for key, field in model.model_fields.items():
            if field.is_required():
                assert props[key]["x-default"] in props[key]["enum"], (name, key)
            else:
                assert props[key]["default"] == json.loads(json.dumps(field.default)), (name, key)
        req = catalog.parse(name, form)
        required = {k: form[k] for k, f in model.model_fields.items() if f.is_required()}
        assert req.options == model(**required), name
        assert req.load == {k: v for k, (v, _) in catalog.LOAD_OPTIONS[d["part_kind"]].items()}
        flags = [f"--{k.replace('_', '-')}={v}" for k, v in required.items()]
        assert catalog.cli_args(req, Path("p.json"), Path(".")) == [name, "p.json", *flags]
        for key, prop in props.items():  # units, bounds and choices the descriptions state
            text = prop.get("description", "")
            if "degrees" in text:
                assert prop["x-unit"] == "°", (name, key)
            if "enum" in prop and prop.get("default") is not None:
                assert prop["default"] in prop["enum"], (name, key)
    fences = next(d for d in client.get("/api/devices").json() if d["name"] == "fences")
    props = fences["options"]["properties"]
    assert props["algorithm"]["enum"] == ["graph", "output-sensitive", "bfs"]
    assert props["algorithm"]["default"] is None  # not the shortest design unless asked
    assert props["min_margin"]["default"] == 2.5 and props["min_margin"]["x-unit"] == "°"


def test_workers_run_with_the_servers_settings(monkeypatch: pytest.MonkeyPatch) -> None:
    """The settings (``PARTFEEDER_*``) of the server's environment when it
    starts reach every worker, whatever the shared fork server inherited."""
    from partfeeder.web.app import create_app

    monkeypatch.setenv("PARTFEEDER_FENCE_PHYSICS_TRIALS", "3")
    with TestClient(create_app(workers=1, time_limit=120)) as c:
        monkeypatch.setenv("PARTFEEDER_FENCE_PHYSICS_TRIALS", "5")  # too late: not used
        pid = c.post("/api/examples/example_part.json").json()["id"]
        job = design(c, pid, "fences")
        assert job["state"] == "done", job["error"]
        assert json.loads(job["result"]["json"])["physics"]["trials"] == 3
        assert job["time_limit"] == 1800  # physics-checked: the longer time limit
        push = design(c, pid, "push")
        assert push["time_limit"] == 120
        assert c.get("/api/health").json()["physics_time_limit"] == 1800


@pytest.mark.slow
def test_design_of_an_uploaded_mesh_names_it_like_the_cli(client: TestClient,
                                                           part_files: dict[str, Path]) -> None:
    pid = upload(client, part_files["stl"]).json()["id"]
    job = design(client, pid, "jaw3d")
    assert job["state"] == "done", job["error"]
    code, out, _ = cli(["jaw3d", part_files["stl"].name, "--json"], part_files["stl"].parent)
    assert code == 0 and job["result"]["json"] == out


def test_design_errors(client: TestClient, bracket: str, part_files: dict[str, Path]) -> None:
    # infeasible requests: the CLI's message
    for device, options, args in [
        ("fences", {"angles": "45"}, ["--angles=45"]),
        ("fences", {"belt_width": 1.0}, ["--belt-width", "1"]),
        ("trap", {"kind": "balcony", "feed": 1.0}, ["--kind", "balcony", "--feed", "1"]),
    ]:
        job = design(client, bracket, device, **options)
        code, _, err = cli([device, "example_part.json", *args, "--json"], DATA)
        assert code == 2 and job["state"] == "error"
        assert job["error"] == err.strip().removeprefix("partfeeder: ")
    # refused before any work
    r = client.post("/api/jobs", json={"type": "design", "part": bracket, "device": "fences",
                                       "options": {"friction": -1}})
    assert r.status_code == 400 and "friction" in r.json()["error"]
    r = client.post("/api/jobs", json={"type": "design", "part": bracket, "device": "fences",
                                       "options": {"no_such_option": 1}})
    assert r.status_code == 400
    assert r.json()["error"] == "unknown option 'no_such_option' for device 'fences'"
    r = client.post("/api/jobs", json={"type": "design", "part": bracket, "device": "laser"})
    assert r.status_code == 400 and "unknown device" in r.json()["error"]
    r = client.post("/api/jobs", json={"type": "design", "part": "nope", "device": "push"})
    assert r.status_code == 404
    r = client.post("/api/jobs", json={"type": "mine bitcoin"})
    assert r.status_code == 400
    r = client.post("/api/jobs", json={"type": "validate", "design": "nope"})
    assert r.status_code == 404
    # a planar device on a mesh
    pid = upload(client, part_files["obj"]).json()["id"]
    job = design(client, pid, "push")
    assert job["state"] == "error" and "push designs need a polygon" in job["error"]
    assert client.get("/api/health").json()["ok"]


def test_trap_analysis_of_an_uploaded_trap(client: TestClient, bracket: str,
                                           tmp_path: Path) -> None:
    trap = {"kind": "gap", "parameters": {"length": 24.2}}
    job = design(client, bracket, "trap", kind="analyse", analyse=json.dumps(trap))
    assert job["state"] == "done", job["error"]
    (tmp_path / "trap.json").write_text(json.dumps(trap))
    (tmp_path / "example_part.json").write_bytes((DATA / "example_part.json").read_bytes())
    code, out, _ = cli(["trap", "example_part.json", "--analyse", "trap.json", "--json"], tmp_path)
    assert code == 0 and job["result"]["json"] == out
    r = client.post("/api/jobs", json={"type": "design", "part": bracket, "device": "trap",
                                       "options": {"kind": "analyse"}})
    assert r.status_code == 400 and "trap JSON" in r.json()["error"]
    job = design(client, bracket, "trap", kind="analyse", analyse="{not json")
    assert job["state"] == "error" and job["error"].startswith("the trap to analyse is not")


# ---------------------------------------------------- validation and files
def test_validation_streams_progress(client: TestClient, bracket: str) -> None:
    d = design(client, bracket, "push")
    r = client.post("/api/jobs", json={"type": "validate", "design": d["id"], "trials": 30})
    assert r.status_code == 200
    events = []
    with client.stream("GET", r.json()["events"]) as s:
        for line in s.iter_lines():
            if line.startswith("data:"):
                events.append(json.loads(line[5:]))
    kinds = [e["type"] for e in events]
    assert kinds[0] == "state" and kinds[-1] == "done"
    prog = [e for e in events if e["type"] == "progress"]
    assert prog and prog[-1]["done"] == prog[-1]["total"]
    rep = events[-1]["result"]["report"]
    tol = rep["tolerance"]
    assert tol["trials"] == 30 and 0 <= tol["interval"][0] <= tol["success_probability"] \
        <= tol["interval"][1] <= 1
    assert events[-1]["result"]["summary"]
    r = client.post("/api/jobs", json={"type": "validate", "design": d["id"], "trials": 10_000})
    assert r.status_code == 400 and "trials" in r.json()["error"]
    r = client.post("/api/jobs", json={"type": "validate", "design": d["id"], "trials": 5,
                                       "tolerance": "none"})
    job = finish(client, r.json()["id"])
    assert job["state"] == "error" and job["error"].startswith("nothing to do")


def test_files_of_a_trap(client: TestClient, bracket: str) -> None:
    d = design(client, bracket, "trap", kind="gap")
    r = client.post("/api/jobs", json={"type": "files", "design": d["id"]})
    job = finish(client, r.json()["id"])
    assert job["state"] == "done", job["error"]
    names = {f["name"]: f for f in job["result"]["files"]}
    assert {"trap-gap.json", "trap-gap.dxf", "trap-gap.png", "trap-gap.svg"} <= set(names)
    dxf = client.get(names["trap-gap.dxf"]["url"])
    assert dxf.status_code == 200 and b"SECTION" in dxf.content
    png = client.get(names["trap-gap.png"]["url"])
    assert png.content[:4] == b"\x89PNG" and png.headers["content-type"] == "image/png"
    js = client.get(names["trap-gap.json"]["url"])
    assert js.content.decode() == json.dumps(json.loads(d["result"]["json"]), indent=2)
    assert client.get(f"/api/jobs/{job['id']}/files/..%2F..%2Fetc%2Fpasswd").status_code == 404
    assert client.get(f"/api/jobs/{job['id']}/files/nope.png").status_code == 404
    assert client.get(f"/api/jobs/{d['id']}/files/trap-gap.png").status_code == 404


# --------------------------------------------------------------- the pool
def test_cancel_and_time_limit(client: TestClient) -> None:
    r = client.post("/api/jobs", json={"type": "sleep", "seconds": 30})
    jid = r.json()["id"]
    for _ in range(200):
        if client.get(f"/api/jobs/{jid}").json()["state"] == "running":
            break
        time.sleep(0.05)
    # while the worker sleeps, the server answers
    assert client.get("/api/health").json()["running"] >= 1
    c = client.delete(f"/api/jobs/{jid}")
    assert c.status_code == 200 and c.json()["cancelled"] is True
    job = finish(client, jid)
    assert job["state"] == "cancelled"
    assert client.delete(f"/api/jobs/{jid}").json()["cancelled"] is False
    assert client.get("/api/jobs/unknown").status_code == 404


def test_time_limit_stops_a_job() -> None:
    from partfeeder.web.app import create_app

    with TestClient(create_app(workers=1, time_limit=4, test_jobs=True)) as c:
        jid = c.post("/api/jobs", json={"type": "sleep", "seconds": 20}).json()["id"]
        job = finish(c, jid)
        assert job["state"] == "error" and job["error"].startswith("time limit exceeded")
        # queued jobs are cancelled before they start, and the next job runs
        a = c.post("/api/jobs", json={"type": "sleep", "seconds": 0.1}).json()["id"]
        assert finish(c, a)["state"] == "done"


def test_workers_are_shared_fairly_between_clients() -> None:
    from partfeeder.web.app import create_app

    with TestClient(create_app(workers=1, time_limit=60, test_jobs=True)) as c:
        a = [c.post("/api/jobs", json={"type": "sleep", "seconds": 0.3},
                    headers={"X-Partfeeder-Client": "alice"}).json()["id"] for _ in range(4)]
        b = c.post("/api/jobs", json={"type": "sleep", "seconds": 0.3},
                   headers={"X-Partfeeder-Client": "bob"}).json()["id"]
        assert c.get("/api/health").json()["queued"] >= 3
        for j in [*a, b]:
            assert finish(c, j)["state"] == "done"
        order = {j: c.get(f"/api/jobs/{j}").json()["start_order"] for j in [*a, b]}
        # bob's one job runs as soon as a worker frees up, not after alice's queue
        assert order[b] == 1 and sorted(order[j] for j in a) == [0, 2, 3, 4]


def test_too_many_jobs_per_client() -> None:
    from partfeeder.web.app import create_app
    from partfeeder.web.jobs import MAX_PER_OWNER

    with TestClient(create_app(workers=1, time_limit=60, test_jobs=True)) as c:
        ids = []
        for _ in range(MAX_PER_OWNER + 1):
            r = c.post("/api/jobs", json={"type": "sleep", "seconds": 5},
                       headers={"X-Partfeeder-Client": "greedy"})
            if r.status_code != 200:
                break
            ids.append(r.json()["id"])
        assert r.status_code == 429 and r.json()["error"].startswith("too many jobs")
        assert len(ids) == MAX_PER_OWNER
        ok = c.post("/api/jobs", json={"type": "sleep", "seconds": 0.01},
                    headers={"X-Partfeeder-Client": "other"})
        assert ok.status_code == 200
        for j in ids:
            c.delete(f"/api/jobs/{j}")


def test_concurrent_designs(client: TestClient, bracket: str) -> None:
    ids = [client.post("/api/jobs", json={"type": "design", "part": bracket, "device": dev,
                                          "options": {}}).json()["id"]
           for dev in ("push", "pull", "push", "squeeze")]
    texts = [finish(client, i) for i in ids]
    assert all(t["state"] == "done" for t in texts)
    assert texts[0]["result"]["json"] == texts[2]["result"]["json"]


def test_serve_command_refuses_bad_options() -> None:
    code, _, err = cli(["serve", "--port", "70000"], DATA)
    assert code == 2 and err.strip() == "partfeeder: --port must be in 1..65535, not 70000"
    code, _, err = cli(["serve", "--workers", "0"], DATA)
    assert code == 2 and "--workers" in err


def test_serve_binds_localhost_by_default(monkeypatch: pytest.MonkeyPatch) -> None:
    import uvicorn

    seen: dict[str, Any] = {}
    monkeypatch.setattr(uvicorn, "run", lambda app, **kw: seen.update(kw, app=app))
    code, _, err = cli(["serve"], DATA)
    assert code == 0 and seen["host"] == "127.0.0.1" and seen["port"] == 8000
    assert "http://127.0.0.1:8000/" in err
    code, _, err = cli(["serve", "--host", "0.0.0.0", "--port", "8123"], DATA)
    assert code == 0 and seen["host"] == "0.0.0.0" and seen["port"] == 8123
    assert "other machines can reach this server" in err


def test_design_progress_counts_the_physics_checks() -> None:
    """A physics-checked design reports its checks as they run, and the
    library's functions are restored afterwards."""
    from partfeeder.feeders.fences import tradeoff
    from partfeeder.web import work

    original = tradeoff.physics_check
    events: list[dict[str, Any]] = []
    part = {"name": "example_part.json", "ext": ".json",
            "data": (DATA / "example_part.json").read_bytes()}
    res = work.design({"device": "fences", "options": {}, "part": part}, events.append)
    checks = [e for e in events if e["task"] == "pymunk check of a fence design"]
    assert checks and checks[0]["done"] == 1
    assert json.loads(res["json"])["physics"]["trials"] == tradeoff.PHYSICS_TRIALS
    assert tradeoff.physics_check is original
    events.clear()
    work.design({"device": "fences", "options": {"physics_trials": 0}, "part": part},
                events.append)
    assert [e["task"] for e in events] == ["design", "design"]  # no check, no hooks
