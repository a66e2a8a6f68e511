"""How the parameters of the synthetic worn S1002 (exurail.geometry.profiles.WORN_S1002) were chosen.

The source study's worn S1002 on 60E1 1/40 (gauge 1.435 m) had flange contact at about 8 mm
lateral displacement, an equivalent conicity of about 0.174 at 3 mm amplitude and a contact
angle of about 0.128 rad at 3 mm. No measurement of that wheel is public, so exurail shapes a
synthetic worn profile (tread hollow + flange-face wear, see worn_s1002_function) and tunes its
parameters by Nelder-Mead so that exurail's own contact search reproduces the three figures.
Run:  python validation/worn_s1002/tune.py   (about a minute). The check is check.py beside it.
"""

import numpy as np
from scipy.optimize import minimize

from exurail.geometry.conicity import conicity_of_track
from exurail.geometry.profiles import WORN_S1002, s1002_worn
from exurail.geometry.placement import WheelsetTrack

TARGET = {"flange_contact_m": 0.008, "conicity_3mm": 0.174, "delta_3mm_rad": 0.128}
FLANGE_ANGLE = 1.0  # rad: contact on the flange flank


def figures(params):
    track = WheelsetTrack(wheel_left=s1002_worn(**params))
    lam, (y, res) = conicity_of_track(track, 0.003, y_max=0.012)
    i3 = np.argmin(np.abs(y - 0.003))
    on_flange = (y > 0) & (res["delta_left_rad"] > FLANGE_ANGLE)
    yf = float(y[np.argmax(on_flange)]) if on_flange.any() else np.inf
    return {"flange_contact_m": yf, "conicity_3mm": float(lam),
            "delta_3mm_rad": float(res["delta_left_rad"][i3])}


def main():
    keys = ["hollow_depth", "hollow_centre", "hollow_width", "flange_wear"]
    x0 = np.array([WORN_S1002[k] for k in keys])

    def cost(x):
        p = dict(WORN_S1002, **dict(zip(keys, x)))
        if p["hollow_depth"] < 0 or p["hollow_width"] < 2e-3 or p["flange_wear"] < 0:
            return 1e3
        try:
            f = figures(p)
        except Exception:
            return 1e3
        return sum(((f[k] - TARGET[k]) / TARGET[k]) ** 2 for k in TARGET)

    res = minimize(cost, x0, method="Nelder-Mead",
                   options={"xatol": 1e-5, "fatol": 1e-6, "maxiter": 200, "disp": True})
    best = dict(WORN_S1002, **dict(zip(keys, res.x)))
    print({k: round(float(v), 6) for k, v in best.items()})
    print(figures(best))


if __name__ == "__main__":
    main()
