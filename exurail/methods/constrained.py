"""The constraint-based contact methods behind one contract.

Every method turns the wheelset's lateral position relative to the track centre line ``y'`` and
the gauge irregularity ``ga`` into the contact geometry of both sides: rolling radius, contact
angle, contact point relative to the wheelset centre, lateral curvature sum (wheel + rail, for
the Hertz ellipse), and the wheelset's roll and vertical position with their derivatives (so
that ``z`` and roll, and their rates, follow the geometry). Methods are chosen by name:

``lut``
    Lookup tables from the offline contact search (:mod:`exurail.geometry.tables`), interpolated with
    jump handling; curvatures from the table at every query.
``expfit``
    Keck et al. (Mechatronics 73, 2021): ``r(u) = r1 + r2 exp(r3 u)``,
    ``delta(u) = d1 exp(d2 u) + d3 exp(d4 u)`` with ``u = y' - ga/2`` on the left and
    ``u = -y' - ga/2`` on the right, fitted by least squares to the contact search at ``ga = 0``,
    weighted to the tread, up to flange contact; on the flange the search's flank up to its
    steepest angle, then a falling branch of the contact angle (and a rising one of the radius)
    fitted separately and joining continuously; held beyond the search's range
    (:mod:`exurail.geometry.expfit`). Contact angles in the track frame.
``conicity``
    Conical wheels: ``r = r0 + lambda u``; ``lambda`` is the equivalent conicity at 3 mm
    amplitude and ``delta0`` the contact angle at 3 mm, both from exurail's own contact search
    (overridable). Contact angles (model key ``conicity_contact_angles``):

    * ``rolled`` (default): ``delta0`` relative to the wheelset, i.e. ``delta0 + roll`` (left)
      and ``delta0 - roll`` (right) in the track frame, as for a cone on a rail
      (``validation/conicity``), with ``z`` and roll consistent with the normals (below):
      ``roll ~ delta0 y' / b0``, ``z ~ z0 + sigma lambda y'^2 / (2 b0)`` with the effective
      ``sigma = delta0 / lambda`` (0.54 new, 0.80 worn; the search's roll gives 0.20 and 0.81);
      wavelength 9.059 m (new) and 9.296 m (worn), Klingel with the roll term
      ``sqrt(1 + sigma r0 lambda / b0)`` (LUT 8.861 / 8.968 m).
    * ``constant`` (the source study, MODEL.md section 7): ``delta_L = delta_R =
      delta0`` in the track frame, ``z`` and roll constant (their values of the centred
      wheelset), contact points fixed on the wheels at ``+-b0``. The frictionless balance then
      loads both wheels alike and the normals' lateral components cancel, as the constant ``z``
      requires (residual second order: 0.2 N new, 0.5 N worn, from the unequal radii in the
      roll levers). Because the wheelset does not roll, no contact angle is held while the axle
      tilts (which would tilt the spin axis against the normals and add a spurious lateral
      spin force); its kinematic wavelength is Klingel's (8.769 m new, 8.849 m worn against
      8.769 / 8.848 m). But each contact on its own is not closed by the motion (only the
      symmetric sum is): the normals' lateral resultant ``(N_R - N_L) sin(delta0)`` of unequal
      normal forces (roll moments of friction, suspension, roll inertia) is not the
      ``-(sum N n_z) dz/dy' - (sum M) droll/dy' = 0`` the constraint implies, so explicit normal
      forces and constraint multipliers would act differently (with ``multiplier`` normal
      forces a wheel's reported Y is then its creep force alone: the element applies no
      lateral normal force, :func:`~exurail.methods.contact_forces.constraint_lateral_share`);
      and without a height gradient
      the wheelset has no gravitational stiffness (on the default scenario of seed 1 it
      wanders to y' = 8.8 mm where ``rolled`` stays within 5.4 mm). Hence ``rolled`` is the
      default.

Curvatures of methods 2-3 are constant in both directions (:func:`longitudinal_curvature`):
lateral the wheel + rail curvature sum of the search at ``y' = 0``, longitudinal
``cos(delta(0)) / r(0)`` of the method at the centre (the fit's; ``cos(delta0) / r0``), so the
Hertz semi-axis ratio is constant and ``a, b ~ N^(1/3)``.

Height and roll of methods 2-3 (except ``constant``) follow from the contact condition, not from
the radii: the contact points are the lowest points of the rolled wheels (arm ``b0 - u`` along
the rolled axle, the rolling radius perpendicular to it) and each contact must stay closed,
``n_y du + n_z dz + (u x n)_x droll = 0`` per side (:func:`consistent_rates`, a 2x2 system at
every ``y'``); ``z(y')`` and ``roll(y')`` are integrated from it at ``ga = 0`` and tabulated
(cubic Hermite in y' with the exact slopes on ga lines 0.1 mm (expfit) / 0.2 mm (conicity)
apart, linear between them;
:func:`consistent_table`). By
virtual work the normal forces' lateral resultant is then ``-W dz/dy'`` for the frictionless
balance of eq. 9 (``validation/expfit_conicity_geometry``). ``z = (r_L + r_R)/2`` with
``roll = sigma (r_L - r_R) / (2 b0)``, used before, gave the new profile's fit
``dz/dy' = 0.23`` at 3 mm where its normals imply 0.035 (now 0.042, the search's 0.042).

The geometry vector of one query (:data:`GEOMETRY_KEYS`) is filled by :func:`geometry_kernel`,
which the per-step force kernel calls directly.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..geometry.contact_search import contact_search
from ..geometry.conicity import conicity_of_track
from ..errors import ExurailError, InputError, SetupError, TableRangeError
from ..geometry.placement import WheelsetTrack
from ..geometry.tables import SIDE_COLUMNS, ContactTable, lut_kernel

METHOD_NAMES = ("lut", "expfit", "conicity")
LUT, EXPFIT, CONICITY = 0, 1, 2

#: Order of the geometry vector.
GEOMETRY_KEYS = ("roll_rad", "z_m", "droll_dy", "dz_dy", "droll_dga", "dz_dga",
                 "r_left_m", "delta_left_rad", "cy_left_m", "cz_left_m", "curv_y_left_1pm",
                 "r_right_m", "delta_right_rad", "cy_right_m", "cz_right_m", "curv_y_right_1pm",
                 # the second contact point of each wheel (LUT only; has2 = 0 elsewhere): its
                 # radius, angle, position, lateral curvature sum and normal gap
                 "r2_left_m", "delta2_left_rad", "cy2_left_m", "cz2_left_m",
                 "curv_y2_left_1pm", "gap2_left_m", "has2_left",
                 "r2_right_m", "delta2_right_rad", "cy2_right_m", "cz2_right_m",
                 "curv_y2_right_1pm", "gap2_right_m", "has2_right")
#: start of the second-point block of a side in the geometry vector: I_SECOND + 7 side
I_SECOND = 16
N_GEOMETRY = len(GEOMETRY_KEYS)
# the LUT branch of geometry_kernel reads the table's side columns in the order of
# tables.SIDE_COLUMNS: r 0, delta 1, curv_wheel 2, curv_rail 3, ywheel 4, yrail 5, cy 6, cz 7
if not (len(SIDE_COLUMNS) == 8 and SIDE_COLUMNS[6].startswith("cy_")):  # pragma: no cover
    raise RuntimeError("exurail.methods: the LUT column order no longer matches tables.py")


#: EXPFIT parameter layout: 0-6 left fit, 7-13 right fit, 14 b0, 15-16 lateral curvature sums
#: (left, right), 17-18 the method's u range, 19-20 constant longitudinal curvatures, 21-22 the
#: left fit's domain (held beyond), 23-24 the right fit's, 25-36 the left flange branch
#: (:data:`EXP_FLANGE`), 37-48 the right's; then the height and roll table.
EXP_HEADER = 49
#: Per side the flange branch of the fit (:attr:`~exurail.geometry.expfit.SideFit.flange`):
#: u_hold (the rising exponentials' end), u_peak, delta_p (the steepest angle; delta linear from
#: delta_h at u_hold to delta_p at u_peak), g, e1, e2 (delta = delta_p (g exp(-e1 v) + (1 - g)
#: exp(-e2 v)), v = u - u_peak), r_hold, ra1, k1, ra2, k2 (r = r_hold + ra1 (1 - exp(-k1 w)) +
#: ra2 (1 - exp(-k2 w)), w = u - u_hold), delta_h.
EXP_FLANGE = 12
#: CONICITY parameter layout: 0-1 r0 (left, right), 2 lambda, 3 delta0, 4 b0, 5-6 lateral
#: curvature sums, 7-8 the u range, 9 contact angles (0 rolled, 1 constant), 10-11 constant
#: longitudinal curvatures, 12 flange (0 none, 1 spring), 13 the flange spring's stiffness k0
#: [N/m], 14-15 its dead band delta_f (left, right) [m]; then the height and roll table.
CON_HEADER = 16
#: The conicity method's flange (model key ``conicity_flange``): ``spring`` (a lateral flange
#: spring with a dead band, :func:`conicity_flange_force`) or ``none`` (the source study's
#: method 3: no flange).
CONICITY_FLANGES = ("spring", "none")
#: Stiffness k0 of the flange spring [N/m]: the value of True and co-workers for the Cooperrider
#: bogie's flange force (README, "The conicity method's flange").
FLANGE_STIFFNESS = 14.6e6
#: Height and roll table (after the header): ny, y0, dy, nga, ga0, dga, then for each ga line
#: ga0 + j dga the ny values each of z, dz/dy', roll, droll/dy' on the grid y0 + k dy.
TABLE_HEAD = 6
CONTACT_ANGLES = ("rolled", "constant")


@njit(cache=True)
def longitudinal_curvature(kind, params, delta, r, side):
    """The wheel's longitudinal curvature for the Hertz ellipse (compiled kernel).

    ``cos(delta) / r`` of the current contact for the LUT; for methods 2-3 the constant value of
    the method at y' = 0 (``cos(delta(0)) / r(0)`` of the fit; ``cos(delta0) / r0`` for the
    conicity method), so that their ellipse semi-axis ratio is constant.

    Parameters
    ----------
    kind : int
        the method: ``LUT``, ``EXPFIT`` or ``CONICITY`` (0, 1, 2)
    params : ndarray
        the method's parameter vector [SI units; layouts ``EXP_HEADER``, ``CON_HEADER``]
    delta : float
        contact angle of the current contact [rad]
    r : float
        rolling radius of the current contact [m]
    side : int
        0 left, 1 right

    Returns
    -------
    float
        longitudinal curvature [1/m]

    References
    ----------
    Keck et al., Mechatronics 73 (2021) (constant curvatures of methods 2-3).
    """
    if kind == 1:
        return params[19 + side]
    if kind == 2:
        return params[10 + side]
    return math.cos(delta) / r


@njit(cache=True)
def _sides(kind, params, ul, ur, roll, out):
    """Per-side geometry of methods 2-3 at ``(u_L, u_R)`` for the wheelset roll ``roll`` into
    ``out[6:16]`` (order of :data:`GEOMETRY_KEYS`)."""
    cr, sr = math.cos(roll), math.sin(roll)
    if kind == 1:
        b0 = params[14]
        for side in range(2):
            off = 7 * side
            u = ul if side == 0 else ur
            uc = min(max(u, params[21 + 2 * side]), params[22 + 2 * side])   # held beyond
            fl = 25 + EXP_FLANGE * side
            base = 6 + 5 * side
            uh = params[fl]
            if uc <= uh:        # the rising exponentials (tread, flange root)
                out[base] = params[off] + params[off + 1] * math.exp(params[off + 2] * uc)
                out[base + 1] = (params[off + 3] * math.exp(params[off + 4] * uc)
                                 + params[off + 5] * math.exp(params[off + 6] * uc))
            else:               # the flange branch: steepest angle, then falling
                w = uc - uh
                out[base] = (params[fl + 6] + params[fl + 7] * (1.0 - math.exp(-params[fl + 8] * w))
                             + params[fl + 9] * (1.0 - math.exp(-params[fl + 10] * w)))
                if uc <= params[fl + 1]:    # the flank, up to its steepest point
                    out[base + 1] = params[fl + 11] + (params[fl + 2] - params[fl + 11]) * (
                        w / max(params[fl + 1] - uh, 1e-12))
                else:
                    v = uc - params[fl + 1]
                    g = params[fl + 3]
                    out[base + 1] = params[fl + 2] * (g * math.exp(-params[fl + 4] * v)
                                                      + (1.0 - g) * math.exp(-params[fl + 5] * v))
            out[base + 4] = params[15 + side]
        al, ar = b0 - ul, b0 - ur
    else:
        b0 = params[4]
        out[6] = params[0] + params[2] * ul
        out[11] = params[1] + params[2] * ur
        out[10] = params[5]
        out[15] = params[6]
        if params[9] == 0.0:
            # rolled: delta0 relative to the wheelset, as for a cone on a rail
            out[7] = params[3] + roll
            out[12] = params[3] - roll
            al, ar = b0 - ul, b0 - ur
        else:
            # constant (the source study): delta0 in the track frame, contact points fixed on
            # the wheels at +-b0 (so the frictionless balance loads both wheels alike)
            out[7] = params[3]
            out[12] = params[3]
            al, ar = b0, b0
    # contact points: the lowest points of the rolled wheels, arm along the axle and the radius
    # perpendicular to it (the spin about the rolled axle then gives no spurious longitudinal
    # slip)
    out[8] = al * cr + out[6] * sr
    out[9] = al * sr - out[6] * cr
    out[13] = -ar * cr + out[11] * sr
    out[14] = -ar * sr - out[11] * cr


@njit(cache=True)
def consistent_rates(kind, params, y, ga, roll, tmp):
    """Rates of z and roll that keep both contacts closed (rigid contact, first order; compiled).

    Per side ``n_y du + n_z dz + (u x n)_x droll = 0`` in the normal and arm of that side at
    ``(y', ga, roll)``. With these rates the normal forces' lateral resultant equals
    ``-(sum N n_z) dz/dy' - (sum N (u x n)_x) droll/dy'`` for any normal forces (virtual work).

    Parameters
    ----------
    kind : int
        the method: ``LUT``, ``EXPFIT`` or ``CONICITY`` (0, 1, 2)
    params : ndarray
        the method's parameter vector [SI units; layouts ``EXP_HEADER``, ``CON_HEADER``]
    y : float
        lateral position y' relative to the track centre line [m], positive to the left
    ga : float
        gauge irregularity [m]
    roll : float
        wheelset roll [rad], positive: left side up
    tmp : ndarray
        work array of length ``N_GEOMETRY`` [-]

    Returns
    -------
    det : float
        determinant of the 2x2 system [m] (0: singular)
    dz_dy : float
        dz/dy' [-]
    droll_dy : float
        droll/dy' [rad/m]
    dz_dga : float
        dz/dga [-]
    droll_dga : float
        droll/dga [rad/m]
    """
    _sides(kind, params, y - 0.5 * ga, -y - 0.5 * ga, roll, tmp)
    sl, cl = math.sin(tmp[7]), math.cos(tmp[7])
    sr, cr = math.sin(tmp[12]), math.cos(tmp[12])
    ml = tmp[8] * cl + tmp[9] * sl
    mr = tmp[13] * cr - tmp[14] * sr
    det = cl * mr - cr * ml
    if det == 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    return (det, (sl * mr + ml * sr) / det, -(cl * sr + cr * sl) / det,
            0.5 * (ml * sr - sl * mr) / det, 0.5 * (cr * sl - cl * sr) / det)


@njit(cache=True)
def conicity_flange_force(params, u_left, u_right):
    """The flange spring forces of the conicity method (compiled kernel).

    Cooperrider's piecewise linear flange force with a dead band, per wheel: the wheel at
    ``u`` (its lateral position relative to its rail, positive towards its flange: ``u_L = y' -
    ga/2``, ``u_R = -y' - ga/2``) presses its flange against the rail with ``k0 (u - delta_f)``
    for ``u > delta_f`` and not at all before; the force acts on the wheelset laterally (track
    Y), away from the flanging rail. Zero with ``conicity_flange = none``.

    Parameters
    ----------
    params : ndarray
        the conicity method's parameter vector [SI units, layout :data:`CON_HEADER`]
    u_left, u_right : float
        the wheels' lateral positions relative to their rails [m], positive towards the flange

    Returns
    -------
    f_left, f_right : float
        each flange's force on its rail, positive pushing the rail outward (away from the
        track centre) [N], >= 0; on the wheelset they are ``-f_left`` and ``+f_right`` along Y

    References
    ----------
    N. K. Cooperrider, J. Eng. Ind. 94 (1972) (pages not verified; the flange force of the bogie
    model);
    H. True and co-workers (k0 = 14.6 MN/m; README).
    """
    if params[12] < 0.5:
        return 0.0, 0.0
    k0 = params[13]
    fl = k0 * (u_left - params[14]) if u_left > params[14] else 0.0
    fr = k0 * (u_right - params[15]) if u_right > params[15] else 0.0
    return fl, fr


def flange_clearance_of(track, search=None, y_max=0.012, step=2e-5, tol=1e-7):
    """Per wheel the lateral position where the contact jumps onto the flange (ideal track).

    From exurail's own contact search at ``ga = 0``: the largest rise of the wheel's contact
    angle between neighbouring positions over ``0 < u <= y_max`` (the jump from the tread or
    flange root onto the flange: new S1002 on 60E1 1/40 about 6.25 mm, the worn profile about
    7.84 mm), located by bisection to ``tol`` and returned as the position just past it.

    Parameters
    ----------
    track : WheelsetTrack
        profiles and their placement
    search : tuple or None
        ``(y, res)``: a contact search at ``ga = 0`` over ``-y_max ... y_max`` (e.g. the one of
        :func:`~exurail.geometry.conicity.conicity_of_track`); ``None``: searched here
    y_max : float
        half-width of the searched range [m]
    step : float
        its step [m]
    tol : float
        the bisection's tolerance [m]

    Returns
    -------
    tuple of float
        ``(delta_f_left, delta_f_right)`` [m]

    Raises
    ------
    SetupError
        where the contact angle has no jump onto a flange (a rise of less than 0.3 rad between
        neighbouring positions, e.g. a cone): use ``conicity_flange = none``
    """
    if search is None:
        y = np.arange(-y_max, y_max + step / 2, step)
        search = (y, contact_search(track, y, 0.0))
    y, res = search
    out = []
    for sgn, key in ((1.0, "delta_left_rad"), (-1.0, "delta_right_rad")):
        mask = sgn * y > 0
        u = sgn * y[mask]
        d = res[key][mask]
        order = np.argsort(u)
        u, d = u[order], d[order]
        jump = np.diff(d)
        i = int(np.argmax(jump))
        if not jump[i] > 0.3:
            raise SetupError(f"conicity method: the {key[6:-4]} wheel's contact angle has no jump "
                             f"onto a flange within {u[-1] * 1e3:.1f} mm (largest rise "
                             f"{jump[i]:.3f} rad); conicity_flange = spring needs a flanged "
                             "wheel profile (use conicity_flange = none)")
        lo, hi, d_lo = u[i], u[i + 1], d[i]
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            dm = float(contact_search(track, np.array([sgn * mid]), 0.0)[key][0])
            if dm - d_lo > 0.5 * jump[i]:
                hi = mid
            else:
                lo = mid
        out.append(float(hi))
    return tuple(out)


@njit(cache=True)
def _hermite(params, iv, ip, i, t, dy):
    """Cubic Hermite value and slope on cell ``i`` at ``t`` in [0, 1] from the values at
    ``params[iv:]`` and the slopes at ``params[ip:]``."""
    t2, t3 = t * t, t * t * t
    v0, v1 = params[iv + i], params[iv + i + 1]
    p0, p1 = params[ip + i] * dy, params[ip + i + 1] * dy
    v = (2 * t3 - 3 * t2 + 1) * v0 + (t3 - 2 * t2 + t) * p0 + (-2 * t3 + 3 * t2) * v1 \
        + (t3 - t2) * p1
    d = (6 * t2 - 6 * t) * v0 + (3 * t2 - 4 * t + 1) * p0 + (-6 * t2 + 6 * t) * v1 \
        + (3 * t2 - 2 * t) * p1
    return v, d / dy


@njit(cache=True)
def _height_roll(params, h, y, ga):
    """z, roll and their derivatives from the table at ``params[h:]``: cubic Hermite in y'
    (values and exact slopes at the nodes) on the two neighbouring ga lines, linear between
    them. Returns ``(status, z, roll, dz/dy', droll/dy', dz/dga, droll/dga)``, status 1 for y'
    and 2 for ga outside the table."""
    ny, y0, dy = int(params[h]), params[h + 1], params[h + 2]
    nga, ga0, dga = int(params[h + 3]), params[h + 4], params[h + 5]
    s = (y - y0) / dy
    if not (s >= 0.0 and s <= ny - 1):
        return 1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    q = (ga - ga0) / dga
    if not (q >= 0.0 and q <= nga - 1):
        return 2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    i = min(int(math.floor(s)), ny - 2)
    t = s - i
    j = min(int(math.floor(q)), max(nga - 2, 0))
    w = q - j if nga > 1 else 0.0
    b0 = h + TABLE_HEAD + 4 * ny * j
    z0, dz0 = _hermite(params, b0, b0 + ny, i, t, dy)
    r0, dr0 = _hermite(params, b0 + 2 * ny, b0 + 3 * ny, i, t, dy)
    if nga == 1:
        return 0, z0, r0, dz0, dr0, 0.0, 0.0
    b1 = b0 + 4 * ny
    z1, dz1 = _hermite(params, b1, b1 + ny, i, t, dy)
    r1, dr1 = _hermite(params, b1 + 2 * ny, b1 + 3 * ny, i, t, dy)
    return (0, (1.0 - w) * z0 + w * z1, (1.0 - w) * r0 + w * r1, (1.0 - w) * dz0 + w * dz1,
            (1.0 - w) * dr0 + w * dr1, (z1 - z0) / dga, (r1 - r0) / dga)


@njit(cache=True)
def geometry_kernel(kind, table, params, y, ga, out):
    """Geometry of one query into ``out`` (order :data:`GEOMETRY_KEYS`; compiled kernel).

    Parameters
    ----------
    kind : int
        ``LUT``, ``EXPFIT`` or ``CONICITY`` (0, 1, 2)
    table : ndarray
        the LUT's packed table [SI units of each column] (a dummy for methods 2-3)
    params : ndarray
        for LUT ``[y0, dy, ga0, dga]`` [m]; for EXPFIT and CONICITY the layouts of
        :data:`EXP_HEADER` and :data:`CON_HEADER`, followed by the height and roll table [SI units]
    y : float
        lateral position y' relative to the track centre line [m], positive to the left
    ga : float
        gauge irregularity [m]
    out : ndarray
        output [SI units, order of :data:`GEOMETRY_KEYS`]

    Returns
    -------
    int
        0 ok, 1 y' outside the method's range, 2 ga outside it
    """
    for k in range(16, 30):
        out[k] = 0.0
    if kind == 0:
        # lut_kernel's output: the 22 primary/roll/z values read here, then the second-point
        # block (tables.lut_output_keys); never longer than the packed table's columns
        tmp = np.empty(table.shape[2])
        st = lut_kernel(table, params[0], params[1], params[2], params[3], 8, y, ga, tmp)
        if st != 0:
            return st
        out[0] = tmp[16]
        out[1] = tmp[17]
        out[2] = tmp[18]
        out[3] = tmp[19]
        out[4] = tmp[20]
        out[5] = tmp[21]
        for side in range(2):
            s0 = side * 8
            base = 6 + side * 5
            out[base] = tmp[s0 + 0]
            out[base + 1] = tmp[s0 + 1]
            out[base + 2] = tmp[s0 + 6]
            out[base + 3] = tmp[s0 + 7]
            out[base + 4] = tmp[s0 + 2] + tmp[s0 + 3]
            # second point: lut_output_keys' block r2, delta2, curv_wheel2, curv_rail2,
            # ywheel2, yrail2, cy2, cz2, g2, has2 after the 22 primary/roll/z values
            t0 = 22 + side * 10
            b2 = 16 + side * 7
            out[b2] = tmp[t0]
            out[b2 + 1] = tmp[t0 + 1]
            out[b2 + 2] = tmp[t0 + 6]
            out[b2 + 3] = tmp[t0 + 7]
            out[b2 + 4] = tmp[t0 + 2] + tmp[t0 + 3]
            out[b2 + 5] = tmp[t0 + 8]
            out[b2 + 6] = tmp[t0 + 9]
        return 0
    ul = y - 0.5 * ga
    ur = -y - 0.5 * ga
    if kind == 1:
        umin, umax, h = params[17], params[18], EXP_HEADER
    else:
        umin, umax, h = params[7], params[8], CON_HEADER
    if ul < umin or ul > umax or ur < umin or ur > umax:
        return 1
    # z and roll consistent with the normals and arms (see ContactMethod docs)
    st, z, roll, dz, droll, dzg, drollg = _height_roll(params, h, y, ga)
    if st != 0:
        return st
    _sides(kind, params, ul, ur, roll, out)
    out[0] = roll
    out[1] = z
    out[2] = droll
    out[3] = dz
    out[4] = drollg
    out[5] = dzg
    return 0


@njit(cache=True)
def _geometry_vector(kind, table, params, y, ga, out, status):
    for n in range(y.size):
        status[n] = geometry_kernel(kind, table, params, y[n], ga[n], out[n])


class ContactMethod:
    """A contact method: ``geometry(y, ga)`` for arrays, and the data of the per-step kernel.

    The kernel data are :attr:`kind`, :attr:`table` and :attr:`params`.

    Parameters
    ----------
    track : WheelsetTrack
        profiles and their placement
    """

    name = ""
    kind = -1

    def __init__(self, track: WheelsetTrack):
        self.track = track
        self.table = np.zeros((1, 1, 1))
        self.params = np.zeros(1)

    def range_text(self) -> str:
        """The method's valid range in words (subclasses say it).

        Returns
        -------
        str
            e.g. ``"|y' -+ ga/2| within -15 ... 15 mm"``
        """
        raise NotImplementedError

    def describe(self) -> dict:
        """The method's parameters for result metadata.

        Returns
        -------
        dict
            at least ``{"method": name}``
        """
        return {"method": self.name}

    def geometry(self, y, ga=0.0) -> dict:
        """Contact geometry at ``(y', ga)`` (broadcast).

        Parameters
        ----------
        y : float or array_like
            lateral position y' relative to the track centre line [m], positive to the left
        ga : float or array_like
            gauge irregularity [m]

        Returns
        -------
        dict of ndarray
            keyed by :data:`GEOMETRY_KEYS` plus ``dr_m`` (units in the names: roll [rad], z [m],
            radii [m], contact angles [rad] positive towards the track centre, curvatures [1/m])

        Raises
        ------
        TableRangeError
            outside the method's range
        InputError
            for NaN
        """
        y, ga = np.broadcast_arrays(np.asarray(y, dtype=float), np.asarray(ga, dtype=float))
        if not (np.all(np.isfinite(y)) and np.all(np.isfinite(ga))):
            raise InputError(f"{self.name}: y and ga must be finite (NaN given)")
        out = np.empty((y.size, N_GEOMETRY))
        st = np.zeros(y.size, dtype=np.int64)
        _geometry_vector(self.kind, self.table, self.params, np.ascontiguousarray(y.ravel()),
                         np.ascontiguousarray(ga.ravel()), out, st)
        if np.any(st != 0):
            i = int(np.argmax(st != 0))
            raise TableRangeError(
                f"{self.name}: wheelset position y' = {y.ravel()[i] * 1e3:.3f} mm, ga = "
                f"{ga.ravel()[i] * 1e3:.3f} mm is outside the method's range ({self.range_text()})")
        res = {k: out[:, n].reshape(y.shape) for n, k in enumerate(GEOMETRY_KEYS)}
        res["dr_m"] = res["r_left_m"] - res["r_right_m"]
        return res


#: Grid steps of the height and roll table of methods 2-3 [m] and its ga range.
TABLE_STEP = 2e-5
TABLE_STEP_GA = 2e-4
TABLE_GA_RANGE = (-0.010, 0.010)
#: The exponential fit's ga lines are closer (0.1 mm): its contact angle rises from the tread to
#: the flange within 0.5 mm (d4 about 2500 /m), and with lines 0.2 mm apart the linear
#: interpolation between them left 1.1 % (new) / 1.3 % (worn) of max |W dz/dy'| in the lateral
#: resultant on the tread (validation/expfit_conicity_geometry; the issue's limit 1 %).
EXP_TABLE_STEP_GA = 1e-4


@njit(cache=True)
def _rk4(kind, header, x, roll, h, along_ga, tmp):
    """One classical Runge-Kutta step of (z, roll) along y' (at ga = x[1]) or along ga (at
    y' = x[0]); returns (dz, droll, min det)."""
    k = np.empty((4, 2))
    dets = 1.0
    for st in range(4):
        c = 0.0 if st == 0 else (0.5 if st < 3 else 1.0)
        rr = roll if st == 0 else roll + c * h * k[st - 1, 1]
        yy, gg = (x[0], x[1] + c * h) if along_ga else (x[0] + c * h, x[1])
        det, zy, ry, zg, rg = consistent_rates(kind, header, yy, gg, rr, tmp)
        dets = min(dets, -det)
        if along_ga:
            k[st, 0], k[st, 1] = zg, rg
        else:
            k[st, 0], k[st, 1] = zy, ry
    return (h * (k[0, 0] + 2 * k[1, 0] + 2 * k[2, 0] + k[3, 0]) / 6.0,
            h * (k[0, 1] + 2 * k[1, 1] + 2 * k[2, 1] + k[3, 1]) / 6.0, dets)


@njit(cache=True)
def _integrate_table(kind, header, ny, dy, nga, ga0, dga, z0, roll0, cols):
    """Fill ``cols[j, 0:4, :]`` (z, dz/dy', roll, droll/dy' on ga line j): along ga at y' = 0
    from (z0, roll0) at ga = 0, then along y' from y' = 0 on every line. Returns the smallest
    -det met (<= 0: singular) and where."""
    tmp = np.empty(N_GEOMETRY)
    n_half = (ny - 1) // 2
    x = np.empty(2)
    worst, wy, wg = 1.0, 0.0, 0.0
    seeds = np.empty((nga, 2))
    j0 = int(round(-ga0 / dga))
    seeds[j0, 0], seeds[j0, 1] = z0, roll0
    for direction in (1, -1):
        zz, rr = z0, roll0
        j = j0
        while 0 <= j + direction < nga:
            x[0], x[1] = 0.0, ga0 + j * dga
            dz, dr, d = _rk4(kind, header, x, rr, direction * dga, True, tmp)
            zz += dz
            rr += dr
            j += direction
            seeds[j, 0], seeds[j, 1] = zz, rr
            if d < worst:
                worst, wy, wg = d, x[0], x[1]
    for j in range(nga):
        ga = ga0 + j * dga
        cols[j, 0, n_half], cols[j, 2, n_half] = seeds[j, 0], seeds[j, 1]
        for direction in (1, -1):
            zz, rr = seeds[j, 0], seeds[j, 1]
            for k in range(n_half):
                i = n_half + direction * k
                x[0], x[1] = (i - n_half) * dy, ga
                dz, dr, d = _rk4(kind, header, x, rr, direction * dy, False, tmp)
                zz += dz
                rr += dr
                cols[j, 0, i + direction], cols[j, 2, i + direction] = zz, rr
                if d < worst:
                    worst, wy, wg = d, x[0], x[1]
        for i in range(ny):
            det, zy, ry, zg, rg = consistent_rates(kind, header, (i - n_half) * dy, ga,
                                                   cols[j, 2, i], tmp)
            cols[j, 1, i], cols[j, 3, i] = zy, ry
            if -det < worst:
                worst, wy, wg = -det, (i - n_half) * dy, ga
    return worst, wy, wg


def consistent_table(kind, header, y_max, step=TABLE_STEP, ga_range=TABLE_GA_RANGE,
                     step_ga=TABLE_STEP_GA, constant=False) -> np.ndarray:
    """The height and roll table of methods 2-3 (layout :data:`TABLE_HEAD`).

    ``z(y', ga)`` and ``roll(y', ga)`` integrated (classical Runge-Kutta) from
    :func:`consistent_rates` along ga at y' = 0 and then along y' on every ga line, so that z and
    the contact arms are consistent with the normals; started at ``z0 = (r_L + r_R)/2``,
    ``roll0 = (r_L - r_R)/(2 b0)`` of the centred wheelset.

    Parameters
    ----------
    kind : int
        ``EXPFIT`` or ``CONICITY``
    header : ndarray
        the method's parameter header [SI units; ``EXP_HEADER`` or ``CON_HEADER`` layout]
    y_max : float
        half-width of the y' range [m]
    step : float
        step in y' [m]
    ga_range : tuple of float
        range of ga [m]
    step_ga : float
        step in ga [m]
    constant : bool
        z and roll held at the centred values (the conicity method with constant contact angles)

    Returns
    -------
    ndarray
        the table: ny, y0, dy, nga, ga0, dga, then per ga line z [m], dz/dy' [-], roll [rad],
        droll/dy' [rad/m]
    """
    header = np.ascontiguousarray(header, dtype=float)
    n_half = int(round(y_max / step))
    ny = 2 * n_half + 1
    j_lo, j_hi = int(round(ga_range[0] / step_ga)), int(round(ga_range[1] / step_ga))
    if not j_lo <= 0 <= j_hi:
        raise InputError(f"methods 2-3: the ga range {ga_range} m must contain 0")
    nga = j_hi - j_lo + 1
    ga0 = j_lo * step_ga
    tmp = np.empty(N_GEOMETRY)
    _sides(kind, header, 0.0, 0.0, 0.0, tmp)
    b0 = header[14] if kind == EXPFIT else header[4]
    z0, roll0 = 0.5 * (tmp[6] + tmp[11]), (tmp[6] - tmp[11]) / (2.0 * b0)
    cols = np.zeros((nga, 4, ny))
    if constant:
        cols[:, 0], cols[:, 2] = z0, roll0
    else:
        worst, wy, wg = _integrate_table(kind, header, ny, float(step), nga, float(ga0),
                                         float(step_ga), z0, roll0, cols)
        # -det is about 2 b0 cos(delta); a sign change means the two contacts cannot both close
        if not worst > 1e-3 * b0:
            raise SetupError(f"methods 2-3: the rigid contact geometry is singular at y' = "
                             f"{wy * 1e3:.3f} mm, ga = {wg * 1e3:.3f} mm (determinant "
                             f"{-worst:.3g} m of the two contacts' normal and roll-lever system)")
    return np.concatenate([[float(ny), -n_half * float(step), float(step), float(nga),
                            float(ga0), float(step_ga)], cols.ravel()])


#: What the method constructors derive from a set-up by contact search and integration (the
#: exponential fit, the Klingel conicity and its search, the flange clearance, the height and roll
#: tables), kept per process by their inputs: these are deterministic functions of them, so a
#: repeated build (a sweep's or an ensemble's cases, the test suite) gets the same arrays, bit for
#: bit, without searching again. The set-up enters by :meth:`WheelsetTrack.describe` (each
#: profile's points and smoothing by their digest, radii, spacing, gauge, inclinations: the key of
#: the on-disk contact-table cache, :mod:`exurail.geometry.cache`). At most :data:`_BUILT_MAX`
#: entries (the oldest dropped first).
_BUILT: dict = {}
_BUILT_MAX = 32


def _built(what, track, args, build):
    """``build()``, or its earlier result for the same ``what``, set-up and ``args``."""
    import json
    key = (what, None if track is None else json.dumps(track.describe(), sort_keys=True,
                                                       default=repr), args)
    if key not in _BUILT:
        value = build()
        while len(_BUILT) >= _BUILT_MAX:
            _BUILT.pop(next(iter(_BUILT)))
        _BUILT[key] = value
    return _BUILT[key]


def _consistent_table(kind, header, y_max, step_ga=TABLE_STEP_GA, constant=False):
    """:func:`consistent_table` through :func:`_built` (a copy: the caller may keep it)."""
    header = np.ascontiguousarray(header, dtype=float)
    return _built("consistent_table", None,
                  (kind, header.tobytes(), float(y_max), float(step_ga), bool(constant)),
                  lambda: consistent_table(kind, header, y_max, step_ga=step_ga,
                                           constant=constant)).copy()


def _centre_curvatures(track):
    c = contact_search(track, np.array([0.0]), 0.0)
    return (float(c["curv_wheel_left_1pm"][0] + c["curv_rail_left_1pm"][0]),
            float(c["curv_wheel_right_1pm"][0] + c["curv_rail_right_1pm"][0]))


class LUTMethod(ContactMethod):
    """Lookup tables from the offline contact search (method 1 of the source study).

    Parameters
    ----------
    track : WheelsetTrack
        profiles and their placement
    table : ContactTable or None
        a table built for ``track`` (``None``: from the on-disk cache, or built and cached)
    y_range : tuple of float
        table range of y' [m]
    ga_range : tuple of float
        table range of ga [m]
    step_y : float
        grid step in y' [m]
    step_ga : float
        grid step in ga [m]
    progress : callable or None
        called with the fraction done [-] while building
    """

    name, kind = "lut", LUT

    def __init__(self, track, table: ContactTable | None = None, y_range=(-0.015, 0.015),
                 ga_range=(-0.010, 0.010), step_y=5e-5, step_ga=1e-3, progress=None):
        super().__init__(track)
        if table is None:     # from the on-disk cache, or built and cached (exurail.geometry.cache)
            from ..geometry.cache import cached_table
            table = cached_table(track, y_range, ga_range, step_y, step_ga, progress)
        elif not table.matches(track):
            raise InputError("lut: the given contact table was built for another set-up "
                             f"(table input hash {table.meta.get('input_hash')})")
        self.contact_table = table
        packed, _ = table.packed()
        self.table = packed
        y0, dy, ga0, dga = table.grid()
        self.params = np.array([y0, dy, ga0, dga])

    def range_text(self):
        """The table's extent in words.

        Returns
        -------
        str
            e.g. ``"table y' = -15.0 ... 15.0 mm, ga = -10.0 ... 10.0 mm"``
        """
        t = self.contact_table
        return (f"table y' = {t.y[0] * 1e3:.1f} ... {t.y[-1] * 1e3:.1f} mm, ga = "
                f"{t.ga[0] * 1e3:.1f} ... {t.ga[-1] * 1e3:.1f} mm")

    def describe(self):
        """The method and its table's input hash and grid, for result metadata.

        Returns
        -------
        dict
            ``method``, ``table_input_hash`` and the grid [m]
        """
        return {"method": "lut", "table_input_hash": self.contact_table.meta["input_hash"],
                "grid": self.contact_table.meta["grid"]}


def _check_bounded(method, u_range):
    """Methods 2-3 must stay physical over their whole range: |delta| < pi/2 (cos delta > 0 in
    Hertz and the balance) and rolling radii within half and twice r0."""
    y = np.linspace(0.5 * (u_range[0] - u_range[1]), 0.5 * (u_range[1] - u_range[0]), 1201)
    g = method.geometry(y, 0.0)
    for side, r0 in (("left", method.track.r0_left), ("right", method.track.r0_right)):
        d, r = g[f"delta_{side}_rad"], g[f"r_{side}_m"]
        if not (np.all(np.cos(d) > 0) and np.all(np.abs(d) < 0.5 * np.pi)):
            i = int(np.argmax(np.abs(d)))
            raise ExurailError(f"{method.name}: contact angle {d[i]:.4g} rad ({side}) at y' = "
                               f"{y[i] * 1e3:.2f} mm: not below pi/2")
        if not np.all((r > 0.5 * r0) & (r < 2.0 * r0)):
            i = int(np.argmax(np.abs(r - r0)))
            raise ExurailError(f"{method.name}: rolling radius {r[i]:.4g} m ({side}) at y' = "
                               f"{y[i] * 1e3:.2f} mm: outside {0.5 * r0:.3g} ... {2 * r0:.3g} m")


def _flange_header(f):
    """The kernel's flange block (:data:`EXP_FLANGE`) of one side's fit; without a flange branch
    (the earlier design) delta and r held from ``u_hold`` (a constant branch)."""
    uh = f.joint
    dp, rh = float(f.delta_unbounded(uh)), float(f.r_unbounded(uh))
    if f.flange is None:
        return [uh, uh, dp, 1.0, 0.0, 0.0, rh, 0.0, 0.0, 0.0, 0.0, dp]
    u_peak, _, d_peak, g, e1, e2, ra1, k1, ra2, k2 = f.flange
    return [uh, u_peak, d_peak, g, e1, e2, rh, ra1, k1, ra2, k2, dp]


class ExpFitMethod(ContactMethod):
    """Analytic exponential functions fitted to the contact search (method 2 of the source study).

    With the fit's flange branch, held beyond the fitted domain (see
    :mod:`exurail.geometry.expfit`); z and
    roll consistent with the normals (:func:`consistent_table`); constant curvatures (lateral from
    the search at y' = 0, longitudinal ``cos(delta(0)) / r(0)`` of the fit).

    Parameters
    ----------
    track : WheelsetTrack
        profiles and their placement
    fit : ExpFit or None
        the fits (``None``: :func:`~exurail.geometry.expfit.fit_exponential` of ``track``)
    u_range : tuple of float
        range of ``u = +-y' - ga/2`` the method accepts [m]

    References
    ----------
    Keck et al., Mechatronics 73 (2021).
    """

    name, kind = "expfit", EXPFIT

    def __init__(self, track, fit=None, u_range=(-0.015, 0.015)):
        from ..geometry.expfit import fit_exponential
        super().__init__(track)
        self.fit = fit or _built("fit_exponential", track, (), lambda: fit_exponential(track))
        kyl, kyr = _centre_curvatures(track)
        fl, fr = self.fit.left, self.fit.right
        kxl = float(np.cos(fl.delta(0.0)) / fl.r(0.0))
        kxr = float(np.cos(fr.delta(0.0)) / fr.r(0.0))
        p = list(fl.params) + list(fr.params)
        self.u_range = u_range
        header = np.array(p + [track.b0, kyl, kyr, u_range[0], u_range[1], kxl, kxr,
                               *fl.domain, *fr.domain, *_flange_header(fl), *_flange_header(fr)])
        self.params = np.concatenate([header, _consistent_table(
            EXPFIT, header, 0.5 * (u_range[1] - u_range[0]), step_ga=EXP_TABLE_STEP_GA)])
        self.longitudinal_curvatures = (kxl, kxr)
        _check_bounded(self, u_range)

    def range_text(self):
        """The accepted range of ``u`` in words.

        Returns
        -------
        str
            e.g. ``"|y' -+ ga/2| within -15 ... 15 mm"``
        """
        return f"|y' -+ ga/2| within {self.u_range[0] * 1e3:.0f} ... {self.u_range[1] * 1e3:.0f} mm"

    def describe(self):
        """The method and its fit report, for result metadata.

        Returns
        -------
        dict
            ``method`` and :meth:`ExpFit.report` (units in the names)
        """
        return {"method": "expfit", **self.fit.report(),
                "longitudinal_curvature_1pm": list(self.longitudinal_curvatures)}


class ConicityMethod(ContactMethod):
    """Constant equivalent conicity and contact angle (method 3 of the source study).

    ``r = r0 + lambda u``; contact angles by ``contact_angles`` (module docstring); constant
    curvatures (lateral from the search at y' = 0, longitudinal ``cos(delta0) / r0``).

    Parameters
    ----------
    track : WheelsetTrack
        profiles and their placement
    conicity : float or None
        equivalent conicity lambda [-] (``None``: EN 15302 Klingel at ``amplitude`` from exurail's
        contact search)
    contact_angle : float or None
        contact angle delta0 [rad] (``None``: the search's at ``y' = amplitude``)
    amplitude : float
        amplitude of the conicity and position of the contact angle [m]
    u_range : tuple of float
        range of ``u = +-y' - ga/2`` the method accepts [m]
    contact_angles : str
        ``"rolled"`` (delta0 relative to the wheelset) or ``"constant"`` (in the track frame)
    flange : str
        ``"spring"`` (a lateral flange spring with a dead band, :func:`conicity_flange_force`)
        or ``"none"`` (the source study's method 3)
    flange_stiffness : float
        the flange spring's stiffness k0 [N/m]
    flange_clearance : tuple of float or None
        its dead band delta_f per wheel (left, right) [m] (``None``: :func:`flange_clearance_of`,
        where exurail's contact search jumps onto the flange)

    References
    ----------
    EN 15302:2008+A1 (equivalent conicity); the source study's method 3; Cooperrider (1972) and
    True and co-workers (the flange spring).
    """

    name, kind = "conicity", CONICITY

    def __init__(self, track, conicity: float | None = None, contact_angle: float | None = None,
                 amplitude: float = 0.003, u_range=(-0.015, 0.015),
                 contact_angles: str = "rolled", flange: str = "spring",
                 flange_stiffness: float = FLANGE_STIFFNESS, flange_clearance=None):
        super().__init__(track)
        if contact_angles not in CONTACT_ANGLES:
            raise InputError(f"conicity method: contact_angles = {contact_angles!r}; expected "
                             f"{' or '.join(CONTACT_ANGLES)}")
        if flange not in CONICITY_FLANGES:
            raise InputError(f"conicity method: flange = {flange!r}; expected "
                             f"{' or '.join(CONICITY_FLANGES)}")
        if not (np.isfinite(flange_stiffness) and flange_stiffness > 0):
            raise InputError(f"conicity method: flange_stiffness = {flange_stiffness!r} N/m: "
                             "expected a positive number")
        search = None
        if conicity is None or contact_angle is None:
            lam, search = _built("conicity_of_track", track, (float(amplitude),),
                                 lambda: conicity_of_track(track, amplitude, "klingel"))
            y, res = search
            i = int(np.argmin(np.abs(y - amplitude)))
            conicity = lam if conicity is None else conicity
            contact_angle = (float(res["delta_left_rad"][i]) if contact_angle is None
                             else contact_angle)
        for name, v, lo, hi in (("conicity", conicity, 0.0, 1.0),
                                ("contact_angle_rad", contact_angle, -0.5, 1.3)):
            if not (np.isfinite(v) and lo < v <= hi):
                raise InputError(f"conicity method: {name} = {v!r} is outside {lo} ... {hi}")
        self.conicity = float(conicity)
        self.contact_angle = float(contact_angle)
        self.contact_angles = contact_angles
        self.amplitude = amplitude
        self.u_range = u_range
        kyl, kyr = _centre_curvatures(track)
        kxl = math.cos(self.contact_angle) / track.r0_left
        kxr = math.cos(self.contact_angle) / track.r0_right
        constant = contact_angles == "constant"
        self.flange = flange
        self.flange_stiffness = float(flange_stiffness)
        self.flange_clearance = (None if flange == "none" else
                                 tuple(float(v) for v in flange_clearance)
                                 if flange_clearance is not None
                                 else _built("flange_clearance_of", track,
                                             (None if search is None else float(amplitude),),
                                             lambda: flange_clearance_of(track, search)))
        if self.flange_clearance is not None and not all(
                0.0 < v < u_range[1] for v in self.flange_clearance):
            raise InputError(f"conicity method: flange clearance {self.flange_clearance} m is "
                             f"outside 0 ... {u_range[1]} m")
        dfl, dfr = self.flange_clearance or (0.0, 0.0)
        header = np.array([track.r0_left, track.r0_right, self.conicity, self.contact_angle,
                           track.b0, kyl, kyr, u_range[0], u_range[1], float(constant),
                           kxl, kxr, float(flange == "spring"), self.flange_stiffness, dfl, dfr])
        self.params = np.concatenate([header, _consistent_table(
            CONICITY, header, 0.5 * (u_range[1] - u_range[0]), constant=constant)])
        self.longitudinal_curvatures = (kxl, kxr)
        #: sigma in roll = sigma lambda y' / b0 near the centre (0 with constant angles)
        self.roll_coefficient = float(self.geometry(0.0)["droll_dy"]) * track.b0 / self.conicity
        _check_bounded(self, u_range)

    def range_text(self):
        """The accepted range of ``u`` in words.

        Returns
        -------
        str
            e.g. ``"|y' -+ ga/2| within -15 ... 15 mm"``
        """
        return f"|y' -+ ga/2| within {self.u_range[0] * 1e3:.0f} ... {self.u_range[1] * 1e3:.0f} mm"

    def describe(self):
        """The method's conicity, contact angle and curvatures, for result metadata.

        Returns
        -------
        dict
            ``conicity`` [-], ``contact_angle_rad``, ``amplitude_m``, ``contact_angles``,
            ``roll_coefficient`` [-], ``longitudinal_curvature_1pm``
        """
        return {"method": "conicity", "conicity": self.conicity,
                "contact_angle_rad": self.contact_angle, "amplitude_m": self.amplitude,
                "contact_angles": self.contact_angles, "roll_coefficient": self.roll_coefficient,
                "longitudinal_curvature_1pm": list(self.longitudinal_curvatures),
                "flange": self.flange, "flange_stiffness_Npm": self.flange_stiffness,
                "flange_clearance_m": (None if self.flange_clearance is None
                                       else list(self.flange_clearance))}
