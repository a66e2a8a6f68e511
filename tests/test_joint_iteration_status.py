"""The one-point-per-wheel multiplier solve of normal and creep forces in ``contact_kernel_geo``
where its fixed-point iteration does not converge (issue 8: the sweep's stops at 20 m/s).

Before, that iteration ended the run: status 14 ("did not converge in 30 joint iterations") or
16/17 ("the iteration cycles", Painleve-type). At the two stored states below a solution with
both wheels loaded exists (checked here on the equations written out from the per-contact
``creep_force``, not on the kernel's solver): lut 20 m/s x0.5 (status 14: the fixed point
alternates with a contraction of about 0.6 per iterate and needs some 35 iterations) and expfit
20 m/s x2 (status 17: a two-cycle between a loaded right wheel with its saturated creep force
and a pulled one without). The kernel now hands such a state to the safeguarded Newton
continuation (``joint_solve``) and returns the solution (status 0): its contact forces carry the
load (vertical force and roll moment) to 1e-6 of it, with each wheel's creep force that of the
creep law at its normal force. Status 14 is retired (the iteration no longer stops there).
States: tests/data/joint_normal_creep_states.json (tests/joint_states.py)."""

import math

import numpy as np
import pytest

from exurail.methods import contact_forces as cf
from joint_states import Balance, kernel_args, load_states

STATES = load_states()


@pytest.fixture(scope="module")
def case(one_point_kernel_case):
    return one_point_kernel_case


def test_converging_iteration_is_ok(case):
    out = np.zeros(cf.N_OUT)
    assert cf._contact_kernel_geo.py_func(*case, out) == 0
    assert out[cf.I_LEFT] > 0 and out[cf.I_RIGHT] > 0


@pytest.mark.parametrize("name", ["lut_20mps_x0.5", "expfit_20mps_x2"])
def test_states_the_fixed_point_missed_are_solved(name):
    s = STATES[name]
    assert ("did not converge" in s["stop_message_before"]
            or "iteration cycles" in s["stop_message_before"])
    bal = Balance(s)
    out = np.zeros(cf.N_OUT)
    st = cf.contact_kernel_geo(*kernel_args(s), out)
    assert st == 0
    nl, nr = out[cf.I_LEFT], out[cf.I_RIGHT]
    assert nl > 0.0 and nr > 0.0
    scale = abs(s["load_z"]) + abs(s["load_mx"]) / 0.75
    # Newton's law on the kernel's applied contact forces (all of them, normal and creep)
    assert abs(out[2] - s["load_z"]) < 1e-6 * scale
    assert abs(out[3] - s["load_mx"]) < 1e-6 * scale
    # ... and the same normal forces solve the equations written out independently
    r = bal.residual(nl, nr)
    assert math.hypot(r[0], r[1] / 0.75) < 1e-6 * scale
    for side, base in ((0, cf.I_LEFT), (1, cf.I_RIGHT)):
        *_, fx, fy = bal.contact(side, out[base])
        assert out[base + 1] == pytest.approx(fx, rel=1e-9, abs=1e-9)
        assert out[base + 2] == pytest.approx(fy, rel=1e-9, abs=1e-9)


def test_status_14_is_retired():
    assert 14 not in cf.STATUS and 14 not in cf.SOFT_STATUS
