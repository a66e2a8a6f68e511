"""Within a process the expfit and conicity methods reuse what their construction derives from a
set-up (exurail.methods.constrained._built: the exponential fit, the Klingel conicity and its
search, the flange clearance, the height and roll tables): a repeated build of the same set-up
gives the parameters of a fresh build bit for bit, another set-up or another amplitude is
computed anew, and no two methods share a parameter array."""

import numpy as np
import pytest

from exurail.methods import constrained as C
from exurail.methods.constrained import ConicityMethod
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track


@pytest.mark.parametrize("name", ["expfit", "conicity"])
def test_repeated_build_is_the_fresh_build_and_set_ups_are_told_apart(name):
    m = load_model()
    C._BUILT.clear()
    a = build_method(name, build_track(m, "new"), m)             # computed
    n = len(C._BUILT)
    assert n >= 2                                                # the derivations are kept
    b = build_method(name, build_track(m, "new"), m)             # another track object: reused
    assert len(C._BUILT) == n
    assert b.params.tobytes() == a.params.tobytes() and b.params is not a.params
    w = build_method(name, build_track(m, "worn"), m)            # another set-up: computed
    assert len(C._BUILT) > n
    assert w.params.shape != a.params.shape or not np.array_equal(w.params, a.params)
    b.params[:] = np.nan                                         # a caller's own array
    assert build_method(name, build_track(m, "new"), m).params.tobytes() == a.params.tobytes()
    C._BUILT.clear()                                             # worn without new's entries
    assert build_method(name, build_track(m, "worn"), m).params.tobytes() == w.params.tobytes()
    if name == "expfit":
        assert a.fit.report() == b.fit.report() != w.fit.report()


def test_conicity_amplitude_is_part_of_the_key():
    """The Klingel conicity and the search it comes from depend on the amplitude."""
    track = build_track(load_model(), "new")
    C._BUILT.clear()
    a, b = ConicityMethod(track, amplitude=0.003), ConicityMethod(track, amplitude=0.005)
    C._BUILT.clear()
    fresh = ConicityMethod(track, amplitude=0.005)
    assert a.conicity != b.conicity == fresh.conicity
    assert b.params.tobytes() == fresh.params.tobytes()
    assert b.flange_clearance == fresh.flange_clearance



def test_reference_steepest_flange_reused_per_set_up(monkeypatch):
    """The reference element's flange criterion point (the contact search's steepest flange
    angle per side, ~3.5 s) is searched once per process per set-up: a second reference run on
    an equal set-up (a new track and method object) does not search again and gets the fresh
    search's values; the worn set-up, and the new profiles at another gauge, are searched
    anew."""
    import exurail.mbs.reference_element as RE
    from exurail.mbs.criteria import steepest_flange, steepest_flange_angle
    from exurail.mbs.simulate import simulate
    from exurail.scenarios.run import irregularities_for
    calls = []

    def counted(method):
        calls.append(method)
        return steepest_flange(method)

    monkeypatch.setattr(RE, "steepest_flange", counted)
    m = load_model().set(["distance_m=0.1"])
    wide = m.set(["gauge_m=1.437"])          # the same profiles, names and digests: gauge only
    C._BUILT.clear()
    steep = {}
    for case, model, profile in (("new", m, "new"), ("new", m, "new"), ("worn", m, "worn"),
                                 ("wide", wide, "new")):
        track = build_track(model, profile)
        method = build_method("reference", track, model)
        r = simulate(model, track, method, irregularities_for(model), profile, progress=False)
        assert r.status == "complete", r.message
        steep.setdefault(case, method._steepest_flange)
        assert method._steepest_flange == steep[case]
    assert [c.track.describe() for c in calls] == [
        build_track(m, "new").describe(), build_track(m, "worn").describe(),
        build_track(wide, "new").describe()]
    fresh = build_method("reference", build_track(m, "new"), m)
    s = steepest_flange(fresh)
    assert steep["new"] == (s, steepest_flange_angle(fresh, s))
    assert steep["new"] != steep["worn"] and steep["new"] != steep["wide"]
    C._BUILT.clear()
