"""The non-contact loads of eq. 9 (``balance`` normal forces) of the element over N wheelsets.

Per wheelset gravity and axle load plus the connectors registered by
:meth:`BalanceLoads.add_connector_load`, read from Exudyn's outputs in the pre-step into the
load array the compiled kernels read (:func:`_connector_loads`), and the t = 0 fixed point of
eq. 9's lagged friction (:meth:`BalanceLoads._start_balance`). :class:`BalanceLoads` is a base
of :class:`~exurail.mbs.contact.WheelRailContact`. Re-exported by :mod:`exurail.mbs.contact`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

import exudyn as exu

from ..errors import InputError
from ..methods.contact_forces import I_LEFT, I_RIGHT, MULTIPLIER
from .contact_kernels import _forces_all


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


class BalanceLoads:
    """The eq. 9 loads of :class:`~exurail.mbs.contact.WheelRailContact` (``balance``).

    A base class of the element (its state is the element's: ``loads``, ``base_loads``,
    ``connector_loads``): connectors whose forces enter eq. 9, their outputs read into the
    load array, the lagged friction's fixed point at t = 0.
    """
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
