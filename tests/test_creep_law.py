"""The creep-law option (model key ``creep_law``): Kalker's linear theory against Kalker's
coefficients, the kernel's switch and the key's refusal (the comparison with Polach's model at
small creepage: validation/polach/check_creep_law.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from exurail.errors import ExurailError, ModelFileError
from exurail.mechanics.hertz import semi_axes
from exurail.mechanics.kalker import kalker_coefficients, kalker_linear_kernel
from exurail.mechanics.polach import polach_kernel
from exurail.methods.contact_forces import creep_force, material_vector
from exurail.modelfile import load_model

YOUNG, NU = 2.1e11, 0.3
G = YOUNG / (2 * (1 + NU))
#: a wheel load and ellipse of the S1002 / 60E1 tread (b/a about 2, as MODEL.md section 19)
Q = 54.5e3
A_SEMI, B_SEMI = 0.0055, 0.0110
MU = 0.4


def _c():
    return kalker_coefficients(A_SEMI, B_SEMI, NU)


def test_kalker_linear_is_kalkers_linear_theory():
    """F_x = -f11 s_x, F_y = -f22 s_y - f23 phi with f11 = G a b C11, f22 = G a b C22,
    f23 = G (a b)^1.5 C23 from exurail's Kalker coefficients; linear (no saturation: at a
    creepage of 0.1 the force is far beyond mu Q)."""
    c11, c22, c23 = _c()
    ab = A_SEMI * B_SEMI
    f11, f22, f23 = G * ab * c11, G * ab * c22, G * ab ** 1.5 * c23
    for sx, sy, phi in ((1e-3, 0.0, 0.0), (0.0, -2e-3, 0.0), (0.0, 0.0, 0.3),
                        (4e-4, 7e-4, -0.2), (0.1, 0.0, 0.0)):
        fx, fy = kalker_linear_kernel(sx, sy, phi, A_SEMI, B_SEMI, G, c11, c22, c23)
        assert fx == pytest.approx(-f11 * sx, rel=1e-14, abs=1e-9)
        assert fy == pytest.approx(-f22 * sy - f23 * phi, rel=1e-14, abs=1e-9)
    fx, _fy = kalker_linear_kernel(0.1, 0.0, 0.0, A_SEMI, B_SEMI, G, c11, c22, c23)
    assert abs(fx) > 10 * MU * Q           # unsaturated (85 mu Q)


def test_creep_force_follows_the_model_key():
    """The contact kernel's creep forces with ``creep_law = kalker_linear``: Kalker's linear
    forces at the creepages and ellipse the kernel computed itself; ``polach`` (the default)
    stays Polach's. A rolling wheel (V 30 m/s, r 0.46 m) with a small lateral velocity, a slip
    of 1e-4 and the normal tilted by 0.05 rad (spin)."""
    V, r, d = 30.0, 0.46, 0.05
    args = (Q, 1.0 / r, 1.0 / 0.3, 0.0, 0.75, -r, 0.0, -math.sin(d), math.cos(d), 0.02, 0.0,
            0.0, V / r * (1 - 1e-4), 0.0, V)
    out_k = creep_force(*args, material_vector(YOUNG, NU, creep_law="kalker_linear"))
    out_p = creep_force(*args, material_vector(YOUNG, NU))
    fx, fy, xi_x, xi_y, phi, a, b = out_k[:7]
    assert abs(xi_x) > 1e-5 and abs(xi_y) > 1e-5 and abs(phi) > 1e-3
    a_h, b_h, _d, _k, _ok = semi_axes(Q, 1.0 / r, 1.0 / 0.3, YOUNG, NU)
    assert (a, b) == (a_h, b_h)
    c11, c22, c23 = kalker_coefficients(a, b, NU)
    assert fx == pytest.approx(-G * a * b * c11 * xi_x, rel=1e-12)
    assert fy == pytest.approx(-G * a * b * c22 * xi_y - G * (a * b) ** 1.5 * c23 * phi,
                               rel=1e-12)
    fxp, fyp, _m = polach_kernel(xi_x, xi_y, phi, Q, a, b, 0.4, 1.0, 0.0, V, G, c11, c22, c23,
                                 1.0, 1.0)
    assert (out_p[0], out_p[1]) == pytest.approx((fxp, fyp), rel=1e-12)
    assert abs(out_p[1] - fy) > 0.01 * abs(fy)
    # friction 0 skips the creep forces with either law (the energy checks' convention)
    zero = creep_force(*args, material_vector(YOUNG, NU, friction=0.0, creep_law="kalker_linear"))
    assert zero[0] == 0.0 and zero[1] == 0.0


def test_unknown_creep_law_refused_naming_the_key():
    with pytest.raises(ModelFileError, match="creep_law = 'kalker'.*polach or kalker_linear"):
        load_model().set(["creep_law=kalker"])
    with pytest.raises(ExurailError, match="creep_law"):
        material_vector(creep_law="linear")
    m = load_model().set(["creep_law=kalker_linear"])
    assert m["creep_law"] == "kalker_linear"
    assert load_model()["creep_law"] == "polach"
    assert np.isfinite(material_vector(creep_law="kalker_linear")).all()
