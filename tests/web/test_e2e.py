"""End-to-end tests in a real headless Chromium (Selenium): upload every file
type, draw a polygon, design with every device, watch the animation start,
validate, download the JSON and compare it with the command line's, and get
a clean error for a broken upload.  Skipped when Chromium is not installed
(``.ci/run`` installs it)."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import pytest

from tests.web.browser import chromium, have_chromium, live_server
from tests.web.conftest import DATA, cli, have_occ

pytestmark = [pytest.mark.skipif(not have_chromium(),
                                 reason="needs /usr/bin/chromium, chromedriver and selenium"),
              pytest.mark.slow]

WAIT = 120  # seconds: the longest single wait (a design on a loaded machine)


@pytest.fixture(scope="module")
def downloads(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("downloads")


@pytest.fixture(scope="module")
def page(downloads: Path):  # type: ignore[no-untyped-def]
    with live_server() as url, chromium(downloads) as driver:
        driver.set_page_load_timeout(60)
        driver.get(url + "/")
        wait(driver, lambda d: d.execute_script("return document.body.dataset.ready") == "1")
        yield driver
        # JavaScript errors fail the tests; refused requests (4xx, the error tests) do not
        errors = [e for e in driver.get_log("browser") if e["level"] == "SEVERE"
                  and not (e.get("source") == "network" and " status of 4" in e["message"])]
        assert not errors, errors


def wait(driver: Any, cond: Any, timeout: float = WAIT) -> Any:
    from selenium.webdriver.support.ui import WebDriverWait

    return WebDriverWait(driver, timeout, poll_frequency=0.25).until(cond)


def by_id(driver: Any, name: str) -> Any:
    from selenium.webdriver.common.by import By

    return driver.find_element(By.ID, name)


def load_file(driver: Any, path: Path) -> dict[str, Any]:
    before = driver.execute_script("return window.pf.part && window.pf.part.id")
    by_id(driver, "file").send_keys(str(path))
    wait(driver, lambda d: d.execute_script("return window.pf.part && window.pf.part.id")
         != before or by_id(d, "part-error").text)
    assert by_id(driver, "part-error").text == ""
    return driver.execute_script("return window.pf.part.info")  # type: ignore[no-any-return]


def pick_example(driver: Any, name: str) -> None:
    from selenium.webdriver.support.ui import Select

    before = driver.execute_script("return window.pf.part && window.pf.part.id")
    Select(by_id(driver, "example")).select_by_value("")
    Select(by_id(driver, "example")).select_by_value(name)
    wait(driver, lambda d: d.execute_script("return window.pf.part && window.pf.part.id")
         != before)


def run_design(driver: Any, device: str, **options: Any) -> str:
    """Design with ``device``; returns the error line shown next to the form
    (empty when the design succeeded)."""
    from selenium.webdriver.support.ui import Select

    Select(by_id(driver, "device")).select_by_value(device)
    for key, value in options.items():
        box = by_id(driver, f"opt-{key}")
        if box.get_attribute("type") == "checkbox":
            if box.is_selected() != bool(value):
                box.click()
        elif box.tag_name == "select":
            Select(box).select_by_value(str(value))
        else:
            box.clear()
            box.send_keys(str(value))
    driver.execute_script("window.pf.design = null; document.getElementById('error')"
                          ".textContent = ''")
    by_id(driver, "design").click()
    wait(driver, lambda d: d.execute_script("return !!window.pf.design")
         or by_id(d, "error").text)
    pause(driver)
    return by_id(driver, "error").text  # type: ignore[no-any-return]


def pause(driver: Any) -> None:
    """Pause the animation (a paused animation draws nothing: the browser
    idles through the rest of the tests)."""
    driver.execute_script("if (window.pf.anim && !window.pf.anim.paused) "
                          "document.getElementById('play').click()")


def animation_runs(driver: Any) -> bool:
    """The animation plays: its frames advance (then it is paused again)."""
    assert by_id(driver, "play").text == "Play"  # run_design paused it
    by_id(driver, "play").click()
    f0 = int(by_id(driver, "anim").get_attribute("data-frames"))
    wait(driver, lambda d: int(by_id(d, "anim").get_attribute("data-frames")) > f0 + 3, 20)
    pause(driver)
    f1 = int(by_id(driver, "anim").get_attribute("data-frames"))
    time.sleep(0.3)
    assert int(by_id(driver, "anim").get_attribute("data-frames")) == f1  # paused: no frames
    return True


def select_device(driver: Any, device: str) -> None:
    """Choose ``device`` in the list (also one the current part cannot take)."""
    driver.execute_script("const s = document.getElementById('device'); s.value = arguments[0];"
                          "s.dispatchEvent(new Event('change'))", device)


def test_forms_are_the_option_models(page: Any) -> None:
    """Every device's form, as the page fills it, sends the option model's
    defaults: the page's design is the bare command line's."""
    from partfeeder.devices import DEVICES
    from partfeeder.web import catalog

    for name, dev in DEVICES.items():
        select_device(page, name)
        sent = page.execute_script("return window.pf.formOptions()")
        req = catalog.parse(name, sent)
        required = {"kind": "gap"} if name == "trap" else {}
        assert req.options == dev.options(**required), name
        assert req.load == {k: v for k, (v, _) in catalog.LOAD_OPTIONS[dev.part_kind].items()}
        # the labels say the units the model's descriptions state
        for key, field in dev.options.model_fields.items():
            label = page.execute_script(
                f"return document.querySelector('label[for=opt-{key}]').textContent")
            if "degrees" in (field.description or ""):
                assert label.endswith("(°)"), (name, key, label)


def test_upload_every_file_type(page: Any, part_files: dict[str, Path]) -> None:
    types = [("json", "planar", "bracket"), ("dxf", "planar", "plate"), ("svg", "planar", "tab"),
             ("stl", "polyhedral", "tet"), ("obj", "polyhedral", "tet"),
             ("ply", "polyhedral", "tet"), ("mesh-json", "polyhedral", "tet")]
    if have_occ():
        types.append(("step", "polyhedral", "block"))
    for fmt, kind, name in types:
        info = load_file(page, part_files[fmt])
        assert info["kind"] == kind and info["name"] == name, fmt
        assert name in by_id(page, "partinfo").text
        assert "stable" in by_id(page, "stable-list").text
        if kind == "planar":
            n = page.execute_script("return document.querySelectorAll('#outline').length")
            assert n == 1 and by_id(page, "partview").is_displayed()
        else:
            assert by_id(page, "view3d").is_displayed()
    if have_occ():  # a STEP solid: every device, planar ones on its footprint
        enabled = page.execute_script("return [...document.querySelectorAll('#device option')]"
                                      ".filter((o) => !o.disabled).map((o) => o.value)")
        assert enabled == list(catalog_names())
        assert run_design(page, "push") == ""
        d = json.loads(page.execute_script("return window.pf.design.json"))
        code, out, _ = cli(["push", part_files["step"].name, "--json"], part_files["step"].parent)
        assert code == 0 and d == json.loads(out)


def catalog_names() -> tuple[str, ...]:
    from partfeeder.web.catalog import DEVICE_NAMES

    return DEVICE_NAMES


def test_broken_upload_gives_the_cli_line(page: Any, part_files: dict[str, Path]) -> None:
    for key, command in [("broken", "push"), ("broken-step", "jaw3d")]:
        if key == "broken-step" and not have_occ():
            continue
        broken = part_files[key]
        code, _, err = cli([command, broken.name], broken.parent)
        assert code == 2
        page.execute_script("document.getElementById('part-error').textContent = ''")
        by_id(page, "file").send_keys(str(broken))
        wait(page, lambda d: by_id(d, "part-error").text)
        assert by_id(page, "part-error").text == err.strip().removeprefix("partfeeder: ")
    # the page and the server go on working
    assert load_file(page, part_files["json"])["name"] == "bracket"


def test_draw_a_polygon_and_move_its_centre_of_mass(page: Any) -> None:
    from selenium.webdriver.common.action_chains import ActionChains

    by_id(page, "draw").click()
    svg = by_id(page, "partview")
    w, h = svg.size["width"], svg.size["height"]
    clicks = [(-0.3, 0.3), (0.3, 0.3), (0.3, -0.1), (0.0, -0.3), (-0.3, -0.1), (0.1, 0.1)]
    for fx, fy in clicks:
        ActionChains(page).move_to_element_with_offset(svg, int(fx * w), int(fy * h)) \
            .click().perform()
    assert svg.get_attribute("data-vertices") == str(len(clicks))
    by_id(page, "undo").click()  # drop the last (interior) click
    assert svg.get_attribute("data-vertices") == str(len(clicks) - 1)
    by_id(page, "pname").clear()
    by_id(page, "pname").send_keys("pentagon")
    before = page.execute_script("return window.pf.part.id")
    by_id(page, "close").click()
    wait(page, lambda d: d.execute_script("return window.pf.part.id") != before
         or by_id(d, "part-error").text)
    assert by_id(page, "part-error").text == ""
    info = page.execute_script("return window.pf.part.info")
    assert info["name"] == "pentagon" and info["n"] == 5
    xs = sorted({round(v[0], 6) for v in info["vertices"]})
    assert all(abs(x / 5 - round(x / 5)) < 1e-9 for x in xs)  # snapped to the 5-unit grid
    com0 = info["center_of_mass"]
    before = page.execute_script("return window.pf.part.id")
    ActionChains(page).drag_and_drop_by_offset(by_id(page, "com"), 12, 8).perform()
    wait(page, lambda d: d.execute_script("return window.pf.part.id") != before)
    com1 = page.execute_script("return window.pf.part.info.center_of_mass")
    assert com1[0] > com0[0] and com1[1] < com0[1]  # right and down on the screen (y up)
    assert run_design(page, "push") == ""
    assert json.loads(page.execute_script("return window.pf.design.json"))["part"][
        "center_of_mass"] == pytest.approx(com1)


@pytest.mark.parametrize("device,options", [
    ("push", {}), ("squeeze", {"grasp": "push-grasp"}), ("pull", {}), ("trap", {"kind": "gap"}),
])  # fences: test_download_json_is_the_cli_output
def test_design_every_planar_device(page: Any, device: str, options: dict[str, Any]) -> None:
    pick_example(page, "example_part.json")
    assert run_design(page, device, **options) == ""
    d = json.loads(page.execute_script("return window.pf.design.json"))
    assert d["verified"] is True
    check_result(page, device, d)


def check_result(page: Any, device: str, d: dict[str, Any]) -> None:
    """The step table, layout, transfer plot and animation of a planar design."""
    rows = page.execute_script("return document.querySelectorAll('#steps tbody tr').length")
    expected = {"fences": d.get("n_fences"), "trap": len(d.get("orientations", []))}.get(
        device, len(d.get("steps", [])))
    assert rows == expected
    assert page.execute_script("return document.querySelectorAll('#layout *').length") > 2
    plot = by_id(page, "transfer")
    assert int(plot.get_attribute("data-steps")) >= 1
    if device == "pull":  # one pull function per stable vertex, chosen in a list
        assert plot.get_attribute("data-kind") == "pull"
        which = by_id(page, "transfer-which")
        n = len(which.find_elements("css selector", "option"))
        assert n == len(page.execute_script("return window.pf.design.transfer")) >= 2
        from selenium.webdriver.support.ui import Select

        Select(which).select_by_value(str(n - 1))
        assert f"stable vertex {n - 1}" in by_id(page, "transfer-title").text
    assert animation_runs(page)


def test_infeasible_request_shows_the_cli_line(page: Any) -> None:
    pick_example(page, "example_part.json")
    error = run_design(page, "fences", angles="45")
    code, _, err = cli(["fences", "example_part.json", "--angles=45", "--json"], DATA)
    assert code == 2 and error == err.strip().removeprefix("partfeeder: ")
    by_id(page, "opt-angles").clear()


def test_cancel_a_design(page: Any) -> None:
    from selenium.webdriver.support.ui import Select

    pick_example(page, "example_part.json")
    Select(by_id(page, "device")).select_by_value("trap")
    Select(by_id(page, "opt-kind")).select_by_value("polygon")
    by_id(page, "opt-seed").clear()
    by_id(page, "opt-seed").send_keys("7")
    by_id(page, "design").click()
    wait(page, lambda d: by_id(d, "cancel").is_enabled())
    by_id(page, "cancel").click()
    wait(page, lambda d: by_id(d, "error").text)
    assert by_id(page, "error").text == "cancelled"
    assert by_id(page, "design").is_enabled()


def test_validate_to_completion(page: Any) -> None:
    pick_example(page, "example_part.json")
    assert run_design(page, "push") == ""
    by_id(page, "trials").clear()
    by_id(page, "trials").send_keys("40")
    by_id(page, "validate").click()
    wait(page, lambda d: "%" in by_id(d, "vresult").text or by_id(d, "verror").text)
    assert by_id(page, "verror").text == ""
    rep = page.execute_script("return window.pf.validation.report")
    assert rep["tolerance"]["trials"] == 40
    assert f"{rep['tolerance']['success_probability'] * 100:.1f}%" in by_id(page, "vresult").text
    bar = by_id(page, "vprogress")
    assert float(bar.get_attribute("value")) == float(bar.get_attribute("max")) > 1


def _downloaded(folder: Path, pattern: str) -> Path:
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        done = [p for p in folder.glob(pattern) if not p.name.endswith(".crdownload")]
        if done:
            return done[0]
        time.sleep(0.1)
    raise AssertionError(f"no download {pattern}")


def test_download_json_is_the_cli_output(page: Any, downloads: Path) -> None:
    pick_example(page, "example_part.json")
    assert run_design(page, "fences", friction=0.3, alternate=True) == ""
    by_id(page, "dl-json").click()
    got = _downloaded(downloads, "fence-design*.json").read_bytes()
    code, out, _ = cli(["fences", "example_part.json", "--friction", "0.3", "--alternate",
                        "--json"], DATA)
    assert code == 0 and got == out.encode()  # byte for byte, with the same physics check
    check_result(page, "fences", json.loads(out))
    by_id(page, "dl-gif").click()
    assert _downloaded(downloads, "fences-animation*.gif").read_bytes()[:6] == b"GIF89a"
    by_id(page, "dl-svg").click()
    assert b"<svg" in _downloaded(downloads, "fences-layout*.svg").read_bytes()[:300]
    by_id(page, "dl-dxf").click()
    import ezdxf

    doc = ezdxf.readfile(_downloaded(downloads, "fences-layout*.dxf"))
    lines = doc.modelspace().query("LINE")
    d = json.loads(out)
    assert len(lines) > 4 * d["n_fences"]
    ys = [y for e in lines for y in (e.dxf.start.y, e.dxf.end.y)]
    assert max(ys) >= max(f["position"] for f in d["fences"])  # belt coordinates, y up


def test_design_polyhedral_devices(page: Any, part_files: dict[str, Path]) -> None:
    """jaw3d and plates on the small tetrahedron (plates in spec 5.4's model:
    ``physics`` off), each the command line's JSON; then a physics-checked
    plate design runs as a background job under the longer time limit, with
    progress, and is cancelled."""
    from selenium.webdriver.common.action_chains import ActionChains

    f = part_files["mesh-json"]
    load_file(page, f)
    for device, options, args in [("jaw3d", {}, []),
                                  ("plates", {"physics": False}, ["--no-physics"])]:
        assert run_design(page, device, **options) == ""
        got = page.execute_script("return window.pf.design.json")
        code, out, _ = cli([device, f.name, *args, "--json"], f.parent)
        assert code == 0 and got == out
        d = json.loads(got)
        assert d["verified"] is True and d["schema"].startswith(f"partfeeder/{device[:5]}")
        assert animation_runs(page)
        # the 3D view turns when dragged
        yaw0 = by_id(page, "anim").get_attribute("data-yaw")
        ActionChains(page).drag_and_drop_by_offset(by_id(page, "anim"), 40, 10).perform()
        assert by_id(page, "anim").get_attribute("data-yaw") != yaw0
    # physics on (the command line's default): minutes in MuJoCo, so a job with
    # the stated physics time limit, its progress shown, and a Cancel button
    by_id(page, "opt-physics").click()
    assert by_id(page, "opt-physics").is_selected()
    by_id(page, "design").click()
    wait(page, lambda d: "time limit 1800 s" in by_id(d, "status").text)
    by_id(page, "cancel").click()
    wait(page, lambda d: by_id(d, "error").text)
    assert by_id(page, "error").text == "cancelled" and by_id(page, "design").is_enabled()
