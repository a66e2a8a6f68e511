"""What the contact element over N wheelsets reuses within an iteration (exurail.mbs.contact)
gives the numbers it would compute afresh: the Jacobian's base point taken from the force
evaluation just before at the same state, and the z/roll constraint's residuals and Jacobian
returned for the list of coordinates of the last evaluation. Checked at every call of a short
vehicle run (Manchester vehicle, LUT, default irregularities, 30 m/s)."""

from pathlib import Path

import numpy as np

import exurail.mbs.contact as C
from exurail.mbs import vehicle as V
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track
from exurail.scenarios.vehicle_run import vehicle_irregularities

MODEL = Path(__file__).resolve().parents[1] / "models" / "manchester_vehicle"


def test_reused_results_are_the_fresh_ones(monkeypatch):
    model = load_model(MODEL).set(["speed_mps=30", "distance_m=4.5"])
    track = build_track(model, "new")
    irr = vehicle_irregularities(model)
    method = build_method("lut", track, model, {})
    jac, evc = C.WheelRailContact.jacobian, C.WheelRailContact._evaluate_constraints
    seen = {"given": 0, "jacobians": 0, "hits": 0, "constraints": 0}
    worst = [0.0, 0.0]

    def jacobian(self, mbs, t, i, q, q_t, f_q, f_qt):
        b = self._base_q
        seen["jacobians"] += 1
        if b is not None and q == b[0] and q_t == b[1]:
            seen["given"] += 1
            keep = self._base_q
            self._base_q = None                      # evaluate the base point afresh
            fresh = jac(self, mbs, t, i, q, q_t, f_q, f_qt).copy()
            out, status = self.out.copy(), self.status.copy()
            self._base_q = keep
            got = jac(self, mbs, t, i, q, q_t, f_q, f_qt)
            worst[0] = max(worst[0], float(np.max(np.abs(got - fresh))),
                           float(np.max(np.abs(self.out - out))),
                           float(np.max(np.abs(self.status - status))))
            return got
        return jac(self, mbs, t, i, q, q_t, f_q, f_qt)

    def evaluate_constraints(self, t, q):
        seen["constraints"] += 1
        hit = type(q) is list and q == self._q_list
        evc(self, t, q)
        seen["hits"] += hit
        # every call against a fresh evaluation (both caches off)
        c, cj = self._c.copy(), self._cj.copy()
        self._q_list = None
        self._last_q[-1] = 0.0                        # the kernel's own cache off as well
        evc(self, t, q)
        worst[1] = max(worst[1], float(np.max(np.abs(self._c - c))),
                       float(np.max(np.abs(self._cj - cj))))
    monkeypatch.setattr(C.WheelRailContact, "jacobian", jacobian)
    monkeypatch.setattr(C.WheelRailContact, "_evaluate_constraints", evaluate_constraints)
    r = V.simulate_vehicle(model, track, method, irr, "new", progress=False)
    assert r.status == "complete"
    # the reuse happens (Exudyn asks for the Jacobian right after the residual, for the
    # constraint and its Jacobian at the same iterate) ...
    assert seen["given"] >= 0.9 * seen["jacobians"] and seen["jacobians"] > 40
    assert seen["hits"] >= 0.3 * seen["constraints"]
    # ... and gives exactly the numbers evaluated afresh
    assert worst == [0.0, 0.0]
