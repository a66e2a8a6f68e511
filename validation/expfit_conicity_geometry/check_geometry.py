"""Validation: the geometry of methods 2-3 (exponential fit, constant conicity) is consistent
with its own normals (virtual work), bounded over the whole range, has a constant Hertz
semi-axis ratio, and the worn fit guides the wheelset at its flange (README.md)."""

import json
import math

import numpy as np
import pytest

from exurail.cli import main
from exurail.geometry.expfit import SideFit
from exurail.methods import make_method
from exurail.modelfile import load_model
from exurail.mechanics.normal_force import normal_force_kernel
from exurail.rigs.contact import rig_forces
from exurail.scenarios.run import PROFILES, build_method, build_track

W = 1813.0 * 9.81                      # gravity only (the source study's wheelset)
H = 1e-6                               # finite-difference step of the reported z [m]


@pytest.fixture(scope="module")
def methods():
    model = load_model()
    out = {}
    for prof in PROFILES:
        track = build_track(model, prof)
        ex = build_method("expfit", track, model)
        out[prof, "expfit"] = ex
        for v in ("constant", "rolled"):
            out[prof, f"conicity-{v}"] = make_method("conicity", track, contact_angles=v)
    return out


def tread(methods, prof, ga=0.0):
    """The tread: both wheels' u = +-y' - ga/2 up to 0.5 mm before the fit's flange contact
    (6.26 mm new, 7.86 mm worn), where the weighting of the fit is 1."""
    u_t = methods[prof, "expfit"].fit.left.flange_contact_u - 5e-4
    return np.linspace(-u_t - 0.5 * ga, u_t + 0.5 * ga, 241)


def lateral_residual(m, y, ga=0.0, admissible=None):
    """Frictionless eq. 9 with gravity only: (sum N_s n_s,y, W dz/dy', sum N_s n_s,y) with
    dz/dy' by central differences of the reported z. Every position must have an admissible
    balance (both normal forces positive) unless ``admissible`` (a list) is given: then it
    receives the mask of admissible positions and the residual is NaN elsewhere."""
    g = m.geometry(y, ga)
    dz = (m.geometry(y + H, ga)["z_m"] - m.geometry(y - H, ga)["z_m"]) / (2 * H)
    fy = np.empty(y.size)
    mask = np.ones(y.size, dtype=bool)
    for i in range(y.size):
        dl, dr = g["delta_left_rad"][i], g["delta_right_rad"][i]
        nl = (0.0, -math.sin(dl), math.cos(dl))
        nr = (0.0, math.sin(dr), math.cos(dr))
        fl, fr, ok = normal_force_kernel(nl, nr, (0.0, g["cy_left_m"][i], g["cz_left_m"][i]),
                                         (0.0, g["cy_right_m"][i], g["cz_right_m"][i]),
                                         (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), -W, 0.0)
        mask[i] = ok and fl > 0 and fr > 0
        if admissible is None:
            assert mask[i], f"eq. 9 inadmissible at y' = {y[i] * 1e3:.3f} mm"
        fy[i] = fl * nl[1] + fr * nr[1] if mask[i] else np.nan
    if admissible is not None:
        admissible.append(mask)
    return fy, W * dz, g


def roll_lever(g, side):
    """The flange normal's roll lever ``cy cos(delta) + cz sin(delta)`` (left; mirrored right) of
    each position [m]: negative beyond about 57 deg, where eq. 9 has no admissible solution."""
    d = g[f"delta_{side}_rad"]
    sgn = 1.0 if side == "left" else -1.0
    return sgn * g[f"cy_{side}_m"] * np.cos(d) + g[f"cz_{side}_m"] * np.sin(d)


