"""The reference contact model on curved track (issue 12, MODEL.md §13, §17).

The reference (online elastic search, z and roll free, :mod:`exurail.methods.reference`) runs
in the same track-following frame as the constraint methods (:mod:`exurail.mbs.curve`): the
wheelsets' node coordinates are relative to a level frame F moving along the centre line (each
wheelset's own, or one per vehicle at the car body's station), each wheelset's contact is
evaluated in its canted local rail frame at the foot of its centre on the centre line, and F's
fictitious loads are added in the same compiled call. Nothing of the frame is implemented
twice: the element uses the frame hook of :mod:`exurail.mbs.curve` (:class:`RailFrames`,
:func:`_frame_to_rail` into the rail frames, :func:`forces_to_frame` /
:func:`jacobian_to_frame` back into F) around the tangent-track reference kernels of
:mod:`exurail.mbs.wheelset` (``_ref_generalized``, ``_ref_jacobian``), unchanged. So the
creepage terms are those of the constraint methods (the absolute yaw rate ``psi_dot + Omega
cos(phi)`` in the longitudinal creepages and the spin, the centre's absolute velocity resolved
along and across the local tangent, ``Omega x_i`` and ``V (1 - kappa y)`` included, the roll
rate relative to the rolling rail frame, the gyroscopic moment ``I_spin omega Omega`` in F's
fictitious loads; :mod:`exurail.mbs.curve`'s docstring). What differs from the constraint
methods is what differs on tangent track: z and roll are free, so F's fictitious loads in z
and roll act on the wheelset directly (a constraint method's multipliers carry them), and the
normal forces follow from the penetrations.

One ``ObjectGenericODE2`` over all wheelset nodes, one force and one Jacobian user function,
each one compiled call for all wheelsets (the architecture's rule 3; on tangent track the
reference keeps one element per wheelset). The per-wheelset checks and outputs are those of
:class:`~exurail.mbs.wheelset.ReferenceContact` (lift-off as a flight, derailment), evaluated
in the rail frames in the element's pre-step.
"""

from __future__ import annotations

import numpy as np
from numba import njit

import exudyn as exu
from exudyn.itemInterface import ObjectGenericODE2

from ..errors import InputError, SimulationError
from ..methods.contact_forces import N_OUT
from ..methods.reference import EXTRA_KEYS
from .contact import WheelRailContact, pre_step_hooks
from .curve import RailFrames, _frame_to_rail, forces_to_frame, jacobian_to_frame
from .wheelset import _ref_generalized, _ref_jacobian, add_reference_wheelset

#: kernel statuses a Newton iterate may have (judged at the converged state in the pre-step):
#: 5 non-Hertzian contact, 9 penetration beyond the limit (as the tangent-track element)
_SOFT = (0, 5, 9)


@njit(cache=True)
def _ref_curve_forces(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx, ial, iga, ivl,
                      icl, x_ref, z_ref, q, q_t, out, extra, res, res_c, qa, status, cx0, cdx,
                      ck, cphi, inertia, qc, vc, rot, fict, shared, s_c, v_f, plan):
    """The reference's generalised contact forces of all wheelsets in F (compiled).

    The coordinates into the canted rail frames (:func:`exurail.mbs.curve._frame_to_rail`),
    per wheelset the tangent-track reference kernel there (``_ref_generalized``), the forces
    back into F with F's fictitious loads (:func:`exurail.mbs.curve.forces_to_frame`).
    ``status[k]`` each wheelset's kernel status; returns the first status outside
    :data:`_SOFT` (0: none)."""
    _frame_to_rail(q, q_t, x_ref, z_ref, False, cx0, cdx, ck, cphi, shared, s_c, v_f,
                   plan[0][0], plan[0][1], plan[1], plan[2], plan[3], plan[4], qc, vc, rot)
    first = 0
    for k in range(x_ref.size):
        o = 6 * k
        for i in range(6):
            qa[i] = qc[o + i]
        qa[0] += x_ref[k]
        st = _ref_generalized(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx, ial,
                              iga, ivl, icl, z_ref[k], qa, vc[o:o + 6], out[k], extra[k],
                              res_c[o:o + 6])
        status[k] = st
        if st != 0 and st != 5 and st != 9 and first == 0:
            first = st
    forces_to_frame(res_c, res, rot, q, q_t, inertia, fict)
    return first


