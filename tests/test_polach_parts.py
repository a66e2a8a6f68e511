"""Polach's kernel is its two compiled parts (issue 10, duplication D8 of the 2026-12-16 notes):
``polach_kernel`` = ``polach_creep_force`` and then ``polach_spin_force`` divided by ``s_C``
(the module docstring's ``F_yS``), bit for bit; the diagnostic of
``validation/vehicle_critical_speed/wet_study.py --spin-sx-free`` builds on the same parts with
``|s_yC|`` instead, which differs exactly where ``s_x != 0``."""

import numpy as np
import pytest

from exurail.mechanics.polach import polach_creep_force, polach_kernel, polach_spin_force

C11, C22, C23 = 4.12, 3.67, 1.47
ARGS = dict(q=6e4, a=6e-3, b=4e-3, mu0=0.3, ratio_a=0.4, decay_b=0.2, speed=40.0, shear=8.077e10)


def _parts(sx, sy, spin, s_ref=None):
    p = ARGS
    fx, fy, mu, syc, sc = polach_creep_force(sx, sy, spin, p["q"], p["a"], p["b"], p["mu0"],
                                             p["ratio_a"], p["decay_b"], p["speed"], p["shear"],
                                             C11, C22, 0.3, 0.1)
    if spin != 0.0:
        fy += polach_spin_force(spin, p["q"], p["a"], p["b"], mu, syc, p["shear"], C23,
                                sc if s_ref is None else s_ref(sc, syc))
    return -fx, -fy, mu


@pytest.mark.parametrize("sx, sy, spin", [(1e-3, -2e-3, 0.4), (-4e-3, 1e-3, -1.5),
                                          (2e-4, 3e-4, 0.0), (0.0, 5e-3, 2.0)])
def test_the_kernel_is_its_parts(sx, sy, spin):
    p = ARGS
    got = polach_kernel(sx, sy, spin, p["q"], p["a"], p["b"], p["mu0"], p["ratio_a"],
                        p["decay_b"], p["speed"], p["shear"], C11, C22, C23, 0.3, 0.1)
    assert got == _parts(sx, sy, spin)                      # bit for bit


def test_the_spin_term_is_divided_by_s_c():
    """At ``s_x = 0`` ``s_C = |s_yC|``: the variants agree; with ``s_x`` they do not, and the
    kernel's lateral force is the ``s_C`` one (Polach 1999: the spin force falls as s_x grows)."""
    sy, spin = -2e-3, 0.4
    free = lambda sc, syc: abs(syc)                           # noqa: E731
    assert _parts(0.0, sy, spin, free) == _parts(0.0, sy, spin)
    k = _parts(3e-3, sy, spin)
    alt = _parts(3e-3, sy, spin, free)
    assert k[0] == alt[0] and abs(k[1] - alt[1]) > 1e-3 * abs(k[1])
    # the kernel's spin share is smaller: divided by s_C > |s_yC|
    base = _parts(3e-3, sy, spin, lambda sc, syc: np.inf)     # spin term -> 0
    assert abs(k[1] - base[1]) < abs(alt[1] - base[1])
