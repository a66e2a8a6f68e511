"""Validation of the reference model on its own: static load sharing, quasi-static agreement
with the rigid contact geometry, energy-consistent normal contact, falling through the rail."""

import math

import numpy as np
import pytest

from exurail.methods.contact_forces import N_OUT
from exurail.geometry.contact_search import contact_search
from exurail.methods.contact_forces import material_vector
from exurail.modelfile import load_model
from exurail.methods.reference import EXTRA_KEYS, ReferenceModel, reference_kernel
from exurail.scenarios.run import build_method, build_track, irregularities_for
from exurail.mbs.simulate import simulate

M, G = 1813.0, 9.81


@pytest.fixture(scope="module")
def ref(track):
    return ReferenceModel(track, alpha=0.0)


def forces(ref, y, z, roll, vz=0.0, mu=1e-9):
    out, extra = np.zeros(N_OUT), np.zeros(len(EXTRA_KEYS))
    st = reference_kernel(*ref.kernel_args(), material_vector(friction=mu), y, 0.0, z, roll,
                          0.0, vz, 0.0, 0.0, 0.0, 5.0 / 0.46, 5.0, out, extra)
    assert st in (0,)
    return out, extra


def static_state(ref, y, track):
    """z and roll with Fz = m g and Mx = 0 (Newton on the frictionless kernel)."""
    rig = contact_search(track, np.array([y]), 0.0)
    z, roll = float(rig["z_m"][0]) - 2e-5, float(rig["roll_rad"][0])
    for _ in range(40):
        f0, _ = forces(ref, y, z, roll)
        r = np.array([f0[2] - M * G, f0[3]])
        if np.max(np.abs(r)) < 1e-6 * M * G:
            break
        h = 1e-9
        fz, _ = forces(ref, y, z + h, roll)
        fr, _ = forces(ref, y, z, roll + h)
        jac = np.array([[(fz[2] - f0[2]) / h, (fr[2] - f0[2]) / h],
                        [(fz[3] - f0[3]) / h, (fr[3] - f0[3]) / h]])
        dz, droll = np.linalg.solve(jac, -r)
        z, roll = z + dz, roll + droll
    return z, roll, rig


@pytest.mark.parametrize("y", [0.0, 0.001, 0.003, -0.004])
def test_quasi_static_agreement_with_the_rigid_geometry(ref, track, y):
    z, roll, rig = static_state(ref, y, track)
    out, extra = forces(ref, y, z, roll)
    # the elastic wheelset sits lower by the Hertz approach (about 20 um), with the rigid roll
    sag = float(rig["z_m"][0]) - z
    assert 5e-6 < sag < 4e-5
    # the two sides sag by slightly different Hertz approaches: a few um over 1.5 m
    assert roll == pytest.approx(float(rig["roll_rad"][0]), abs=1e-5)
    assert out[10 + 8] == pytest.approx(float(rig["delta_left_rad"][0]), abs=0.02)
    assert out[24 + 8] == pytest.approx(float(rig["delta_right_rad"][0]), abs=0.02)


def test_static_load_sharing(ref, track):
    """Centred: equal normal forces m g / (2 cos delta0)."""
    z, roll, rig = static_state(ref, 0.0, track)
    out, extra = forces(ref, 0.0, z, roll)
    d0 = float(rig["delta_left_rad"][0])
    # each wheel's normal load: its deepest contact (N) and any second one (extra N2)
    nl, nr = out[10] + extra[0], out[24] + extra[2]
    assert nl == pytest.approx(nr, rel=1e-6)
    assert nl == pytest.approx(M * G / (2 * math.cos(d0)), rel=2e-3)


