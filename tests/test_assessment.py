"""Assessment quantities (exurail.outputs.assessment) against hand calculations."""

import math

import numpy as np
import pytest

from exurail.errors import InputError
from exurail.outputs import assessment as a


def test_nadal_limit_hand_values():
    # tan 70 deg = 2.747477; (2.747477 - 0.4) / (1 + 0.4 * 2.747477) = 2.347477 / 2.098991
    assert a.nadal_limit(math.radians(70), 0.4) == pytest.approx(2.347477 / 2.098991, rel=1e-6)
    assert a.nadal_limit(math.radians(70), 0.36) == pytest.approx(1.20, abs=0.005)
    assert a.nadal_limit(math.radians(70), 0.5) == pytest.approx(0.95, abs=0.005)
    # frictionless: tan(gamma); 45 deg, mu 0.2: (1 - 0.2) / 1.2
    assert a.nadal_limit(0.3, 0.0) == pytest.approx(math.tan(0.3), rel=1e-12)
    assert a.nadal_limit(math.pi / 4, 0.2) == pytest.approx(0.8 / 1.2, rel=1e-12)
    v = a.nadal_limit(np.radians([60.0, 70.0]), 0.4)
    assert v.shape == (2,) and v[0] < v[1]
    for g, m in ((math.radians(70), -0.1), (math.pi / 2, 0.3), (float("nan"), 0.3)):
        with pytest.raises(InputError, match="nadal_limit"):
            a.nadal_limit(g, m)


def test_prudhomme_limit():
    # 2 x 54.55 kN = 109.1 kN: 10 + 109.1 / 3 = 46.367 kN
    assert a.prudhomme_limit_N(109.1e3) == pytest.approx(46366.67, rel=1e-6)
    assert a.prudhomme_limit_N(180e3, alpha=0.85) == pytest.approx(0.85 * 70e3, rel=1e-12)
    with pytest.raises(InputError, match="axle load"):
        a.prudhomme_limit_N(-1.0)
    with pytest.raises(InputError, match="alpha"):
        a.prudhomme_limit_N(1e5, alpha=0.0)


def test_y_over_q_and_unloaded_policy():
    assert a.y_over_q(30e3, 60e3) == pytest.approx(0.5)
    assert a.y_over_q(-6e3, 60e3) == pytest.approx(-0.1)
    with pytest.raises(InputError, match="Q = -5 N <= 0 at sample 1"):
        a.y_over_q([1.0, 2.0, 3.0], [10.0, -5.0, 0.0])
    r = a.y_over_q([1.0, 2.0, 3.0], [10.0, -5.0, 0.0], unloaded="nan")
    assert r[0] == pytest.approx(0.1) and np.isnan(r[1]) and np.isnan(r[2])
    assert a.count_unloaded([10.0, -5.0, 0.0]) == 2
    with pytest.raises(InputError, match="unloaded"):
        a.y_over_q(1.0, 1.0, unloaded="zero")


def test_sum_y_sign():
    # a wheelset pushed to the left: the left wheel's flange pushes the left rail outward (+Y
    # on the track, Y_L > 0), the right wheel pulls the right rail inward (Y_R < 0, i.e. +Y
    # too): the net force on the track is to the left, Y_L - Y_R > 0
    assert a.sum_y(20e3, -5e3) == pytest.approx(25e3)
    # equal outward pushes (gauge spreading) give no net force
    assert a.sum_y(4e3, 4e3) == 0.0


def test_delta_q_and_t_gamma():
    assert a.delta_q_over_q0(30e3, 50e3) == pytest.approx(0.4)
    assert a.delta_q_over_q0(60e3, 50e3) == pytest.approx(-0.2)
    with pytest.raises(InputError, match="Q0"):
        a.delta_q_over_q0(1.0, 0.0)
    # 5 kN x 2e-3 + |-3 kN x -1e-3| = 10 + 3 N; + |20 N m x 0.05 1/m| = 1 N
    assert a.t_gamma(5e3, 2e-3, -3e3, -1e-3) == pytest.approx(13.0)
    assert a.t_gamma(-5e3, 2e-3, -3e3, 1e-3, Mz=20.0, phi=-0.05) == pytest.approx(14.0)
    with pytest.raises(InputError, match="both"):
        a.t_gamma(1, 1, 1, 1, Mz=1.0)


