"""The reference model on the moving-mass track (``reference_track = moving_mass``), validated
standalone: the rails' static deflection, the wheelset-on-track vertical (P2-type) mode against
a hand model, energy without dampers, and the rigid default unchanged. Criteria: README.md."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from exurail.methods.contact_forces import I_TAIL, N_OUT, N_TAIL, material_vector
from exurail.methods.reference import (EXTRA_KEYS, MAX_CONTACTS, N_COL, ReferenceModel,
                                       contact_normal, reference_forces, reference_forces_rails,
                                       reference_kernel, reference_search,
                                       reference_search_rails)

from track_runs import run_every_step

SLOW = os.environ.get("EXURAIL_SLOW") == "1"
MASS, G = 1813.0, 9.81

# the source's values (Zhai, Wang & Lin 2004 as transcribed in DanielCanteroNTNU/TTB-2D;
# lateral: Hindawi Adv. Civ. Eng. 2021, 8847633, Table 2), written out here again so that the
# reduction is checked against its formulas, not against itself
E, I_V, I_L, MR, A = 2.059e11, 3.217e-5, 5.24e-6, 60.64, 0.6
KP, CP, MS, KB, CB = 6.5e7, 7.5e4, 125.5, 1.3775e8, 5.88e4
KL, CL = 1.5e7, 5.0e4


def beam(kf, ei):
    """(beta, point stiffness 8 EI beta^3) of an infinite beam on a Winkler foundation."""
    beta = (kf / (4.0 * ei)) ** 0.25
    return beta, 8.0 * ei * beta ** 3


KF_V = 1.0 / (1.0 / KP + 1.0 / KB) / A
BETA_V, K_V = beam(KF_V, E * I_V)
BETA_L, K_L = beam(KL / A, E * I_L)
C_L_RED = 1.5 / BETA_L * CL / A          # the lateral damper reduced as the support


@pytest.fixture(scope="module")
def static_run():
    return run_every_step("new", 0.0, distance=0.25)     # 0.05 s


# -- (1) static deflection --------------------------------------------------------------------
def test_static_rail_deflection_is_load_over_support_stiffness(static_run):
    """Centred, at rest on the track: each rail's vertical displacement is its vertical contact
    force over the beam's point stiffness 8 EI beta^3 (= 2 k_f / beta, 114.0 MN/m), the lateral
    one its lateral force over 32.2 MN/m, to 1e-6 of the wheel load at the start (the
    consistent initial state) and 1e-4 after 0.05 s of rolling (laterally with the damper's
    force: the rail follows the creep forces' slow change, 134 N at the start, 71 N at
    0.25 s); the two rails carry the weight."""
    r = static_run
    assert r["message"] == ""
    assert K_V == pytest.approx(1.14023e8, rel=1e-4) and K_L == pytest.approx(3.2229e7, rel=1e-4)
    for i, tol in ((0, 1e-6), (-1, 1e-4)):
        for side in range(2):
            tail = I_TAIL + side * N_TAIL
            fy, fz = -r["out"][i, tail], -r["out"][i, tail + 1]    # on the rail
            u, w = r["qt"][i, 3 * side], r["qt"][i, 3 * side + 1]
            assert w * K_V == pytest.approx(fz, rel=tol), (i, side, w, fz)
            # laterally the rail follows the slowly changing creep forces: with its damper
            u_t = r["vt"][i, 3 * side]
            assert abs(u * K_L + C_L_RED * u_t - fy) <= tol * abs(fz), (i, side, u, u_t, fy)
            assert w < -7e-5                                       # 78 um down
    fz_total = -(r["out"][0, I_TAIL + 1] + r["out"][0, I_TAIL + N_TAIL + 1])
    assert fz_total == pytest.approx(-MASS * G, rel=1e-6)


# -- (2) the wheelset-on-track vertical mode -----------------------------------------------------
def hand_model(kc, cc, moving=True):
    """Symmetric vertical motion, per side: half the wheelset (m/2) on the linearised contact
    (kc, cc) on the rail (L m', bending spring k_f/(2 beta) to the ground) on the pad to the
    sleeper (L m_s/a) on the ballast; L = 3/(2 beta). Returns (M, D, K) in (z_w, w, s); rigid
    rails: z_w alone."""
    if not moving:
        return np.array([[MASS / 2]]), np.array([[cc]]), np.array([[kc]])
    L = 1.5 / BETA_V
    kp, kb, cp, cb = L * KP / A, L * KB / A, L * CP / A, L * CB / A
    kbend = KF_V / (2.0 * BETA_V)
    m = np.diag([MASS / 2, L * MR, L * MS / A])
    k = np.array([[kc, -kc, 0.0], [-kc, kc + kbend + kp, -kp], [0.0, -kp, kp + kb]])
    d = np.array([[cc, -cc, 0.0], [-cc, cc + cp, -cp], [0.0, -cp, cp + cb]])
    return m, d, k


def response(m, d, k, v0, t):
    """z_w(t) - z_w(0) of the linear model from equilibrium with z_w' = v0 (modal solution);
    also its eigenvalues."""
    n = m.shape[0]
    mi = np.linalg.inv(m)
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-mi @ k, -mi @ d]])
    lam, vec = np.linalg.eig(a)
    x0 = np.zeros(2 * n)
    x0[n] = v0
    c = np.linalg.solve(vec, x0)
    z = (vec[0, :][None, :] * c[None, :] * np.exp(np.outer(t, lam))).sum(axis=1).real
    return z, lam


def linearised_contact(ref, z_rel):
    """Total vertical contact stiffness and damping of both wheels at the relative height
    z_rel, centred, from the reference's own force law (forward speed, spin as rolling)."""
    mat = material_vector(friction=0.4)
    out, extra = np.zeros(N_OUT), np.zeros(len(EXTRA_KEYS))
    spin = 5.0 / ref.track.r0_left

    def fz(z, vz=0.0):
        st = reference_kernel(*ref.kernel_args(), mat, 0.0, 0.0, z, 0.0, 0.0, vz, 0.0, 0.0, 0.0,
                              spin, 5.0, out, extra)
        assert st == 0
        return out[2]

    h = 1e-8
    return -(fz(z_rel + h) - fz(z_rel - h)) / (2 * h), -(fz(z_rel, 1e-5) - fz(z_rel, -1e-5)) / 2e-5


def test_vertical_mode_against_the_hand_model():
    """Centred, pushed down at 1 mm/s from its consistent start: the wheelset's height over 0.06
    s follows the linear hand model (contact linearised from the reference's force law, the
    track from the source's values by the same reduction, written out in the test) within 5 %
    of its largest excursion, and is far (> 50 %) from the same wheelset on rigid rails. The
    hand model's P2-type mode (the wheelset on the track): README."""
    v0 = -1e-3
    r = run_every_step("new", 0.0, distance=0.3, step=5e-4, vz0=v0)
    assert r["message"] == ""
    t = r["t"][r["t"] <= 0.06]
    dz = r["q"][: t.size, 2] - r["q"][0, 2]
    c = r["contact"]
    z_rel = c.z_ref + r["q"][0, 2] - r["qt"][0, 1]
    kc, cc = linearised_contact(r["ref"], z_rel)
    zh, lam = response(*hand_model(kc / 2, cc / 2), v0, t)
    zr, _lam = response(*hand_model(kc / 2, cc / 2, moving=False), v0, t)
    err, far = np.max(np.abs(dz - zh)), np.max(np.abs(dz - zr))
    p2 = lam[np.argmin(np.abs(lam))]
    print(f"contact {kc / 2:.4g} N/m, {cc / 2:.4g} N s/m per side; P2-type mode "
          f"{abs(p2) / (2 * math.pi):.1f} Hz, damping ratio {-p2.real / abs(p2):.3f}; all: "
          f"{np.abs(lam[lam.imag > 0]) / (2 * math.pi)} Hz, "
          f"{-lam[lam.imag > 0].real / np.abs(lam[lam.imag > 0])}; error {err:.3g} m of "
          f"{np.max(np.abs(zh)):.3g} m; rigid-rail model off by {far:.3g} m")
    assert err <= 0.05 * np.max(np.abs(zh)), (err, np.max(np.abs(zh)))
    assert far > 0.5 * np.max(np.abs(zh))


# -- (3) energy with the dampers off -----------------------------------------------------------
def total_energy(r):
    """Kinetic + W z of the wheelset, the Hertz energy of every contact share at the rails'
    displacements (the reference's own search and law) and the track's kinetic and spring
    energy. Returns the array over the recorded steps."""
    from track_runs import wheelset_energy
    ref, c = r["ref"], r["contact"]
    wheel, nwheel, rail, nrail, sp, _alpha = ref.kernel_args()
    m, _d, k = ref.moving_track.matrices()
    found = np.zeros((2, MAX_CONTACTS, N_COL))
    ncont = np.zeros(2, dtype=np.int64)
    e = np.zeros(r["t"].size)
    for i in range(e.size):
        q, qt, vt = r["q"][i], r["qt"][i], r["vt"][i]
        z = c.z_ref + q[2]
        rails = np.array([qt[0], qt[1], qt[3], qt[4]])
        assert reference_search_rails(wheel, nwheel, rail, nrail, sp, q[1], 0.0, z, q[3], rails,
                                      found, ncont) == 0
        for side in range(2):
            for j in range(ncont[side]):
                cd = 1.0 / math.sqrt(1.0 + found[side, j, 4] ** 2)
                _n, en, _ky, ok = contact_normal(found[side, j], cd / found[side, j, 7], 2.1e11,
                                                 0.3)
                assert ok
                e[i] += en
        e[i] += 0.5 * vt @ m @ vt + 0.5 * qt @ k @ qt
    return e + wheelset_energy(r["q"], r["v"], c.z_ref)


@pytest.mark.parametrize("case", [
    ("new", 0.0, -0.05, 0.05, 0.10),
    pytest.param(("new", 0.0075, 0.0, 0.5, 0.30), marks=pytest.mark.skipif(
        not SLOW, reason="EXURAIL_SLOW=1: the flange start, 0.5 s"))])
def test_energy_is_bounded_without_dampers(case):
    """alpha = 0, the track's dampers off, frictionless: the total energy may not grow by more
    than 5 % of the energy put in (as validation/reference_model/check_flange.py (d); centred:
    the initial push, m v0^2 / 2 = 2.3 J; on the flange the slide's release, W times the drop
    of the axle, about 100 J) and not fall by more than the generalized-alpha's numerical
    dissipation (spectral radius 0.8) of the stiff modes: centred 10 % (the 565 Hz rail-on-
    contact mode at h = 0.5 ms; measured 5.5 %; the reaction on the rails scaled by 0.9, a
    temporary edit, loses 24 %), on the flange 30 % (the impacts, as check_flange.py (d)
    allows 25 % on rigid rails)."""
    profile, y0, v0, t_end, loss = case
    r = run_every_step(profile, y0, distance=5.0 * t_end, alpha=0.0, friction=1e-9,
                       track_damping=False, vz0=v0)
    assert r["message"] == ""
    e = total_energy(r)
    de = e - e[0]
    if y0 == 0.0:
        scale = 0.5 * MASS * v0 ** 2
    else:
        from exurail.geometry.contact_search import contact_search
        c0 = contact_search(r["track"], np.array([y0, 0.0]), 0.0)
        scale = MASS * G * float(c0["z_m"][0] - c0["z_m"][1])
    print(f"energy put in {scale:.2f} J; gained at most {de.max():.3f} J, lost {-de.min():.3f} J")
    assert de.max() < 0.05 * scale
    assert de.min() > -loss * scale


# -- (4) the rigid default unchanged -------------------------------------------------------------
def test_rigid_rails_are_the_old_kernels_bit_for_bit(track):
    """With the rails at rest the moving-rail search and forces are the rigid ones bit for bit
    (the rigid path calls them so); on ``rigid`` no track node is built. The CSV of the main
    job's reference case (``exurail run --method reference --set distance_m=2``, both profiles)
    was compared byte for byte against the branch before this change: identical (README)."""
    ref = ReferenceModel(track)
    assert ref.rails == "rigid" and ref.moving_track is None
    args = ref.kernel_args()
    mat = material_vector(friction=0.4)
    z0 = 0.4597
    for y, z, roll in ((0.0, z0, 0.0), (0.0062, z0 + 0.004, 0.004), (-0.003, z0 - 1e-6, -1e-3)):
        f1, n1 = np.zeros((2, MAX_CONTACTS, N_COL)), np.zeros(2, dtype=np.int64)
        f2, n2 = np.zeros((2, MAX_CONTACTS, N_COL)), np.zeros(2, dtype=np.int64)
        assert reference_search(*args[:5], y, 0.0, z, roll, f1, n1) == \
            reference_search_rails(*args[:5], y, 0.0, z, roll, np.zeros(4), f2, n2)
        assert np.array_equal(f1, f2) and np.array_equal(n1, n2)
        o1, e1 = np.zeros(N_OUT), np.zeros(len(EXTRA_KEYS))
        o2, e2 = np.zeros(N_OUT), np.zeros(len(EXTRA_KEYS))
        v = (0.01, -0.002, 0.003, 1e-3, 2e-3, 10.9, 5.0)
        reference_forces(f1, n1, 0.5, mat, z, roll, v[0], v[1], v[2], v[3], v[4], v[5], v[6],
                         o1, e1)
        reference_forces_rails(f2, n2, 0.5, mat, z, roll, v[0], v[1], v[2], v[3], v[4], v[5],
                               v[6], np.zeros(4), o2, e2)
        assert np.array_equal(o1, o2) and np.array_equal(e1, e2)


def test_a_displaced_rail_is_a_shifted_wheelset(track):
    """Moving the left rail by (u, w) is, for the left side's contacts, the wheelset moved by
    (-u, -w): the search's geometry only ever sees the relative position."""
    ref = ReferenceModel(track)
    args = ref.kernel_args()
    f1, n1 = np.zeros((2, MAX_CONTACTS, N_COL)), np.zeros(2, dtype=np.int64)
    f2, n2 = np.zeros((2, MAX_CONTACTS, N_COL)), np.zeros(2, dtype=np.int64)
    u, w = 2e-4, -8e-5
    reference_search_rails(*args[:5], 0.001, 0.0, 0.4597, 0.0, np.array([u, w, 0.0, 0.0]), f1, n1)
    reference_search(*args[:5], 0.001 - u, 0.0, 0.4597 - w, 0.0, f2, n2)
    assert n1[0] == n2[0] and np.allclose(f1[0, :n1[0]], f2[0, :n2[0]], rtol=0, atol=1e-12)


def test_bad_track_model_is_refused(track):
    from exurail.errors import ExurailError
    from exurail.modelfile import load_model
    with pytest.raises(ExurailError, match="reference_track"):
        ReferenceModel(track, rails="ballast")
    with pytest.raises(ExurailError, match="reference_track"):
        load_model().set(["reference_track=ballast"])


# -- (5) at the flange start (issue 8's first check; EXURAIL_SLOW=1) ---------------------------
FLANGE_CASES = [("new", 0.0075), ("worn", 0.009)]


def _simulate(profile, method, *sets):
    from exurail.modelfile import load_model
    from exurail.scenarios.run import build_method, build_track, irregularities_for
    from exurail.mbs.simulate import simulate
    model = load_model().set(["irregularities=none", *sets])
    track = build_track(model, profile)
    return simulate(model, track, build_method(method, track, model), irregularities_for(model),
                    profile, progress=False)


@pytest.fixture(scope="module")
def flange_track_runs():
    out = {}
    for prof, y0 in FLANGE_CASES:
        out[prof, "lut"] = _simulate(prof, "lut", f"y0_m={y0}", "distance_m=30",
                                     "output_step_s=0.003")
        common = (f"y0_m={y0}", "reference_track=moving_mass", "step_s=0.0005",
                  "output_step_s=0.0005")
        out[prof, "contract"] = _simulate(prof, "reference", *common, "distance_m=30")
        out[prof, "episode"] = _simulate(prof, "reference", *common, "distance_m=2",
                                         "liftoff_window_s=1e9")
    return out


def _episode(r):
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).parents[1] / "flange_contact"))
    from check_flange_runs import _flange_episode
    return _flange_episode(r)


