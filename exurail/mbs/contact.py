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
"""

from __future__ import annotations

import numpy as np
from numba import njit

import exudyn as exu
from exudyn.itemInterface import (MarkerNodeCoordinates, MarkerObjectODE2Coordinates,
                                  NodePointGround, ObjectConnectorCoordinateVector,
                                  ObjectGenericODE2)

from ..errors import InputError
from ..methods.constrained import N_GEOMETRY, geometry_kernel
from ..methods.registry import spec_of
from ..methods.contact_forces import (I_LEFT, I_RIGHT, I_TAIL, MULTIPLIER, N_OUT, N_TAIL,
                                      SOFT_STATUS)
from ..vehicle.wheelset import WheelsetParameters
from ..track.irregularities import lookup_kernel
from .wheelset import (CLAMPED, _constraint_rows, _create_wheelset, _generalized_cached,
                       _geometry_cached, _hard, _jacobian_work, _vertical_rows)


# -------------------------------------------------------------------------------------------
# compiled loops over wheelsets
# -------------------------------------------------------------------------------------------
@njit(cache=True)
def _forces_all(mode, kind, table, params, material, ix0, idx, ial, iga, x_ref, q, q_t, loads,
                prev, geo, out, res, qa, status, key, cache, clamp):
    """Generalised contact forces of all wheelsets into ``res`` (6 per wheelset); ``q``, ``q_t``
    the element's coordinates (displacements), ``x_ref`` the nodes' reference x, ``loads[k]``
    the (z, roll) loads, ``prev[k]`` the lagged friction, ``out[k]`` the outputs; ``status[k]``
    each wheelset's kernel status. Returns the first hard status (0: none)."""
    first = 0
    for k in range(x_ref.size):
        o = 6 * k
        for i in range(6):
            qa[i] = q[o + i]
        qa[0] += x_ref[k]
        st = _generalized_cached(mode, kind, table, params, material, ix0, idx, ial, iga, qa,
                                 q_t[o:o + 6], loads[k, 0], loads[k, 1], prev[k], geo, out[k],
                                 res[o:o + 6], key[k], cache[k], clamp)
        status[k] = st
        if st != 0 and first == 0 and _hard(st):
            first = st
    return first


@njit(cache=True)
def _jacobian_all(mode, kind, table, params, material, ix0, idx, ial, iga, x_ref, q, q_t,
                  loads, prev, geo, out, f_q, f_qt, jac, block, base, pert, pert2, qa, qq, vv,
                  status, geo_b, prev_w, key, cache, given, base_res, base_out, base_status):
    """Block-diagonal Jacobian ``-(f_q dQ/dq + f_qt dQ/dq_t)`` of all wheelsets into ``jac``
    (6N x 6N, zero outside the 6 x 6 blocks); work arrays passed in. With ``given`` the force
    kernel's results at this very state (``base_res``, ``base_out``, ``base_status``) are the
    base point (:func:`~exurail.mbs.wheelset._jacobian_work`)."""
    n = x_ref.size
    for i in range(6 * n):
        for j in range(6 * n):
            jac[i, j] = 0.0
    first = 0
    for k in range(n):
        o = 6 * k
        for i in range(6):
            qa[i] = q[o + i]
            vv[i] = q_t[o + i]
        qa[0] += x_ref[k]
        for i in range(6):
            qq[i] = qa[i]
        g = -1
        if given:
            g = base_status[k]
            for i in range(6):
                base[i] = base_res[o + i]
            for i in range(out.shape[1]):
                out[k, i] = base_out[k, i]
        st = _jacobian_work(mode, kind, table, params, material, ix0, idx, ial, iga, qa,
                            q_t[o:o + 6], loads[k, 0], loads[k, 1], prev[k], geo, out[k],
                            f_q, f_qt, block, base, pert, pert2, qq, vv, geo_b, prev_w,
                            key[k], cache[k], True, g)
        status[k] = st
        if st != 0 and first == 0 and _hard(st):
            first = st
        for i in range(6):
            for j in range(6):
                jac[o + i, o + j] = block[i, j]
    return first


