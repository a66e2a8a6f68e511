"""EN 15302 Klingel conicity of measured-type wheelset pairs (exurail's profiles) against an
independent step-by-step integration of the kinematic equation, and analytic limits.

The independent computation (``ode_conicity``) knows nothing of exurail's energy method: it
integrates ``y'' = -delta_r(y) / (2 b0 r0)`` with scipy's ``solve_ivp`` from a turning point
``(y_s, 0)``, shoots on ``y_s`` until half the peak-to-peak of the motion is the amplitude, and
measures the wavelength as the mean spacing of the upward zero crossings of ``y - mean`` (mean =
the midpoint of the motion's extremes) over three periods."""

import math
import re

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from exurail.geometry.conicity import (conicity_of_track, en15302_tolerance, equivalent_conicity,
                                       klingel)
from exurail.geometry.contact_search import contact_search
from exurail.errors import OscillationError, TableRangeError
from exurail.geometry.profiles import s1002_worn
from exurail.geometry.placement import WheelsetTrack

B0R0 = 0.75 * 0.46
Y = np.arange(-0.014, 0.014 + 1e-9, 2e-5)
#: relative agreement of the energy method and the step-by-step integration: both are exact
#: for the piecewise-linear delta_r up to the ODE tolerance (1e-10) and the wavelength
#: quadrature (20000 points); 1e-3 leaves room for the integrator's steps across the kinks.
REL = 1e-3


def _rhs(y, dr):
    k = 1.0 / (2.0 * B0R0)
    return lambda _x, s: (s[1], -k * np.interp(s[0], y, dr))


def ode_half_swing(y, dr, y_start):
    """From the upper turning point (y_start, 0) to the next turning point: the lower one."""
    def turn(_x, s):
        return s[1]
    turn.direction, turn.terminal = 1.0, True
    span = 4 * math.pi * math.sqrt(B0R0 / 0.0005)
    sol = solve_ivp(_rhs(y, dr), (0.0, span), (y_start, 0.0), rtol=1e-9,
                    atol=1e-12, events=turn)
    if sol.t_events[0].size == 0:
        return y[0], span                 # did not come back within lambda >= 0.0005
    return float(sol.y_events[0][0][0]), float(sol.t_events[0][0])


def ode_conicity(y, dr, amplitude, y_eq):
    """The independent Klingel conicity (see the module docstring)."""
    def miss(s):
        return 0.5 * (s - ode_half_swing(y, dr, s)[0]) - amplitude
    y_s = brentq(miss, max(y_eq, y[0]) + 1e-7, min(y_eq + 2.2 * amplitude, y[-1] - 1e-6),
                 xtol=1e-9)
    y_low, t_half = ode_half_swing(y, dr, y_s)
    mean = 0.5 * (y_s + y_low)

    def up(_x, s):
        return s[0] - mean
    up.direction = 1.0
    sol = solve_ivp(_rhs(y, dr), (0.0, 7.0 * t_half), (y_s, 0.0), rtol=1e-9,
                    atol=1e-12, events=up)
    ev = sol.t_events[0]
    assert ev.size >= 3, "fewer than three periods"
    wl = float(np.mean(np.diff(ev)))
    return B0R0 * (2 * math.pi / wl) ** 2, mean


def dr_of(track):
    return contact_search(track, Y, 0.0)["dr_m"]


def equilibrium(y, dr):
    i = np.nonzero((dr[:-1] < 0) & (dr[1:] >= 0))[0]
    j = i[np.argmin(np.abs(y[i]))]
    return float(y[j] - dr[j] * (y[j + 1] - y[j]) / (dr[j + 1] - dr[j]))


def flat_centre(dr, c):
    """S1002/60E1's delta_r pulled apart by a flat centre of half-width c (a cylindrical band)."""
    out = np.zeros_like(dr)
    out[Y > c] = np.interp(Y[Y > c] - c, Y, dr)
    out[Y < -c] = np.interp(Y[Y < -c] + c, Y, dr)
    return out


def several_crossings(dr):
    return dr - 0.0008 * (np.exp(-((Y - 0.0016) / 0.0005) ** 2)
                          - np.exp(-((Y + 0.0016) / 0.0005) ** 2))


