"""The impulse columns after a step Exudyn rejected and repeated smaller.

Exudyn 1.13.6's generalized-alpha does not restore its algorithmic accelerations when Newton
fails and the step is repeated with a smaller size: the failed attempt has replaced the memory
a_n by its first update (a_n / 2 at spectral radius 0), and the repeated attempt starts from
that. Measured (2026-12-17), new S1002 from y0 = 7.40 mm: one rejection at the landing (60 ms);
the reported vertical force equals m z_tt of Exudyn's converged state at every step (3.5e-10
relative), but the impulse column, summed with the memory a_n, exceeded the node's m dv_z from
that step on by 12.9, 6.4, 3.2, ... N s (25.8 N s in all: the whole miss of the validation's
impulse balance at that start). :func:`exurail.mbs.simulate.memory_scale` recovers the scale
from Exudyn's own accelerations."""

import numpy as np

from exurail.modelfile import load_model
from exurail.mbs.simulate import memory_scale, simulate
from exurail.scenarios.run import build_method, build_track, irregularities_for
from pre_step_probe import record_pre_step

MASS, G = 1813.0, 9.81


def test_impulse_column_is_the_integrators_velocity_update_after_a_rejected_step(monkeypatch):
    """LUT, new S1002 from 7.40 mm, no irregularities, 0.75 m (h = 3 ms; Exudyn rejects the step
    at 60 ms once): between consecutive output rows the increment of Q_impulse_Ns minus W dt
    equals m times the increment of the node's vertical velocity (Exudyn's own velocity update,
    read by a probe in the pre-step) to 1e-6 of m |dv| + W dt; and the reported Q - W equals
    m z_tt of Exudyn's converged state at every accepted step (1e-6). Seen red (2026-12-17)
    with the memory scale forced to 1 (the recorder before the fix; a temporary edit of
    step_scale in exurail/mbs/simulate.py): largest difference 19.3 N s, in the row interval
    after the rejection, and every row interval from 63 ms on beyond the tolerance."""
    import exudyn as exu
    from exurail.outputs.results import _K

    def probe(mbs_, d):
        c = d.contacts[0].wheelsets[0]
        i = mbs_.GetNodeODE2Index(c.node) + 2
        return (mbs_.systemData.GetTime(exu.ConfigurationType.StartOfStep),
                float(mbs_.systemData.GetODE2Coordinates_t()[i]),
                float(mbs_.systemData.GetODE2Coordinates_tt()[i]),
                float(c.last[_K["force_Z_left"]] + c.last[_K["force_Z_right"]]))
    seen = record_pre_step(monkeypatch, probe)
    model = load_model().set(["irregularities=none", "y0_m=0.0074", "distance_m=0.75",
                              "output_step_s=0.003"])
    track = build_track(model, "new")
    r = simulate(model, track, build_method("lut", track, model), irregularities_for(model),
                 "new", progress=False)
    assert r.status == "complete", r.message
    s = np.array(seen)
    repeated = np.nonzero(np.diff(s[:, 0]) == 0.0)[0]
    assert repeated.size >= 1, "no rejected step: the test does not test what it says"
    last = np.r_[np.diff(s[:, 0]) != 0.0, True]        # the accepted attempt's call per state
    ts, vz, ztt, q = s[last].T
    w = MASS * G
    assert np.all(np.abs(q - w - MASS * ztt) <= 1e-6 * np.maximum(np.abs(MASS * ztt), w))
    d = r.data
    t, imp = d["t_s"], d["Q_impulse_Ns"]
    k = np.searchsorted(ts, t[:-1])                    # rows at states (the end row has none)
    assert np.all(ts[k] == t[:-1])
    dimp = np.diff(imp[:-1]) - w * np.diff(t[:-1])
    dmom = MASS * np.diff(vz[k])
    err = np.abs(dimp - dmom)
    print(f"rejected at {s[repeated, 0]} s; max |d impulse - m dv| {err.max():.2e} N s")
    assert np.all(err <= 1e-6 * (np.abs(dmom) + w * np.diff(t[:-1]))), \
        (t[1:-1][err > 1e-6], err[err > 1e-6])


def test_memory_scale_recovers_the_repeated_first_updates():
    """memory_scale on synthetic vectors: k = 0, 1, 2, 3 un-undone first updates
    T(a) = c a + d q_tt_n of generalized-alpha give s = c^k, at rho = 0 (alpha_f = 0) and
    rho = 0.8 (alpha_f != 0: the affine part is recovered too)."""
    rng = np.random.default_rng(3)
    for rho in (0.0, 0.8):
        am, af = (2.0 * rho - 1.0) / (rho + 1.0), rho / (rho + 1.0)
        c, dd = -am / (1.0 - am), af / (1.0 - am)
        a_n, q_n, q_next = rng.normal(size=(3, 12))
        for k in range(4):
            a_s = a_n.copy()
            for _ in range(k):
                a_s = c * a_s + dd * q_n
            a_next = c * a_s + dd * q_n + (1.0 - c - dd) * q_next
            got = memory_scale(a_n, q_n, a_next, q_next, am, af)
            assert abs(got - c ** k) <= 1e-12 * abs(c ** k), (rho, k, got)
