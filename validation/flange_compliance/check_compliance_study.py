"""compliance_study.py's cheapest case, run again and compared with the committed JSON.

The case (``compliance_study.quick_case``): the energy check's run shortened to 0.1 s at
h = 3 ms (friction 0, spectral radius 1, alpha = 0, LUT new S1002 with ``flange_compliance =
hertz``, ideal track, 5 m/s, y0 = 6 mm), about 2 s of CPU once the kernels are cached. It must
reproduce the ``quick`` section of ``compliance_study.json`` (written by the script from the
same function), so that the JSON is what the committed code gives; a change of the compliant
contact, the element or the script's energy bookkeeping moves these numbers (then rerun
``compliance_study.py --only quick`` and say why in the commit). The tolerance 1e-6 relative
allows round-off of another BLAS, not a model change.

Checked red (2026-12-17): with the quick case's duration 0.1 -> 0.099 s, and with
GAP_MASS_SHARE 1e-4 -> 2e-4 in exurail/mbs/contact_flight.py, the test fails (see the commit)."""

import json
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import compliance_study as S  # noqa: E402

KEYS = ("steps", "t_end_s", "energy_exchanged_J", "max_abs_drift_J", "final_drift_J",
        "max_elastic_J")


def test_quick_case_reproduces_the_json():
    doc = json.loads(S.OUT.read_text())["quick"]
    r = S.run_energy(S.quick_case())
    assert r["status"] == "complete", r["message"]
    assert r["case"] == doc["case"]
    for k in KEYS:
        assert r[k] == pytest.approx(doc[k], rel=1e-6, abs=1e-9), k
    for k in ("y_range_mm", "min_N_N", "max_N_N"):
        assert r[k] == pytest.approx(doc[k], rel=1e-6, abs=1e-9), k
    # the bookkeeping: the series' drift is E - E(0), zero at the start; the elastic energy
    # of the Hertz law is there from t = 0 (the static approach) and positive
    assert r["series"]["drift_J"][0] == 0.0
    assert min(r["series"]["elastic_J"]) > 0.0
