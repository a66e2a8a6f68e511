"""Bogie steady curving in R 3000 m (MODEL.md §19): the vehicle's wheelsets against the linear
two-axle bogie solution with the car body's secondary yaw restraint, and with Polach at small
creepage (README.md beside this file: reference, source, tolerance)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE))
from bogie_closed_form import (bogie_steady_curving, elastic_bogie_closed_form,  # noqa: E402
                               polach_bogie_steady_curving)
from vehicle_curve_runs import CURVE_DISTANCE, _arc, _vehicle_run  # noqa: E402


def _bogie_r3000(extra):
    """The R 3000 m bogie case (balanced cant, 30 m/s, conicity with constant contact angles,
    the settings ``extra`` added): per bogie the measured means in the arc ``(y_lead, aoa_lead,
    y_trail, aoa_trail)``, MODEL.md §19's closed form (free frame; Kalker's f11, f22 at the
    static load), the linear solution with ks (Kalker) and the same with Polach's small-creepage
    coefficients (:func:`polach_bogie_steady_curving`); printed."""
    from exurail.methods.stability import creep_coefficients_at_centre
    R, V = 3000.0, 30.0
    h = 1.5 * math.sin(math.atan(V * V / (9.81 * R)))          # balanced: V^2 kappa = g tan phi
    m, meth, r = _vehicle_run([f"speed_mps={V}", f"curve_radius_m={R}", f"cant_m={h!r}",
                               "tangent_m=50", "transition_m=50", "arc_m=200",
                               CURVE_DISTANCE, "irregularities=none",
                               "conicity_contact_angles=constant"] + list(extra), "conicity")
    veh = m.vehicle
    r0, b0, lam = meth.track.r0_left, meth.track.b0, float(meth.params[2])
    f11, f22, _g, _det = creep_coefficients_at_centre(meth, 2 * veh.static_wheel_load_N(),
                                                      m["young_Pa"], m["poisson"])
    a = veh.bogie_frame.semi_wheelbase_m
    ky = 2 * veh.primary.stiffness_y_Npm
    kpsi = veh.primary.yaw_stiffness_Nmprad()
    sec = veh.secondary
    ks = 2 * sec.stiffness_x_Npm * sec.lateral_semi_spacing_m ** 2 + 2 * sec.yaw_stiffness_Nmprad
    d = r.data
    arc = _arc(d)
    cf = elastic_bogie_closed_form(a, R, b0, r0, lam, f11, f22, ky, kpsi)
    free = bogie_steady_curving(a, R, b0, r0, lam, f11, f22, ky, kpsi, 0.0, 0.0)
    # the linear model without the secondary is the closed form (the test's own model checked)
    assert np.allclose(free, cf, rtol=1e-9, atol=0.0)
    print(f"R3000 balanced (h {h * 1e3:.2f} mm), {' '.join(extra)} mu {m['friction']:g}: lambda "
          f"{lam:.4f}, f11 {f11:.4g} N, f22 {f22:.4g} N, ky {ky:.4g} N/m, kpsi {kpsi:.4g} N m/rad, "
          f"ks {ks:.4g} N m/rad")
    print(f"  closed form (free frame): y {cf[0] * 1e3:.4f} / {cf[2] * 1e3:.4f} mm, "
          f"aoa {cf[1] * 1e3:.4f} / {cf[3] * 1e3:.4f} mrad")
    out = []
    for bogie, xb in ((0, veh.bogie_x_m[0]), (1, veh.bogie_x_m[1])):
        lin = bogie_steady_curving(a, R, b0, r0, lam, f11, f22, ky, kpsi, ks, xb)
        pol, fp = polach_bogie_steady_curving(a, R, b0, r0, lam, f11, f22, ky, kpsi, ks, xb)
        i, j = 2 * bogie + 1, 2 * bogie + 2
        meas = tuple(float(np.mean(d[k][arc])) for k in (f"y_{i}_m", f"aoa_{i}_rad",
                                                          f"y_{j}_m", f"aoa_{j}_rad"))
        y_l, a_l, y_t, a_t = meas
        print(f"  bogie {bogie + 1} (x {xb:+g} m): linear with ks: y {lin[0] * 1e3:.4f} / "
              f"{lin[2] * 1e3:.4f} mm, aoa {lin[1] * 1e3:.4f} / {lin[3] * 1e3:.4f} mrad; "
              f"exurail: y {y_l * 1e3:.4f} / {y_t * 1e3:.4f} mm "
              f"({(y_l / lin[0] - 1) * 100:+.2f} / {(y_t / lin[2] - 1) * 100:+.2f} %), aoa "
              f"{a_l * 1e3:.4f} / {a_t * 1e3:.4f} mrad ({(a_l / cf[1] - 1) * 100:+.2f} / "
              f"{(a_t / cf[3] - 1) * 100:+.2f} % of the closed form)")
        print(f"    Polach's small-creepage coefficients {fp[0]:.4g} / {fp[1]:.4g} N: y "
              f"{pol[0] * 1e3:.4f} / {pol[2] * 1e3:.4f} mm, aoa {pol[1] * 1e3:.4f} / "
              f"{pol[3] * 1e3:.4f} mrad; exurail off by " + " / ".join(
                  f"{(e / q - 1) * 100:+.2f}" for e, q in zip(meas, pol[:4])) + " %")
        out.append((meas, cf, lin, pol))
    return out


def test_bogie_steady_curving_r3000():
    """R 3000 m, balanced cant, 30 m/s, conicity with constant contact angles, with the creep law
    the closed form assumes, Kalker's linear theory (``creep_law = kalker_linear``): each
    bogie's angles of attack within 5 % of MODEL.md §19's elastic-primary closed form (free
    frame) and the wheelsets' lateral positions within 5 % of the linear steady-curving solution
    with the secondary yaw restraint (:func:`bogie_steady_curving`), with exurail's own f11, f22
    at the static wheel load (the issue's check, on the issue's settings otherwise: delta0
    auto, mu 0.4). With Polach's law (the default) the same run is off by up to 44 % (README:
    Polach's combined-creepage coefficient c_jj, not Kalker's f11, f22)."""
    for (y_l, a_l, y_t, a_t), cf, lin, _pol in _bogie_r3000(["creep_law=kalker_linear"]):
        assert a_l == pytest.approx(cf[1], rel=0.05) and a_t == pytest.approx(cf[3], rel=0.05)
        assert y_l == pytest.approx(lin[0], rel=0.05) and y_t == pytest.approx(lin[2], rel=0.05)


def test_bogie_steady_curving_r3000_polach_small_creepage():
    """The same bogie case on the closed form's premise and against exurail's creep law's own
    small-creepage limit (examined after the check above failed): contact angle 0 (no spin from
    the cone: with the auto delta0 0.0898 rad and constant angles each wheel spins at
    sin(delta0)/r0, about 0.2 1/m, opposite on the two wheels, its lateral forces cancelling on
    the wheelset only while creep is linear), mu 1.0 (the schema's upper
    bound; at mu 0.4 the leading wheelset's longitudinal creepage, about 9e-4, is half-way to
    saturation), and the linear solution with Polach's combined-creepage coefficient
    ``sqrt((f11 s_x)^2 + (f22 s_y)^2) / s`` per wheelset (:func:`polach_bogie_steady_curving`)
    instead of Kalker's f11, f22: every angle of attack and lateral position within 5 % (the
    issue's tolerance; what remains at mu 1.0 is saturation, 0.3 % with mu 5 set past the
    schema in an experiment)."""
    for meas, _cf, _lin, pol in _bogie_r3000(["contact_angle_rad=0", "friction=1.0"]):
        for e, q in zip(meas, pol[:4]):
            assert e == pytest.approx(q, rel=0.05)
