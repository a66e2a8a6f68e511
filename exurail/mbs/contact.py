"""One wheel-rail contact element over N wheelsets (issue 10, deliverable 3).

:func:`create_wheel_rail_contact` adds N wheelsets (nodes and rigid bodies as
:func:`exurail.mbs.wheelset.add_wheelset`) and, for all of them together:

* one ``ObjectGenericODE2`` over all wheelset nodes, with one force and one Jacobian user
  function per evaluation; each calls one compiled kernel (:func:`_forces_all`,
  :func:`_jacobian_all`) that loops over the wheelsets into preallocated arrays (no allocation
  inside, no Python callable);
* one ``ObjectConnectorCoordinateVector`` on the element's coordinates
  (``MarkerObjectODE2Coordinates``) carrying, per wheelset, the z/roll geometry constraint
  ``z = z(y', ga)``, ``roll = roll(y', ga)`` (2 rows per wheelset): one constraint and one
  constraint-Jacobian call per evaluation, one compiled kernel (:func:`_constraints_all`);
* per wheelset ``dx/dt = V`` as a velocity-level ``CoordinateConstraint`` with a constant
  offset, no Python (``x = x0 + V t`` up to round-off);
* one pre-step per system, owned by the adapter (:func:`pre_step_hooks`): with ``balance``
  normal forces it first writes each wheelset's eq. 9 loads (gravity plus the connectors
  registered by :meth:`WheelRailContact.add_connector_load`, from their own Exudyn outputs)
  into the load array the kernels read; it evaluates all
  wheelsets at the converged state in one kernel call, then runs the per-wheelset checks of
  :class:`~exurail.mbs.wheelset.WheelsetContact` (lift-off, flange climb); user hooks are
  appended (``contact.hooks.append(f)``, ``f(mbs, t)``; returning False stops), never replaced.

The numerics per wheelset are those of :func:`~exurail.mbs.wheelset.add_wheelset` (the same
kernels: :func:`~exurail.mbs.wheelset._generalized`, ``_jacobian_work``,
``_constraint_vertical``); the per-wheelset state (multipliers, lagged friction, outputs
``last``) lives in views of one array per element, so
:class:`~exurail.mbs.wheelset.WheelsetContact`'s checks and messages apply unchanged
(``contact.wheelsets[k]``).

The element is split by concern; every public name keeps its import path here (re-exported, listed
in ``__all__``): :mod:`~exurail.mbs.contact_kernels` (the compiled loops over the wheelsets),
:mod:`~exurail.mbs.connector_loads` (eq. 9's loads, ``balance``),
:mod:`~exurail.mbs.contact_flight` (``liftoff = "flight"``), :mod:`~exurail.mbs.compliant_contact`
(``flange_compliance = "hertz"``), :mod:`~exurail.mbs.linear_step` (``integration =
"linear_implicit"``), :mod:`~exurail.mbs.pre_step` (the system's pre-step
dispatcher). This module keeps
the element itself (:class:`WheelRailContact`: its items, its Exudyn user functions, its
pre-step) and :func:`create_wheel_rail_contact`.
"""

from __future__ import annotations

import numpy as np

import exudyn as exu
from exudyn.itemInterface import (CoordinateConstraint, MarkerNodeCoordinate,
                                  MarkerNodeCoordinates, MarkerObjectODE2Coordinates,
                                  NodeGenericODE2, ObjectConnectorCoordinateVector,
                                  ObjectGenericODE2)

from ..errors import InputError
from ..methods.constrained import CONICITY, N_GEOMETRY
from ..methods.registry import spec_of
from ..methods.contact_forces import (I_LEFT, I_RIGHT, I_TAIL, MULTIPLIER, N_OUT, N_TAIL,
                                      SOFT_STATUS)
from ..vehicle.wheelset import WheelsetParameters
from ..methods.reference import HUNT_CROSSLEY_ALPHA
from .wheelset import CLAMPED, LIFTOFF_MODES, _create_wheelset
from .user_functions import exudyn_user_function
# the element's parts (re-exported: every import path of exurail.mbs.contact keeps working)
from .contact_kernels import (GEOMETRIC_STIFFNESS_DY_M, _constraints_all, _forces_all,
                              _carry_friction, _carry_sharing, _converged_forces,
                              _forces_step, _gap_terms, _geometric_stiffness, _jacobian_all,
                              _jacobian_step, direct_entry, gap_matrix)
from .compliant_contact import (FLANGE_COMPLIANCE_MODES, GAP_SLOPE_DY_M, CompliantContact,
                                _compliant_all, _compliant_at, _compliant_jacobian,
                                _gap_slope_terms)