@njit(cache=True)
def _ref_curve_jacobian(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx, ial, iga, ivl,
                        icl, x_ref, z_ref, q, q_t, out, extra, f_q, f_qt, jac, jac_c, block, qa,
                        status, cx0, cdx, ck, cphi, inertia, qc, vc, rot, shared, s_c, v_f,
                        plan):
    """Jacobian ``-(f_q dQ/dq + f_qt dQ/dq_t)`` of :func:`_ref_curve_forces` (compiled): per
    wheelset the tangent-track reference Jacobian (``_ref_jacobian``, differences in the rail
    frame's coordinates) as a 6 x 6 block, then ``M^T J_c M`` and the fictitious loads'
    Jacobian (:func:`exurail.mbs.curve.jacobian_to_frame`, an iteration matrix)."""
    _frame_to_rail(q, q_t, x_ref, z_ref, False, cx0, cdx, ck, cphi, shared, s_c, v_f,
                   plan[0][0], plan[0][1], plan[1], plan[2], plan[3], plan[4], qc, vc, rot)
    n = x_ref.size
    for i in range(6 * n):
        for j in range(6 * n):
            jac_c[i, j] = 0.0
    first = 0
    for k in range(n):
        o = 6 * k
        for i in range(6):
            qa[i] = qc[o + i]
        qa[0] += x_ref[k]
        st = _ref_jacobian(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx, ial, iga,
                           ivl, icl, z_ref[k], qa, vc[o:o + 6], out[k], extra[k], f_q, f_qt,
                           block)
        status[k] = st
        if st != 0 and st != 5 and st != 9 and first == 0:
            first = st
        for i in range(6):
            for j in range(6):
                jac_c[o + i, o + j] = block[i, j]
    jacobian_to_frame(jac_c, jac, rot, q, q_t, inertia, f_q, f_qt)
    return first