def test_butterworth_sections_match_the_closed_form_gain():
    fs = 400.0
    f = np.linspace(0.5, 190.0, 300)
    for kind, e in (("lowpass", (20.0,)), ("bandpass", (4.0, 8.0))):
        h = np.abs(a._response(a._sos(kind, e, fs), 2 * np.pi * f / fs)) ** 2
        assert np.max(np.abs(h - a.butterworth_gain(kind, e, fs, f))) < 1e-12
    # the gain at a cut-off of the zero-phase (two-pass) filter is 1/2
    assert a.butterworth_gain("lowpass", (20.0,), fs, 20.0) == pytest.approx(0.5)
    assert a.butterworth_gain("bandpass", (4.0, 8.0), fs, [4.0, 8.0]) == pytest.approx(0.5)


def test_sliding_mean_of_a_ramp_and_a_constant():
    # s = 2 + 0.1 x: the 2 m mean centred at c is 2 + 0.1 c exactly (trapezoid on a linear
    # signal); no filter (None)
    x = np.linspace(0.0, 50.0, 5001)
    r = a.en14363_sliding_mean(x, 2 + 0.1 * x, lowpass_Hz=None, speed_mps=10.0)
    assert r.x_m[0] == pytest.approx(1.0) and r.x_m[-1] == pytest.approx(49.0)
    assert np.allclose(np.diff(r.x_m), 0.5)
    assert np.max(np.abs(r.values - (2 + 0.1 * r.x_m))) < 1e-12
    assert r.n == 97 and "maximum" in r.statistic
    assert r.p99_85 == pytest.approx(2 + 0.1 * 49.0) and r.p0_15 == pytest.approx(2.1)
    assert r.p50 == pytest.approx(2 + 0.1 * 25.0)


def test_sliding_mean_sinusoid_closed_form():
    # s = A sin(k x), V = 20 m/s, wavelength 8 m (2.5 Hz): the 2 m mean is
    # A G sin(k c) sin(k w/2) / (k w/2) with G the low-pass gain at 2.5 Hz
    V, lam, A, w = 20.0, 8.0, 0.3, 2.0
    k = 2 * math.pi / lam
    x = np.arange(0.0, 400.0 + 1e-9, V * 1e-3)             # 1 kHz
    r = a.en14363_sliding_mean(x, A * np.sin(k * x), speed_mps=V)
    g = a.butterworth_gain("lowpass", (20.0,), 1000.0, V / lam)
    expect = A * g * np.sin(k * r.x_m) * math.sin(k * w / 2) / (k * w / 2)
    inner = (r.x_m > 20) & (r.x_m < 380)
    # the trapezoidal rule's error on a sinusoid: relative (k dx)^2 / 12 (dx = 0.02 m)
    dx = V * 1e-3
    assert np.max(np.abs(r.values - expect)[inner]) < 1.2 * A * (k * dx) ** 2 / 12
    assert r.n == 797 and r.statistic.startswith("percentiles")
    amp = A * g * math.sin(k * w / 2) / (k * w / 2)
    assert r.p99_85 == pytest.approx(amp, rel=1e-3)
    assert r.p0_15 == pytest.approx(-amp, rel=1e-3)


def test_lowpass_removes_high_frequency():
    # 60 Hz content (3 times the cut-off) is reduced to 1/(1 + 3^4) of its amplitude
    V = 30.0
    x = np.arange(0.0, 200.0, V / 2000.0)
    t = x / V
    r0 = a.en14363_sliding_mean(x, 0.5 + 0.2 * np.sin(2 * math.pi * 60 * t), speed_mps=V,
                                window_m=V / 60 * 0.5)   # half a period: the mean shows it
    g = a.butterworth_gain("lowpass", (20.0,), 2000.0, 60.0)
    assert g == pytest.approx(1 / (1 + (math.tan(math.pi * 60 / 2000) /
                                        math.tan(math.pi * 20 / 2000)) ** 4))
    inner = (r0.x_m > 5) & (r0.x_m < 195)
    assert np.max(np.abs(r0.values[inner] - 0.5)) < 1.05 * 0.2 * g * 2 / math.pi