@pytest.mark.parametrize("name", ["expfit", "conicity-rolled"])
@pytest.mark.parametrize("profile", PROFILES)
def test_lateral_resultant_balances_the_height_gradient(methods, profile, name):
    """Virtual work of the rigid constraint z(y'), roll(y'): sum N n_y + W dz/dy' = 0 within
    1 % of max |W dz/dy'| over the tread, at ga = 0, on other ga lines of the table (2 mm) and
    between them (1.25 and -3.35 mm: off the lines of both tables, 0.1 mm apart for expfit,
    0.2 mm for conicity)."""
    m = methods[profile, name]
    for ga in (0.0, 0.002, 0.00125, -0.00335):
        fy, wdz, _ = lateral_residual(m, tread(methods, profile, ga), ga)
        scale = np.max(np.abs(wdz))
        res = np.max(np.abs(fy + wdz))
        print(f"{profile} {name} ga = {ga * 1e3:+.2f} mm: max |sum N n_y + W dz/dy'| = "
              f"{res:.3g} N, max |W dz/dy'| = {scale:.1f} N ({100 * res / scale:.4f} %)")
        assert res <= 0.01 * scale


@pytest.mark.parametrize("name", ["expfit", "conicity-rolled"])
@pytest.mark.parametrize("profile", PROFILES)
def test_lateral_resultant_on_the_flange_at_ideal_gauge(methods, profile, name):
    """At ga = 0 (where z and roll are integrated) the balance holds over the whole range,
    flange included: 1 % of max |W dz/dy'| there, wherever eq. 9 is admissible. It is not (a
    normal force negative) exactly where the flange normal's roll lever is negative (expfit since
    its flange follows the search to 70 deg, 2026-12-17: new 6.175-7.475 mm, worn 7.825-9.100 mm
    at ga = 0; the search's own geometry has such a band too), one band per side around the
    steepest angle; conicity has none. The band contains both joints of the fit's flange
    pieces (flange contact 6.255 / 7.855 mm, the steepest point 6.40 / 8.00 mm), so this check
    does not cover the table's miss there (README.md, "Open (review 2026-12-17)")."""
    m = methods[profile, name]
    y = np.linspace(-0.014, 0.014, 1121)
    adm = []
    fy, wdz, g = lateral_residual(m, y, admissible=adm)
    ok = adm[0]
    res, scale = np.max(np.abs(fy + wdz)[ok]), np.max(np.abs(wdz)[ok])
    print(f"{profile} {name}, |y'| <= 14 mm: {res:.3g} N of {scale:.1f} N; eq. 9 inadmissible "
          f"at {np.count_nonzero(~ok)} of {y.size} positions")
    assert res <= 0.01 * scale
    negative = (roll_lever(g, "left") < 0) | (roll_lever(g, "right") < 0)
    assert np.array_equal(~ok, negative)
    if name == "expfit":
        steep = methods[profile, "expfit"].fit.left.flange[0]
        for sgn in (1.0, -1.0):
            band = y[~ok & (sgn * y > 0)] * sgn
            print(f"  band {band.min() * 1e3:.3f} ... {band.max() * 1e3:.3f} mm")
            assert band.size and band.min() <= steep <= band.max()
            assert band.size == round((band.max() - band.min()) / (y[1] - y[0])) + 1  # one band
    else:
        assert ok.all()


@pytest.mark.parametrize("profile", PROFILES)
def test_constant_contact_angles_cancel_laterally(methods, profile):
    """Constant angles, z and roll constant: dz/dy' = 0, so the normals' lateral components
    must cancel: within 1 % of one wheel's lateral component W tan(delta0) / 2."""
    m = methods[profile, "conicity-constant"]
    y = tread(methods, profile)
    fy, wdz, g = lateral_residual(m, y)
    assert np.max(np.abs(wdz)) <= 1e-9 * W
    assert np.all(g["delta_left_rad"] == m.contact_angle)
    assert np.all(g["delta_right_rad"] == m.contact_angle)
    scale = 0.5 * W * math.tan(m.contact_angle)
    print(f"{profile}: max |sum N n_y| = {np.max(np.abs(fy)):.3g} N against {scale:.1f} N")
    assert np.max(np.abs(fy)) <= 0.01 * scale


