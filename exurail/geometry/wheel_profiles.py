"""Wheel profiles: the analytic S1002 (Netter's definition of EN 13715), the synthetic worn
S1002 (a calibration, ``validation/worn_s1002``), a pure cone for validation, and the flange
figures Sh, Sd and qR of a wheel profile (EN 15313). Each returns a
:class:`~exurail.geometry.profiles.Profile` in metres, ``y`` from the taping line, negative
towards the flange.
"""

from __future__ import annotations

import numpy as np

from ..errors import ProfileError
from .profile_checks import WHEEL
from .profile_spline import Profile


# S1002 (EN 13715 / UIC 510-2), analytic definition by H. Netter (DLR), see DATA.md section 1.1
_S1002 = dict(
    AA=1.364323640, BA=0.066666667,
    AB=0.0, BB=3.358537058e-02, CB=1.565681624e-03, DB=2.810427944e-05, EB=5.844240864e-08,
    FB=1.562379023e-08, GB=5.309217349e-15, HB=5.957839843e-12, IB=2.646656573e-13,
    AC=4.320221063e+03, BC=1.038384026e+03, CC=1.065501873e+02, DC=6.051367875,
    EC=2.054332446e-01, FC=4.169739389e-03, GC=4.687195829e-05, HC=2.252755540e-07,
    AD=16.446, BD=13.0, CD=26.210665,
    AE=93.576667419, BE=2.747477419,
    AF=8.834924130, BF=20.0, CF=58.558326413,
    AG=16.0, BG=12.0, CG=55.0,
    AH=9.519259302, BH=20.5, CH=49.5,
)
#: Section breakpoints of S1002 in mm (from the field side to the flange back).
S1002_BREAKPOINTS_MM = (60.0, 32.15796, -26.0, -35.0, -38.426669071, -39.764473993,
                        -49.662510381, -62.764705882, -70.0)


def s1002_function_mm(s_mm):
    """Radius increase F(S) of the S1002 wheel over the taping line (Netter's 8-section definition).

    Parameters
    ----------
    s_mm : float or array_like
        lateral coordinate S from the taping line [mm], negative towards the flange (-70 ... +60)

    Returns
    -------
    ndarray
        radius increase F(S) [mm] (the flange has F > 0)

    References
    ----------
    EN 13715 / UIC 510-2 (S1002); the analytic definition by H. Netter (DLR Oberpfaffenhofen), in
    public copies (the same definition is said to be reproduced in Shabana, Zaazaa & Sugiyama,
    *Railroad Vehicle Dynamics*, CRC 2008; not checked against the book).
    """
    c = _S1002
    s = np.asarray(s_mm, dtype=float)
    out = np.full(s.shape, np.nan)
    bp = S1002_BREAKPOINTS_MM
    sec = [
        (bp[1], bp[0], lambda x: c["AA"] - c["BA"] * x),
        (bp[2], bp[1], lambda x: (c["AB"] - c["BB"] * x + c["CB"] * x**2 - c["DB"] * x**3
                                  + c["EB"] * x**4 - c["FB"] * x**5 + c["GB"] * x**6
                                  - c["HB"] * x**7 + c["IB"] * x**8)),
        (bp[3], bp[2], lambda x: (-c["AC"] - c["BC"] * x - c["CC"] * x**2 - c["DC"] * x**3
                                  - c["EC"] * x**4 - c["FC"] * x**5 - c["GC"] * x**6
                                  - c["HC"] * x**7)),
        (bp[4], bp[3], lambda x: c["AD"] - np.sqrt(np.maximum(c["BD"]**2 - (x + c["CD"])**2, 0))),
        (bp[5], bp[4], lambda x: -c["AE"] - c["BE"] * x),
        (bp[6], bp[5], lambda x: c["AF"] + np.sqrt(np.maximum(c["BF"]**2 - (x + c["CF"])**2, 0))),
        (bp[7], bp[6], lambda x: c["AG"] + np.sqrt(np.maximum(c["BG"]**2 - (x + c["CG"])**2, 0))),
        (bp[8], bp[7], lambda x: c["AH"] + np.sqrt(np.maximum(c["BH"]**2 - (x + c["CH"])**2, 0))),
    ]
    for lo, hi, f in sec:
        m = (s >= lo) & (s <= hi) & np.isnan(out)
        if m.any():
            out[m] = f(s[m])
    return out


def s1002(step: float = 5e-5) -> Profile:
    """The new S1002 wheel profile (flange height 28 mm, flange thickness 32.5 mm, qR 10.8 mm).

    Sampled from the flange back (-70 mm) to the field side (+60 mm).

    Parameters
    ----------
    step : float
        sampling step [m]

    Returns
    -------
    Profile
        the wheel profile, ``y`` from the taping line (negative towards the flange)

    References
    ----------
    EN 13715 / UIC 510-2; H. Netter's (DLR Oberpfaffenhofen) analytic 8-section definition, in
    public copies (:func:`s1002_function_mm`).
    """
    s_mm = np.arange(-70.0, 60.0 + 1e-9, step * 1e3)
    return Profile(WHEEL, s_mm * 1e-3, s1002_function_mm(s_mm) * 1e-3, name="S1002 (new)",
                   source="analytic S1002 (Netter, DLR; EN 13715)")


