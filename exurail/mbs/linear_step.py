"""The linear-implicit step of the element over N wheelsets (``integration = "linear_implicit"``).

With it the contact element (:class:`~exurail.mbs.contact.WheelRailContact`, of which
:class:`LinearStep` is a base) registers no Exudyn user function. Once per step its pre-step
evaluates the compiled force and Jacobian kernels about the state predicted at the step's end,
``q + h q_t``, and writes them into Exudyn's own ``ObjectGenericODE2`` (force vector, stiffness
and damping matrices) and the z/roll rows into a built-in ``ObjectConnectorCoordinateVector``
(:meth:`LinearStep._linearise`): Exudyn then solves a linear step without any Python call
(docs/run.md, "Linear-implicit steps"; validation/linear_implicit). Re-exported by
:mod:`exurail.mbs.contact`.
"""

from __future__ import annotations

import numpy as np

import exudyn as exu
from exudyn.itemInterface import (MarkerObjectODE2Coordinates, ObjectConnectorCoordinateVector,
                                  ObjectGenericODE2)

from ..methods.contact_forces import N_OUT
from .contact_kernels import (_constraints_all, _forces_step, _jacobian_step,
                              _linear_step_parts)

#: the words of the model key ``integration``: ``newton`` (the contact forces and the z/roll
#: constraint evaluated at every Newton iterate through Exudyn's user functions) or
#: ``linear_implicit`` (both linearised once per step about the step-end prediction, in the
#: pre-step; Exudyn then solves a linear step without any Python call: :class:`LinearStep`)
INTEGRATION_MODES = ("newton", "linear_implicit")