from .contact_flight import FLIGHT_DEN_MIN, GAP_MASS_SHARE, FlightGaps
from .linear_step import INTEGRATION_MODES, LinearStep
from .connector_loads import START_PASSES, START_TOL_N, BalanceLoads, _connector_loads
from .pre_step import _PreStep, install_pre_step, pre_step_hooks, state_time

__all__ = ["BalanceLoads", "CompliantContact", "FLANGE_COMPLIANCE_MODES", "FLIGHT_DEN_MIN",
           "FlightGaps", "GAP_MASS_SHARE", "INTEGRATION_MODES", "LinearStep", "GAP_SLOPE_DY_M", "GEOMETRIC_STIFFNESS_DY_M",
           "START_PASSES", "START_TOL_N", "WheelRailContact", "create_wheel_rail_contact",
           "direct_entry", "gap_matrix", "install_pre_step", "pre_step_hooks", "state_time"]


class WheelRailContact(BalanceLoads, FlightGaps, CompliantContact, LinearStep):
    """The contact element over N wheelsets and the items it created.

    ``wheelsets[k]`` is wheelset k's :class:`~exurail.mbs.wheelset.WheelsetContact` (node,
    body, state, checks; its ``last`` holds its outputs at the last converged state).

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system the element is added to
    wheelsets : list of WheelsetContact
        the wheelsets (created by :func:`create_wheel_rail_contact`)
    grounds : int
        the ground node of the z/roll constraint
    speed : float
        forward speed V [m/s]
    liftoff : str
        ``"stop"`` or ``"flight"`` (per wheelset a gap node and two gap constraints, released
        at a lift-off and held again at the landing: :meth:`_flight_loads`; multiplier normal
        forces only)
    flange_compliance : str
        ``"off"`` or ``"hertz"`` (per wheelset a gap node whose constraints never act: both
        wheels' normal forces from a Hertz law on it, :func:`_compliant_at`; lut and expfit,
        multiplier normal forces, ``liftoff = "stop"``)
    integration : str
        ``"newton"`` or ``"linear_implicit"`` (:data:`INTEGRATION_MODES`; the latter with
        multiplier normal forces, ``liftoff = "stop"`` and ``flange_compliance = "off"`` only:
        :class:`~exurail.mbs.linear_step.LinearStep`)
    """

    #: add the z/roll constraint's geometric stiffness to the Jacobian (multiplier normal
    #: forces; :func:`_geometric_stiffness`: fewer Newton iterations, the same solution)
    geometric_stiffness = True
    #: flange_compliance = "hertz": the rows' (dA/dy') s term in their Jacobian
    #: (:func:`_gap_slope_terms`; False only to measure its effect)
    gap_slope = False

    def __init__(self, mbs, wheelsets, grounds, speed, liftoff="stop", flange_compliance="off",
                 integration="newton"):
        self.wheelsets = wheelsets
        n = len(wheelsets)
        self.n = n
        if integration not in INTEGRATION_MODES:
            raise InputError(f"integration = {integration!r}: expected one of "
                             f"{', '.join(INTEGRATION_MODES)}")
        if integration == "linear_implicit" and (
                wheelsets[0].mode != MULTIPLIER or liftoff != "stop"
                or flange_compliance != "off"):
            raise InputError(
                "integration = 'linear_implicit' needs normal_forces = 'multiplier', liftoff = "
                f"'stop' and flange_compliance = 'off' (got normal_forces = "
                f"'{wheelsets[0].normal_forces}', liftoff = '{liftoff}', flange_compliance = "
                f"'{flange_compliance}')")
        #: integration = "linear_implicit": the forces and the z/roll rows linearised per step
        self.linear = integration == "linear_implicit"
        self.integration = integration
        if liftoff not in LIFTOFF_MODES:
            raise InputError(f"liftoff = {liftoff!r}: expected one of {', '.join(LIFTOFF_MODES)}")
        if liftoff == "flight" and wheelsets[0].mode != MULTIPLIER:
            raise InputError("liftoff = 'flight' needs normal_forces = 'multiplier' (eq. 9's "
                             "balance has no constraint reaction to release)")
        if flange_compliance not in FLANGE_COMPLIANCE_MODES:
            raise InputError(f"flange_compliance = {flange_compliance!r}: expected one of "
                             f"{', '.join(FLANGE_COMPLIANCE_MODES)}")
        if flange_compliance == "hertz":
            if wheelsets[0].mode != MULTIPLIER:
                raise InputError("flange_compliance = 'hertz' needs normal_forces = "
                                 "'multiplier' (the gap coordinates' reaction is the z/roll "
                                 "constraint's)")
            if liftoff == "flight":
                raise InputError("flange_compliance = 'hertz' with liftoff = 'flight': the "
                                 "elastic contact flies and lands by itself; use liftoff = stop")
            if wheelsets[0]._kargs[0] == CONICITY:
                raise InputError("flange_compliance = 'hertz' is for the lut and expfit "
                                 "methods (the conicity method's flange is a spring already)")
        self.liftoff = liftoff
        self.flight = liftoff == "flight"
        #: flange_compliance = "hertz": both wheels' normal forces from an elastic law on the
        #: gap coordinates, all the time (_compliant_at); the gap constraints never act
        self.compliant = flange_compliance == "hertz"
        self.flange_compliance = flange_compliance
        self.gapped = self.flight or self.compliant
        self.compliance_alpha = HUNT_CROSSLEY_ALPHA
        for c in wheelsets:
            c.liftoff = liftoff
        c0 = wheelsets[0]
        self.mode = c0.mode
        self.speed = float(speed)
        self._kargs = c0._kargs
        self._irr = c0._irr
        self._vert = c0._vert           # level and cross level (on the grid of _irr)
        self.material = c0.material
        self.x_ref = np.array([c.x_ref for c in wheelsets])
        # one array per element for the state that survives a step; the wheelsets' own
        # arrays become views of it
        self.loads = np.zeros((n, 2))
        # per wheelset the start of the joint normal/creep iteration: the wheelset's 4 entries
        # (forces per unit normal force, or the lagged friction) and, with multiplier normal
        # forces, the last converged friction forces' vertical force and roll moment, which
        # start the two-point sharing (the same fixed point, in fewer iterations)
        self.prev = np.zeros((n, 6))
        self.out = np.zeros((n, N_OUT))
        self.lam = np.zeros((n, 2))
        for k, c in enumerate(wheelsets):
            self.lam[k] = c._lam
            c._lam = self.lam[k]
            self.prev[k, :4] = c.prev
            c.prev = self.prev[k, :4]
            c._out = self.out[k]
        np.negative(self.lam, out=self.loads)    # the t = 0 loads (initial-acceleration solve)
        # balance (eq. 9): per wheelset the non-contact forces the element knows without
        # Exudyn (gravity and axle load: fz, 0) and the connectors on the wheelset whose forces
        # enter eq. 9 (add_connector_load: (object, marker, sign) each), read from Exudyn's
        # outputs into ``loads`` in the pre-step, never in the force evaluation
        self.base_loads = np.array([[-(c.params.mass * c.params.gravity + c.params.axle_load),
                                     0.0] for c in wheelsets])
        self.connector_loads = [[] for _ in wheelsets]
        self._conn_items = []
        self._conn_c = np.zeros((n, 3))
        self._loads_read = False
        if self.mode != MULTIPLIER:
            self.loads[:] = self.base_loads
        self.status = np.zeros(n, dtype=np.int64)
        self._geo = np.empty(N_GEOMETRY)
        self._geo_b = np.empty(N_GEOMETRY)
        self._geo_s = np.empty(N_GEOMETRY)
        # per wheelset the geometry of the last (y', ga) looked up: key (valid, y', ga)
        self._key = np.zeros((n, 3))
        self._cache = np.zeros((n, N_GEOMETRY))
        #: per wheelset, evaluations at Newton iterates outside the method's range (y' or ga),
        #: made at the range's edge so that Newton and the step reduction can go on; the
        #: converged state is judged unclamped in the pre-step (leaving the range stops there)
        self.range_clamps = np.zeros(n, dtype=np.int64)
        self._prev_w = np.empty(6)
        nc = 8 * n if self.gapped else 6 * n      # the element's coordinates (gap nodes: +2)
        self._res = np.zeros(nc)
        self._jac = np.zeros((nc, nc))
        self._block = np.zeros((6, 6))
        self._w = [np.empty(6) for _ in range(6)]
        self._c = np.zeros(2 * n)
        self._cj = np.zeros((2 * n, 6 * n))
        self._c_out = np.zeros(2 * n)             # with the gap terms (flight)
        self._cj_out = np.zeros((2 * n, nc))
        self._c2 = np.zeros(2)
        self._cj2 = np.zeros((2, 6))
        self._last_q = np.zeros(6 * n + 1)
        self._q_list = None             # the q (a list) that _c, _cj belong to, else None
        # the last force evaluation (q, q_t lists; None: invalid) and its results, the base
        # point of a Jacobian at the same state
        self._base_q = None
        self._base_res = np.zeros(nc)
        self._base_out = np.zeros((n, N_OUT))
        self._base_status = np.zeros(n, dtype=np.int64)
        self._qa = np.zeros(6)
        self._qs = np.zeros((n, 6))      # the pre-step's coordinates, absolute x, per wheelset
        self._trk = np.zeros((n, 2))     # and the alignment and its slope there
        # the compiled overloads the user functions call directly once resolved (direct_entry).
        # Their entry points unbox the arguments without checking them: every array the
        # element hands a kernel keeps the dtype, dimension and layout it had when resolved
        # (never rebound after __init__; filled in place), else numba reads memory wrongly
        # (tests/test_element_calls.py checks every call of a solve)
        self._force_call = None
        self._jacobian_call = None
        self._constraints_call = None
        self._converged_call = None
        self._carry_call = None
        self._sharing_call = None
        self._lin_force_call = None
        self._lin_jacobian_call = None
        self._lin_constraints_call = None
        self._lin_parts_call = None
        #: the pre-step's coordinates are coordinates()'s (not a subclass's, as the curved
        #: track's rail frames): their types are fixed, its kernel's entry point is called
        cls = type(self)
        self._plain_state = (cls._kernel_state is WheelRailContact._kernel_state
                             and cls.coordinates is WheelRailContact.coordinates)
        self.calls = 0
        self.jacobian_calls = 0
        self.nodes = [c.node for c in wheelsets]
        # liftoff = "flight": per wheelset a gap node s = (s_L, s_R) (the linearised normal
        # gaps of its wheels), held at s = 0 by two coordinate constraints that the pre-step
        # releases at a lift-off and holds again at the landing (_flight_*)
        self.gap_nodes, self.gap_constraints = [], []
        self.fs = np.zeros((n, 2))          # generalised forces on the gap coordinates [N]
        self.flight_clips = 0               # pre-steps with a one-wheel Painleve clip
        self._ramp = [[None, None] for _ in range(n)]
        #: one wheel released: per step the relative difference between the load the
        #: constraint carried over it and the held wheel's contact force set for it at its
        #: start (:meth:`_flight_loads`; the gap forces' check; large where the other loads
        #: change within the step: it lags by one step as every multiplier load)
        self.flight_carry_errors = []
        self._target = [None] * n
        self._released = np.zeros(n, dtype=np.int64)     # per wheelset: a wheel released
        self._t_flight = None
        self._gap_idx = None
        if self.gapped:
            m_g = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=grounds, coordinate=0))
            for c in wheelsets:
                g = mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0, 0.0],
                                                initialCoordinates=[0.0, 0.0],
                                                initialCoordinates_t=[0.0, 0.0],
                                                numberOfODE2Coordinates=2))
                mu = GAP_MASS_SHARE * c.params.mass
                mbs.AddObject(ObjectGenericODE2(nodeNumbers=[g], massMatrix=exu.MatrixContainer(
                    np.eye(2) * mu)))
                self.gap_nodes.append(g)
        m_ground = mbs.AddMarker(MarkerNodeCoordinates(nodeNumber=grounds))
        if self.linear:
            self._linear_items(mbs, m_ground)
        else:
            self.contact_object = mbs.AddObject(ObjectGenericODE2(
                nodeNumbers=self.nodes + self.gap_nodes, massMatrix=exu.MatrixContainer(),
                forceUserFunction=self.force, jacobianUserFunction=self.jacobian))
            m_all = mbs.AddMarker(MarkerObjectODE2Coordinates(objectNumber=self.contact_object))
            self.constraint_object = mbs.AddObject(ObjectConnectorCoordinateVector(
                markerNumbers=[m_all, m_ground], scalingMarker0=np.zeros((2 * n, 1)),
                constraintUserFunction=self.constraint,
                jacobianUserFunction=self.constraint_jacobian))
        for c in wheelsets:
            c.contact_object = self.contact_object
            c.zroll_constraint = self.constraint_object
        # the gap constraints after the z/roll constraint (their multipliers last: with every
        # wheel held the gap coordinates are decoupled, _gap_terms, and the wheelsets' Newton
        # system is eliminated in the same order as without them)
        for g in self.gap_nodes:
            cons = []
            for side in range(2):
                m_s = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=g, coordinate=side))
                cons.append(mbs.AddObject(CoordinateConstraint(
                    markerNumbers=[m_g, m_s], activeConnector=not self.compliant)))
            self.gap_constraints.append(cons)
        if self.compliant:
            self._released[:] = 1             # the gap terms in every row (_gap_terms)
            self._fs2 = np.zeros(2)
            self._cq = np.zeros(8 * n)
            self._cv = np.zeros(8 * n)
            self._cqq = np.zeros(8 * n)
            self._cvv = np.zeros(8 * n)
            self._cbase = np.zeros(8 * n)
            #: per wheelset and side: steps with the wheel unloaded (N = 0), all steps, the
            #: largest normal force [N] and approach (-s) [m] at a converged state
            self.compliance_stats = [{"steps": 0, "unloaded_steps": [0, 0],
                                      "max_N": [0.0, 0.0], "max_approach_m": [0.0, 0.0],
                                      "missing_lateral_N": []}
                                     for _ in range(n)]
            self._static_gaps(mbs)
        self.hooks = pre_step_hooks(mbs).hooks
        pre_step_hooks(mbs).contacts.append(self)
        self._started = False
        self._ode2 = None
        self._warm_kernels()
        if self.linear:
            self._linearise_initial(mbs)

    def _warm_kernels(self):
        """Compile (or load from numba's cache) the kernels the pre-step calls, at the
        element's construction: the run's warm-up calls the four Exudyn user functions only
        (:func:`exurail.mbs.simulate._warm_up`), whose kernels call these inside compiled code,
        so without this the first pre-step would compile them inside the timed solve. Evaluated
        on copies of the element's arrays at its initial coordinates: its state is unchanged."""
        n = self.n
        q, v = np.zeros(6 * n), np.zeros(6 * n)
        out, prev, status = self.out.copy(), self.prev.copy(), self.status.copy()
        key, cache = self._key.copy(), self._cache.copy()
        args = (self.mode, *self._kargs, self.material, *self._irr, self.x_ref, q, v,
                self.loads.copy(), prev, self._geo.copy(), out, self._res.copy(),
                self._qa.copy(), status, key, cache)
        _forces_all(*args, False)
        _converged_forces(*args, self._qs.copy(), self._trk.copy())
        _carry_friction(self.mode == MULTIPLIER, out, prev)
        _carry_sharing(out, prev)


    def _count_clamped(self):
        for k in range(self.n):
            if self.status[k] == CLAMPED:
                self.range_clamps[k] += 1

    def _fail(self, t, q_disp, status_array):
        for k, c in enumerate(self.wheelsets):
            st = int(status_array[k])
            if st != 0 and st not in SOFT_STATUS:
                qa = np.array(q_disp[6 * k:6 * k + 6], dtype=float)
                qa[0] += c.x_ref
                c.fail(st, t, qa)

    def _compiled(self, slot, kernel, args, fixed):
        """``kernel(*args)``; where ``fixed`` (the arguments' types are those of every call:
        the element's own arrays, float64 arrays of Exudyn's lists), through the overload's
        entry point (:func:`direct_entry`), resolved at the first such call and kept in the
        attribute ``slot``."""
        if not fixed:
            return kernel(*args)
        call = getattr(self, slot)
        if call is None:
            out = kernel(*args)
            setattr(self, slot, direct_entry(kernel, args))
            return out
        return call(*args)

    # -- Exudyn user functions ------------------------------------------------------------
    @exudyn_user_function("force", coordinates="the element's coordinates (displacements; per "
                          "wheelset x, y, z [m], roll, yaw, spin [rad]; with gap nodes "
                          "(liftoff = flight, flange_compliance = hertz) then per wheelset "
                          "the gaps s_L, s_R [m])")
    def force(self, mbs, t, itemNumber, q, q_t):
        """Exudyn force user function: the generalised contact forces on all wheelsets (one kernel call).

        Returns
        -------
        ndarray
            generalised forces [N, N m], 6 per wheelset, then 2 per wheelset on its gap
            coordinates [N] where the element has gap nodes
        """
        self.calls += 1
        # Exudyn hands lists: one numpy conversion each (numba would reflect a list)
        qn, qn_t = np.asarray(q, dtype=float), np.asarray(q_t, dtype=float)
        self._base_q = None
        if self.compliant:
            st = _compliant_all(*self._kargs, self.material, *self._irr, self.x_ref, qn, qn_t,
                                self.compliance_alpha, self._geo, self.out, self._res, self._qa,
                                self._fs2, self.status, self._key, self._cache, True)
            self._count_clamped()
            if st != 0:
                self._fail(t, qn, self.status)
            return self._res
        if self.mode != MULTIPLIER and not self._loads_read:
            self._start_balance(mbs, qn, qn_t)   # before the first pre-step (t = 0); then lagged
        # Exudyn's lists: the results are the base point of a Jacobian at the same state
        # (Exudyn asks for one right after), kept by the kernel (_forces_step)
        save = type(q) is list and type(q_t) is list
        args = (self.mode, *self._kargs, self.material, *self._irr, self.x_ref, qn, qn_t,
                self.loads, self.prev, self._geo, self.out, self._res, self._qa, self.status,
                self._key, self._cache, self.range_clamps, save, self._base_res,
                self._base_out, self._base_status)
        # with lists the arguments' types are fixed (the element's arrays; float64 arrays)
        st = self._compiled("_force_call", _forces_step, args, save)
        if st != 0:
            self._fail(t, qn, self.status)
        if save:
            self._base_q = (list(q), list(q_t))
        return self._res

    @exudyn_user_function("jacobian")
    def jacobian(self, mbs, t, itemNumber, q, q_t, f_q, f_qt):
        """Exudyn Jacobian user function of :meth:`force` (block diagonal, one kernel call).

        Returns
        -------
        ndarray
            ``f_q df/dq + f_qt df/dq_t``, (6 N) x (6 N), (8 N) x (8 N) with gap nodes
            (``f_q`` [s^2], ``f_qt`` [s]: entries in kg, kg m, kg m^2)
        """
        self.jacobian_calls += 1
        if self.compliant:
            qn, qn_t = np.asarray(q, dtype=float), np.asarray(q_t, dtype=float)
            st = _compliant_jacobian(*self._kargs, self.material, *self._irr, self.x_ref, qn,
                                     qn_t, self.compliance_alpha, self._geo, self.out,
                                     self._res, self._cbase, self._qa, self._cqq, self._cvv,
                                     self._fs2, self.status, self._key, self._cache,
                                     float(f_q), float(f_qt), self._jac)
            if self.geometric_stiffness:
                _geometric_stiffness(*self._kargs, *self._irr, self.x_ref, qn, self.loads,
                                     float(f_q), self._jac, self._geo_s)
            self._count_clamped()
            if st != 0:
                self._fail(t, qn, self.status)
            return self._jac
        w = self._w
        b = self._base_q
        lists = type(q) is list and type(q_t) is list
        given = b is not None and q == b[0] and q_t == b[1]
        q, q_t = np.asarray(q, dtype=float), np.asarray(q_t, dtype=float)
        if self.mode != MULTIPLIER and not self._loads_read:
            self._start_balance(mbs, q, q_t)
        args = (self.mode, *self._kargs, self.material, *self._irr, self.x_ref, q, q_t,
                self.loads, self.prev, self._geo, self.out, float(f_q), float(f_qt), self._jac,
                self._block, w[0], w[1], w[2], w[3], w[4], w[5], self.status, self._geo_b,
                self._prev_w, self._key, self._cache, given, self._base_res, self._base_out,
                self._base_status, bool(self.mode == MULTIPLIER and self.geometric_stiffness),
                self._geo_s, self.range_clamps, self._jac, self._block)
        st = self._compiled("_jacobian_call", _jacobian_step, args, lists)
        if st != 0:
            self._fail(t, q, self.status)
        return self._jac

    def _evaluate_constraints(self, t, q):
        """Fill the residuals ``_c`` and their Jacobian ``_cj`` at ``q`` (one compiled call for
        both user functions; the geometry is shared through the element's cache)."""
        # Exudyn asks for the residuals and their Jacobian (the reaction forces of every
        # residual evaluation) at the same q several times per iteration: the same list
        # returns at once, without the kernel's dispatch (they depend on q only)
        listed = type(q) is list
        if listed and q == self._q_list:
            return
        self._q_list = None
        qn = np.asarray(q, dtype=float)
        args = (*self._kargs, *self._irr, *self._vert, qn[:6 * self.n] if self.gapped else qn,
                self._geo, self._c, self._cj, self._c2, self._cj2, self._last_q, self._key,
                self._cache, self.range_clamps)
        # with a list the arguments' types are fixed (the element's arrays, a float64 array)
        st, k = self._compiled("_constraints_call", _constraints_all, args, listed)
        if st != 0:
            self.wheelsets[k].fail(st, t, np.asarray(q[6 * k:6 * k + 6]))
        if self.gapped:
            _gap_terms(self._cache, qn, self._c, self._cj, self._c_out, self._cj_out,
                       self._released)
            if self.compliant and self.gap_slope:
                _gap_slope_terms(*self._kargs, *self._irr, qn, self._cj_out, self._geo_s,
                                 GAP_SLOPE_DY_M)
        if listed:
            self._q_list = list(q)

    @exudyn_user_function("constraint")
    def constraint(self, mbs, t, itemNumber, q, q_t, velocityLevel):
        """Exudyn constraint user function: per wheelset ``z - z(y', ga)`` and ``roll - roll(y', ga)``.

        Returns
        -------
        ndarray
            2 residuals per wheelset [m, rad]
        """
        self._evaluate_constraints(t, q)
        return self._c_out if self.gapped else self._c

    @exudyn_user_function("constraint")
    def constraint_jacobian(self, mbs, t, itemNumber, q, q_t, velocityLevel):
        """Exudyn Jacobian user function of :meth:`constraint`.

        Returns
        -------
        ndarray
            (2 N) x (6 N) Jacobian of the residuals
        """
        self._evaluate_constraints(t, q)
        return self._cj_out if self.gapped else self._cj

    def coordinates(self, mbs):
        """The element's coordinates and rates (displacements, 6 per wheelset).

        Parameters
        ----------
        mbs : exudyn.MainSystem
            the system

        Returns
        -------
        q : ndarray
            per wheelset x, y, z [m], roll, yaw, spin [rad] (displacements)
        v : ndarray
            their rates [m/s, rad/s]
        """
        # the nodes' entries of the system's coordinate vectors (two calls instead of 2 N
        # node outputs and their concatenation; the indices exist once the system is assembled)
        if self._ode2 is None:
            self._ode2 = np.concatenate([np.arange(6) + mbs.GetNodeODE2Index(n)
                                         for n in self.nodes])
        sd = mbs.systemData
        return sd.GetODE2Coordinates()[self._ode2], sd.GetODE2Coordinates_t()[self._ode2]

    @exudyn_user_function("pre_step")
    def pre_step(self, mbs, t):
        """All wheelsets at the converged state of the last step (one kernel call), then their checks.

        The per-wheelset bookkeeping and checks are those of
        :meth:`~exurail.mbs.wheelset.WheelsetContact.pre_step`.

        Returns
        -------
        bool
            True to go on
        """
        self._base_q = None             # the loads change: no force evaluation is a base point
        q, v = self.coordinates(mbs)
        if self.mode == MULTIPLIER:
            lam = mbs.GetObjectOutput(self.constraint_object, exu.OutputVariableType.Force)
            lam = np.asarray(lam, dtype=float).reshape(self.n, 2)
            # exactly zero multipliers are not a solved state (before the first solve, after a
            # repeated step): keep the last converged ones
            if self._started:
                la = self.lam
                for k, (lz, lr) in enumerate(lam.tolist()):
                    if not (lz == 0.0 and lr == 0.0):
                        la[k, 0] = lz
                        la[k, 1] = lr
            else:
                self._started = True
                for c in self.wheelsets:   # so that a wheelset's own pre_step reads them too
                    c._started = True
        if self.mode != MULTIPLIER and not self._loads_read:
            self._start_balance(mbs, q, v)
        self._update_loads(mbs, t)
        q, v = self._kernel_state(q, v, t)
        self._loads_read = True
        if self.compliant:
            return self._compliant_pre_step(mbs, t, q, v)
        if self.flight:
            ts = state_time(mbs)
            self._flight_state = (q, v)
            gaps, gap_rates = self._gap_state(mbs)
            self._flight_landings(mbs, ts, q, v, gaps, gap_rates)
            self._flight_loads(q, v)
        qs = self._qs
        args = (self.mode, *self._kargs, self.material, *self._irr, self.x_ref, q, v,
                self.loads, self.prev, self._geo, self.out, self._res, self._qa, self.status,
                self._key, self._cache, qs, self._trk)
        # q, v of coordinates(): float64 arrays of one layout on every call
        self._compiled("_converged_call", _converged_forces, args, self._plain_state)
        status = self.status.tolist()
        trk = self._trk.tolist()
        for k, c in enumerate(self.wheelsets):
            # the friction passed on is set for all wheelsets below (_carry_friction)
            c._after_evaluation(t, qs[k], v[6 * k:6 * k + 6], status[k], carry=False,
                                track=trk[k])
        multiplier = self.mode == MULTIPLIER
        # the element's own arrays and a bool: their types are fixed (direct entry points)
        self._compiled("_carry_call", _carry_friction, (multiplier, self.out, self.prev), True)
        if self.flight:
            self._flight_releases(mbs, ts, q, v)
        if multiplier:
            self._compiled("_sharing_call", _carry_sharing, (self.out, self.prev), True)
        if self.linear:
            self._linear_pre_step(mbs, t, q, v)
        return True

    def _eval_one(self):
        """The kernel at the current loads, into ``out`` (the pre-step's evaluation)."""
        q, v = self._flight_state
        _forces_all(self.mode, *self._kargs, self.material, *self._irr, self.x_ref, q, v,
                    self.loads, self.prev, self._geo, self.out, self._res, self._qa,
                    self.status, self._key, self._cache, False)

    def _kernel_state(self, q, v, t=float("nan")):
        """The coordinates and rates the kernels evaluate at the pre-step's ``t`` [s] (here
        the nodes'; a curved track's element, :mod:`exurail.mbs.curve`, gives those in the
        canted rail frames, and the judged state's time in the message of a stop there)."""
        return q, v

    @property
    def status_code(self):
        """The worst status of the wheelsets (:data:`~exurail.methods.contact_forces.STATUS`; 0 ok).
        """
        return max((c.status for c in self.wheelsets), default=0)


