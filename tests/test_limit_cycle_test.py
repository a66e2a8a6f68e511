"""The limit-cycle test shared by the wheelset's and the vehicle's searches
(:func:`exurail.scenarios.limit_cycle.limit_cycle_test`; issue 10, duplication D6 of the
2026-12-16 notes): the reference run from ``y_d`` (when its amplitude is not given), then the
confirming run from ``y_d / 2`` judged against ``y_d``'s persisting threshold, and the verdict of
:func:`~exurail.scenarios.limit_cycle.confirmation_of`."""

import pytest

from exurail.scenarios.limit_cycle import limit_cycle_test


def _recorder(amplitudes):
    calls = []

    def run(y0, thr):
        calls.append((y0, thr))
        return {"speed_mps": 60.0, "amplitude_m": amplitudes[len(calls) - 1],
                "outcome": "persists", "duration_s": 12.0, "message": ""}
    return run, calls


def test_the_runs_and_their_disturbances():
    run, calls = _recorder([1.2e-3, 1.15e-3])
    c = limit_cycle_test(run, 0.005)
    assert calls == [(0.005, None), (0.0025, 0.005)]
    assert c["agrees"] and c["y_d_m"] == 0.0025 and c["reference_amplitude_m"] == 1.2e-3
    run, calls = _recorder([1.0e-3])
    c = limit_cycle_test(run, 0.005, amplitude=1.2e-3, half_amplitude=1.25e-3)
    assert calls == [(0.0025, 0.005)]
    assert not c["agrees"] and c["amplitude_m"] == pytest.approx(1.0e-3)   # 17 % apart
    run, calls = _recorder([1.2e-3])
    c = limit_cycle_test(run, 0.005, amplitude=1.2e-3, half_amplitude=1.5e-3)
    assert not c["levels_off"] and not c["agrees"]            # 1.2 < 0.9 x 1.5 mm