def _contacts(ref, y, z, roll):
    """The reference's own search at (y, z, roll): per share of a contact's penetrated region
    (side, d_normal, cx, ky, weight); a contact's normal force is the weighted sum of its shares'
    Hertz forces."""
    from exurail.methods.reference import MAX_CONTACTS, N_COL, N_TERMS, side_contacts
    wheel, nwheel, rail, nrail, sp, _a = ref.kernel_args()
    found = []
    for side in (0, 1):
        sgn = 1.0 if side == 0 else -1.0
        res = np.zeros((MAX_CONTACTS, N_COL))
        n = side_contacts(wheel, nwheel, rail, nrail, sp, side, sgn * y, z, sgn * roll, res)
        for j in range(n):
            delta = math.atan(res[j, 4])
            for t in range(N_TERMS):
                w = res[j, 11 + 3 * t]
                if w > 0.0:
                    found.append((side, res[j, 12 + 3 * t] * math.cos(delta),
                                  math.cos(delta) / res[j, 7],
                                  max(res[j, 5] + res[j, 6], res[j, 13 + 3 * t]), w))
    return found


def test_sphere_formula_of_the_check():
    """The check's own Hertz (Johnson 1985 eqs. 4.39-4.41, flange_rigid.hertz_johnson): the
    sphere's closed form d = (9 N^2 / (16 E*^2 R))^(1/3) (eq. 4.23) in the limit of a circle,
    and the N^(2/3) law of the approach."""
    from flange_rigid import hertz_johnson
    e_star = 2.1e11 / (2 * (1 - 0.3 ** 2))
    for radius in (0.05, 0.46):
        n = 1.0e4
        exact = (9 * n ** 2 / (16 * e_star ** 2 * radius)) ** (1 / 3)
        assert hertz_johnson(n, 1 / radius, 1 / radius * (1 + 1e-6)) == pytest.approx(exact,
                                                                                   rel=1e-5)
    d1, d2 = hertz_johnson(1e4, 2.0, 50.0), hertz_johnson(8e4, 2.0, 50.0)
    assert d2 / d1 == pytest.approx(8 ** (2 / 3), rel=1e-9)


@pytest.mark.parametrize("y", [0.003, -0.004, 0.0075])
def test_normal_law_is_hertz_by_johnsons_formula(ref, track, y):
    """Each contact's normal force is N(d) of Hertz's theory, computed here independently of
    exurail.mechanics.hertz (flange_rigid.hertz_johnson: Johnson's elliptic-integral equations solved by
    root finding) at the contact's curvatures and the reference's penetration: per side the sum
    over its contacts within 0.2 % (the reference interpolates a dense table of the same
    theory to 1e-7; the rest is the check's root-finding tolerance). Tread (3, -4 mm) and
    flange (7.5 mm, delta = 1.0 rad)."""
    from flange_rigid import hertz_johnson
    z0, roll, _rig = static_state(ref, y, track)
    out, _extra = forces(ref, y, z0, roll)
    expect = [0.0, 0.0]
    for side, d, cx, ky, w in _contacts(ref, y, z0, roll):
        # invert delta(N) = d: delta grows as N^(2/3)
        expect[side] += w * 1e4 * (d / hertz_johnson(1e4, cx, ky)) ** 1.5
    assert out[10] == pytest.approx(expect[0], rel=2e-3)
    assert out[24] == pytest.approx(expect[1], rel=2e-3)
    assert min(expect) > 1000.0


@pytest.mark.parametrize("y", [0.003, 0.0075])
def test_contact_forces_are_the_gradient_of_the_hertz_energy(ref, track, y):
    """Without damping and friction the contact force is conservative: F = -grad U with
    U = sum (2/5) K d^(5/2) (K from Johnson's formula, d from the search at the state),
    differenced here over (y', z, roll): vertical force and roll moment within 0.5 %, lateral
    force within 2 % of the resultant (U's gradient also carries the change of the contact
    angle along the profile, which the force law leaves out: first order in d). A force law
    that is not Hertz's, a wrong lever or a wrong normal fails."""
    from flange_rigid import hertz_constant_johnson

    def energy_at(yy, zz, rr):
        return sum(w * 0.4 * hertz_constant_johnson(cx, ky) * d ** 2.5
                   for _s, d, cx, ky, w in _contacts(ref, yy, zz, rr))
    z0, roll, _rig = static_state(ref, y, track)
    out, _extra = forces(ref, y, z0, roll)
    h = 1e-8
    grad = [-(energy_at(y + h, z0, roll) - energy_at(y - h, z0, roll)) / (2 * h),
            -(energy_at(y, z0 + h, roll) - energy_at(y, z0 - h, roll)) / (2 * h),
            -(energy_at(y, z0, roll + h) - energy_at(y, z0, roll - h)) / (2 * h)]
    scale = math.hypot(out[1], out[2])
    assert out[2] == pytest.approx(grad[1], rel=5e-3)
    assert out[3] == pytest.approx(grad[2], abs=5e-3 * scale * 0.75)
    assert out[1] == pytest.approx(grad[0], abs=0.02 * scale)