@pytest.mark.skipif(not SLOW, reason="EXURAIL_SLOW=1: LUT 30 m and two reference runs")
@pytest.mark.parametrize("profile", ["new", "worn"])
def test_flange_impulse_on_the_moving_track_against_the_lut(flange_track_runs, profile):
    """The issue's impulse criterion with the moving-mass reference: the LUT's impulse differs
    from the reference's by at most 15 % of the reference's gross (measured: README)."""
    (tl, il, _gl) = _episode(flange_track_runs[profile, "lut"])
    (tr, ir, gr) = _episode(flange_track_runs[profile, "episode"])
    print(f"{profile}: impulse LUT {il:.1f} / moving-mass reference {ir:.1f} N s, allowed "
          f"{0.15 * gr:.1f}; leaves {tl:.4f} / {tr:.4f} s")
    assert abs(il - ir) <= 0.15 * gr


@pytest.mark.skipif(not SLOW, reason="EXURAIL_SLOW=1: LUT 30 m and two reference runs")
@pytest.mark.xfail(strict=True, reason=(
    "measured 2026-12-17: on the moving-mass track the reference still leaves its flange at "
    "45.0 / 43.0 ms (new / worn), where the rigid balance needs tension; the LUT at 60.0 / 57.0 "
    "ms (25 % apart, allowed 10 %): README"))
