"""Statuses 16/17 of the one-point-per-wheel multiplier solve in ``contact_kernel_geo``: a
friction clip,
no admissible normal forces with the creep law's forces (issue 8: the sweep's stops at 20 m/s
x1 and x2, new S1002).

At the two stored states (the wheelset rebounding from its flange, tests/joint_states.py) the
frictionless balance loads both wheels, but with the creep forces no pair of normal forces
N_L, N_R >= 0 carries the load the z/roll constraint carries: checked here independently of the
kernel's solver, by minimising the residual of the equations written out from the per-contact
``creep_force`` over 0 <= N <= 4 load_z (grid and bounded local search): its smallest norm is
above 10 % of the vertical load (measured 17.5 % and 18.4 %). The tread wheel's saturated
lateral creep force (0.37 N per N) moves its line of action onto the flange contact's, so the
contacts cannot make the roll moment; before, the fixed-point iteration ended the run (status 14
or 16, "cycles"), and where it converged it gave the flange wheel -280 kN (pulled onto its rail)
and the tread wheel 105 kN with a 35 kN creep force. Now the kernel follows the equations from
the frictionless balance with the creep forces scaled by s = 0 ... 1 and stops where the flange
wheel unloads: a friction clip (16 / 17), the creep forces of both wheels scaled down by that
s < 1 (a regularisation that keeps the wheelset on its rail, not sticking), the normal forces
carrying the load with them. The kernel's N_balance (the lift-off mean's input) keeps the full
balance's signed normal force (test_clip_feeds_full_balance_to_liftoff). The pre-step counts
these steps and stops the run, with the message "friction clip: no admissible normal forces
...", where they fill at least half of the lift-off window (test_jam_persistence)."""

import math

import numpy as np
import pytest

from exurail.methods import contact_forces as cf
from joint_states import Balance, kernel_args, load_states

STATES = load_states()


@pytest.mark.parametrize("name, status", [("lut_20mps_x1", 16), ("lut_20mps_x2", 17)])
def test_no_admissible_normal_forces_is_a_jam(name, status):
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
    named, other = (cf.I_LEFT, cf.I_RIGHT) if status == 16 else (cf.I_RIGHT, cf.I_LEFT)
    # the named wheel is the one the creep forces unload: (nearly) no normal force left
    assert 0.0 <= out[named] < 0.01 * abs(lz) and out[other] > 0.9 * abs(lz)
    # the contact forces carry the load (Newton's law on the applied forces) ...
    scale = abs(lz) + abs(s["load_mx"]) / 0.75
    assert abs(out[2] - lz) < 1e-6 * scale and abs(out[3] - s["load_mx"]) < 1e-6 * scale
    # ... with the creep law's creep forces of both wheels scaled by one factor below 1
    ratios = []
    for side, base in ((0, cf.I_LEFT), (1, cf.I_RIGHT)):
        *_, fx, fy = bal.contact(side, out[base])
        ratios += [out[base + 1] / fx, out[base + 2] / fy]
    assert 0.0 <= ratios[0] < 1.0 and np.allclose(ratios, ratios[0], rtol=1e-9)
    assert math.isfinite(out[3])
    text = cf.STATUS[status]
    assert "a friction clip" in text and "Painleve-type" in text and "lift-off window" in text
    assert "stops as lift-off" not in text
    assert ("left" if status == 16 else "right") + " wheel carrying the smaller" in text


def _frictionless(g, yaw):
    cps = math.cos(yaw)
    dl, dr = g[7], g[12]
    nly, nlz, nry, nrz = -math.sin(dl), math.cos(dl), math.sin(dr), math.cos(dr)
    ml = g[8] * cps * nlz - g[9] * nly
    mr = g[13] * cps * nrz - g[14] * nry
    return nlz, nrz, ml, mr


def _rule_host():
    from types import SimpleNamespace

    from exurail.errors import SimulationError
    from exurail.mbs.wheelset import TimeWindow

    def stop(t, q, cause):
        raise SimulationError(cause)
    return SimpleNamespace(_jam_window=TimeWindow(), jam_steps=0,
                           jam_x=[], liftoff_window=0.03, _stop=stop)


def test_jam_persistence():
    """The pre-step's rule: each converged step with status 16/17 (a friction clip) is counted
    with its x; each step stands for the interval since the previous one, and the run stops
    once clip steps fill at least half of the last lift-off window (30 ms: ten steps of 3 ms)."""
    from exurail.errors import SimulationError
    from exurail.mbs.wheelset import WheelsetContact

    rule = WheelsetContact._jammed
    c = _rule_host()
    h = 0.003
    t = 0.0
    for k in range(4):                      # 4 clips, then 7 clean steps: below half
        t += h
        rule(c, t, (10.0 + k, 0.0), 16)
    for k in range(7):
        t += h
        rule(c, t, (14.0 + k, 0.0), 0)
    assert c.jam_steps == 4 and c.jam_x[0] == 10.0
    for k in range(4):                      # window: 6 clean + 4 clips < 50 %
        t += h
        rule(c, t, (30.0 + k, 0.0), 17)
    with pytest.raises(SimulationError, match="right wheel the less loaded"):
        t += h                              # 5 of 10: half the window
        rule(c, t, (34.0, 0.0), 17)
    assert c.jam_steps == 9


