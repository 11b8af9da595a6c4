"""Measured plate-to-plate hand-over (docs/plates.md, "Measured hand-over"):
the hand-over scene places the next plate where the cascade's layout does, a
box flat on its large face lands on the next plate on a facet of the model,
reproducibly, and a design that fails in MuJoCo is refused with its rate."""

from __future__ import annotations

import math

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from partfeeder.errors import NoDesignExists  # noqa: E402
from partfeeder.feeders import plates as fp  # noqa: E402
from partfeeder.geometry.polyhedron import box  # noqa: E402
from partfeeder.mechanics.push3d import JawModel  # noqa: E402
from partfeeder.physics.plates import (  # noqa: E402
    HandoverGeometry,
    exit_point,
    measure_handovers,
)


def test_exit_point_is_the_tip_end_moved_downhill() -> None:
    s, h = math.radians(40), math.radians(30)
    F = fp.plate_frame(s, h)
    e = exit_point(F, np.zeros(3), s, h, 2.0, 5.0, 0.0)
    # the tip (centre R below the lower edge along -z_P) turns the surface
    # vertical: its end is the centre moved R horizontally downhill, i.e.
    # R (1 - sin s) downhill of and R cos s below the plate's lower edge
    g = np.array([math.cos(h), math.sin(h), 0.0])
    d = e - 2.0 * F[:, 0]
    assert float(d @ g) == pytest.approx(5.0 * (1 - math.sin(s)))
    assert float(d[2]) == pytest.approx(-5.0 * math.cos(s))
    e2 = exit_point(F, np.zeros(3), s, h, 2.0, 5.0, 1.5)
    assert np.allclose(e2 - e, 1.5 * g)


def test_layout_puts_each_landing_point_the_handover_drop_below_the_exit() -> None:
    b = box(40.0, 20.0, 10.0)
    d = fp.design_plates(b, fp.PlateLimits(friction=0.1), search=False)
    data = fp.plate_design_json(d, True, 0)
    D = data["part_diameter"]
    assert D == pytest.approx(math.sqrt(40 ** 2 + 20 ** 2 + 10 ** 2))
    assert data["plates"][0]["drop"] == 0.0
    rho = float(np.max(np.linalg.norm(b.hull_vertices - b.center_of_mass, axis=1)))
    geo = HandoverGeometry(D, rho, fp.TIP_RADIUS * D, fp.APRON * D)
    for prev, p in zip(data["plates"], data["plates"][1:], strict=False):
        F = np.asarray(prev["frame_matrix"])
        ex = exit_point(F, np.asarray(prev["origin"]), prev["slope"], prev["heading"],
                        prev["exit_point"][0], prev["tip_radius"], 0.0)
        Fn = np.asarray(p["frame_matrix"])
        land = np.asarray(p["origin"]) + Fn[:, :2] @ np.asarray(p["landing_point"])
        assert np.allclose(land[:2], ex[:2])
        assert ex[2] - land[2] == pytest.approx(geo.drop(p["slope"]))
        assert p["drop"] == pytest.approx(geo.drop(p["slope"]))
        # the apron: the plate ends APRON diameters above the landing point
        assert p["length"] - p["landing_point"][1] == pytest.approx(fp.APRON * D)


def test_a_flat_box_lands_on_a_model_facet_reproducibly() -> None:
    b = box(40.0, 20.0, 10.0)
    m = JawModel(b)
    hv = np.asarray(b.hull_vertices)
    D = float(np.max(np.linalg.norm(hv[:, None] - hv[None], axis=2)))
    rho = float(np.max(np.linalg.norm(hv - b.center_of_mass, axis=1)))
    geo = HandoverGeometry(D, rho, fp.TIP_RADIUS * D, fp.APRON * D)
    # on its large face, long side along the fall line
    s = next(k for k, st in enumerate(m.states) if abs(b.facets[st.face].normal[2]) > 0.99)
    pose = [m.rotation(s)]
    args = ((math.radians(40), 0.0), (math.radians(30), math.radians(90)), geo)
    a = measure_handovers(b, pose, *args, mu_plate=0.1, perturbations=((0.0, 0.0, 1.0),))
    again = measure_handovers(b, pose, *args, mu_plate=0.1, perturbations=((0.0, 0.0, 1.0),))
    R = a[0][0].rotation
    assert R is not None and np.allclose(R, again[0][0].rotation)
    assert a[0][0].travel >= 0
    t, _ = fp._landed_state(m, R, math.radians(30), math.radians(90), "left", -math.radians(40))
    assert t is not None  # rests on a stable facet of the model