class LinearStep:
    """The ``integration = "linear_implicit"`` part of :class:`~exurail.mbs.contact.WheelRailContact`.

    A base class of the element (its state is the element's: ``nodes``, ``wheelsets``, the
    kernels' arrays); the element calls :meth:`_linear_items` instead of creating its
    user-function objects, :meth:`_linearise_initial` at the end of its construction and
    :meth:`_linear_pre_step` at the end of every pre-step.
    """

    def _linear_items(self, mbs, m_ground):
        """The contact object and the z/roll constraint without user functions, and the
        linearisation's arrays (zeros until :meth:`_linearise_initial`)."""
        n = self.n
        self._qref = None
        self._jac_v = np.zeros((6 * n, 6 * n))
        self._block_v = np.zeros((6, 6))
        self._f_lin = np.zeros(6 * n)
        self._off_lin = np.zeros(2 * n)
        self._s_lin = np.zeros((2 * n, 6 * n))
        self._q_lin, self._v_lin, self._qr_lin = np.zeros(6 * n), np.zeros(6 * n), np.zeros(6 * n)
        self._lin_args = None
        self._out_lin = np.zeros((n, N_OUT))
        self._status_lin = np.zeros(n, dtype=np.int64)
        self.contact_object = mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=self.nodes, massMatrix=exu.MatrixContainer(),
            stiffnessMatrix=exu.MatrixContainer(np.zeros((6 * n, 6 * n))),
            dampingMatrix=exu.MatrixContainer(np.zeros((6 * n, 6 * n))),
            forceVector=np.zeros(6 * n)))
        m_all = mbs.AddMarker(MarkerObjectODE2Coordinates(objectNumber=self.contact_object))
        self.constraint_object = mbs.AddObject(ObjectConnectorCoordinateVector(
            markerNumbers=[m_all, m_ground], scalingMarker0=np.zeros((2 * n, 6 * n)),
            scalingMarker1=np.zeros((2 * n, 0)), offset=np.zeros(2 * n)))

    def _linearise_initial(self, mbs):
        """The linearisation at the nodes' initial state (h = 0), for Exudyn's
        initial-acceleration solve, before the first pre-step."""
        q0 = np.concatenate([mbs.GetNodeParameter(c.node, "initialCoordinates")
                             for c in self.wheelsets]).astype(float)
        v0 = np.concatenate([mbs.GetNodeParameter(c.node, "initialVelocities")
                             for c in self.wheelsets]).astype(float)
        self._linearise(mbs, 0.0, q0, v0)

    def _linear_pre_step(self, mbs, t, q, v):
        """The pre-step's linearisation about the state predicted at the step's end,
        ``q + h q_t`` (``h``: the coming step, the pre-step's ``t`` [s] less the state's
        time), so that the step's forces see where the step goes (a LUT's jump in the geometry
        included) and x the step's end."""
        ts = self.wheelsets[0]._t_state
        h = 0.0 if ts is None else max(0.0, float(t) - ts)
        self._linearise(mbs, t, q, v, h)

    def _q_ref(self, mbs):
        """The nodes' reference coordinates (6 per wheelset), read once."""
        if self._qref is None:
            self._qref = np.concatenate([mbs.GetNodeParameter(n, "referenceCoordinates")
                                         for n in self.nodes]).astype(float)
        return self._qref

    def _linearise(self, mbs, t, q, v, h=0.0):
        """``integration = linear_implicit``: the contact forces and the z/roll rows linearised
        about ``q0 = q + h v``, ``v0 = v`` (``q``, ``v`` the state's displacements and rates,
        ``h`` [s] the coming step: ``q0`` the state predicted at its end; the rows see
        reference + displacement) for the coming step, into the contact object's stiffness, damping
        and force and the z/roll constraint's ``S q + offset = 0``.

        The forces ``F(q, v) ~ F0 - K (q - q0) - D (v - v0)`` with ``F0`` the kernel's forces at
        ``q0``, ``v0`` with the loads and lagged friction the coming step uses (those a Newton
        iterate of the step would use), ``K = -dF/dq`` (with the z/roll rows' geometric
        stiffness at the lagged multipliers, the linearised change of their reaction), ``D =
        -dF/dq_t`` (the Jacobian kernel's differences); Exudyn's ``ObjectGenericODE2`` applies
        ``forceVector - K q - D q_t``, so ``forceVector = F0 + K q0 + D v0``. The rows ``c(q) ~
        c0 + C (q - q0)``: ``scalingMarker0 = -C``, ``offset = C q0 - c0`` (the same rows; the
        sign keeps the multipliers' meaning). Exudyn then solves a
        linear step (one Newton iteration, no Python call inside it); what it leaves out is the
        forces' and the rows' second-order change between ``q0`` and the step's end. A hard
        kernel status at ``q0`` stops the run with the state's time and position (the
        message's status says what the prediction met)."""
        lq, lv, lr, qref = self._q_lin, self._v_lin, self._qr_lin, self._q_ref(mbs)
        np.multiply(v, h, out=lq)
        lr[:] = q
        lr += qref
        lr += lq
        lq += q
        lv[:] = v
        if self._lin_args is None:
            # the arguments once: the element's own arrays and the state's copies, filled in
            # place (their types never change: the kernels' entry points are called)
            out, status, w = self._out_lin, self._status_lin, self._w
            self._lin_args = (
                (self.mode, *self._kargs, self.material, *self._irr, self.x_ref, lq, lv,
                 self.loads, self.prev, self._geo, out, self._res, self._qa, status,
                 self._key, self._cache, self.range_clamps, True, self._base_res,
                 self._base_out, self._base_status),
                (self.mode, *self._kargs, self.material, *self._irr, self.x_ref, lq, lv,
                 self.loads, self.prev, self._geo, out, 1.0, 1.0, self._jac,
                 self._block, w[0], w[1], w[2], w[3], w[4], w[5], status, self._geo_b,
                 self._prev_w, self._key, self._cache, True, self._base_res, self._base_out,
                 self._base_status, bool(self.geometric_stiffness), self._geo_s,
                 self.range_clamps, self._jac_v, self._block_v),
                (*self._kargs, *self._irr, *self._vert, lr, self._geo, self._c, self._cj,
                 self._c2, self._cj2, self._last_q, self._key, self._cache, self.range_clamps),
                (self._res, self._jac, self._jac_v, lq, lv, self._f_lin, self._c, self._cj, lr,
                 self._s_lin, self._off_lin))
        fa, ja, ca, pa = self._lin_args
        # a hard status at the prediction stops the run with the state's time and position
        # (the newton path's messages: _fail adds the absolute x; the rows' q is absolute)
        st = self._compiled("_lin_force_call", _forces_step, fa, True)
        if st != 0:
            self._fail(t, q, self._status_lin)
        st = self._compiled("_lin_jacobian_call", _jacobian_step, ja, True)
        if st != 0:
            self._fail(t, q, self._status_lin)
        st, k = self._compiled("_lin_constraints_call", _constraints_all, ca, True)
        if st != 0:
            o = slice(6 * k, 6 * k + 6)
            self.wheelsets[k].fail(st, t, np.asarray(q[o]) + qref[o])
        # written as -C q - (c0 - C q0) = 0: Exudyn's multipliers of a built-in coordinate
        # vector have the opposite sign of its user-function rows' (measured), so the rows'
        # multipliers keep the meaning the loads read from them have with newton
        self._compiled("_lin_parts_call", _linear_step_parts, pa, True)
        obj = self.contact_object
        # numpy arrays, not one MatrixContainer refilled: Exudyn 1.13.6 keeps a container's
        # triplets, so SetWithDenseMatrix on a container set before adds the new matrix to
        # the old one at every step (measured; a fresh container or an array is replaced)
        mbs.SetObjectParameter(obj, "stiffnessMatrix", self._jac)
        mbs.SetObjectParameter(obj, "dampingMatrix", self._jac_v)
        mbs.SetObjectParameter(obj, "forceVector", self._f_lin)
        mbs.SetObjectParameter(self.constraint_object, "scalingMarker0", self._s_lin)
        mbs.SetObjectParameter(self.constraint_object, "offset", self._off_lin)