# Synthetic worn S1002 (MODEL.md section 4)
#: Parameters of the synthetic worn S1002, in metres. Tuned so that exurail's own contact search
#: on 60E1 1/40, gauge 1.435 m, reproduces the source study's worn-profile figures (flange
#: contact at about 8 mm, equivalent conicity about 0.174 and contact angle about 0.128 rad at
#: 3 mm); the check is ``validation/worn_s1002``.
WORN_S1002 = dict(
    hollow_depth=1.117e-3,    # tread hollow: depth at its centre
    hollow_centre=6.45e-3,    # ... centre, lateral from the taping line (field side positive)
    hollow_width=13.195e-3,   # ... Gaussian half-width
    flange_wear=1.70e-3,      # flange face thinning (lateral shift of the flange towards its back)
    flange_wear_start=-20.0e-3,  # the shift fades in between this y ...
    flange_wear_full=-34.0e-3,   # ... and this y (smooth cubic step)
)


def worn_s1002_function(y, hollow_depth, hollow_centre, hollow_width, flange_wear,
                        flange_wear_start, flange_wear_full):
    """Radius increase of the synthetic worn S1002 at lateral position ``y``.

    ``F_worn(y) = F_new(y + t_f * w(y)) - h * exp(-((y - y_h) / w_h)^2)``

    * tread hollow: a Gaussian groove of depth ``h`` centred at ``y_h`` with half-width ``w_h``;
    * flange wear: the flange is moved towards the flange back by ``t_f`` (material removed from
      the flange face), ``w(y)`` a smooth cubic step from 0 at ``flange_wear_start`` to 1 at
      ``flange_wear_full``; the flange back keeps its place because ``F_new`` is sampled
      from the moved coordinate only on the flange side.

    Parameters
    ----------
    y : float or array_like
        lateral coordinate from the taping line [m], negative towards the flange
    hollow_depth : float
        depth of the tread hollow h [m]
    hollow_centre : float
        lateral position of the hollow's centre y_h [m]
    hollow_width : float
        Gaussian half-width of the hollow w_h [m]
    flange_wear : float
        thinning of the flange face t_f [m]
    flange_wear_start, flange_wear_full : float
        the lateral positions [m] between which the flange shift fades in (0 to 1)

    Returns
    -------
    ndarray
        radius increase over the taping line [m]
    """
    y = np.asarray(y, dtype=float)
    t = np.clip((flange_wear_start - y) / (flange_wear_start - flange_wear_full), 0.0, 1.0)
    w = t * t * (3.0 - 2.0 * t)
    s_new = y + flange_wear * w
    f = s1002_function_mm(np.clip(s_new, -0.070, 0.060) * 1e3) * 1e-3
    return f - hollow_depth * np.exp(-((y - hollow_centre) / hollow_width) ** 2)


def s1002_worn(step: float = 5e-5, **params) -> Profile:
    """The synthetic worn S1002 (see :func:`worn_s1002_function` and :data:`WORN_S1002`).

    A calibration: its parameters are tuned so that exurail's contact search reproduces the source
    study's worn-profile figures (``validation/worn_s1002``).

    Parameters
    ----------
    step : float
        sampling step [m]
    **params : float
        overrides of the :data:`WORN_S1002` parameters [m]

    Returns
    -------
    Profile
        the worn wheel profile
    """
    p = dict(WORN_S1002)
    unknown = set(params) - set(p)
    if unknown:
        raise ProfileError(f"unknown worn-S1002 parameter(s) {sorted(unknown)}; "
                           f"known: {sorted(p)}")
    p.update(params)
    y = np.arange(-0.070 + p["flange_wear"], 0.060 + 1e-12, step)
    z = worn_s1002_function(y, **p)
    z = z - worn_s1002_function(np.array([0.0]), **p)[0]  # taping line at z = 0
    return Profile(WHEEL, y, z, name="S1002 (worn, synthetic)",
                   source="synthetic worn S1002 (exurail.geometry.profiles.worn_s1002_function)")


# Simple shapes for validation
def conical_wheel(conicity: float, width: float = 0.12, step: float = 1e-4) -> Profile:
    """A pure cone without flange: radius increase ``-conicity * y`` (larger towards y < 0).

    Parameters
    ----------
    conicity : float
        cone slope lambda [-]
    width : float
        width of the profile, centred on the taping line [m]
    step : float
        sampling step [m]

    Returns
    -------
    Profile
        the conical wheel profile
    """
    y = np.arange(-width / 2, width / 2 + 1e-12, step)
    return Profile(WHEEL, y, -conicity * y, name=f"cone {conicity:g}", source="analytic cone")


def s1002_shape_figures(profile: Profile) -> dict:
    """Flange height Sh, flange thickness Sd and qR of a wheel profile (EN 15313 style).

    Sh: flange tip height over the taping line. Sd: lateral distance from the flange back (the
    profile's flange-side end) to the flange face point 10 mm above the taping line. qR: lateral
    distance between the flange face points 2 mm below the flange tip and 10 mm above the
    taping line.

    Parameters
    ----------
    profile : Profile
        a wheel profile

    Returns
    -------
    dict
        ``flange_height_m``, ``flange_thickness_m``, ``qr_m`` [m]

    References
    ----------
    EN 15313 (in-service wheelset dimensions: Sh, Sd, qR).
    """
    y = np.linspace(profile.y[0], 0.0, 140001)
    z = np.interp(y, profile.y, profile.z)
    i_tip = int(np.argmax(z))
    sh = float(z[i_tip])
    face_y, face_z = y[i_tip:], z[i_tip:]          # from the tip towards the tread: decreasing z

    def face_at(h):
        return float(np.interp(h, face_z[::-1], face_y[::-1]))

    y10 = face_at(0.010)
    sd = y10 - float(profile.y[0])
    qr = y10 - face_at(sh - 0.002)
    return {"flange_height_m": sh, "flange_thickness_m": sd, "qr_m": qr}
