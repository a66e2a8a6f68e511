"""The report figures of a curve run (issue 12 item 3): over the stations, with the layout's
curvature and cant in a panel beside and the note of the planar contact geometry under every
Y/Q figure, for the single wheelset and the vehicle; tangent runs keep their figures without
the layout."""

from pathlib import Path

import numpy as np
import pytest

import exurail.outputs.layout_figures as LF
from exurail.modelfile import load_model

ROOT = Path(__file__).resolve().parents[1]


def test_layout_of_a_curve_and_of_tangent_track():
    m = load_model(ROOT / "models" / "single_wheelset")
    assert LF.layout_of(m, 0.0, 100.0) is None
    c = m.set(["curve_radius_m=300", "cant_m=0.12", "tangent_m=20", "transition_m=30",
               "arc_m=50"])
    lay = LF.layout_of(c, 0.0, 120.0)
    x, k, h = lay["x_m"], lay["curvature_1pm"], lay["cant_m"]
    assert x[0] == 0.0 and x[-1] >= 120.0
    assert np.all(k[x < 20.0] == 0.0) and np.all(h[x < 20.0] == 0.0)
    arc = (x > 50.5) & (x < 99.5)
    assert k[arc] == pytest.approx(1 / 300.0) and h[arc] == pytest.approx(0.12)
    assert k[x > 130.5].size == 0 or np.all(k[x > 130.5] < 1 / 300.0)


@pytest.fixture
def calls(monkeypatch):
    seen = {"layout": 0, "note": 0}
    draw, note = LF.draw_layout, LF.add_note

    def d(*a, **k):
        seen["layout"] += 1
        return draw(*a, **k)

    def n(*a, **k):
        seen["note"] += 1
        return note(*a, **k)
    monkeypatch.setattr(LF, "draw_layout", d)
    monkeypatch.setattr(LF, "add_note", n)
    return seen


CURVE = ["curve_radius_m=300", "cant_m=0.05", "tangent_m=25", "transition_m=5", "arc_m=20",
         "irregularities=none"]


@pytest.mark.parametrize("curve", [True, False], ids=["curve", "tangent"])
def test_vehicle_run_figures(tmp_path, calls, curve):
    from exurail.scenarios.vehicle_run import run_vehicle
    m = load_model(ROOT / "models" / "manchester_vehicle").set(
        ["distance_m=30", "speed_mps=20"] + (CURVE if curve else ["irregularities=none"]))
    run_vehicle(m, ["conicity"], ["new"], tmp_path, progress=False)
    for tag in ("wheelsets", "leading", "car_body"):
        assert (tmp_path / f"new_{tag}.png").stat().st_size > 1000
    # one layout panel per figure (one method), the note under the Y/Q figure
    assert calls == ({"layout": 3, "note": 1} if curve else {"layout": 0, "note": 0})


@pytest.mark.parametrize("curve", [True, False], ids=["curve", "tangent"])
def test_single_wheelset_run_figure(tmp_path, calls, curve):
    from exurail.scenarios.run import run
    m = load_model(ROOT / "models" / "single_wheelset").set(
        ["distance_m=30", "speed_mps=10"] + (["curve_radius_m=300", "cant_m=0.05",
                                               "tangent_m=5", "transition_m=10", "arc_m=20",
                                               "irregularities=none"] if curve else []))
    run(m, ["conicity"], ["new"], tmp_path, progress=False)
    assert (tmp_path / "new_comparison.png").stat().st_size > 1000
    assert calls == ({"layout": 1, "note": 1} if curve else {"layout": 0, "note": 0})