def _model_energy(ref, y, z, roll):
    """The reference's own elastic energy at (y, z, roll): per contact the sum over its shares
    of w_t 2/5 K_t d_t^2.5 (``contact_normal``, the energy the vehicle_energy check holds)."""
    from exurail.methods.reference import (MAX_CONTACTS, N_COL, contact_normal,
                                           reference_search)
    wheel, nwheel, rail, nrail, sp, _a = ref.kernel_args()
    found, ncont = np.zeros((2, MAX_CONTACTS, N_COL)), np.zeros(2, dtype=np.int64)
    reference_search(wheel, nwheel, rail, nrail, sp, y, 0.0, z, roll, found, ncont)
    e = 0.0
    for side in (0, 1):
        for j in range(int(ncont[side])):
            r = found[side, j]
            cd = 1.0 / math.sqrt(1.0 + r[4] ** 2)
            e += contact_normal(r, cd / r[7], 2.1e11, 0.3)[1]
    return e


@pytest.mark.xfail(strict=True, reason=(
    "the force along the normals alone is not -grad U on new S1002's two tread points "
    "(measured by review 2026-12-17: vertical 7.6 / 7.3 / 6.0 / 4.0 % off at y' = 0 / 0.1 / "
    "-0.2 / 0.3 mm, the Hertz constants' change with the state; the test fails at this "
    "vertical assert first, so the lateral force (up to 1.7 % of the resultant, the shares', "
    "measured separately earlier) and the roll moment are not tested here); the conservative "
    "kernel on branch refcons-conservative passes (<= 0.06 %) but moves N off Hertz's N(d) "
    "and the static load sharing by 7 % (validation/vehicle_energy/README.md)"))
@pytest.mark.parametrize("y", [0.0, 0.0001, -0.0002, 0.0003])
def test_two_point_contact_forces_are_the_gradient_of_the_model_energy(ref, track, y):
    """New S1002 on 60E1 1/40 touches at two tread points near the centre, their penetrated
    regions shared (``side_contacts``): the shares' weights, levels and Hertz constants depend
    on the state. Without damping and friction the force must still be -grad U of the model's
    own energy U (the shares' sum of w_t 2/5 K_t d_t^2.5), differenced here over (y', z, roll):
    vertical force and lateral force within 0.2 % of the resultant, roll moment within 0.2 % of
    it times 0.75 m. The kernel's force along the normals alone misses by up to 7.6 % (vertical,
    the Hertz constants' change with the state: 7.6 / 7.3 / 6.0 / 4.0 % at the four y'); the
    vertical assert comes first and fails, so the lateral one (1.7 %, the shares', measured
    separately) and the roll moment are not reached while this is an xfail; the
    frictionless, undamped vehicle gains 1.9 J in 1 s (validation/vehicle_energy). A kernel
    with the rest of the gradient (branch refcons-conservative) passes at <= 0.06 %."""
    z0, roll, _rig = static_state(ref, y, track)
    out, extra = forces(ref, y, z0, roll)
    assert extra[6] == 2 or extra[7] == 2       # a two-point contact on a side
    h = 1e-7
    grad = [-(_model_energy(ref, y + h, z0, roll) - _model_energy(ref, y - h, z0, roll)) / (2 * h),
            -(_model_energy(ref, y, z0 + h, roll) - _model_energy(ref, y, z0 - h, roll)) / (2 * h),
            -(_model_energy(ref, y, z0, roll + h) - _model_energy(ref, y, z0, roll - h)) / (2 * h)]
    scale = math.hypot(out[1], out[2])
    assert out[2] == pytest.approx(grad[1], abs=2e-3 * scale)
    assert out[1] == pytest.approx(grad[0], abs=2e-3 * scale)
    assert out[3] == pytest.approx(grad[2], abs=2e-3 * scale * 0.75)


