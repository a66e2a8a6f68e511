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

MASS, G = 1813.0, 9.81


def test_rows_and_impulse_follow_the_states_time_through_repeated_steps():
    """x = x0 + V t is prescribed: every row's x_m equals V t_s (x0 = 0) to 1e-9 m, also at
    the landing where steps are repeated; the vertical impulse balance from 0.03 s (on the
    flange) to 0.15 s (on the tread, clear of the landing's ringing) closes within 5 % of
    m dz_t + 15 N s (the issue's criterion; measured 11 N s, before this fix 82 N s)."""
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
    repeated step (new S1002 on its tread, y0 = 3 mm), the columns are the step-end sums of the
    rows' N + N2 (the rule of Q_impulse_Ns) to 1e-6 of their value; and the two wheels' loads
    carry the weight over the run."""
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
        cum = np.concatenate([[0.0], np.cumsum(n[1:] * np.diff(t))])
        assert np.allclose(d[f"N_{side}_impulse_Ns"], cum, rtol=1e-6, atol=1e-6), side
    both = d["N_left_impulse_Ns"][-1] + d["N_right_impulse_Ns"][-1]
    # N cos(delta) and the creep forces' vertical parts carry W (measured 0.9988)
    assert 0.98 < both / (MASS * G * t[-1]) < 1.02