def test_a_design_that_fails_in_mujoco_is_refused_with_its_rate(monkeypatch) -> None:
    b = box(40.0, 20.0, 10.0)

    def no_measured(*a, **k):
        raise NoDesignExists("no measured design (test)")

    def poor(data, drops, seed, **k):
        return {"successes": 3, "drops": drops, "rate": 3 / drops, "interval": [0.03, 0.26],
                "recommended": False, "mu_plate": 0.1}

    import partfeeder.physics.plates as pp

    monkeypatch.setattr(fp, "design_plates_measured", no_measured)
    monkeypatch.setattr(pp, "physics_check", poor)
    with pytest.raises(NoDesignExists, match=r"3/20 MuJoCo drops \(15%, 95% Wilson 3%-26%"):
        fp.physical_design(b, fp.PlateLimits(), drops=20, cache=False)
    design, data = fp.physical_design(b, fp.PlateLimits(), drops=20, cache=False, require=False)
    assert data["verified"] is False and data["physics"]["successes"] == 3
    # the check says why the spec 5.4 design was dropped instead
    assert data["physics"]["notes"][0] == "no measured design: no measured design (test)"
    assert data["limits"]["friction"] == 0.1  # raised to the simulated plate friction


def test_pose_error_is_up_to_the_parts_own_symmetry() -> None:
    from partfeeder.geometry.polyhedron import rotation_about
    from partfeeder.io.mesh import example_polyhedron
    from partfeeder.physics.plates import pose_error

    b = box(40.0, 20.0, 10.0)
    hull = np.asarray(b.hull_vertices) - b.center_of_mass
    flip = rotation_about([0.0, 0.0, 1.0], math.pi)
    assert pose_error(np.eye(3), flip, hull) == pytest.approx(0.0, abs=1e-9)
    w = example_polyhedron("wedge")  # no symmetry: a half turn is a wrong pose
    hw = np.asarray(w.hull_vertices) - w.center_of_mass
    assert pose_error(np.eye(3), flip, hw) > math.radians(25)
    small = rotation_about([0.3, -0.2, 1.0], math.radians(5.0))
    e = pose_error(np.eye(3), small, hw)
    assert math.radians(1.0) < e <= math.radians(5.0) + 1e-9


@pytest.mark.slow
def test_a_population_design_of_a_box_feeds_it_in_mujoco() -> None:
    """The default design: every plate chosen by where seeded drops go.  The
    box's plates record the states their drops leave them in, the design
    predicts the most frequent pose, plates keep to the length limit, and
    other drops (the check's seed) end in the predicted pose."""
    b = box(40.0, 20.0, 10.0)
    design, data = fp.physical_design(b, fp.PlateLimits(), drops=10, cache=False,
                                      population=10, require=False)
    assert design.method == "measured-handover"
    plates = data["plates"]
    assert all(p["measured_states"] for p in plates)
    assert design.final_state == plates[-1]["measured_states"][0]
    assert max(p["length"] for p in plates) <= fp.MAX_PLATE_LENGTH * data["part_diameter"]
    assert data["physics"]["successes"] >= 9, data["physics"]["notes"]


def test_a_population_design_whose_own_drops_fall_short_is_not_recommended(monkeypatch) -> None:
    """A population design that stopped short (its drops 85% in one pose) is
    not recommended even when the check's other drops reach 92%."""
    import dataclasses

    import partfeeder.physics.plates as pp

    b = box(40.0, 20.0, 10.0)
    short = dataclasses.replace(fp.design_plates(b, fp.PlateLimits()), own_rate=51 / 60,
                                notes=("the search stopped at the limit of 8 plates",))

    def good(data, drops, seed, **k):
        return {"successes": 46, "drops": drops, "rate": 46 / drops, "interval": [0.81, 0.97],
                "recommended": True, "mu_plate": 0.1, "notes": []}

    monkeypatch.setattr(fp, "design_plates_measured", lambda *a, **k: short)
    monkeypatch.setattr(pp, "physics_check", good)
    with pytest.raises(NoDesignExists, match=r"46/50 MuJoCo drops"):
        fp.physical_design(b, fp.PlateLimits(), drops=50, cache=False)
    _, data = fp.physical_design(b, fp.PlateLimits(), drops=50, cache=False, require=False)
    ph = data["physics"]
    assert not ph["recommended"] and data["verified"] is False
    assert ph["notes"][0].startswith("the search stopped")
    assert ph["notes"][-1].startswith("not recommended: only 85% of the drops that chose")
    # reaching 90% in its own drops as well, it is recommended
    monkeypatch.setattr(fp, "design_plates_measured",
                        lambda *a, **k: dataclasses.replace(short, own_rate=59 / 60))
    _, data = fp.physical_design(b, fp.PlateLimits(), drops=50, cache=False)
    assert data["physics"]["recommended"] and data["verified"] is True
