"""Statuses 16/17 of the one-point-per-wheel multiplier solve in ``contact_kernel_geo``: a wheel
unloaded by the creep forces (issue 8: the sweep's stops at 20 m/s x1 and x2, new S1002).

At the two stored states (the wheelset rebounding from its flange, tests/joint_states.py) the
frictionless balance loads both wheels, but with the creep forces no pair of normal forces
N_L, N_R >= 0 carries the load the z/roll constraint carries: checked here independently of the
kernel's solver, by minimising the residual of the equations written out from the per-contact
``creep_force`` over 0 <= N <= 4 load_z (grid and bounded local search): its smallest norm is
above 10 % of the vertical load (measured 17.5 % and 18.4 %). The tread wheel's saturated lateral creep
force (about 0.37 N) moves its line of action onto the flange contact's, so the contacts cannot
make the roll moment; before, the fixed-point iteration ended the run (status 14 or 16,
"cycles"), and where it converged it gave the flange wheel -280 kN (pulled onto its rail) and
the tread wheel 105 kN with a 35 kN creep force. Now the kernel unloads the flange wheel (16 /
17): it carries nothing, the tread wheel carries the vertical force with its creep force (of the
creep law at its normal force), and the roll moment no contact force can make is left to the
z/roll constraint; the pre-step counts these steps and stops the run as lift-off where they last
over the lift-off window (test_unloaded_by_friction_persistence)."""

import math

import numpy as np
import pytest

from exurail.methods import contact_forces as cf
from joint_states import Balance, kernel_args, load_states

STATES = load_states()


@pytest.mark.parametrize("name, status", [("lut_20mps_x1", 16), ("lut_20mps_x2", 17)])
def test_a_wheel_the_creep_forces_unload_is_unloaded(name, status):
    s = STATES[name]
    bal = Balance(s)
    lz = s["load_z"]
    # the frictionless balance loads both wheels ...
    g = np.array(s["geo"])
    n0l, n0r, ok = cf.solve_2x2(*_frictionless(g, s["yaw"]), lz, s["load_mx"])
    assert ok and n0l > 0.0 and n0r > 0.0
    # ... and with the creep forces no admissible normal forces exist (independent check)
    assert bal.min_admissible_residual() > 0.10 * abs(lz)
    out = np.zeros(cf.N_OUT)
    st = cf.contact_kernel_geo(*kernel_args(s), out)
    assert st == status and status in cf.SOFT_STATUS and status in cf.JAM_STATUS
    unloaded, loaded = (cf.I_LEFT, cf.I_RIGHT) if status == 16 else (cf.I_RIGHT, cf.I_LEFT)
    tail_u = cf.I_TAIL + (0 if status == 16 else cf.N_TAIL)
    tail_l = cf.I_TAIL + (cf.N_TAIL if status == 16 else 0)
    assert out[unloaded] == 0.0 and out[unloaded + 1] == 0.0 and out[unloaded + 2] == 0.0
    assert out[tail_u + 4] == 0.0
    # the loaded wheel carries the vertical force with its creep law's creep force
    assert out[tail_l + 1] == pytest.approx(lz, rel=1e-9)
    side = 1 if status == 16 else 0
    *_, fx, fy = bal.contact(side, out[loaded])
    assert out[loaded + 2] == pytest.approx(fy, rel=1e-9) and abs(fy) > 0.3 * abs(lz)
    assert math.isfinite(out[3])
    text = cf.STATUS[status]
    assert ("left" if status == 16 else "right") + " wheel is unloaded by the creep forces" in text
    assert "Painleve-type" in text and "lift-off window" in text


def _frictionless(g, yaw):
    cps = math.cos(yaw)
    dl, dr = g[7], g[12]
    nly, nlz, nry, nrz = -math.sin(dl), math.cos(dl), math.sin(dr), math.cos(dr)
    ml = g[8] * cps * nlz - g[9] * nly
    mr = g[13] * cps * nrz - g[14] * nry
    return nlz, nrz, ml, mr


def test_unloaded_by_friction_persistence():
    """The pre-step's rule: each converged step with status 16/17 is counted with its x; the run
    stops as lift-off once they have followed each other over the lift-off window (30 ms: ten
    steps of 3 ms), and any other status in between starts the count again."""
    from types import SimpleNamespace

    from exurail.errors import SimulationError
    from exurail.mbs.wheelset import WheelsetContact

    def stop(t, q, cause):
        raise SimulationError(cause)
    c = SimpleNamespace(_t_unf=None, _unf_s=0.0, unloaded_steps=0, unloaded_x=[],
                        liftoff_window=0.03, _stop=stop)
    rule = WheelsetContact._unloaded_by_friction
    h = 0.003
    t = 0.0
    for k in range(9):                      # 0 ... 24 ms of unloaded steps, then a loaded one
        t += h
        rule(c, t, (10.0 + k, 0.0), 16)
    t += h
    rule(c, t, (19.0, 0.0), 0)
    assert c.unloaded_steps == 9 and c.unloaded_x[0] == 10.0 and c._unf_s == 0.0
    for k in range(9):                      # each step stands for the interval before it
        t += h
        rule(c, t, (20.0 + k, 0.0), 17)
    with pytest.raises(SimulationError, match="right wheel has been unloaded by the creep"):
        t += h
        rule(c, t, (30.0, 0.0), 17)
    assert c.unloaded_steps == 19