def create_wheel_rail_contact(mbs, method, irregularities, speed: float,
                              params: WheelsetParameters = WheelsetParameters(), x0=None,
                              y0=0.0, yaw0=0.0, spin_rate0=None, friction: float = 0.4,
                              young: float = 2.1e11, poisson: float = 0.3,
                              polach: dict | None = None, normal_forces: str = "multiplier",
                              liftoff_window: float = 0.03, static_load=0.0,
                              liftoff: str = "stop",
                              flange_compliance: str = "off",
                              integration: str = "newton") -> WheelRailContact:
    """Add N wheelsets with one contact element over all of them to ``mbs``.

    The other arguments as :func:`exurail.mbs.wheelset.add_wheelset` (``external_force_z`` and
    ``external_moment_x`` are not offered: with ``multiplier`` normal forces the constraint
    reactions carry every force). The method must constrain z and roll (``lut``, ``expfit``,
    ``conicity``). No pre-step needs installing: the element owns the system's
    (:func:`pre_step_hooks`).

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system to add to
    method : ContactMethod
        a constraint-based contact method
    irregularities : Irregularities
        alignment and gauge over x [m], covering every wheelset's run
    speed : float
        forward speed V [m/s]
    params : WheelsetParameters
        mass and inertias (the same for every wheelset)
    x0 : sequence of float or None
        the wheelsets' start positions along the track, absolute x [m] (one wheelset per entry;
        default: one wheelset at the first x of the irregularity data)
    y0 : float or sequence of float
        initial lateral positions [m], absolute, positive to the left (scalar: all alike)
    yaw0 : float or sequence of float
        initial yaw angles [rad]
    spin_rate0 : float or sequence of float or None
        initial spin rates [rad/s] (default ``V / r0``)
    friction : float
        friction coefficient mu0 [-]
    young : float
        Young's modulus [Pa]
    poisson : float
        Poisson's ratio [-]
    polach : dict or None
        optional Polach (2005) parameters
    normal_forces : str
        ``"multiplier"`` or ``"balance"``
    liftoff_window : float
        averaging window of the lift-off judgement [s]
    liftoff : str
        ``"stop"`` (a lift-off stops the run) or ``"flight"`` (the wheel's contact constraint
        is released until its gap closes: :meth:`WheelRailContact._flight_loads`; model key
        ``liftoff``, whose default is ``flight``; this function's default stays ``stop`` for
        the vehicles, whose flights are not covered)
    static_load : float or sequence of float
        the vertical load each wheelset carries at t = 0 beyond its weight (a preloaded
        suspension's) [N]; it sets only the t = 0 multipliers, so the first evaluation
        carries the static load
    flange_compliance : str
        ``"off"`` (the rigid normal contact) or ``"hertz"`` (model key ``flange_compliance``:
        both wheels' normal forces from a Hertz law with Hunt-Crossley damping on the gap
        coordinates, :func:`_compliant_at`; lut and expfit, multiplier normal forces,
        ``liftoff = "stop"``)
    integration : str
        ``"newton"`` (default: the forces and the z/roll rows evaluated at every Newton
        iterate) or ``"linear_implicit"`` (model key ``integration``: both linearised once per
        step about the step-end prediction, :meth:`LinearStep._linearise`; multiplier normal forces,
        ``liftoff = "stop"``, ``flange_compliance = "off"``)

    Returns
    -------
    WheelRailContact
        the element; ``.wheelsets[k]`` per wheelset
    """
    if not spec_of(method).constrained:
        raise InputError("create_wheel_rail_contact: the reference method leaves z and roll "
                         "free; use exurail.mbs.wheelset.add_reference_wheelset")
    xs = [None] if x0 is None else [float(v) for v in np.atleast_1d(x0)]
    n = len(xs)
    if n == 0:
        raise InputError("create_wheel_rail_contact: x0 is empty (one entry per wheelset)")

    def per(name, v):
        a = [v] * n if np.ndim(v) == 0 else list(v)
        if len(a) != n:
            raise InputError(f"create_wheel_rail_contact: {name} has {len(a)} entries, x0 {n}")
        return a
    ys, yaws, spins = per("y0", y0), per("yaw0", yaw0), per("spin_rate0", spin_rate0)
    loads = per("static_load", static_load)
    wheelsets, grounds = [], []
    for k in range(n):
        c, g = _create_wheelset(mbs, method, irregularities, speed, params, float(ys[k]),
                                float(yaws[k]), spins[k], friction, young, poisson, polach,
                                None, None, normal_forces, liftoff_window, xs[k],
                                x_constraint="velocity", static_load=float(loads[k]))
        wheelsets.append(c)
        grounds.append(g)
    return WheelRailContact(mbs, wheelsets, grounds[0], speed, liftoff=liftoff,
                            flange_compliance=flange_compliance, integration=integration)
