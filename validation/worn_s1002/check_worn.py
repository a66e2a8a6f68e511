"""The synthetic worn S1002: a CALIBRATION to the source study's three figures, plus checks of
quantities it was not tuned to.

``tune.py`` fits the profile's four parameters so that exurail's contact search reproduces the
source study's three figures; reproducing them is therefore a calibration, not a validation
(test_calibration_target_reproduced only guards against the profile or the contact search
drifting away from the calibration). The other tests check what the calibration did not fit,
with tolerances fixed before computing (README.md):

* wear only removes material: with the same wheel centre, the worn radius never exceeds the
  new one (1 um numerical tolerance), on the part of the wheel that meets the rail (flange tip
  to field side) and, as a known deviation, not on the flange back;
* the in-service limits of a wheel that has run (TSI LOC&PAS / EN 15313, wheels >= 840 mm):
  flange height <= 36 mm, flange thickness 22 ... 33 mm, qR >= 6.5 mm;
* flange contact by the other usual definitions (onset of two-point contact, contact angle
  past 0.5 rad) lies within the same 10 % of "about 8 mm" as the calibrated definition.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))
from tune import TARGET, figures  # noqa: E402

from exurail.geometry.contact_search import contact_search  # noqa: E402
from exurail.geometry.profiles import (WORN_S1002, s1002_function_mm,  # noqa: E402
                                       s1002_shape_figures, s1002_worn, worn_s1002_function)
from exurail.geometry.placement import WheelsetTrack  # noqa: E402

#: the rail-facing part of the wheel starts at the new flange's tip [m]
Y = np.arange(-0.070 + WORN_S1002["flange_wear"], 0.060, 1e-5)
WEAR_TOL = 1e-6


@pytest.fixture(scope="module")
def worn_figures():
    return figures(WORN_S1002)


@pytest.mark.parametrize("key", list(TARGET))
def test_calibration_target_reproduced(worn_figures, key):
    """Calibrated, not validated: tune.py fitted exactly these three figures."""
    assert worn_figures[key] == pytest.approx(TARGET[key], rel=0.10)


def _added_material():
    """Radius of the worn wheel minus the new one's [m], same wheel centre (positive = added)."""
    new = s1002_function_mm(Y * 1e3) * 1e-3
    return new, worn_s1002_function(Y, **WORN_S1002) - new


def test_wear_only_removes_material_where_the_rail_meets_the_wheel():
    new, added = _added_material()
    rail_side = Y >= Y[np.argmax(new)]           # from the new flange's tip to the field side
    print(f"largest material added, tip to field side: {added[rail_side].max() * 1e3:.4f} mm; "
          f"largest removed {-added.min() * 1e3:.2f} mm")
    assert added[rail_side].max() <= WEAR_TOL


@pytest.mark.xfail(strict=True, reason="the flange is shifted towards its back, not thinned on "
                   "its face: up to 2.9 mm of material appears on the flange back (y' < -56 mm, "
                   "never in contact with the running rail); see README.md")
def test_wear_only_removes_material_on_the_whole_wheel():
    _, added = _added_material()
    assert added.max() <= WEAR_TOL, f"{added.max() * 1e3:.2f} mm added at {Y[added.argmax()]}"


def test_in_service_limits_of_a_worn_wheel():
    f = s1002_shape_figures(s1002_worn())
    sh, sd, qr = (f[k] * 1e3 for k in ("flange_height_m", "flange_thickness_m", "qr_m"))
    print(f"Sh {sh:.2f} mm, Sd {sd:.2f} mm, qR {qr:.2f} mm")
    assert sh <= 36.0
    assert 22.0 <= sd <= 33.0
    assert qr >= 6.5


@pytest.mark.parametrize("definition", ["two-point contact", "contact angle > 0.5 rad"])
def test_flange_contact_by_other_definitions(definition):
    track = WheelsetTrack(wheel_left=s1002_worn())
    y = np.arange(0.0, 0.012, 5e-6)
    c = contact_search(track, y, 0.0)
    hit = c["two_point_left"] > 0 if definition == "two-point contact" else \
        c["delta_left_rad"] > 0.5
    assert hit.any()
    yf = float(y[np.argmax(hit)])
    print(f"{definition}: flange contact from y' = {yf * 1e3:.3f} mm")
    assert yf == pytest.approx(TARGET["flange_contact_m"], rel=0.10)