@njit(cache=True)
def _constraints_all(kind, table, params, ix0, idx, ial, iga, ivl, icl, q, geo, c, cj, c2, cj2,
                     last_q, key, cache, clamped):
    """Per wheelset k, rows 2k, 2k+1: ``z - z(y', ga)``, ``roll - roll(y', ga)`` and their
    Jacobian (2N x 6N, zero outside its 2 x 6 blocks); ``q`` reference + displacement (the
    element's coordinates). Returns ``(status, k)`` of the first failure (0, -1: none).
    ``last_q`` (length 6N + 1; its last entry 1 where ``c, cj`` are valid for it): a call at
    the same ``q`` as the last successful one returns at once (Exudyn asks for the constraint
    and its Jacobian at the same state; they depend on ``q`` only)."""
    n = q.size // 6
    if last_q[6 * n] == 1.0:
        same = True
        for i in range(6 * n):
            if q[i] != last_q[i]:
                same = False
                break
        if same:
            return 0, -1
    last_q[6 * n] = 0.0
    for i in range(2 * n):
        for j in range(6 * n):
            cj[i, j] = 0.0
    for k in range(n):
        o = 6 * k
        # _constraint_vertical with the geometry shared with the force evaluation at this q
        qk = q[o:o + 6]
        al, ga, dal, dga, ok = lookup_kernel(ix0, idx, ial, iga, qk[0])
        if not ok:
            return 10, k
        st = _geometry_cached(kind, table, params, qk[1] - al, ga, key[k], cache[k], geo, True)
        if st > 0:
            return st, k
        if st < 0:
            clamped[k] += 1     # a Newton iterate beyond the range: its edge's geometry
        _constraint_rows(qk, geo, dal, dga, c2, cj2)
        st = _vertical_rows(ix0, idx, ivl, icl, qk, c2, cj2)
        if st != 0:
            return st, k
        for m in range(2):
            c[2 * k + m] = c2[m]
            for j in range(6):
                cj[2 * k + m, o + j] = cj2[m, j]
    for i in range(6 * n):
        last_q[i] = q[i]
    last_q[6 * n] = 1.0
    return 0, -1


#: half-width of the central difference of the geometry's slopes in y' [m]
#: (:func:`_geometric_stiffness`)
GEOMETRIC_STIFFNESS_DY_M = 1e-6


@njit(cache=True)
def _geometric_stiffness(kind, table, params, ix0, idx, ial, iga, x_ref, q, loads, f_q, jac,
                         geo):
    """Add the z/roll constraint's geometric stiffness to the element's Jacobian ``jac``.

    The constraint's reactions on wheelset k are ``C_q^T lam`` with ``C_y = (-dz/dy',
    -droll/dy')``; their derivative in y, ``-(lam_z z'' + lam_roll roll'')``, is not in the
    Jacobian Exudyn builds for a user-function constraint (it takes ``C_q`` only). Without it
    modified Newton converges linearly wherever the contact geometry is curved. ``loads`` are
    the last converged multipliers' negatives (multiplier normal forces), ``z''``, ``roll''``
    the central differences of the geometry's slopes over :data:`GEOMETRIC_STIFFNESS_DY_M`.
    A Jacobian term only: the converged solution is unchanged. Where a look-up fails (outside
    the range) the term is left out."""
    h = GEOMETRIC_STIFFNESS_DY_M
    for k in range(x_ref.size):
        o = 6 * k
        al, ga, _dal, _dga, ok = lookup_kernel(ix0, idx, ial, iga, q[o] + x_ref[k])
        if not ok:
            continue
        y = q[o + 1] - al
        if geometry_kernel(kind, table, params, y + h, ga, geo) != 0:
            continue
        dz, dr = geo[3], geo[2]
        if geometry_kernel(kind, table, params, y - h, ga, geo) != 0:
            continue
        zpp = (dz - geo[3]) / (2.0 * h)
        rpp = (dr - geo[2]) / (2.0 * h)
        jac[o + 1, o + 1] += f_q * (loads[k, 0] * zpp + loads[k, 1] * rpp)


@njit(cache=True)
def _connector_loads(base, ws, sign, f, p, c, loads):
    """``loads[k]`` = ``base[k]`` + the vertical force and roll moment about ``c[k]`` (track X)
    of the connector forces ``sign[j] f[j]`` acting at ``p[j]`` on wheelset ``ws[j]``."""
    for k in range(loads.shape[0]):
        loads[k, 0] = base[k, 0]
        loads[k, 1] = base[k, 1]
    for j in range(ws.size):
        k = ws[j]
        loads[k, 0] += sign[j] * f[j, 2]
        loads[k, 1] += sign[j] * ((p[j, 1] - c[k, 1]) * f[j, 2] - (p[j, 2] - c[k, 2]) * f[j, 1])