CASES = {
    # wheel diameters 920 / 918 mm (EN 15302's unequal-radii family): delta_r offset by 1 mm
    "radii_920_918": lambda: dr_of(WheelsetTrack(r0_right=0.459)),
    # mixed profiles: new S1002 left, worn S1002 right: asymmetric, equilibrium at +3.3 mm
    "mixed_new_worn": lambda: dr_of(WheelsetTrack(wheel_right=s1002_worn())),
    # both: the equilibrium near 0 but left and right flanks of different shape
    "mixed_and_radii": lambda: dr_of(WheelsetTrack(wheel_right=s1002_worn(), r0_right=0.459)),
    # a flat centre of +-1.5 mm (conicity 0 inside it)
    "flat_centre": lambda: flat_centre(dr_of(WheelsetTrack()), 0.0015),
    # several zero crossings: S1002's delta_r with two dips (a wheel worn hollow on both sides
    # of the tread): crossings at -1.76, -1.40, 0, +1.38, +1.74 mm, three stable equilibria
    "several_crossings": lambda: several_crossings(dr_of(WheelsetTrack())),
}
AMPS = (0.001, 0.002, 0.003, 0.004, 0.005)


@pytest.fixture(scope="module")
def deltas():
    return {k: f() for k, f in CASES.items()}


@pytest.mark.parametrize("case", sorted(CASES))
def test_klingel_agrees_with_step_by_step_integration(deltas, case):
    dr = deltas[case]
    y_eq = equilibrium(Y, dr)
    rows = []
    for a in AMPS:
        lam, info = klingel(Y, dr, a, B0R0, details=True)
        if lam == 0.0:
            rows.append((a, lam, None, info.get("note")))
            continue
        ref, mean = ode_conicity(Y, dr, a, y_eq)
        rows.append((a, lam, ref, mean))
        assert lam == pytest.approx(ref, rel=REL), (case, a)
        assert info["mean_m"] == pytest.approx(mean, abs=2e-6)
    print(case, [(a * 1e3, round(lam, 4), None if r is None else round(r, 4)) for a, lam, r, _ in
                 rows])
    assert sum(r[2] is not None for r in rows) >= 3


def test_flat_centre_gives_zero_inside_and_rises_outside(deltas):
    dr = deltas["flat_centre"]
    lam = equivalent_conicity(Y, dr, [0.0005, 0.001, 0.0015, 0.0016, 0.002, 0.003])
    assert list(lam[:3]) == [0.0, 0.0, 0.0]
    assert 0 < lam[3] < lam[4] < lam[5]
    # the step-by-step motion just outside the flat centre: a very long wavelength
    ref, _ = ode_conicity(Y, dr, 0.0016, 0.0)
    assert ref == pytest.approx(lam[3], rel=REL) and ref < 0.03


def test_several_crossings_inner_well_separatrix_and_beyond(deltas):
    """Oscillations inside the central well up to 1.396 mm; none about the centre between that
    and 1.929 mm (separatrices: an OscillationError saying so, not a silent 0); beyond,
    oscillations across the three wells. The
    step-by-step motion confirms the values inside the well and the fall towards 0 at both
    edges of the gap (next to a separatrix the wavelength depends logarithmically on the
    distance to it, so there the two computations are compared by the trend, not the digits)."""
    dr = deltas["several_crossings"]
    assert np.nonzero(np.diff(np.sign(dr)))[0].size == 5
    with pytest.raises(OscillationError) as exc:
        klingel(Y, dr, 0.0015)
    msg = str(exc.value)
    print(msg)
    # why, and which y ranges the oscillations on either side of the gap reach
    assert "separatrix" in msg and "amplitude 1.396 mm" in msg and "amplitude 1.929 mm" in msg
    assert re.search(r"reach at most y = -1\.\d+ \.\.\. 1\.\d+ mm", msg), msg
    assert klingel(Y, dr, 0.0013) == pytest.approx(ode_conicity(Y, dr, 0.0013, 0.0)[0], rel=REL)
    ode = {a: ode_conicity(Y, dr, a, 0.0)[0] for a in (0.001, 0.00139, 0.00195, 0.003)}
    ours = {a: klingel(Y, dr, a) for a in ode}
    for d in (ode, ours):
        assert d[0.00139] < 0.35 * d[0.001] and d[0.00195] < 0.35 * d[0.003]
    print("several crossings, energy / step-by-step:",
          {a * 1e3: (round(ours[a], 4), round(ode[a], 4)) for a in ode})