class CurvedReferenceContact(RailFrames):
    """The reference model's contact element over N wheelsets on a curved, canted track.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system
    wheelsets : list of ReferenceContact
        the wheelsets (nodes and bodies added, no element of their own:
        :func:`create_curved_reference`)
    speed : float
        forward speed V [m/s]
    design : TrackDesign
        the layout (:mod:`exurail.track.design`)
    s_range : tuple of float
        the stations the run covers [m] (the kernels' grid extends 5 m beyond them)
    fictitious : bool
        add F's fictitious loads (False only for tests of the contact alone)
    frame_offsets : sequence of float or None
        None: each wheelset in its own frame F at its station (the single wheelset); else one
        frame F for all (a vehicle's), the wheelsets' stations relative to F's origin [m]
        (front positive), as :class:`exurail.mbs.curve.CurvedWheelRailContact`
    """

    #: the element's coordinates and rates (6 per wheelset), as the constraint methods' element
    coordinates = WheelRailContact.coordinates
    status_code = WheelRailContact.status_code

    def __init__(self, mbs, wheelsets, speed, design, s_range, fictitious=True,
                 frame_offsets=None):
        self.wheelsets = list(wheelsets)
        self.n = n = len(self.wheelsets)
        c0 = self.wheelsets[0]
        self.method = c0.method
        self.speed = float(speed)
        self._kargs = c0._kargs
        self._irr = c0._irr
        self._vert = c0._vert
        self.material = c0.material
        self.x_ref = np.array([c.x_ref for c in self.wheelsets])
        # the nodes' reference heights: the axle height above rail-top level of the centred
        # rigid contact, the reference kernel's z_ref
        self._init_frames(self.wheelsets, speed, design, [c.z_ref for c in self.wheelsets],
                          s_range, fictitious, frame_offsets)
        self.out = np.zeros((n, N_OUT))
        self.extra = np.zeros((n, len(EXTRA_KEYS)))
        for k, c in enumerate(self.wheelsets):
            c._out = self.out[k]
            c.extra = self.extra[k]
        self.status = np.zeros(n, dtype=np.int64)
        self._res = np.zeros(6 * n)
        self._jac = np.zeros((6 * n, 6 * n))
        self._block = np.zeros((6, 6))
        self._qa = np.zeros(6)
        self._res_w = np.zeros(6)
        self.calls = 0
        self.jacobian_calls = 0
        self.nodes = [c.node for c in self.wheelsets]
        self.contact_object = mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=self.nodes, massMatrix=exu.MatrixContainer(),
            forceUserFunction=self.force, jacobianUserFunction=self.jacobian))
        #: no z/roll constraint: the reference's z and roll are free
        self.constraint_object = -1
        for c in self.wheelsets:
            c.contact_object = self.contact_object
        d = pre_step_hooks(mbs)
        d.contacts.append(self)
        self.hooks = d.hooks
        self._ode2 = None

    def _args(self):
        return (*self._kargs, self.material, *self._irr, *self._vert, self.x_ref, self.z_ref)

    def _fail(self, t):
        for k, c in enumerate(self.wheelsets):
            st = int(self.status[k])
            if st not in _SOFT:
                qa = np.array(self._qc[6 * k:6 * k + 6], dtype=float)
                qa[0] += c.x_ref
                c.fail(st, t, qa)

    def force(self, mbs, t, itemNumber, q, q_t):
        """Exudyn force user function: the elastic contact forces in the rail frames and F's
        fictitious loads, all wheelsets in one compiled call.

        Parameters
        ----------
        mbs : exudyn.MainSystem
            the system
        t : float
            time [s]
        itemNumber : int
            the object's item number
        q : array_like
            the element's coordinates (displacements; per wheelset station, y, z [m], roll, yaw,
            spin [rad] in the frame F)
        q_t : array_like
            their rates [m/s, rad/s]

        Returns
        -------
        ndarray
            generalised forces [N, N m], 6 per wheelset
        """
        self.calls += 1
        q, q_t = np.asarray(q, dtype=float), np.asarray(q_t, dtype=float)
        self._check_stations(t, q)
        st = _ref_curve_forces(*self._args(), q, q_t, self.out, self.extra, self._res,
                               self._res_c, self._qa, self.status, *self._track, self._inertia,
                               self._qc, self._vc, self._rot, self.fictitious, *self._frame)
        if st != 0:
            self._fail(t)
        return self._res

    def jacobian(self, mbs, t, itemNumber, q, q_t, f_q, f_qt):
        """Exudyn Jacobian user function of :meth:`force` (one compiled call).

        Parameters
        ----------
        mbs : exudyn.MainSystem
            the system
        t : float
            time [s]
        itemNumber : int
            the object's item number
        q : array_like
            the element's coordinates (displacements)
        q_t : array_like
            their rates
        f_q : float
            factor of the stiffness part [-]
        f_qt : float
            factor of the damping part [s]

        Returns
        -------
        ndarray
            ``f_q df/dq + f_qt df/dq_t``, (6 N) x (6 N)
        """
        self.jacobian_calls += 1
        q, q_t = np.asarray(q, dtype=float), np.asarray(q_t, dtype=float)
        self._check_stations(t, q)
        st = _ref_curve_jacobian(*self._args(), q, q_t, self.out, self.extra, float(f_q),
                                 float(f_qt), self._jac, self._jac_c, self._block, self._qa,
                                 self.status, *self._track, self._inertia, self._qc, self._vc,
                                 self._rot, *self._frame)
        if st != 0:
            self._fail(t)
        return self._jac

    def pre_step(self, mbs, t):
        """Every wheelset at the converged state of the last step, in its rail frame: the
        outputs stored and the checks of :class:`~exurail.mbs.wheelset.ReferenceContact`
        (its pre-step's, in the same order).

        Parameters
        ----------
        mbs : exudyn.MainSystem
            the system
        t : float
            time [s]

        Returns
        -------
        bool
            True to go on (a stop raises :class:`~exurail.errors.SimulationError`)
        """
        q, v = self.coordinates(mbs)
        qc, vc = self.rail_state(q, v)
        for k, c in enumerate(self.wheelsets):
            o = 6 * k
            qa = qc[o:o + 6].copy()
            qa[0] += c.x_ref
            va = vc[o:o + 6].copy()
            st = _ref_generalized(*self._kargs, self.material, *self._irr, *self._vert,
                                  float(self.z_ref[k]), qa, va, c._out, c.extra, self._res_w)
            if st != 0:
                c.fail(st, t, qa)
            if "error" in c.initial:        # no consistent initial state
                c.status = 12
                raise SimulationError(c.initial["error"])
            c.last[:] = c._out
            c.last_extra[:] = c.extra
            c._flight(t, qa)
            c._check_state(t, qa, va)
        return True


