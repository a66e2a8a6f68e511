"""The contact element's user functions after the per-call overhead was cut (elemfast): the
bookkeeping moved into the compiled kernels gives exactly what the per-wheelset Python gave.

* the lagged friction the pre-step passes on (``prev``, :func:`_carry_friction`,
  :func:`_carry_sharing`) equals, bit for bit, the per-wheelset rule of
  :meth:`WheelsetContact._carry_friction` on the same outputs (multiplier and balance), and
  the alignment look-up the pre-step's kernel hands ``_check_state`` its own;
* an evaluation at an iterate beyond the table counts one clamp for that wheelset only;
* the user functions called with Exudyn's lists (the kernels' entry points called directly,
  :func:`direct_entry`) return what the dispatcher returns for the same arrays;
  :func:`direct_entry` falls back to the dispatcher where no overload has exactly the types.
"""

import numpy as np
import pytest

import exudyn as exu

import exurail.mbs.wheelset as W
from exurail.methods.contact_forces import I_LEFT, I_RIGHT, I_TAIL, N_TAIL
from exurail.mbs.contact import create_wheel_rail_contact
from exurail.mbs.contact_kernels import _count_clamped, _forces_step, direct_entry
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track
from exurail.track.irregularities import default, lookup_kernel


@pytest.fixture(scope="module")
def method():
    model = load_model()
    return build_method("lut", build_track(model, "new"), model)


def _solved(method, normal_forces, t_end=0.06, hook=None):
    irr = default(40.0, 1)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    e = create_wheel_rail_contact(mbs, method, irr, 5.0, x0=[3.0, 8.0], y0=[0.003, -0.002],
                                  normal_forces=normal_forces)
    if hook is not None:
        e.hooks.append(lambda mbs_, t: hook(e))
    mbs.Assemble()
    mbs.SolveDynamic(W.simulation_settings(t_end))
    return SC, mbs, e


@pytest.mark.parametrize("normal_forces", ["multiplier", "balance"])
def test_carried_friction_is_the_per_wheelset_rule(method, normal_forces):
    """After each pre-step (a hook: the outputs are still the converged state's) the element's
    ``prev`` is what each wheelset's own rule gives on its outputs, bit for bit."""
    checked = []

    def hook(e):
        got = e.prev.copy()
        for k, c in enumerate(e.wheelsets):
            view, c.prev = c.prev, np.full(4, np.nan)
            c._carry_friction()                      # the per-wheelset Python rule
            want, c.prev = c.prev, view
            assert np.array_equal(got[k, :4], want), (k, got[k, :4], want)
        if normal_forces == "multiplier":
            o = e.out
            assert np.array_equal(got[:, 4], o[:, I_LEFT + 11] + o[:, I_RIGHT + 11])
            assert np.array_equal(got[:, 5], o[:, I_TAIL + 5] + o[:, I_TAIL + N_TAIL + 5])
        for k, c in enumerate(e.wheelsets):
            # the look-up _check_state is handed: its own, bit for bit
            al, _ga, dal, _dga, _ok = lookup_kernel(*c._irr, float(e._qs[k, 0]))
            assert e._trk[k].tolist() == [al, dal], (k, e._trk[k], al, dal)
        checked.append(np.all(got[:, :4] != 0.0))     # loaded wheels: friction carried
    _solved(method, normal_forces, hook=hook)
    assert len(checked) >= 19 and all(checked[1:]), checked


def test_clamps_counted_once_per_evaluation_and_wheelset(method):
    SC, mbs, e = _solved(method, "multiplier", t_end=0.03)
    y_max = float(method.params[0]) + (method.table.shape[1] - 1) * float(method.params[1])
    q, v = e.coordinates(mbs)
    q = q.copy()
    q[1] = y_max + 1e-3                              # wheelset 0 beyond the table, 1 not
    q, v = list(q), list(v)
    n0 = e.range_clamps.copy()
    for i in range(3):                               # the first call resolves the entry point
        e.force(mbs, 0.03, 0, q, v)
        assert int(e.status[0]) == W.CLAMPED and int(e.status[1]) != W.CLAMPED
        assert list(e.range_clamps - n0) == [i + 1, 0]
    e.jacobian(mbs, 0.03, 0, q, v, 1.0, 0.01)        # counted by its status as the force's
    assert list(e.range_clamps - n0) == [3 + int(e.status[0] == W.CLAMPED), 0]


