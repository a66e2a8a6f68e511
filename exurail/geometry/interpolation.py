"""Interpolation kernels shared by the contact tables and the track irregularities.

:func:`hermite` is the cubic Hermite interpolant of samples ``v`` on a uniform grid of step ``h``
with central-difference node slopes (one-sided at the ends): continuous in value and slope.
Used where a quantity enters a constraint whose multipliers carry the contact load (the LUT's z
and roll, the irregularities along x): there a slope jump at every grid point makes the
constraint force jump (MODEL.md §12, the multiplier variant)."""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def node_slope(v, i, h, n):
    """Slope [units of v per unit of x] of ``v`` at node ``i`` of ``n``: central difference,
    one-sided at the ends."""
    if i <= 0:
        return (v[1] - v[0]) / h
    if i >= n - 1:
        return (v[n - 1] - v[n - 2]) / h
    return (v[i + 1] - v[i - 1]) / (2.0 * h)


@njit(cache=True)
def hermite(v, i, t, h, n):
    """``(value, derivative)`` of the cubic Hermite interpolant in cell ``i`` (between nodes i
    and i + 1) at the fraction ``t`` in [0, 1]; ``h`` the grid step."""
    f0, f1 = v[i], v[i + 1]
    m0 = node_slope(v, i, h, n) * h
    m1 = node_slope(v, i + 1, h, n) * h
    t2 = t * t
    t3 = t2 * t
    val = ((2 * t3 - 3 * t2 + 1) * f0 + (t3 - 2 * t2 + t) * m0 + (-2 * t3 + 3 * t2) * f1
           + (t3 - t2) * m1)
    der = ((6 * t2 - 6 * t) * f0 + (3 * t2 - 4 * t + 1) * m0 + (-6 * t2 + 6 * t) * f1
           + (3 * t2 - 2 * t) * m1) / h
    return val, der