#: ``balance``: passes of the t = 0 fixed point of eq. 9's lagged friction, and its tolerance [N]
START_PASSES = 50
START_TOL_N = 1e-6


# -------------------------------------------------------------------------------------------
class _PreStep:
    """The one pre-step user function of a system: every contact element's pre-step, then
    the user hooks in the order appended."""

    def __init__(self):
        self.contacts = []
        self.hooks = []

    def __call__(self, mbs, t):
        for c in self.contacts:
            c.pre_step(mbs, t)
        ok = True
        for h in self.hooks:
            if h(mbs, t) is False:
                ok = False
        return ok


def pre_step_hooks(mbs) -> _PreStep:
    """The pre-step dispatcher of ``mbs``, created and installed on first use.

    Kept in ``mbs.variables["exurail_pre_step"]``: append user hooks ``f(mbs, t)`` to its
    ``hooks`` list rather than calling ``mbs.SetPreStepUserFunction``, which would replace it.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system

    Returns
    -------
    _PreStep
        the dispatcher (``.contacts``, ``.hooks``)
    """
    d = mbs.variables.get("exurail_pre_step")
    if not isinstance(d, _PreStep):
        d = _PreStep()
        mbs.variables["exurail_pre_step"] = d
        mbs.SetPreStepUserFunction(d)
    return d