@pytest.mark.parametrize("profile", ["new", "worn"])
def test_flange_leaving_time_on_the_moving_track_against_the_lut(flange_track_runs, profile):
    (tl, _il, _gl) = _episode(flange_track_runs[profile, "lut"])
    (tr, _ir, _gr) = _episode(flange_track_runs[profile, "episode"])
    assert abs(tl - tr) <= 0.1 * tr


@pytest.mark.skipif(not SLOW, reason="EXURAIL_SLOW=1: LUT 30 m and two reference runs")
@pytest.mark.parametrize("profile", ["new", "worn"])
def test_the_contract_run_on_the_moving_track_completes(flange_track_runs, profile):
    """Since 2026-12-17 the reference flies and lands (it stops only on a derailment): the
    contract run completes on the moving-mass track too. Until then a strict xfail: it
    stopped with lift-off at 0.099 / 0.096 s (the 30 ms flight stop)."""
    r = flange_track_runs[profile, "contract"]
    assert r.status == "complete", r.message


@pytest.mark.skipif(not SLOW, reason="EXURAIL_SLOW=1: LUT 30 m and two reference runs")
@pytest.mark.xfail(strict=True, reason=(
    "measured 2026-12-17 on the completed 30 m runs: the flights remain on the moving-mass "
    "track: new left wheel 4 flights, the longest 50.0 ms, 95.5 ms without contact, right 2 / "
    "6.0 ms; worn left 4 / 49.0 ms / 96 ms, right none (rigid rails: left 22 / 53.0 ms new, "
    "11 / 57.5 ms worn; README)"))
@pytest.mark.parametrize("profile", ["new", "worn"])
def test_the_contract_run_on_the_moving_track_has_no_flight(flange_track_runs, profile):
    r = flange_track_runs[profile, "contract"]
    assert r.status == "complete", r.message
    f = r.flights
    assert f["left"]["flights"] == 0 and f["right"]["flights"] == 0, f