@pytest.mark.parametrize("name", ["expfit", "conicity-rolled"])
@pytest.mark.parametrize("profile", PROFILES)
def test_reported_slopes_are_those_of_the_height_and_roll(methods, profile, name):
    """The constraint's Jacobian (dz/dy', droll/dy', dz/dga, droll/dga) is the derivative of the
    z and roll the constraint prescribes, over the whole range (between the table's ga lines,
    0.1 mm (expfit) / 0.2 mm (conicity) apart, where z is linear in ga; 1e-3 relative, central differences with h = 0.1 um:
    at the fit's steepest flange angle (a kink of delta, +25 to -360 rad/m, where dz/dy' is
    about 11) the cubic pieces' second derivative jumps by some 1e5 /m at a node, and a central
    difference straddling it is off by h times a quarter of that: 0.025 with h = 1 um (1.2e-3 of
    the slope, seen 2026-12-17), 0.0025 with 0.1 um)."""
    m = methods[profile, name]
    y = np.linspace(-0.0132, 0.0132, 529)
    h = 1e-7
    for ga in (0.00125, -0.00335):
        g = m.geometry(y, ga)
        for key, arg in (("z_m", "y"), ("roll_rad", "y"), ("z_m", "ga"), ("roll_rad", "ga")):
            if arg == "y":
                fd = (m.geometry(y + h, ga)[key] - m.geometry(y - h, ga)[key]) / (2 * h)
                got = g["dz_dy" if key == "z_m" else "droll_dy"]
            else:
                fd = (m.geometry(y, ga + h)[key] - m.geometry(y, ga - h)[key]) / (2 * h)
                got = g["dz_dga" if key == "z_m" else "droll_dga"]
            assert np.max(np.abs(got - fd)) <= 1e-3 * max(1.0, np.max(np.abs(fd)))


@pytest.mark.parametrize("profile", PROFILES)
def test_expfit_bounded_over_the_whole_range(methods, profile):
    """Over the method's whole range (|u| <= 15 mm): delta < pi/2, cos delta > 0, rolling radii
    0.40 ... 0.52 m; the kernel's geometry is the fit's (SideFit.r, SideFit.delta: the rising
    exponentials, the flank, the flange branch); the fit is continuous in value (not in slope)
    at its joints (flange contact u_hold, the steepest point u_peak) and pinned to the search there; r and delta held
    below the fitted domain (u < -10 mm) at the fit's end values."""
    m = methods[profile, "expfit"]
    y = np.linspace(-0.015, 0.015, 3001)
    g = m.geometry(y, 0.0)
    for side in ("left", "right"):
        d, r = g[f"delta_{side}_rad"], g[f"r_{side}_m"]
        assert np.all(d < 0.5 * math.pi) and np.all(np.cos(d) > 0)
        assert np.all((r > 0.40) & (r < 0.52))
    f = m.fit.left
    assert np.max(np.abs(g["delta_left_rad"] - f.delta(y))) <= 1e-12
    assert np.max(np.abs(g["r_left_m"] - f.r(y))) <= 1e-12
    assert np.max(np.abs(g["delta_right_rad"] - f.delta(-y))) <= 1e-12
    lo, hi = f.domain
    assert hi == pytest.approx(0.015)
    below = y < lo
    assert below.any()
    assert np.all(g["delta_left_rad"][below] == pytest.approx(float(f.delta_unbounded(lo))))
    assert np.all(g["r_left_m"][below] == pytest.approx(float(f.r_unbounded(lo))))
    u_peak, d_peak = f.flange[0], f.flange[2]
    i_fc, i_pk = (int(np.argmin(np.abs(f.u - x))) for x in (f.joint, u_peak))
    assert float(f.delta(f.joint)) == pytest.approx(float(f.delta_data[i_fc]), rel=1e-9)
    assert float(f.delta(u_peak)) == pytest.approx(float(f.delta_data[i_pk]), rel=1e-12)
    assert d_peak == pytest.approx(float(np.max(f.delta_data)), rel=1e-12)
    for x in (f.joint, u_peak):
        for fun in (f.delta, f.r):
            assert abs(float(fun(x + 1e-9)) - float(fun(x - 1e-9))) <= 1e-5 * float(fun(x))


