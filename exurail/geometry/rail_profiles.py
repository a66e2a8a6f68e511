"""Rail profiles: the 60E1 (UIC60) head from its arc construction (R300, R80, R13 and the 1:20
flank; EN 13674-1, the GENSYS construction) and a rail head of one circular arc for validation.
Each returns a :class:`~exurail.geometry.profiles.Profile` in metres, ``y`` from the head
centre, ``z`` up with the top of rail at 0.
"""

from __future__ import annotations

import numpy as np

from .profile_checks import RAIL
from .profile_spline import Profile


# 60E1 / UIC60 rail head (GENSYS construction, DATA.md section 2)
def uic60_construction() -> dict:
    """Centres and end points of the 60E1 head arcs (R300, R80, R13) and the 1:20 flank.

    Re-derived from the published radii and breakpoint widths (tangent-continuous construction).

    Returns
    -------
    dict
        ``r`` (the radii [mm]), ``centres`` ((x, depth) of each arc centre [mm], x lateral from
        the rail centreline, depth below the crown apex, positive down), ``angles`` (end angles
        [rad]) and the breakpoints [mm]

    References
    ----------
    EN 13674-1 (60E1); the construction of the GENSYS manual, "Creation of a rail profile from a
    drawing" (UIC60).
    """
    r1, r2, r3 = 300.0, 80.0, 13.0
    x1, x2, x3 = 20.456 / 2, 52.053 / 2, 72.000 / 2
    c1 = (0.0, r1)
    fi1 = np.arcsin(x1 / r1)
    c2 = ((r1 - r2) * np.sin(fi1), c1[1] - (r1 - r2) * np.cos(fi1))
    fi2 = np.arcsin((x2 - c2[0]) / r2)
    c3 = (c2[0] + (r2 - r3) * np.sin(fi2), c2[1] - (r2 - r3) * np.cos(fi2))
    fi3 = np.arcsin((x3 - c3[0]) / r3)
    flank0 = (c3[0] + r3 * np.sin(fi3), c3[1] - r3 * np.cos(fi3))
    return dict(r=(r1, r2, r3), centres=(c1, c2, c3), angles=(fi1, fi2, fi3),
                breaks=(x1, x2, x3), flank_start=flank0)


def uic60_depth_mm(x_mm):
    """Depth of the 60E1 head below its crown apex.

    Parameters
    ----------
    x_mm : float or array_like
        lateral coordinate from the rail centreline [mm], ``|x| <= 38``

    Returns
    -------
    ndarray
        depth below the crown apex [mm], positive down

    References
    ----------
    EN 13674-1 (60E1); GENSYS manual, "Creation of a rail profile from a drawing".
    """
    c = uic60_construction()
    (r1, r2, r3), (c1, c2, c3) = c["r"], c["centres"]
    x1, x2, _ = c["breaks"]
    fx, fd = c["flank_start"]
    ax = np.abs(np.asarray(x_mm, dtype=float))
    d = np.where(ax <= x1, c1[1] - np.sqrt(np.maximum(r1**2 - ax**2, 0)), np.nan)
    d = np.where((ax > x1) & (ax <= x2), c2[1] - np.sqrt(np.maximum(r2**2 - (ax - c2[0])**2, 0)), d)
    d = np.where((ax > x2) & (ax <= fx), c3[1] - np.sqrt(np.maximum(r3**2 - (ax - c3[0])**2, 0)), d)
    d = np.where(ax > fx, fd + 20.0 * (ax - fx), d)
    return d


def uic60(depth: float = 0.040) -> Profile:
    """The 60E1 (UIC60) rail head, uninclined, from the crown down the flanks.

    Points are dense in arc length (the R13 gauge corners are sampled by angle), so the gauge
    point 14 mm down is located accurately.

    Parameters
    ----------
    depth : float
        how far down the flanks the profile reaches [m]

    Returns
    -------
    Profile
        the rail profile, ``y`` from the head centre, ``z`` up with the top of rail at 0

    References
    ----------
    EN 13674-1 (60E1); the arc construction of the GENSYS manual, "Creation of a rail profile
    from a drawing" (R300, R80, R13, 1:20 flank).
    """
    c = uic60_construction()
    (_r1, _r2, r3), (_c1, _c2, c3) = c["r"], c["centres"]
    x2 = c["breaks"][1]
    fx, fd = c["flank_start"]
    xa = np.arange(0.0, x2, 0.05)                      # crown and R80 by x
    a0 = np.arcsin((x2 - c3[0]) / r3)
    ang = np.linspace(a0, c["angles"][2], 400)[1:]     # R13 corner by angle
    xb = c3[0] + r3 * np.sin(ang)
    dmax = depth * 1e3
    dc = np.arange(fd + 0.25, dmax + 1e-9, 0.25)        # flank by depth
    xc = fx + (dc - fd) / 20.0
    xh = np.concatenate([xa, xb, xc])
    dh = np.concatenate([uic60_depth_mm(xa), c3[1] - np.sqrt(r3**2 - (xb - c3[0])**2), dc])
    x = np.concatenate([-xh[:0:-1], xh])
    d = np.concatenate([dh[:0:-1], dh])
    return Profile(RAIL, x * 1e-3, -d * 1e-3, name="60E1 (UIC60)",
                   source="analytic 60E1 (GENSYS arc construction; EN 13674-1)")


def circular_rail(radius: float, half_width: float = 0.030, step: float = 1e-4) -> Profile:
    """A rail head that is one circular arc of ``radius``, top at ``y = 0``.

    Parameters
    ----------
    radius : float
        arc radius [m]
    half_width : float
        lateral extent on either side of the top [m]
    step : float
        sampling step [m]

    Returns
    -------
    Profile
        the rail profile
    """
    y = np.arange(-half_width, half_width + 1e-12, step)
    return Profile(RAIL, y, -(radius - np.sqrt(radius**2 - y**2)), name=f"circular rail R{radius:g}",
                   source="analytic arc")