def test_direct_entry_gives_the_dispatchers_results(method):
    SC, mbs, e = _solved(method, "multiplier", t_end=0.03)
    q, v = e.coordinates(mbs)
    q = q.copy()
    q[1] += 1e-4
    q[7] -= 2e-4
    lq, lv = list(q), list(v)
    e.force(mbs, 0.03, 0, lq, lv)                    # resolves the entry point
    assert e._force_call is not None and e._force_call is not _forces_step
    f_list = np.array(e.force(mbs, 0.03, 0, lq, lv))
    j_list = np.array(e.jacobian(mbs, 0.03, 0, lq, lv, 1e-5, 3e-3))
    j_list = np.array(e.jacobian(mbs, 0.03, 0, lq, lv, 1e-5, 3e-3))   # entry point
    f_arr = np.array(e.force(mbs, 0.03, 0, q, v))    # arrays: through the dispatcher
    j_arr = np.array(e.jacobian(mbs, 0.03, 0, q, v, 1e-5, 3e-3))
    assert np.array_equal(f_list, f_arr) and np.any(f_arr != 0.0)
    assert np.array_equal(j_list, j_arr) and np.any(j_arr != 0.0)
    qr = np.concatenate([mbs.GetNodeOutput(n, exu.OutputVariableType.Coordinates,
                                           exu.ConfigurationType.Reference)
                         for n in e.nodes]) + q
    c_list = np.array(e.constraint(mbs, 0.03, 0, list(qr), lv, False)).copy()
    qr2 = qr.copy()
    qr2[1] += 1e-5
    e.constraint(mbs, 0.03, 0, list(qr2), lv, False)
    c_list = np.array(e.constraint(mbs, 0.03, 0, list(qr), lv, False)).copy()
    e.constraint(mbs, 0.03, 0, qr2, v, False)
    c_arr = np.array(e.constraint(mbs, 0.03, 0, qr, v, False)).copy()
    assert np.array_equal(c_list, c_arr) and np.any(c_arr != 0.0)


def test_direct_entry_falls_back_to_the_dispatcher():
    status, clamped = np.array([15, 0]), np.zeros(2, dtype=np.int64)
    _count_clamped(status, clamped)
    entry = direct_entry(_count_clamped, (status, clamped))
    assert entry is not _count_clamped               # compiled for exactly these types
    entry(status, clamped)
    assert list(clamped) == [2, 0]
    # no overload of exactly these types (int32 status): the dispatcher itself
    assert direct_entry(_count_clamped, (status.astype(np.int32), clamped)) is _count_clamped


@pytest.mark.parametrize("normal_forces", ["multiplier", "balance"])
def test_direct_entry_arguments_keep_their_types_through_a_run(method, normal_forces,
                                                                monkeypatch):
    """An overload's entry point unboxes its arguments by its signature without checking them
    (numba: a mismatching dtype "will still work and causes potential memory corruption"), so
    every call of a resolved entry point during a solve must hand arguments of exactly the
    types it was resolved for (the element rebinding one of its arrays to another dtype,
    layout or dimension would break this silently). Every call through every entry point of a
    two-wheelset solve is checked against the types it was resolved with."""
    import exurail.mbs.contact as C
    real = C.direct_entry
    resolved, calls, bad = [], [0], []

    def checking(dispatcher, args):
        entry = real(dispatcher, args)
        sig = tuple(dispatcher.typeof_pyval(a) for a in args)
        resolved.append((dispatcher.__name__, entry is not dispatcher))

        def call(*a):
            calls[0] += 1
            now = tuple(dispatcher.typeof_pyval(x) for x in a)
            if now != sig:
                bad.append((dispatcher.__name__, [(i, str(s), str(n)) for i, (s, n) in
                                                  enumerate(zip(sig, now)) if s != n]))
            return entry(*a)
        return call

    monkeypatch.setattr(C, "direct_entry", checking)
    _solved(method, normal_forces, t_end=0.15)
    names = {n for n, _ in resolved}
    # the pre-step's carried friction (and, multiplier, its sharing start) too (vprestep)
    want = {"_forces_step", "_jacobian_step", "_carry_friction"}
    if normal_forces == "multiplier":
        want.add("_carry_sharing")
    assert want <= names, names
    assert all(direct for _, direct in resolved), resolved      # real entry points, no fallback
    assert calls[0] > 50, calls
    assert not bad, bad[:3]