def test_sliding_mean_refuses_bad_input():
    x = np.linspace(0, 10, 11)
    with pytest.raises(InputError, match="give t_s or speed_mps"):
        a.en14363_sliding_mean(x, x)
    with pytest.raises(InputError, match="finite"):
        a.en14363_sliding_mean(x, np.where(x > 5, np.nan, x), speed_mps=5.0)
    with pytest.raises(InputError, match="shorter than one window"):
        a.en14363_sliding_mean(x, x, speed_mps=5.0, section_m=(0.0, 1.0))
    with pytest.raises(InputError, match="increase"):
        a.en14363_sliding_mean(x[::-1], x, speed_mps=5.0)


def test_instability_rms_and_limit():
    # SigmaY = A sin(2 pi f0 t) + 8 kN sin(2 pi 0.5 t) (quasi-static, outside the band):
    # band-passed r.m.s. A / sqrt(2) (unit gain at the band's centre)
    V, f0, A = 50.0, 5.0, 12e3
    fs = 500.0
    t = np.arange(0, 8.0, 1 / fs)
    x = V * t
    s = A * np.sin(2 * math.pi * f0 * t) + 8e3 * np.sin(2 * math.pi * 0.5 * t)
    r = a.en14363_instability(x, s, f0, V, 109.1e3)
    g = a.butterworth_gain("bandpass", (3.0, 7.0), fs, f0)
    assert r.limit_N == pytest.approx(0.5 * 46366.67, rel=1e-6)
    assert np.allclose(r.rms_N[1:-1], A * g / math.sqrt(2), rtol=2e-3)
    g_qs = a.butterworth_gain("bandpass", (3.0, 7.0), fs, 0.5)
    assert g_qs < 1e-3
    assert r.passed == (r.max_rms_N <= r.limit_N) and r.passed
    big = a.en14363_instability(x, 3 * s, f0, V, 109.1e3)
    assert not big.passed
    with pytest.raises(InputError, match="f0"):
        a.en14363_instability(x, s, 1.5, V, 109.1e3)


def test_run_csv_assessment_columns():
    """The run's assessment columns from its other columns (recomputed here), and the signs: a
    wheelset released 3 mm left of the centre on ideal track is pushed back to the right by the
    track (gravitational stiffness), so at t = 0 (no creep forces yet) it pushes the track to the
    left: SumY > 0; and the summary carries the EN 14363 values."""
    from exurail.modelfile import load_model
    from exurail.scenarios.run import build_method, build_track, irregularities_for
    from exurail.mbs.simulate import simulate
    m = load_model().set(["irregularities=none", "distance_m=6", "y0_m=0.003"])
    track = build_track(m, "new")
    r = simulate(m, track, build_method("lut", track, m), irregularities_for(m), "new",
                 progress=False)
    assert r.status == "complete", r.message
    d = r.data
    assert np.allclose(d["YQ_left"], d["Y_left_N"] / d["Q_left_N"], rtol=1e-12)
    assert np.allclose(d["YQ_right"], d["Y_right_N"] / d["Q_right_N"], rtol=1e-12)
    assert np.array_equal(d["SumY_N"], d["Y_left_N"] - d["Y_right_N"])
    assert d["SumY_N"][0] > 100.0
    tg = np.abs(d["fx_left_N"] * d["creep_x_left"]) + np.abs(d["fy_left_N"] * d["creep_y_left"])
    assert np.allclose(d["Tgamma_left_N"], tg, rtol=1e-12) and np.max(tg) > 0
    t = np.tan(d["delta_left_rad"])
    mu = m["friction"]
    one = d["N2_left_N"] <= 0            # one contact point: its angle
    assert np.any(one) and np.any(~one)
    assert np.allclose(d["nadal_left"][one], ((t - mu) / (1 + mu * t))[one], rtol=1e-12)
    # two points: the steeper one's angle (delta2 is not a CSV column), so a lower limit
    # than that of delta_left wherever delta2 is the steeper
    assert np.all(d["nadal_left"][~one] >= ((t - mu) / (1 + mu * t))[~one] - 1e-12)
    assert np.all(d["vl_m"] == 0) and np.all(d["cl_m"] == 0)
    e = r.stats()["en14363"]
    assert set(e) == {"YQ_left", "YQ_right", "SumY_N"}
    length = e["SumY_N"]["section_length_m"]
    assert 5.9 < length <= 6.0
    assert e["SumY_N"]["n_sliding_means"] == int(math.floor((length - 2.0) / 0.5 + 1e-9)) + 1
    assert "fewer than 700" in e["SumY_N"]["statistic"]
    assert e["YQ_left"]["p99_85"] >= e["YQ_left"]["p50"] >= e["YQ_left"]["p0_15"]


