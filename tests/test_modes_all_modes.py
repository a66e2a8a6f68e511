"""The vehicle's linear critical speed over all modes (review of 2026-12-16).

A mode of the coupled linear vehicle that loses damping draws its energy from the creep forces
(the suspension alone is passive), so ``linear_mps`` is the lowest speed at which *any* mode's
damping crosses zero; the crossing of the wheelset-kinematic / bogie-yaw / bogie-lateral modes
alone is kept as ``*_hunting_mps``. For worn S1002 with the Polach 2005 wet set the first mode
to grow is a 1.03 Hz car-body upper sway at 19.67 m/s; the old filter gave 35.22 m/s (red on
it). Excluded: only eigenvalues zero by construction (K singular), none for this vehicle.
"""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from exurail.modelfile import load_model
from exurail.scenarios.modes import (vehicle_contact_model, vehicle_critical_speed_of,
                                     vehicle_hunting_critical_speed)
from exurail.scenarios.run import build_method, build_track
from exurail.scenarios.vehicle_stability import polach_creep_scales, vehicle_critical_speed
from exurail.vehicle.modes import linear_vehicle

ROOT = Path(__file__).resolve().parents[1]
VEHICLE = ROOT / "models" / "manchester_vehicle"


@pytest.fixture(scope="module")
def worn():
    m = load_model(VEHICLE)
    track = build_track(m, "worn")
    return m, track, build_method("lut", track, m)


def _lv(model, meth):
    sc = polach_creep_scales(model)
    lm = vehicle_contact_model(model, meth, 0.003)
    return linear_vehicle(model.vehicle, replace(lm, **{c: getattr(lm, c) * f
                                                        for c, f in sc.items()}))


def test_worn_wet_linear_speed_is_the_first_growing_mode_of_any_label(worn):
    m, track, meth = worn
    doc = vehicle_critical_speed(m.set(["polach=wet"]), track, meth, 0.003, linear_only=True,
                                 progress=False)
    v = doc["linear_polach2005_mps"]
    assert v == pytest.approx(19.67, abs=0.05)            # the old filter: 35.22 m/s
    assert doc["linear_polach2005_mode"] == "car body upper sway"
    assert doc["linear_polach2005_frequency_Hz"] == pytest.approx(1.03, abs=0.02)
    assert doc["linear_polach2005_hunting_mps"] == pytest.approx(35.22, abs=0.05)
    assert doc["linear_polach2005_hunting_mode"] == "wheelset kinematic"
    assert doc["linear_polach2005_zero_eigenvalues_excluded"] == 0
    lv = _lv(m.set(["polach=wet"]), meth)
    # no eigenvalue of any kind grows below it, one grows just above
    for s in np.geomspace(0.5, 0.99 * v, 40):
        assert lv.eigenvalues(s)[0].real < 0, s
    assert lv.eigenvalues(1.01 * v)[0].real > 0
    # Kalker's linear_mps is the hunting mode's (both crossings the same)
    assert doc["linear_mps"] == pytest.approx(doc["linear_hunting_mps"], rel=1e-9)
    assert doc["linear_mode"] == "wheelset kinematic"


@pytest.mark.parametrize("profile", ["new", "worn"])
@pytest.mark.parametrize("sets", [[], ["polach=dry"], ["polach=wet"]])
def test_no_mode_grows_at_low_speed_and_none_is_zero(profile, sets, worn):
    """At 0.5 m/s (the scan's start) every eigenvalue decays (no passive-suspension mode is
    unstable, no numerically zero rigid-body eigenvalue): nothing to exclude."""
    m = load_model(VEHICLE)
    meth = worn[2] if profile == "worn" else build_method("lut", build_track(m, "new"), m)
    lv = _lv(m.set(sets), meth)
    ev = lv.eigenvalues(0.5)
    assert ev[0].real < -0.02
    assert np.min(np.abs(ev)) > 0.1
    assert lv.zero_eigenvalue_count(0.5) == 0
    assert lv.least_damped_eigenvalue(0.5) == pytest.approx(complex(ev[0].real,
                                                                    abs(ev[0].imag)))


def test_an_eigenvalue_zero_by_construction_is_excluded(worn):
    """Conicity, gravitational stiffness, spin and roll slope 0: the whole vehicle's lateral
    translation is unrestrained (K singular), lambda = 0 exactly; its computed real part is
    rounding noise and must not make a critical speed."""
    m, _t, meth = worn
    lm = vehicle_contact_model(m, meth, 0.003)
    lm0 = replace(lm, conicity=0.0, gravitational_stiffness=0.0, f23=0.0, roll_slope=0.0)
    lv = linear_vehicle(m.vehicle, lm0)
    ev = lv.eigenvalues(30.0)
    near = np.sort(np.abs(ev))
    # a double zero (the creep damping does not act across the free translation): rounding
    # splits it into a pair +-3e-6 j whose real part came out +7e-11 1/s
    assert near[1] < 1e-4 < 1e-2 < near[2]
    assert lv.zero_eigenvalue_count(30.0) == 2
    lam = lv.least_damped_eigenvalue(30.0)
    assert abs(lam) > 1e-3 and lam.real < 0
    cs = vehicle_critical_speed_of(lv)
    assert cs.speed is None                       # stable: no kinematic oscillation at lambda 0
    assert vehicle_hunting_critical_speed(lv).speed is None