def create_curved_reference(mbs, ref, irregularities, speed, design, params, x0, distance,
                            fictitious=True, **kw) -> CurvedReferenceContact:
    """Add N reference wheelsets on the curved track ``design`` with one contact element.

    As :func:`exurail.mbs.curve.create_curved_contact` (which hands the reference here): the
    wheelsets start on the tangent before the curve, at rest in F, each with the consistent
    elastic initial state of :func:`exurail.mbs.wheelset.add_reference_wheelset` (on tangent
    track F is the track frame).

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system to add to
    ref : ReferenceModel
        the reference model
    irregularities : Irregularities
        alignment, gauge, level and cross level over the station [m]
    speed : float
        forward speed V [m/s]
    design : TrackDesign
        the layout
    params : WheelsetParameters
        mass and inertias
    x0 : sequence of float
        the wheelsets' start stations [m] (on the tangent before the curve)
    distance : float
        the run's distance [m]
    fictitious : bool
        add the frame's fictitious loads (False: tests of the contact alone)
    **kw : dict
        ``y0``, ``yaw0``, ``spin_rate0``, ``friction``, ``young``, ``poisson``, ``polach``,
        ``liftoff_window``, ``static_load`` (per wheelset or one for all), ``frame_offsets``
        (one frame for all wheelsets), ``normal_forces`` (``"multiplier"`` only: the
        reference's normal forces are elastic, the key does not apply)

    Returns
    -------
    CurvedReferenceContact
        the element; ``.wheelsets[k]`` per wheelset

    Raises
    ------
    InputError
        for ``normal_forces`` other than ``"multiplier"``, a wheelset starting inside the
        curve, per-wheelset lists of the wrong length or unknown arguments
    """
    xs = [float(v) for v in np.atleast_1d(x0)]
    n = len(xs)

    def per(name, v):
        a = [v] * n if np.ndim(v) == 0 else list(v)
        if len(a) != n:
            raise InputError(f"create_curved_reference: {name} has {len(a)} entries, x0 {n}")
        return a
    ys, yaws = per("y0", kw.pop("y0", 0.0)), per("yaw0", kw.pop("yaw0", 0.0))
    spins = per("spin_rate0", kw.pop("spin_rate0", None))
    loads = per("static_load", kw.pop("static_load", 0.0))
    normal_forces = kw.pop("normal_forces", "multiplier")
    if normal_forces != "multiplier":
        raise InputError(f"normal_forces = {normal_forces!r} with the reference method on curved "
                         "track: the key does not apply (the reference's normal forces are "
                         "elastic, from the penetrations); expected 'multiplier' (the default)")
    liftoff = kw.pop("liftoff_window", 0.03)
    offsets = kw.pop("frame_offsets", None)
    friction, young = kw.pop("friction", 0.4), kw.pop("young", 2.1e11)
    poisson, polach = kw.pop("poisson", 0.3), kw.pop("polach", None)
    if kw:
        raise InputError(f"create_curved_reference: unknown argument(s) {sorted(kw)}")
    for k, s in enumerate(xs):
        if design.curvature([s])[0] != 0.0 or design.cant([s])[0] != 0.0:
            raise InputError(f"create_curved_reference: wheelset {k} starts at station {s:g} m "
                             "inside the curve; it must start on tangent track")
    wheelsets = [add_reference_wheelset(mbs, ref, irregularities, speed, params, y0=float(ys[k]),
                                        yaw0=float(yaws[k]), spin_rate0=spins[k],
                                        friction=friction, young=young, poisson=poisson,
                                        polach=polach, x0=xs[k], liftoff_window=liftoff,
                                        static_load=float(loads[k]), x_constraint="velocity",
                                        element=False)
                 for k in range(n)]
    return CurvedReferenceContact(mbs, wheelsets, speed, design,
                                  (min(xs), max(xs) + float(distance)), fictitious=fictitious,
                                  frame_offsets=offsets)