def test_alternating_jam_stops():
    """A clip every other step (a period-2 alternation) fills half the window: the run stops,
    which a count of consecutive clip steps never does."""
    from exurail.errors import SimulationError
    from exurail.mbs.wheelset import WheelsetContact

    rule = WheelsetContact._jammed
    c = _rule_host()
    t = 0.0
    with pytest.raises(SimulationError, match="friction clip"):
        for k in range(40):
            t += 0.003
            rule(c, t, (float(k), 0.0), 16 if k % 2 else 0)
    assert 0.03 - 1e-9 <= t <= 0.036


def test_clip_feeds_full_balance_to_liftoff():
    """In a friction-clip step the lift-off mean reads (N_balance) the full balance's signed
    normal force, not the clip's: at lut_20mps_x1 the fixed point with the creep law's forces
    converges with the flange wheel pulled onto its rail (about -280 kN), which the clip keeps
    at a few N."""
    s = STATES["lut_20mps_x1"]
    out = np.zeros(cf.N_OUT)
    assert cf.contact_kernel_geo(*kernel_args(s), out) == 16
    assert 0.0 <= out[cf.I_LEFT] < 0.01 * abs(s["load_z"])
    assert out[cf.I_TAIL + 4] < -10.0 * abs(s["load_z"])
    assert out[cf.I_TAIL + cf.N_TAIL + 4] > 0.0


def test_converged_pull_by_creep_forces_is_a_clip():
    """The second trigger: the fixed-point iteration converges, but to a wheel that only the
    creep forces pull onto its rail (the frictionless balance loads both). Constructed from
    lut_20mps_x1: its last step's creep forces per unit normal force (``prev``) replaced by
    those of the full balance's fixed point (flange wheel pulled, -280 kN: none; tread wheel
    at its normal force there), so that the iteration converges at once. It is a friction
    clip (16), not a lift-off (3), with the pull kept in N_balance for the lift-off mean."""
    s = dict(STATES["lut_20mps_x1"])
    out = np.zeros(cf.N_OUT)
    assert cf.contact_kernel_geo(*kernel_args(s), out) == 16
    n_l, n_r = out[cf.I_TAIL + 4], out[cf.I_TAIL + cf.N_TAIL + 4]
    assert n_l < 0.0 < n_r
    cx, ky, u, n, vy, vz, wx, wy, wz = Balance(s).sides[1]
    r = cf.creep_force(n_r, cx, ky, u[0], u[1], u[2], n[0], n[1], n[2], vy, vz, wx, wy, wz,
                       s["speed"], np.array(s["material"]))
    s["prev"] = [0.0, 0.0, r[10] / n_r, r[11] / n_r]
    out2 = np.zeros(cf.N_OUT)
    st = cf.contact_kernel_geo(*kernel_args(s), out2)
    # the same fixed point: reached by the iteration itself now (not by full_balance's Newton)
    assert abs(out2[cf.I_TAIL + 4] - n_l) < 1e-6 * abs(n_l)
    assert st == 16
    assert 0.0 <= out2[cf.I_LEFT] < 0.01 * abs(s["load_z"])


@pytest.mark.parametrize("name", ["lut_20mps_x1", "lut_20mps_x2"])
def test_clip_scale_resolved(name):
    """The path's end is bisected to JOINT_S_TOL (1e-9) in s: the unloading wheel ends at
    N = 0 to within that tolerance's share of the load (before: s on a 1/1024 grid, N_flange
    5-24 N, jumping with the load), and the clipped forces follow a load change of 1e-4 steps
    smoothly (no step of the other wheel's lateral creep force beyond twice the mean step)."""
    s0 = STATES[name]
    named, other = [], []
    for k in range(-10, 11):
        s = dict(s0)
        s["load_z"], s["load_mx"] = s0["load_z"] * (1 + k * 1e-4), s0["load_mx"] * (1 + k * 1e-4)
        out = np.zeros(cf.N_OUT)
        st = cf.contact_kernel_geo(*kernel_args(s), out)
        assert st in cf.JAM_STATUS
        i, o = (cf.I_LEFT, cf.I_RIGHT) if st == 16 else (cf.I_RIGHT, cf.I_LEFT)
        assert 0.0 <= out[i] < 1e-6 * abs(s["load_z"])
        named.append(out[i])
        other.append(out[o + 2])
    steps = np.abs(np.diff(other))
    assert steps.max() < 2.0 * steps.mean()