def test_the_cli_refuses_an_amplitude_on_a_separatrix(deltas, tmp_path, capsys):
    """`exurail conicity --delta-r several_wells.csv --amplitude 0.0016`: no oscillation has that
    amplitude; the command says so (an error: the reason and the y ranges), never prints 0."""
    from exurail.cli import main
    f = tmp_path / "several_wells.csv"
    np.savetxt(f, np.column_stack([Y, deltas["several_crossings"]]), delimiter=",",
               header="y_m,dr_m", comments="")
    assert main(["conicity", "--delta-r", str(f), "--amplitude", "0.0016"]) != 0
    cap = capsys.readouterr()
    assert "separatrix" in cap.err and "reach at most y =" in cap.err, cap
    assert "0.0000" not in cap.out
    assert main(["conicity", "--delta-r", str(f), "--amplitude", "0.001", "0.003"]) == 0


def test_the_range_error_says_how_far_the_oscillation_would_go():
    """A cone given over |y| <= 3 mm asked for 4 mm: the oscillation (mean 0) would reach
    y = 4 mm, 1 mm beyond the data."""
    y = np.linspace(-0.003, 0.003, 301)
    with pytest.raises(TableRangeError, match=r"would reach about y = 4\.000 mm \(1\.000 mm "
                       r"beyond the data"):
        klingel(y, 0.3 * y, 0.004)


def test_the_cli_computes_the_unequal_radii_and_mixed_pairs(capsys):
    from exurail.cli import main
    import json
    out = {}
    for name, extra in (("radii", ["--r0-right", "0.459"]),
                        ("mixed", ["--wheel-right", "s1002-worn"])):
        assert main(["conicity", "--amplitude", *[str(a) for a in AMPS], "--json", *extra]) == 0
        out[name] = json.loads(capsys.readouterr().out)["conicity"]
    lam_r, _ = conicity_of_track(WheelsetTrack(r0_right=0.459), list(AMPS))
    np.testing.assert_allclose(out["radii"], lam_r, rtol=1e-12)
    assert all(np.isfinite(out["mixed"])) and min(out["mixed"]) > 0


# -- analytic limits ------------------------------------------------------------------------
@pytest.mark.parametrize("lam", [0.05, 0.15, 0.4])
@pytest.mark.parametrize("offset", [0.0, 1e-3, -2e-3])
def test_pure_and_offset_cone(lam, offset):
    """delta_r = 2 lam y + d: a cone about the shifted equilibrium -d / (2 lam)."""
    y = np.linspace(-0.03, 0.03, 6001)
    for a in (0.001, 0.003, 0.006):
        assert equivalent_conicity(y, 2 * lam * y + offset, a) == pytest.approx(lam, rel=1e-6)


def test_asymmetric_cone():
    """Different cones each side: L = pi/k1 + pi/k2, lambda_e = 4 / (lam1^-1/2 + lam2^-1/2)^2
    for every amplitude (the mean moves towards the softer side)."""
    l1, l2 = 0.1, 0.3
    y = np.linspace(-0.02, 0.02, 4001)
    want = 4 / (1 / math.sqrt(l1) + 1 / math.sqrt(l2)) ** 2
    for a in (0.001, 0.004):
        lam, info = klingel(y, np.where(y > 0, 2 * l1 * y, 2 * l2 * y), a, details=True)
        assert lam == pytest.approx(want, rel=1e-6)
        assert info["mean_m"] > 0.0           # the flatter (right) flank is reached farther


def test_cone_with_flat_centre():
    """delta_r = 2 lam (y -+ c) outside |y| <= c, 0 inside: L = (2 pi / k)(1 + 2c / (pi (A - c)))
    so lambda_e = lam / (1 + 2c / (pi (A - c)))^2 for A > c, 0 for A <= c."""
    lam, c = 0.15, 0.0015
    y = np.linspace(-0.015, 0.015, 3001)
    dr = np.where(np.abs(y) > c, 2 * lam * (y - c * np.sign(y)), 0.0)
    for a in (0.001, 0.0015, 0.002, 0.003, 0.006):
        want = 0.0 if a <= c else lam / (1 + 2 * c / (math.pi * (a - c))) ** 2
        assert equivalent_conicity(y, dr, a) == pytest.approx(want, rel=1e-6, abs=1e-12)


def test_leaving_the_data_is_a_clear_error():
    y = np.linspace(-0.012, 0.012, 1201)
    with pytest.raises(TableRangeError, match=r"beyond the end of the delta_r data on the left "
                       r"\(y = -12.000 mm.*largest amplitude is 5.333 mm"):
        equivalent_conicity(y, 0.3 * y + 2e-3, 0.006)


def test_tolerance_of_the_standard_is_wider_than_the_check():
    """The agreement demanded above is far inside EN 15302's acceptance band."""
    assert REL * 0.4 < en15302_tolerance(0.4) and REL * 0.05 < en15302_tolerance(0.05)
