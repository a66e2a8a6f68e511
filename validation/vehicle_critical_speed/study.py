"""The expensive study of validation/vehicle_critical_speed (not run in CI): the Manchester
vehicle's linear and non-linear critical speed for new and worn S1002, LUT and reference, the
sensitivity to the friction coefficient and to the Polach 2005 dry / wet sets, a run length
check (runs twice as long) and a disturbance check (8 mm). Writes ``study.json`` and one folder
of figures per case into ``figures/`` (or the folder given).

    .venv/bin/python validation/vehicle_critical_speed/study.py [OUT] [CASE ...]
"""

import json
import sys
import time
from pathlib import Path

from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track
from exurail.scenarios.vehicle_stability import vehicle_critical_speed

HERE = Path(__file__).resolve().parent
MODEL = HERE.parents[1] / "models" / "manchester_vehicle"

#: case -> (method, profile, --set overrides, keyword arguments of the search)
EN = {"en14363_tolerance": 1.0}
CASES = {
    "new_lut": ("lut", "new", [], EN),
    "worn_lut": ("lut", "worn", [], EN),
    "new_lut_mu0.2": ("lut", "new", ["friction=0.2"], EN),
    "new_lut_mu0.3": ("lut", "new", ["friction=0.3"], EN),
    "new_lut_dry": ("lut", "new", ["polach=dry"], EN),
    "new_lut_wet": ("lut", "new", ["polach=wet"], EN),
    "new_lut_6s": ("lut", "new", [], {"duration": 6.0}),
    "new_lut_8mm": ("lut", "new", [], {"y_d": 0.008}),
    "new_reference": ("reference", "new", [], {"tolerance": 1.0, "v_range": (56.0, 88.0)}),
    "worn_reference": ("reference", "worn", [], {"tolerance": 1.0, "v_range": (58.0, 92.0)}),
    "worn_lut_dry": ("lut", "worn", ["polach=dry"], EN),
    "worn_lut_wet": ("lut", "worn", ["polach=wet"], EN),
    "new_lut_mu0.5": ("lut", "new", ["friction=0.5"], EN),
}


def run_case(name, out):
    meth, prof, sets, kw = CASES[name]
    model = load_model(MODEL).set(sets)
    track = build_track(model, prof)
    method = build_method(meth, track, model)
    lin = build_method("lut", track, model) if meth == "reference" else None
    t0 = time.perf_counter()
    doc = vehicle_critical_speed(model, track, method, 0.003, linear_method=lin,
                                 out_dir=out / name, **kw)
    doc["case_wall_s"] = time.perf_counter() - t0
    doc["profile"], doc["sets"] = prof, sets
    doc.pop("modes_over_speed", None)
    return doc


def main(argv):
    out = Path(argv[0]) if argv else HERE / "figures"
    names = argv[1:] or list(CASES)
    path = out / "study.json"
    res = json.loads(path.read_text()) if path.exists() else {}
    for k, name in enumerate(names, 1):
        sys.stderr.write(f"=== [{k}/{len(names)}] case {name}\n")
        doc = run_case(name, out)
        res[name] = doc
        sys.stderr.write(f"=== {name}: linear {doc['linear_mps']:.3f} m/s, non-linear "
                         f"{doc['nonlinear_mps']}, {len(doc.get('nonlinear_runs', []))} runs, "
                         f"{doc['case_wall_s']:.0f} s\n")
        out.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(res, indent=1, default=float))


if __name__ == "__main__":
    main(sys.argv[1:])