@pytest.mark.parametrize("name", ["expfit", "conicity-constant", "conicity-rolled"])
@pytest.mark.parametrize("profile", PROFILES)
def test_semi_axis_ratio_is_constant(methods, profile, name):
    """Constant curvatures in both directions: a/b the same at every position, tread and
    flange, and a ~ N^(1/3) (the contact rig, 50 kN per wheel; `per-wheel` load, each wheel's
    vertical force prescribed: the default `balance` has no admissible solution on the
    expfit flange's steep part, 2026-12-17)."""
    m = methods[profile, name]
    ratios, scaled = [], []
    for y in np.linspace(-0.012, 0.012, 25):
        r = rig_forces(m, float(y), 0.0, speed=5.0, spin_rate=10.87, wheel_load=50e3,
                       load="per-wheel")
        for s in ("left", "right"):
            c = r[s]
            ratios.append(c["a_m"] / c["b_m"])
            scaled.append(c["a_m"] / c["normal_force_N"] ** (1 / 3))
    ratios, scaled = np.array(ratios), np.array(scaled)
    print(f"{profile} {name}: a/b = {ratios.mean():.5f}, spread {np.ptp(ratios):.2e}")
    assert np.ptp(ratios) <= 1e-9 * ratios.mean()
    assert np.ptp(scaled) <= 1e-9 * scaled.mean()


def test_worn_fit_has_a_flange_and_no_degenerate_term(methods):
    """The worn fit guides the wheelset at its flange: delta > 0.5 rad at y' = 10 mm; no
    degenerate term in either fit; the detector flags the unconstrained worn fit of the earlier
    code (second exponential 8.1e-11 exp(353.6 u), reaching 3e-9 rad)."""
    for prof in PROFILES:
        fit = methods[prof, "expfit"].fit
        assert fit.report()["left"]["degenerate_terms"] == []
    worn = methods["worn", "expfit"]
    assert float(worn.geometry(0.010)["delta_left_rad"]) > 0.5
    assert float(worn.geometry(-0.010)["delta_right_rad"]) > 0.5
    f = worn.fit.left
    old = SideFit((0.45932791546810026, 0.0018990534616671842, 98.31184786901277,
                   0.06847704052162365, 158.3405454649105, 8.097259726945279e-11,
                   353.6434429257481), f.u, f.r_data, f.delta_data, f.tread,
                  f.flange_contact_u)
    flagged = old.degenerate()
    assert len(flagged) == 1 and "d3 exp(d4 u)" in flagged[0]


@pytest.mark.parametrize("wheel", ["s1002", "s1002-worn"])
def test_rig_contract_at_the_flange(wheel, capsys):
    """Issue 8: `exurail rig --wheel W --method expfit --y Y --yaw 0 --speed 5 --spin-rate 10.87
    --wheel-load 50000 --load per-wheel --json` at Y = 6 ... 12 mm (exactly the issue's
    command): contact angles below 1.3 rad, rolling radii
    0.40 ... 0.52 m; the worn fit's flange-side angle at 10 mm above 0.5 rad."""
    for y_mm in range(6, 13):
        rc = main(["rig", "--wheel", wheel, "--method", "expfit", "--y", f"{y_mm / 1000}",
                   "--yaw", "0", "--speed", "5", "--spin-rate", "10.87", "--wheel-load",
                   "50000", "--load", "per-wheel", "--json"])
        captured = capsys.readouterr()
        out = captured.out
        assert rc == 0, captured.err
        res = json.loads(out)
        for side in ("left", "right"):
            assert res[side]["contact_angle_rad"] < 1.3
            assert 0.40 < res[side]["rolling_radius_m"] < 0.52
        if wheel == "s1002-worn" and y_mm == 10:
            assert res["left"]["contact_angle_rad"] > 0.5


def test_report_flags_a_parameter_at_its_bound(methods):
    """The worn fit's d4 ends on D_RATE_MAX (5000 /m: the fit wanted a sharper rise), and both
    fits' flange radius rate k1 (the search's radius jumps by 6 mm at flange contact); the report
    says so under ``at_bound``, and nothing else. Broken once, seen red (2026-12-17): d4 left out
    of SideFit.at_bound's checks: failed; restored."""
    for prof, expect in (("worn", {"d4", "k1"}), ("new", {"k1"})):
        rep = methods[prof, "expfit"].fit.report()["left"]["at_bound"]
        print(prof, rep)
        assert {m.split(" = ")[0] for m in rep} == expect
        assert all(" = 5000 1/m is at its upper bound" in m for m in rep)