@pytest.mark.parametrize("y, yaw", [
    (0.0, 0.005),
    pytest.param(0.0003, -0.004, marks=pytest.mark.xfail(strict=True, reason=(
        "the contact points lack the lead r tan(delta) tan(yaw): the normal forces miss the "
        "yawed axle (measured 2026-12-17: 0.45 N m against 1e-6 x 25 N m; branch "
        "refcons-conservative fixes it, validation/vehicle_energy/README.md)"))),
    pytest.param(0.003, 0.005, marks=pytest.mark.xfail(strict=True, reason=(
        "as above: 1.71 N m against 1e-6 x 41 N m"))),
    pytest.param(0.0075, -0.003, marks=pytest.mark.xfail(strict=True, reason=(
        "as above, on the flange: 34.1 N m against 1e-6 x 410 N m")))])
def test_the_normal_forces_of_a_yawed_wheelset_pass_through_its_axle(ref, track, y, yaw):
    """A wheel's surface normal lies in a plane through its axle, so without friction the
    contact forces have no moment about the yawed, rolled axle (the spin axis, Exudyn's third
    rotation axis: (sin yaw, -cos yaw cos roll, -cos yaw sin roll)). Within 1e-6 of N r yaw;
    the kernel's contact points turn with the axle but lack their lead r tan(delta) tan(yaw),
    which gives about yaw * sum F_y * r (zero for the centred, symmetric wheelset, which
    passes; branch refcons-conservative passes all four)."""
    z0, roll, _rig = static_state(ref, y, track)
    out, extra = np.zeros(N_OUT), np.zeros(len(EXTRA_KEYS))
    st = reference_kernel(*ref.kernel_args(), material_vector(friction=1e-12), y, 0.0, z0, roll,
                          0.0, 0.0, 0.0, yaw, 0.0, 5.0 / 0.46, 5.0, out, extra)
    assert st == 0
    axle = np.array([math.sin(yaw), -math.cos(yaw) * math.cos(roll),
                     -math.cos(yaw) * math.sin(roll)])
    scale = (out[10 + 0] + out[24 + 0]) * 0.46 * abs(yaw)
    assert abs(float(np.dot(out[3:6], axle))) < 1e-6 * scale
    # not vacuous: the normal forces' yaw moment about the vertical is there
    assert abs(out[5]) > 1e-3 * scale or abs(y) < 1e-9


def test_damping_dissipates(track):
    """Hunt-Crossley: moving into the rail the normal force is larger than moving out."""
    damped = ReferenceModel(track, alpha=0.5)
    z0, roll, _rig = static_state(ReferenceModel(track, alpha=0.0), 0.003, track)
    out_in, _ = forces(damped, 0.003, z0, roll, vz=-0.01)
    out_out, _ = forces(damped, 0.003, z0, roll, vz=+0.01)
    assert out_in[2] > out_out[2]


def test_falling_through_the_rail_stops_the_run():
    model = load_model().set(["irregularities=none", "distance_m=2", "axle_load_N=1e6",
                              "young_Pa=1e9"])
    track = build_track(model, "new")
    r = simulate(model, track, build_method("reference", track, model),
                 irregularities_for(model), "new", progress=False)
    assert r.status == "incomplete"
    assert "falling through the rail" in r.message and "t = " in r.message
