"""``partfeeder.batch``: a mixed catalogue through every executor, resuming,
broken files, manifests, the results folder and the command."""

from __future__ import annotations

import csv
import json
import math
import os
import shutil
from pathlib import Path

import pytest
from tests.helpers import one_line_error, part_file, runner
from tests.parts import hexagon, pocket, triangle

from partfeeder.batch import run_batch
from partfeeder.batch import tasks as batch_tasks
from partfeeder.batch.catalogue import read_catalogue
from partfeeder.batch.executors import DaskExecutor, ProcessExecutor, SerialExecutor
from partfeeder.batch.results import TIMING_COLUMNS, comparable, read_table
from partfeeder.cli.main import app
from partfeeder.devices import design
from partfeeder.errors import InvalidInput, NoDesignExists
from partfeeder.feeders.finger import plan_pull
from partfeeder.feeders.jaw import plan_push
from partfeeder.simulation.designs import resimulate

DEVICES = "push,pull,trap:gap"
TET = {"name": "tet", "vertices": [[0, 0, 0], [2, 0, 0], [0, 1, 0], [0, 0, 3]]}


@pytest.fixture(scope="module")
def catalogue(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Mixed parts: asymmetric, symmetric (hexagon), not feedable by pulling
    (pocket), a polyhedron, and three broken files, in nested folders."""
    root = tmp_path_factory.mktemp("catalogue")
    (root / "planar").mkdir()
    for p, name in ((triangle(), "triangle"), (hexagon(), "hexagon"), (pocket(), "pocket")):
        part_file(root / "planar", p, name)
    (root / "solids").mkdir()
    (root / "solids" / "tet.json").write_text(json.dumps(TET))
    (root / "broken").mkdir()
    (root / "broken" / "cut-short.json").write_text('{"vertices": [[0, 0], [1,')
    (root / "broken" / "bow-tie.json").write_text(
        json.dumps({"vertices": [[0, 0], [1, 1], [1, 0], [0, 1]]}))
    (root / "broken" / "empty.dxf").write_text("not a dxf file\n")
    (root / ".hidden").mkdir()
    (root / ".hidden" / "skip.json").write_text("{}")
    (root / "notes.txt").write_text("not a part")
    return root


@pytest.fixture(scope="module")
def serial(catalogue: Path, tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    out = tmp_path_factory.mktemp("serial")
    return run_batch(catalogue, DEVICES, out, executor=SerialExecutor())


def _by(rows: list[dict], part: str, device: str) -> dict:  # type: ignore[type-arg]
    (r,) = [r for r in rows if r["part_id"] == part and r["device"] == device]
    return r


def test_catalogue_folder_is_read_recursively_without_hidden_or_other_files(
        catalogue: Path) -> None:
    ids = [e.id for e in read_catalogue(catalogue)]
    assert ids == ["broken/bow-tie.json", "broken/cut-short.json", "broken/empty.dxf",
                   "planar/hexagon.json", "planar/pocket.json", "planar/triangle.json",
                   "solids/tet.json"]


@pytest.mark.slow
def test_one_row_per_part_and_device_and_broken_files_are_one_line_errors(serial) -> None:  # type: ignore[no-untyped-def]
    rows = serial.rows
    assert len(rows) == 7 * 3
    assert len({(r["part_id"], r["device"]) for r in rows}) == len(rows)
    for part, what in (("broken/cut-short.json", "not valid JSON"),
                       ("broken/bow-tie.json", "self-intersecting"),
                       ("broken/empty.dxf", "")):
        for d in DEVICES.split(","):
            r = _by(rows, part, d)
            assert r["status"] == "error" and r["feasible"] is None, r
            assert what in r["error"] and "\n" not in r["error"]
            assert "Traceback" not in r["error"] and r["design_file"] is None
    for d in DEVICES.split(","):
        r = _by(rows, "solids/tet.json", d)
        assert r["status"] == "n/a" and "polyhedral" in r["reason"]


def test_rows_match_the_single_part_planners(serial) -> None:  # type: ignore[no-untyped-def]
    rows = serial.rows
    for p, name in ((triangle(), "triangle"), (hexagon(), "hexagon"), (pocket(), "pocket")):
        r = _by(rows, f"planar/{name}.json", "push")
        pp = plan_push(p)
        assert r["status"] == "feasible" and r["plan_length"] == pp.plan.length
        assert r["symmetry"] == pp.plan.system.symmetry
        assert math.isclose(r["period"], pp.period)
        # the design file is the object the library (and `partfeeder push --json`) gives
        ref = design("push", p).to_json()
        assert json.loads((serial.out / r["design_file"]).read_text()) == ref
    hexa = _by(rows, "planar/hexagon.json", "push")
    assert hexa["symmetry"] == 6 and hexa["plan_length"] == 1
    assert math.isclose(hexa["period"], math.pi / 3)
    # the pocket cannot be fed by the pulling finger: a reason, no design
    r = _by(rows, "planar/pocket.json", "pull")
    assert r["status"] == "infeasible" and r["feasible"] is False
    assert "cannot be fed by pulling" in r["reason"] and r["design_file"] is None
    with pytest.raises(Exception, match="cannot be fed by pulling"):
        plan_pull(pocket())
    # a gap cannot pick one of the hexagon's orientations (all alike)
    assert _by(rows, "planar/hexagon.json", "trap:gap")["status"] == "infeasible"
    trap = _by(rows, "planar/triangle.json", "trap:gap")
    assert trap["margin_units"] == "mm" and trap["min_margin"] > 0


def test_every_design_file_resimulates_in_its_exact_model(serial) -> None:  # type: ignore[no-untyped-def]
    feasible = [r for r in serial.rows if r["status"] == "feasible"]
    assert len(feasible) == 7
    for r in feasible:
        data = json.loads((serial.out / r["design_file"]).read_text())
        assert data["verified"] is True
        assert resimulate(data, n_random=50)["verified"] is True
        key = {"push": "pushes", "pull": "pulls"}.get(r["device"])
        if key:
            assert data[key] == r["plan_length"]


def test_tables_hold_the_rows(serial) -> None:  # type: ignore[no-untyped-def]
    table = read_table(serial.out)
    assert comparable(table) == comparable(serial.rows)
    with (serial.out / "results.csv").open() as fh:
        csv_rows = list(csv.DictReader(fh))
    assert [(r["part_id"], r["device"], r["status"]) for r in csv_rows] == \
        [(r["part_id"], r["device"], r["status"]) for r in serial.rows]
    report = (serial.out / "report.md").read_text()
    assert "share fed" in report and "planar/pocket.json" in report
    assert (serial.out / "figures" / "share-fed.png").is_file()


@pytest.mark.slow
def test_local_processes_and_dask_give_the_same_rows(catalogue: Path, serial,  # type: ignore[no-untyped-def]
                                                     tmp_path: Path) -> None:
    with ProcessExecutor(2) as ex:
        procs = run_batch(catalogue, DEVICES, tmp_path / "procs", executor=ex, chunk_size=2,
                          report=False)
    with DaskExecutor(local=2, processes=False, resources={"slots": 1}) as ex:
        dask = run_batch(catalogue, DEVICES, tmp_path / "dask", executor=ex, report=False)
    assert procs.computed == dask.computed == len(serial.rows)
    assert comparable(procs.rows) == comparable(serial.rows)
    assert comparable(dask.rows) == comparable(serial.rows)
    assert all(set(TIMING_COLUMNS) <= set(r) for r in dask.rows)
    # Dask received the part files inside its tasks: same messages, original paths
    err = _by(dask.rows, "broken/cut-short.json", "push")["error"]
    assert str(catalogue / "broken" / "cut-short.json") in err


def test_resuming_recomputes_nothing(catalogue: Path, serial, tmp_path: Path,  # type: ignore[no-untyped-def]
                                     monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "resume"
    shutil.copytree(serial.out, out)
    first = serial
    lines = (out / "rows.jsonl").read_text().splitlines()
    calls: list[str] = []
    real = batch_tasks.run_task
    monkeypatch.setattr(batch_tasks, "run_task", lambda t: calls.append(t.key) or real(t))
    again = run_batch(catalogue, DEVICES, out, report=False)
    assert calls == [] and again.computed == 0 and again.reused == len(first.rows)
    assert again.rows == first.rows
    # an interrupted run: the last rows never reached the log, a half line did
    (out / "rows.jsonl").write_text("\n".join(lines[:-3]) + "\n" + lines[-3][:20])
    third = run_batch(catalogue, DEVICES, out, report=False)
    assert len(calls) == 3 and third.computed == 3
    assert comparable(third.rows) == comparable(first.rows)
    # changed options recompute that device only; errors are kept unless asked
    calls.clear()
    run_batch(catalogue, DEVICES, out, options={"trap": {"seed": 1}}, report=False)
    assert len(calls) == 7 and all(k not in {r["task_key"] for r in first.rows} for k in calls)
    calls.clear()
    run_batch(catalogue, DEVICES, out, options={"trap": {"seed": 1}}, retry_errors=True,
              report=False)
    assert len(calls) == 9  # three broken files x three devices


def test_a_worker_that_dies_is_an_error_row_and_the_batch_goes_on(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    if "fork" not in __import__("multiprocessing").get_all_start_methods():
        pytest.skip("needs fork to inject the crash into the workers")
    real = batch_tasks.devices.design

    def crashing(name, part, *args, **kw):  # type: ignore[no-untyped-def]
        if part.name == "regular-6" and name == "push":
            os._exit(3)  # what a segfault in a native library looks like to the pool
        return real(name, part, *args, **kw)

    monkeypatch.setattr(batch_tasks.devices, "design", crashing)
    (tmp_path / "planar").mkdir()
    for p, name in ((triangle(), "triangle"), (hexagon(), "hexagon"), (triangle(), "other")):
        part_file(tmp_path / "planar", p, name)
    with ProcessExecutor(2, start_method="fork") as ex:
        res = run_batch(tmp_path / "planar", "push,pull", tmp_path / "crash", executor=ex,
                        chunk_size=4, report=False)
    r = _by(res.rows, "hexagon.json", "push")
    assert r["status"] == "error" and "died" in r["error"]
    assert _by(res.rows, "hexagon.json", "pull")["status"] == "feasible"
    assert all(r["status"] == "feasible" for r in res.rows if r["part_id"] != "hexagon.json")
    assert len(res.rows) == 3 * 2


def test_manifest_overrides_and_per_part_options(tmp_path: Path) -> None:
    tri = part_file(tmp_path, triangle())
    man = tmp_path / "parts.csv"
    man.write_text(
        "path,name,center_of_mass,options\n"
        f"{tri.name},plain,,\n"
        f"{tri.name},robust,,\"{{\"\"push\"\": {{\"\"robust_extra\"\": 1}}}}\"\n"
        f"{tri.name},heavy-corner,1.2;0.5,\n"
        f"{tri.name},outside,9;9,\n"
        "missing.json,gone,,\n"
        f"{tri.name},bad-option,,\"{{\"\"push\"\": {{\"\"robust_extra\"\": -1}}}}\"\n"
        f"{tri.name},badcom,x;y,\n")
    res = run_batch(man, "push", tmp_path / "out", report=False)
    rows = {r["part_id"]: r for r in res.rows}
    assert sorted(rows) == ["bad-option", "badcom", "gone", "heavy-corner", "outside", "plain",
                            "robust"]
    assert rows["bad-option"]["error"] == "push options: --robust-extra must be >= 0, not -1"
    assert rows["robust"]["plan_length"] == rows["plain"]["plan_length"] + 1
    assert rows["plain"]["part_name"] == "plain"
    shifted = json.loads((res.out / rows["heavy-corner"]["design_file"]).read_text())
    assert shifted["part"]["center_of_mass"] == [1.2, 0.5]
    assert "not inside the part" in rows["outside"]["error"]
    assert "no such file" in rows["gone"]["error"]
    assert "center_of_mass" in rows["badcom"]["error"] and "entry 7" in rows["badcom"]["error"]
    js = tmp_path / "parts.json"
    js.write_text(json.dumps({"parts": [{"path": tri.name, "id": "t1"},
                                        {"path": tri.name, "id": "t1"}]}))
    assert [e.id for e in read_catalogue(js)] == ["t1", "t1~2"]
    with pytest.raises(InvalidInput, match="no 'path' column"):
        (tmp_path / "bad.csv").write_text("file\nx.json\n")
        read_catalogue(tmp_path / "bad.csv")


def test_bad_devices_and_options_stop_before_anything_runs(catalogue: Path,
                                                           tmp_path: Path) -> None:
    with pytest.raises(InvalidInput, match="unknown device"):
        run_batch(catalogue, "push,jaw", tmp_path)
    with pytest.raises(InvalidInput, match="trap needs its kind"):
        run_batch(catalogue, "trap", tmp_path)
    with pytest.raises(InvalidInput, match="fences options: --friction must be a number"):
        run_batch(catalogue, "fences", tmp_path, options={"fences": {"friction": -1}})
    with pytest.raises(InvalidInput, match="unknown option 'colour' for device 'push'"):
        run_batch(catalogue, "push", tmp_path, options={"push": {"colour": 1}})
    assert not (tmp_path / "rows.jsonl").exists()


def test_the_command(tmp_path: Path) -> None:
    catalogue = tmp_path / "parts"
    catalogue.mkdir()
    part_file(catalogue, triangle())
    (catalogue / "cut-short.json").write_text('{"vertices": [[0, 0], [1,')
    (catalogue / "tet.json").write_text(json.dumps(TET))
    opts = tmp_path / "options.toml"
    opts.write_text('["trap:gap"]\nseed = 0\n')
    out = tmp_path / "cli"
    args = ["batch", str(catalogue), "--devices", "push,trap:gap", "--out", str(out),
            "--jobs", "1", "--options", str(opts), "--set", "push.robust_extra=0", "--json"]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    summary = json.loads(res.stdout)
    assert summary["schema"] == "partfeeder/batch@1" and summary["computed"] == 6
    push = next(d for d in summary["devices"] if d["device"] == "push")
    assert (push["feasible"], push["errors"], push["applies"]) == (1, 1, 2)
    again = json.loads(runner.invoke(app, args).stdout)
    assert again["computed"] == 0 and again["reused"] == 6
    assert (out / "report.md").is_file() and (out / "results.parquet").is_file()
    assert "unknown device" in one_line_error(["batch", str(catalogue), "--devices", "nope",
                                               "--out", str(out)])
    assert "DEVICE.OPTION=VALUE" in one_line_error(["batch", str(catalogue), "--set", "x",
                                                    "--out", str(out)])
    assert "neither a folder nor a file" in one_line_error(
        ["batch", str(tmp_path / "none"), "--out", str(out)])


@pytest.mark.parametrize("mode", ["serial", "processes", "dask"])
def test_a_task_over_the_time_limit_is_an_error_row_and_the_batch_goes_on(
        mode: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    if mode == "processes" and "fork" not in __import__("multiprocessing").get_all_start_methods():
        pytest.skip("needs fork to inject the slow task into the workers")
    import time

    real = batch_tasks.devices.design

    def slow(name, part, *args, **kw):  # type: ignore[no-untyped-def]
        if part.name == "regular-6" and name == "push":
            end = time.perf_counter() + 60.0  # pure Python: the watchdog must stop it
            while time.perf_counter() < end:
                pass
        return real(name, part, *args, **kw)

    monkeypatch.setattr(batch_tasks.devices, "design", slow)
    (tmp_path / "planar").mkdir()
    for p, name in ((triangle(), "triangle"), (hexagon(), "hexagon")):
        part_file(tmp_path / "planar", p, name)
    ex = (SerialExecutor() if mode == "serial" else
          ProcessExecutor(2, start_method="fork") if mode == "processes" else
          DaskExecutor(local=2, processes=False))
    with ex:
        res = run_batch(tmp_path / "planar", "push,pull", tmp_path / "out", executor=ex,
                        chunk_size=4, report=False, time_limit=3.0)
    r = _by(res.rows, "hexagon.json", "push")
    assert r["status"] == "error" and r["error"] == "time limit of 3 s exceeded"
    assert r["feasible"] is None and r["design_file"] is None
    assert not (tmp_path / "out" / "designs" / "hexagon.json" / "push.json").exists()
    # the same worker goes on: the hexagon's pull (same chunk) and the triangle
    assert [x["status"] for x in res.rows if x is not r] == ["feasible"] * 3
    if mode == "serial":  # a larger limit recomputes the row that ran into the smaller one
        monkeypatch.setattr(batch_tasks.devices, "design", real)
        again = run_batch(tmp_path / "planar", "push,pull", tmp_path / "out", report=False,
                          time_limit=0)
        assert again.computed == 1 and _by(again.rows, "hexagon.json", "push")["feasible"]


def test_the_watchdog_interrupts_any_thread_and_withdraws_a_late_interruption() -> None:
    import threading

    from partfeeder.batch.tasks import TimeLimit, Watchdog

    seen: list[str] = []

    def spin() -> None:
        try:
            with Watchdog(0.05):
                for _ in range(10**10):  # pure Python; far longer than the limit
                    pass
            seen.append("finished")
        except TimeLimit:
            seen.append("stopped")

    th = threading.Thread(target=spin)
    th.start()
    th.join(60)
    assert seen == ["stopped"]
    with Watchdog(30.0) as dog:  # work that ends in time: nothing raised, nothing pending
        x = sum(range(1000))
    assert not dog.fired and x == 499500
    for _ in range(10**5):  # no interruption arrives afterwards
        pass


def test_each_row_and_design_file_is_the_single_part_design_of_the_file_as_it_is_now(
        tmp_path: Path) -> None:
    """The worker's shortcuts (one parse of a part file for all its devices,
    options validated once, one watchdog thread) give what the single-part
    library call gives, byte for byte, for random 20-gons; a part file edited
    between two runs in the same process is read again (its content, not its
    path, keys the cache), and so are other options."""
    from partfeeder.geometry.random import random_convex_part
    from partfeeder.io.parts import load_part

    cat = tmp_path / "cat"
    cat.mkdir()
    for i in range(4):
        part_file(cat, random_convex_part(20, 20261217 + i), f"p{i}")
    opts = {"fences": {"physics_trials": 0}}

    def check(out: Path, options: dict) -> list[dict]:  # type: ignore[type-arg]
        res = run_batch(cat, "push,fences", out, options=options, report=False)
        for r in res.rows:
            part = load_part(cat / r["part_id"])
            if r["status"] == "infeasible":
                with pytest.raises(NoDesignExists):
                    design(r["device"], part, options.get(r["device"], {}))
                continue
            assert r["status"] == "feasible", r
            ref = design(r["device"], part, options.get(r["device"], {}),
                         source=str(cat / r["part_id"])).to_json()
            text = (out / r["design_file"]).read_text(encoding="utf-8")
            assert text == json.dumps(ref, allow_nan=False), (r["part_id"], r["device"])
            assert r["plan_length"] == ref.get("pushes", ref.get("n_fences"))
        return res.rows

    first = check(tmp_path / "a", opts)
    part_file(cat, hexagon(), "p0")  # same path, other content
    second = check(tmp_path / "b", opts)
    hexa = _by(second, "p0.json", "push")
    assert hexa["symmetry"] == 6 and hexa["part_name"] == hexagon().name
    assert _by(first, "p0.json", "push")["symmetry"] != 6
    robust = check(tmp_path / "c", {**opts, "push": {"robust_extra": 1}})
    assert all(_by(robust, f"p{i}.json", "push")["plan_length"]
               == _by(second, f"p{i}.json", "push")["plan_length"] + 1 for i in range(1, 4))
