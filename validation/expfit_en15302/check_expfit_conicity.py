"""Validation: does each method's rolling-radius difference keep the profile pair's equivalent
conicity? EN 15302's acceptance tolerance at every whole-millimetre amplitude of the tread.

The rule, fixed before any number was computed (README.md):

* amplitudes 1, 2, 3, 4, 5 mm: EN 15302 evaluates 1 ... 7 mm; 6 and 7 mm reach the flange of
  new S1002 on 60E1 1/40 (flange contact from y' = 6.26 mm), beyond the part of the profile the
  exponential fit is built for (the tread);
* reference: the equivalent conicity of the direct contact search's delta_r at ga = 0;
* both profiles, the same harmonic linearisation for reference and method;
* pass: |lambda_method - lambda_search| <= min(0.05, 0.5 lambda_search) (EN 15302 Annex F).

Points that fail are listed in KNOWN with the reason (README.md); they run as xfail, strict
where the miss is far beyond the tolerance, so that a change that fixes them is noticed.
"""

import numpy as np
import pytest

from exurail.geometry.conicity import equivalent_conicity
from exurail.geometry.contact_search import contact_search
from exurail.methods import make_method
from exurail.geometry.profiles import s1002_worn
from exurail.geometry.placement import WheelsetTrack

AMPLITUDES_MM = (1, 2, 3, 4, 5)
PROFILES = ("new", "worn")
METHODS = ("lut", "expfit")
#: (profile, method, amplitude): (reason, strict)
KNOWN = {
    ("new", "expfit", 1): ("the two-parameter exponential r(u) cannot follow new S1002's "
                           "step-like delta_r (contact jumps at +-0.2 mm): too flat at the "
                           "centre", True),
    ("new", "expfit", 2): ("the same: too flat at the centre", True),
    ("new", "expfit", 3): ("the same: too flat at the centre", True),
}
# worn 1 mm was a non-strict xfail (0.0501 against 0.05) until the radius was fitted on the tread
# alone (2026-12-17, expflange: r1 + r2 exp(r3 u) up to flange contact, a flange branch beyond):
# +0.0484, within the tolerance by 0.0016, so no longer listed. New 5 mm passes the same way
# (+0.0484 against 0.05, measured by review 2026-12-17): both sit 0.0016 inside the limit.


@pytest.fixture(scope="module")
def conicities():
    y = np.linspace(-0.008, 0.008, 1601)
    out = {}
    for prof in PROFILES:
        track = WheelsetTrack() if prof == "new" else WheelsetTrack(wheel_left=s1002_worn())
        dr = {"search": contact_search(track, y, 0.0)["dr_m"]}
        for m in METHODS:
            kw = {"y_range": (-0.008, 0.008), "ga_range": (0.0, 0.0)} if m == "lut" else {}
            dr[m] = make_method(m, track, **kw).geometry(y)["dr_m"]
        for a in AMPLITUDES_MM:
            for k, v in dr.items():
                out[prof, k, a] = equivalent_conicity(y, v, a * 1e-3, "harmonic")
    return out


def _cases():
    for prof in PROFILES:
        for m in METHODS:
            for a in AMPLITUDES_MM:
                marks = []
                if (prof, m, a) in KNOWN:
                    reason, strict = KNOWN[prof, m, a]
                    marks = [pytest.mark.xfail(reason=reason, strict=strict)]
                yield pytest.param(prof, m, a, marks=marks, id=f"{prof}-{m}-{a}mm")


@pytest.mark.parametrize("profile,method,amplitude_mm", list(_cases()))
def test_equivalent_conicity_within_en15302_tolerance(conicities, profile, method,
                                                      amplitude_mm):
    ref = conicities[profile, "search", amplitude_mm]
    got = conicities[profile, method, amplitude_mm]
    tol = min(0.05, 0.5 * ref)
    print(f"{profile} {method} {amplitude_mm} mm: {got:.4f} against {ref:.4f} "
          f"(difference {got - ref:+.4f}, tolerance {tol:.4f})")
    assert abs(got - ref) <= tol
