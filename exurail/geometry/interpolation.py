"""Interpolation kernels shared by the contact tables and the track irregularities.

:func:`hermite` is the cubic Hermite interpolant of samples ``v`` on a uniform grid of step ``h``
with central-difference node slopes (one-sided at the ends): continuous in value and slope.
Used where a quantity enters a constraint whose multipliers carry the contact load (the
irregularities along x): there a slope jump at every grid point makes the constraint force jump
(MODEL.md §12, the multiplier variant).

:func:`hermite_monotone` is the same interpolant with the central-difference node slopes limited
where they would overshoot (Hyman's filter, SIAM J. Sci. Stat. Comput. 4 (1983) 645-654): where
the two adjacent secants have the same sign the slope is kept within 3x the smaller of them, the
Fritsch-Carlson sufficient condition for a monotone cubic in both cells (Fritsch & Carlson,
SIAM J. Numer. Anal. 17 (1980) 238-246); elsewhere it is the central difference. So it is C1,
second-order accurate on smooth data (it equals :func:`hermite` wherever the limit is not
reached) and free of overshoot in monotone data. Used for the LUT's z(y') and roll(y'): at a
contact jump (the flange root of new S1002 on 60E1, where dz/dy' rises from 0.4 to 12 within one
0.05 mm cell) the unlimited slope made z dip 22 um below its node values just before the jump,
a potential well that held the wheelset at the flange root (measured, issue 8)."""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def node_slope(v, i, h, n):
    """Slope of ``v`` at node ``i``: central difference, one-sided at the ends (compiled).

    Parameters
    ----------
    v : ndarray
        values on a uniform grid [any unit]
    i : int
        node index
    h : float
        grid step [unit of x]
    n : int
        number of nodes

    Returns
    -------
    float
        slope [unit of v per unit of x]
    """
    if i <= 0:
        return (v[1] - v[0]) / h
    if i >= n - 1:
        return (v[n - 1] - v[n - 2]) / h
    return (v[i + 1] - v[i - 1]) / (2.0 * h)


@njit(cache=True)
def monotone_slope(v, i, h, n):
    """Slope of ``v`` at node ``i`` limited against overshoot (Hyman's filter; compiled).

    The central difference (one-sided at the ends), limited to 3x the smaller adjacent secant,
    with its sign, where the two secants have the same sign.

    Parameters
    ----------
    v : ndarray
        values on a uniform grid [any unit]
    i : int
        node index
    h : float
        grid step [unit of x]
    n : int
        number of nodes

    Returns
    -------
    float
        slope [unit of v per unit of x]

    References
    ----------
    J.M. Hyman, "Accurate monotonicity preserving cubic interpolation", SIAM J. Sci. Stat.
    Comput. 4 (1983) 645-654.
    """
    c = node_slope(v, i, h, n)
    if i <= 0 or i >= n - 1:
        return c
    s0 = (v[i] - v[i - 1]) / h
    s1 = (v[i + 1] - v[i]) / h
    if s0 * s1 <= 0.0:
        return c
    lim = 3.0 * min(abs(s0), abs(s1))
    if s0 > 0.0:
        return min(max(c, 0.0), lim)
    return max(min(c, 0.0), -lim)


@njit(cache=True)
def _cubic(f0, f1, m0, m1, t, h):
    t2 = t * t
    t3 = t2 * t
    val = ((2 * t3 - 3 * t2 + 1) * f0 + (t3 - 2 * t2 + t) * m0 + (-2 * t3 + 3 * t2) * f1
           + (t3 - t2) * m1)
    der = ((6 * t2 - 6 * t) * f0 + (3 * t2 - 4 * t + 1) * m0 + (-6 * t2 + 6 * t) * f1
           + (3 * t2 - 2 * t) * m1) / h
    return val, der


@njit(cache=True)
def hermite_monotone(v, i, t, h, n):
    """``(value, derivative)`` of the overshoot-limited (Hyman) cubic Hermite interpolant (compiled).

    Parameters
    ----------
    v : ndarray
        values on a uniform grid [any unit]
    i : int
        cell index (between nodes i and i + 1)
    t : float
        fraction of the cell, 0 ... 1 [-]
    h : float
        grid step [unit of x]
    n : int
        number of nodes

    Returns
    -------
    value : float
        interpolated value [unit of v]
    derivative : float
        its derivative [unit of v per unit of x]

    References
    ----------
    J.M. Hyman, SIAM J. Sci. Stat. Comput. 4 (1983) 645-654.
    """
    return _cubic(v[i], v[i + 1], monotone_slope(v, i, h, n) * h,
                  monotone_slope(v, i + 1, h, n) * h, t, h)


@njit(cache=True)
def hermite(v, i, t, h, n):
    """``(value, derivative)`` of the cubic Hermite interpolant in cell ``i`` (compiled).

    Parameters
    ----------
    v : ndarray
        values on a uniform grid [any unit]
    i : int
        cell index (between nodes i and i + 1)
    t : float
        fraction of the cell, 0 ... 1 [-]
    h : float
        grid step [unit of x]
    n : int
        number of nodes

    Returns
    -------
    value : float
        interpolated value [unit of v]
    derivative : float
        its derivative [unit of v per unit of x]
    """
    return _cubic(v[i], v[i + 1], node_slope(v, i, h, n) * h, node_slope(v, i + 1, h, n) * h,
                  t, h)
