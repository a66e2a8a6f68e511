"""The run's rows and its impulse column carry the time of the state they record.

Exudyn calls the pre-step with the end time of the coming step and the state at its start;
where Newton fails, it repeats the step from the same state with a smaller size, calling the
pre-step again with an earlier end time. A row timed by the previous call then carries the
state of a step earlier (and the vertical impulse Q_impulse_Ns counts a step that was never
taken): at the worn wheel's flange-to-tread landing from y0 = 9 mm the solver repeats steps
(measured at 0.054-0.057 s) and the output had two identical rows 3 ms apart."""

import numpy as np

from exurail.modelfile import load_model
from exurail.mbs.simulate import simulate
from exurail.scenarios.run import build_method, build_track, irregularities_for
from pre_step_probe import record_pre_step

MASS, G = 1813.0, 9.81


def test_rows_and_impulse_follow_the_states_time_through_repeated_steps():
    """x = x0 + V t is prescribed: every row's x_m equals V t_s (x0 = 0) to 1e-9 m, also at
    the landing where steps are repeated; the vertical impulse balance from 0.03 s (on the
    flange) to 0.15 s (on the tread, clear of the landing's ringing) closes within 5 % of
    m dz_t + 15 N s (the issue's criterion; measured 0.9 N s, 82 N s with the rows timed by the
    previous call, 11 N s with the rows right but a pulled wheel's creep ratio kept; 2026-12-17:
    1.9 N s with the impulse through generalized-alpha's recursion, 1.7 N s with the memory
    Exudyn's repeated steps start from, exurail.mbs.simulate.memory_scale)."""
    model = load_model().set(["irregularities=none", "y0_m=0.009", "distance_m=0.75",
                              "output_step_s=0.003"])
    track = build_track(model, "worn")
    r = simulate(model, track, build_method("lut", track, model), irregularities_for(model),
                 "worn", progress=False)
    assert r.status == "complete", r.message
    d = r.data
    t = d["t_s"]
    assert np.all(np.diff(t) > 0)
    assert np.max(np.abs(d["x_m"] - d["x_m"][0] - model["speed_mps"] * t)) < 1e-9
    a, b = 0.03, 0.15
    imp = np.interp(b, t, d["Q_impulse_Ns"]) - np.interp(a, t, d["Q_impulse_Ns"]) \
        - MASS * G * (b - a)
    mom = MASS * (np.interp(b, t, d["vz_mps"]) - np.interp(a, t, d["vz_mps"]))
    assert abs(mom) > 100.0                 # the landing is inside: m dz_t about 170 N s
    print(f"impulse {imp:.1f} N s, m dz_t {mom:.1f} N s")
    assert abs(imp - mom) < 0.05 * abs(mom) + 15.0, (imp, mom)


def test_wheel_load_impulse_columns_integrate_every_solver_step():
    """N_left_impulse_Ns / N_right_impulse_Ns: with the output at every step (3 ms) and no
    repeated step (new S1002 on its tread, y0 = 3 mm), the columns are the sums of the rows'
    N + N2 as generalized-alpha with spectral radius 0 applies them (the rule of Q_impulse_Ns:
    a_0 = n_0, a_k = (a_k-1 + n_k) / 2, impulse h (-a_k-1 / 2 + 3 a_k / 2); the step-end sums
    until 2026-12-17) to 1e-6 of their value; and the two wheels' loads carry the weight over
    the run."""
    model = load_model().set(["irregularities=none", "y0_m=0.003", "distance_m=2",
                              "output_step_s=0.003"])
    track = build_track(model, "new")
    r = simulate(model, track, build_method("lut", track, model), irregularities_for(model),
                 "new", progress=False)
    assert r.status == "complete", r.message
    d = r.data
    t = d["t_s"]
    for side in ("left", "right"):
        n = d[f"N_{side}_N"] + d[f"N2_{side}_N"]
        a = np.empty_like(n)
        a[0] = n[0]
        for k in range(1, n.size):
            a[k] = 0.5 * (a[k - 1] + n[k])
        cum = np.concatenate([[0.0], np.cumsum(np.diff(t) * (1.5 * a[1:] - 0.5 * a[:-1]))])
        assert np.allclose(d[f"N_{side}_impulse_Ns"], cum, rtol=1e-6, atol=1e-6), side
    both = d["N_left_impulse_Ns"][-1] + d["N_right_impulse_Ns"][-1]
    # N cos(delta) and the creep forces' vertical parts carry W (measured 0.9988)
    assert 0.98 < both / (MASS * G * t[-1]) < 1.02


def test_reported_vertical_forces_are_the_constraints_through_a_flange_landing(monkeypatch):
    """Multiplier normal forces: at every solver step the vertical forces the run reports
    (Q_left + Q_right, the contacts' normal and creep forces) equal the z-constraint's
    multiplier, which is what acts on the wheelset, also at the steps after the flange-to-tread
    landing where the constraint pulls a wheel onto its rail (status 3 / 4: a negative normal
    force, no creep force). Before, the 2x2 of such a step kept the pulled wheel's creep force
    per unit normal force of its last loaded step: new S1002 from 7.5 mm, at 0.066 s, Q -29.1 kN
    against the constraint's -35.2 kN (18 N s of the landing window's impulse balance)."""
    import exudyn as exu
    from exurail.outputs.results import _K

    def probe(mbs_, d):
        e = d.contacts[0]
        c = e.wheelsets[0]
        return (mbs_.systemData.GetTime(exu.ConfigurationType.StartOfStep),
                -float(e.lam[0, 0]),
                float(c.last[_K["force_Z_left"]] + c.last[_K["force_Z_right"]]),
                int(e.status[0]))
    seen = record_pre_step(monkeypatch, probe)
    model = load_model().set(["irregularities=none", "y0_m=0.0075", "distance_m=0.5",
                              "output_step_s=0.003"])
    track = build_track(model, "new")
    r = simulate(model, track, build_method("lut", track, model), irregularities_for(model),
                 "new", progress=False)
    assert r.status == "complete", r.message
    s = np.array(seen)
    pulled = s[:, 3] >= 3
    assert pulled.sum() >= 1                     # the landing has a step with a pulled wheel
    assert np.all(np.abs(s[:, 2] - s[:, 1]) <= 1e-6 * np.abs(s[:, 1]) + 1e-3), \
        s[np.abs(s[:, 2] - s[:, 1]) > 1e-6 * np.abs(s[:, 1]) + 1e-3]