def test_summary_names_unloaded_samples():
    """A run with a wheel unloaded in some samples: its Y/Q is not evaluated, and the summary
    says why and how many samples (the CSV holds nan there); the other wheel and SumY are."""
    from exurail.outputs.results import RunResult
    t = np.arange(0.0, 2.0, 0.005)
    x = 5.0 * t
    ql = np.where((x > 4) & (x < 4.2), -10.0, 9e3)
    qr = np.full_like(t, 9e3)
    d = {"t_s": t, "x_m": x, "Q_left_N": ql, "Q_right_N": qr,
         "YQ_left": a.y_over_q(np.ones_like(t), ql, unloaded="nan"),
         "YQ_right": np.full_like(t, 0.1), "SumY_N": np.full_like(t, 50.0)}
    e = RunResult("new", "lut", d).en14363()
    assert e["YQ_left"]["unloaded_samples"] == int(np.sum(ql <= 0)) > 0
    assert "Q_left_N <= 0" in e["YQ_left"]["not_evaluated"]
    assert e["YQ_right"]["unloaded_samples"] == 0
    assert e["YQ_right"]["p99_85"] == pytest.approx(0.1)
    assert e["SumY_N"]["p50"] == pytest.approx(50.0)


def test_filters_refuse_an_unknown_kind_and_bad_edges():
    """A misspelt filter kind is not silently a band-pass; edges must lie in (0, fs/2)."""
    import numpy as np
    import pytest
    from exurail.errors import InputError
    from exurail.outputs import assessment as A
    x = np.sin(np.linspace(0, 20, 400))
    with pytest.raises(InputError, match="unknown"):
        A.filtfilt("low-pass", (20.0,), 100.0, x)
    with pytest.raises(InputError, match="fs/2"):
        A.filtfilt("lowpass", (60.0,), 100.0, x)
    with pytest.raises(InputError, match="fs/2"):
        A.butterworth_gain("bandpass", (5.0, 3.0), 100.0, 4.0)
    with pytest.raises(InputError, match="edge"):
        A.filtfilt("bandpass", (5.0,), 100.0, x)


def test_instability_of_a_section_shorter_than_100_m_is_not_evaluated():
    """EN 14363's r.m.s. window is 100 m: a 60 m section gets no verdict (evaluated False,
    passed None) however large its ΣY (review of 2026-12-16: it got one r.m.s. and a verdict)."""
    V, f0 = 30.0, 5.0
    t = np.arange(0, 2.0, 1 / 500.0)
    s = 60e3 * np.sin(2 * math.pi * f0 * t)
    r = a.en14363_instability(V * t, s, f0, V, 109.1e3)
    assert not r.evaluated and r.passed is None and "not evaluated" in r.note
    assert r.summary()["evaluated"] is False
    r = a.en14363_instability(V * np.arange(0, 4.0, 1 / 500.0),
                              60e3 * np.sin(2 * math.pi * f0 * np.arange(0, 4.0, 1 / 500.0)),
                              f0, V, 109.1e3)
    assert r.evaluated and r.passed is False