class WheelRailContact:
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
    """

    #: add the z/roll constraint's geometric stiffness to the Jacobian (multiplier normal
    #: forces; :func:`_geometric_stiffness`: fewer Newton iterations, the same solution)
    geometric_stiffness = True

    def __init__(self, mbs, wheelsets, grounds, speed):
        self.wheelsets = wheelsets
        n = len(wheelsets)
        self.n = n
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
        self._res = np.zeros(6 * n)
        self._jac = np.zeros((6 * n, 6 * n))
        self._block = np.zeros((6, 6))
        self._w = [np.empty(6) for _ in range(6)]
        self._c = np.zeros(2 * n)
        self._cj = np.zeros((2 * n, 6 * n))
        self._c2 = np.zeros(2)
        self._cj2 = np.zeros((2, 6))
        self._last_q = np.zeros(6 * n + 1)
        self._q_list = None             # the q (a list) that _c, _cj belong to, else None
        # the last force evaluation (q, q_t lists; None: invalid) and its results, the base
        # point of a Jacobian at the same state
        self._base_q = None
        self._base_res = np.zeros(6 * n)
        self._base_out = np.zeros((n, N_OUT))
        self._base_status = np.zeros(n, dtype=np.int64)
        self._qa = np.zeros(6)
        self.calls = 0
        self.jacobian_calls = 0
        self.nodes = [c.node for c in wheelsets]
        self.contact_object = mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=self.nodes, massMatrix=exu.MatrixContainer(),
            forceUserFunction=self.force, jacobianUserFunction=self.jacobian))
        m_all = mbs.AddMarker(MarkerObjectODE2Coordinates(objectNumber=self.contact_object))
        m_ground = mbs.AddMarker(MarkerNodeCoordinates(nodeNumber=grounds))
        self.constraint_object = mbs.AddObject(ObjectConnectorCoordinateVector(
            markerNumbers=[m_all, m_ground], scalingMarker0=np.zeros((2 * n, 1)),
            constraintUserFunction=self.constraint, jacobianUserFunction=self.constraint_jacobian))
        for c in wheelsets:
            c.contact_object = self.contact_object
            c.zroll_constraint = self.constraint_object
        self.hooks = pre_step_hooks(mbs).hooks
        pre_step_hooks(mbs).contacts.append(self)
        self._started = False
        self._ode2 = None

    # -- loads ----------------------------------------------------------------------------
    def add_connector_load(self, mbs, k, connector, marker):
        """Let a connector's force on wheelset ``k`` enter its eq. 9 (``balance`` normal forces).

        In the pre-step of every step (and before the first, for the initial-acceleration solve)
        the connector's own output, ``GetObjectOutput(connector, Force)``, at the converged state
        of the last step is applied at its marker's position (``GetMarkerOutput(marker,
        Position)``): its vertical component and its roll moment about the wheelset's centre of
        mass (track frame X) are added to the wheelset's gravity in the element's load array,
        which the compiled kernel reads. The suspension law is Exudyn's alone; the lag is one
        step. With ``multiplier`` normal forces nothing is needed (the constraint reactions
        carry every force) and the call is refused.

        Parameters
        ----------
        mbs : exudyn.MainSystem
            the system
        k : int
            the wheelset's index in :attr:`wheelsets`
        connector : int
            an ``ObjectConnectorCartesianSpringDamper`` (Exudyn applies ``+f`` at marker 0 and
            ``-f`` at marker 1, with ``f`` its ``Force`` output, global frame)
        marker : int
            the connector's marker on the wheelset's body

        Raises
        ------
        InputError
            with ``multiplier`` normal forces, for another connector type, or a marker that is
            not the connector's or not on the wheelset's body
        """
        if self.mode == MULTIPLIER:
            raise InputError("add_connector_load: with normal_forces = 'multiplier' the z/roll "
                             "constraint reactions already carry every force on the wheelset")
        if not 0 <= int(k) < self.n:
            raise InputError(f"add_connector_load: wheelset {k!r}: expected 0 ... {self.n - 1}")
        obj = mbs.GetObject(int(connector))
        if obj.get("objectType") != "ConnectorCartesianSpringDamper":
            raise InputError(f"add_connector_load: object {connector} is a "
                             f"{obj.get('objectType')!r}: only ConnectorCartesianSpringDamper "
                             "(its Force output is the force on its markers) is read")
        markers = [int(m) for m in obj["markerNumbers"]]
        if int(marker) not in markers:
            raise InputError(f"add_connector_load: marker {marker} is not one of connector "
                             f"{connector}'s markers {markers}")
        body = mbs.GetMarker(int(marker)).get("bodyNumber", -1)
        if int(body) != int(self.wheelsets[k].body):
            raise InputError(f"add_connector_load: marker {marker} is on body {body}, not on "
                             f"wheelset {k}'s body {self.wheelsets[k].body}")
        sign = 1.0 if markers.index(int(marker)) == 0 else -1.0
        self.connector_loads[int(k)].append((int(connector), int(marker), sign))
        # flat arrays for the compiled sum (the outputs are copied into them in the pre-step)
        items = [(kk, o, m, sg) for kk, conns in enumerate(self.connector_loads)
                 for o, m, sg in conns]
        self._conn_items = [(o, m) for _kk, o, m, _sg in items]
        self._conn_ws = np.array([kk for kk, _o, _m, _sg in items], dtype=np.int64)
        self._conn_sign = np.array([sg for _kk, _o, _m, sg in items])
        self._conn_f = np.zeros((len(items), 3))
        self._conn_p = np.zeros((len(items), 3))
        self._conn_nodes = sorted({kk for kk, _o, _m, _sg in items})

    def _read_connector_loads(self, mbs):
        """``loads[k]`` = gravity and axle load + the registered connectors' vertical force and
        roll moment about the centre of mass, from Exudyn's outputs at the current state."""
        if not self._conn_items:
            self.loads[:] = self.base_loads
            return
        force = exu.OutputVariableType.Force
        pos = exu.OutputVariableType.Position
        f, p, c = self._conn_f, self._conn_p, self._conn_c
        for j, (obj, marker) in enumerate(self._conn_items):
            f[j] = mbs.GetObjectOutput(obj, force)
            p[j] = mbs.GetMarkerOutput(marker, pos)
        for k in self._conn_nodes:
            c[k] = mbs.GetNodeOutput(self.nodes[k], pos)
        _connector_loads(self.base_loads, self._conn_ws, self._conn_sign, f, p, c, self.loads)

    def _start_balance(self, mbs, q, v):
        """Before the first step (``balance``): the loads from the connectors at the initial
        state, and eq. 9's lagged friction made consistent with the friction it gives there.

        There is no previous step at t = 0; a zero lagged friction would give the first
        evaluation (the initial-acceleration solve and the first sample) a vertical contact
        force off by the friction's vertical share (1.3 % of the wheel load, worn profile,
        conicity method, measured). The friction of the initial state is iterated to its fixed
        point instead (a few passes on the tread; at most :data:`START_PASSES`, and not past a
        status other than 0, which the pre-step judges)."""
        self._read_connector_loads(mbs)
        o, prev = self.out, self.prev
        for _ in range(START_PASSES):
            _forces_all(self.mode, *self._kargs, self.material, *self._irr, self.x_ref, q, v,
                        self.loads, prev, self._geo, o, self._res, self._qa, self.status,
                        self._key, self._cache, False)
            if np.any(self.status != 0):
                return
            change = 0.0
            for k in range(self.n):
                for j, i in enumerate((I_LEFT + 10, I_LEFT + 11, I_RIGHT + 10, I_RIGHT + 11)):
                    change = max(change, abs(o[k, i] - prev[k, j]))
                    prev[k, j] = o[k, i]
            if change <= START_TOL_N:
                return

    def _update_loads(self, mbs, t):
        if self.mode == MULTIPLIER:
            np.negative(self.lam, out=self.loads)
        else:
            self._read_connector_loads(mbs)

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

    # -- Exudyn user functions ------------------------------------------------------------
    def force(self, mbs, t, itemNumber, q, q_t):
        """Exudyn force user function: the generalised contact forces on all wheelsets (one kernel call).

        Parameters
        ----------
        mbs : exudyn.MainSystem
            the system
        t : float
            time [s]
        itemNumber : int
            the object's item number
        q : array_like
            the element's coordinates (displacements; per wheelset x, y, z [m], roll, yaw, spin [rad])
        q_t : array_like
            their rates [m/s, rad/s]

        Returns
        -------
        ndarray
            generalised forces [N, N m], 6 per wheelset
        """
        self.calls += 1
        # Exudyn hands lists: one numpy conversion each (numba would reflect a list)
        qn, qn_t = np.asarray(q, dtype=float), np.asarray(q_t, dtype=float)
        self._base_q = None
        if self.mode != MULTIPLIER and not self._loads_read:
            self._start_balance(mbs, qn, qn_t)   # before the first pre-step (t = 0); then lagged
        st = _forces_all(self.mode, *self._kargs, self.material, *self._irr, self.x_ref, qn,
                         qn_t, self.loads, self.prev, self._geo, self.out, self._res, self._qa,
                         self.status, self._key, self._cache, True)
        self._count_clamped()
        if st != 0:
            self._fail(t, qn, self.status)
        # the base point of a Jacobian at the same state (Exudyn asks for one right after)
        if type(q) is list and type(q_t) is list:
            np.copyto(self._base_res, self._res)
            np.copyto(self._base_out, self.out)
            np.copyto(self._base_status, self.status)
            self._base_q = (list(q), list(q_t))
        return self._res

    def jacobian(self, mbs, t, itemNumber, q, q_t, f_q, f_qt):
        """Exudyn Jacobian user function of :meth:`force` (block diagonal, one kernel call).

        Parameters
        ----------
        mbs : exudyn.MainSystem
            the system
        t : float
            time [s]
        itemNumber : int
            the object's item number
        q : array_like
            the element's coordinates (displacements; per wheelset x, y, z [m], roll, yaw, spin [rad])
        q_t : array_like
            their rates [m/s, rad/s]
        f_q : float
            factor of the stiffness part (d force / d q) [-]
        f_qt : float
            factor of the damping part (d force / d q_t) [s]

        Returns
        -------
        ndarray
            ``f_q df/dq + f_qt df/dq_t``, (6 N) x (6 N)
        """
        self.jacobian_calls += 1
        w = self._w
        b = self._base_q
        given = b is not None and q == b[0] and q_t == b[1]
        q, q_t = np.asarray(q, dtype=float), np.asarray(q_t, dtype=float)
        if self.mode != MULTIPLIER and not self._loads_read:
            self._start_balance(mbs, q, q_t)
        st = _jacobian_all(self.mode, *self._kargs, self.material, *self._irr, self.x_ref, q,
                           q_t, self.loads, self.prev, self._geo, self.out, float(f_q),
                           float(f_qt), self._jac, self._block, w[0], w[1], w[2], w[3], w[4],
                           w[5], self.status, self._geo_b, self._prev_w, self._key, self._cache,
                           given, self._base_res, self._base_out, self._base_status)
        if self.mode == MULTIPLIER and self.geometric_stiffness:
            _geometric_stiffness(*self._kargs, *self._irr, self.x_ref, q, self.loads,
                                 float(f_q), self._jac, self._geo_s)
        self._count_clamped()
        if st != 0:
            self._fail(t, q, self.status)
        return self._jac

    def _evaluate_constraints(self, t, q):
        """Fill the residuals ``_c`` and their Jacobian ``_cj`` at ``q`` (one compiled call for
        both user functions; the geometry is shared through the element's cache)."""
        # Exudyn asks for the residuals and their Jacobian (the reaction forces of every
        # residual evaluation) at the same q several times per iteration: the same list
        # returns at once, without the kernel's dispatch (they depend on q only)
        if type(q) is list and q == self._q_list:
            return
        self._q_list = None
        st, k = _constraints_all(*self._kargs, *self._irr, *self._vert, np.asarray(q), self._geo,
                                 self._c, self._cj, self._c2, self._cj2, self._last_q,
                                 self._key, self._cache, self.range_clamps)
        if st != 0:
            self.wheelsets[k].fail(st, t, np.asarray(q[6 * k:6 * k + 6]))
        if type(q) is list:
            self._q_list = list(q)

    def constraint(self, mbs, t, itemNumber, q, q_t, velocityLevel):
        """Exudyn constraint user function: per wheelset ``z - z(y', ga)`` and ``roll - roll(y', ga)``.

        Parameters
        ----------
        mbs : exudyn.MainSystem
            the system
        t : float
            time [s]
        itemNumber : int
            the connector's item number
        q : array_like
            the marked coordinates (reference + displacement) [m, rad]
        q_t : array_like
            their rates [m/s, rad/s]
        velocityLevel : bool
            Exudyn's flag for a velocity-level constraint (position level here)

        Returns
        -------
        ndarray
            2 residuals per wheelset [m, rad]
        """
        self._evaluate_constraints(t, q)
        return self._c

    def constraint_jacobian(self, mbs, t, itemNumber, q, q_t, velocityLevel):
        """Exudyn Jacobian user function of :meth:`constraint`.

        Parameters
        ----------
        mbs : exudyn.MainSystem
            the system
        t : float
            time [s]
        itemNumber : int
            the connector's item number
        q : array_like
            the marked coordinates (reference + displacement) [m, rad]
        q_t : array_like
            their rates [m/s, rad/s]
        velocityLevel : bool
            Exudyn's flag for a velocity-level constraint (position level here)

        Returns
        -------
        ndarray
            (2 N) x (6 N) Jacobian of the residuals
        """
        self._evaluate_constraints(t, q)
        return self._cj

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

    def pre_step(self, mbs, t):
        """All wheelsets at the converged state of the last step (one kernel call), then their checks.

        The per-wheelset bookkeeping and checks are those of
        :meth:`~exurail.mbs.wheelset.WheelsetContact.pre_step`.

        Parameters
        ----------
        mbs : exudyn.MainSystem
            the system
        t : float
            time [s]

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
                for k in range(self.n):
                    if not (lam[k, 0] == 0.0 and lam[k, 1] == 0.0):
                        self.lam[k] = lam[k]
            self._started = True
            for c in self.wheelsets:       # so that a wheelset's own pre_step reads them too
                c._started = True
        if self.mode != MULTIPLIER and not self._loads_read:
            self._start_balance(mbs, q, v)
        self._update_loads(mbs, t)
        q, v = self._kernel_state(q, v)
        self._loads_read = True
        _forces_all(self.mode, *self._kargs, self.material, *self._irr, self.x_ref, q, v,
                    self.loads, self.prev, self._geo, self.out, self._res, self._qa,
                    self.status, self._key, self._cache, False)
        for k, c in enumerate(self.wheelsets):
            qa = q[6 * k:6 * k + 6].copy()
            qa[0] += c.x_ref
            c._after_evaluation(t, qa, v[6 * k:6 * k + 6], int(self.status[k]))
        if self.mode == MULTIPLIER:
            o = self.out
            self.prev[:, 4] = o[:, I_LEFT + 11] + o[:, I_RIGHT + 11]
            self.prev[:, 5] = o[:, I_TAIL + 5] + o[:, I_TAIL + N_TAIL + 5]
        return True

    def _kernel_state(self, q, v):
        """The coordinates and rates the kernels evaluate (here the nodes'; a curved track's
        element, :mod:`exurail.mbs.curve`, gives those in the canted rail frames)."""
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
                              liftoff_window: float = 0.03, static_load=0.0) -> WheelRailContact:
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
    static_load : float or sequence of float
        the vertical load each wheelset carries at t = 0 beyond its weight (a preloaded
        suspension's) [N]; it sets only the t = 0 multipliers, so the first evaluation
        carries the static load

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
    return WheelRailContact(mbs, wheelsets, grounds[0], speed)
