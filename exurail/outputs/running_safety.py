"""Running safety and track loading quantities of each wheel and wheelset (MODEL.md §18):
EN 14363 / UIC 518.

Per wheel the instantaneous ratio :func:`y_over_q` and its Nadal limit :func:`nadal_limit` for
the actual contact angle and friction, the wheel unloading :func:`delta_q_over_q0` and the wear
number :func:`t_gamma`; per wheelset the track-shift force :func:`sum_y` and its Prud'homme
limit :func:`prudhomme_limit_N`. Plain NumPy functions of arrays (SI units: N, m, s, rad);
the signs and the standards' provenance are stated in :mod:`exurail.outputs.assessment`.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError


def nadal_limit(gamma_rad, mu):
    """Nadal's limit of the ratio Y/Q of a climbing flange.

    ``(tan γ - μ) / (1 + μ tan γ)`` (Nadal 1908; EN 14363 and UIC 518 use it as the flange-climb
    criterion). At γ = 70°: μ 0.36 → 1.20, μ 0.40 → 1.12, μ 0.50 → 0.95.

    Parameters
    ----------
    gamma_rad : float or array
        Contact (flange) angle γ [rad] between the contact normal and the vertical, positive
        leaning towards the track centre (MODEL.md §2).
    mu : float or array
        Friction coefficient μ [-], non-negative.

    Returns
    -------
    float or ndarray
        The limit of Y/Q [-].

    Raises
    ------
    InputError
        A non-finite angle or friction, a negative friction, or ``abs(γ) >= π/2``.

    References
    ----------
    M.J. Nadal, *Locomotives à vapeur* (Paris, 1908); EN 14363:2016 and UIC 518 (flange-climb
    criterion; the values at 70° as given in MODEL.md §18, checked in
    ``validation/assessment``).
    """
    g = np.asarray(gamma_rad, dtype=float)
    m = np.asarray(mu, dtype=float)
    if not (np.all(np.isfinite(g)) and np.all(np.isfinite(m))):
        raise InputError(f"nadal_limit: contact angle {gamma_rad!r} rad and friction {mu!r} "
                         "must be finite")
    if np.any(m < 0):
        raise InputError(f"nadal_limit: friction coefficient {mu!r} must be >= 0")
    if np.any(np.abs(g) >= 0.5 * math.pi):
        raise InputError(f"nadal_limit: contact angle {gamma_rad!r} rad must lie within "
                         "(-pi/2, pi/2)")
    t = np.tan(g)
    out = (t - m) / (1.0 + m * t)
    return float(out) if out.ndim == 0 else out


def prudhomme_limit_N(axle_load_static_N, alpha=1.0):
    """Prud'homme's limit of the track-shift force ΣY of a wheelset [N].

    ``ΣY_lim = α (10 + P0 / 3)`` kN with ``P0`` the static axle load in kN (Prud'homme 1970;
    EN 14363 track-shift criterion, UIC 518); α = 1 for passenger vehicles (0.85 for freight
    wagons in EN 14363). In newtons: ``α (10 000 + P0 / 3)`` with P0 in N.

    Parameters
    ----------
    axle_load_static_N : float or array
        Static axle load P0 [N] (both wheels' vertical forces), positive.
    alpha : float
        Factor α [-], positive.

    Returns
    -------
    float or ndarray
        The limit ``ΣY_lim`` [N].

    Raises
    ------
    InputError
        A static axle load that is not positive and finite, or ``alpha`` not positive.

    References
    ----------
    A. Prud'homme (SNCF), lateral track-shift limit of ballasted track, as adopted by
    EN 14363:2016 (track-shift force criterion) and UIC 518; the original paper was not
    checked here.
    """
    p = np.asarray(axle_load_static_N, dtype=float)
    if not np.all(np.isfinite(p)) or np.any(p <= 0):
        raise InputError(f"prudhomme_limit_N: static axle load {axle_load_static_N!r} N must be "
                         "positive and finite")
    if not (math.isfinite(alpha) and alpha > 0):
        raise InputError(f"prudhomme_limit_N: alpha = {alpha!r} must be positive")
    out = alpha * (10e3 + p / 3.0)
    return float(out) if out.ndim == 0 else out


def y_over_q(Y, Q, unloaded="raise"):
    """The instantaneous derailment ratio Y/Q of a wheel.

    Parameters
    ----------
    Y : float or array
        Lateral force of the wheel on the rail [N], positive pushing the rail outward.
    Q : float or array
        Vertical force of the wheel on the rail [N], positive downward.
    unloaded : {"raise", "nan"}
        Where ``Q <= 0`` (the wheel is unloaded: the ratio is not defined): ``"raise"`` raises
        :class:`~exurail.errors.InputError` naming the first such sample; ``"nan"`` returns NaN
        there (for a run's CSV, whose column description says so and whose summary counts
        those samples: see :func:`count_unloaded`).

    Returns
    -------
    float or ndarray
        Y/Q [-]; NaN where ``Q <= 0`` with ``unloaded="nan"``.

    Raises
    ------
    InputError
        ``unloaded`` not one of the two, a non-finite Y or Q, or (``"raise"``) ``Q <= 0``.

    References
    ----------
    EN 14363:2016 and UIC 518 (the ratio Y/Q of a wheel, against :func:`nadal_limit`).
    """
    y = np.asarray(Y, dtype=float)
    q = np.asarray(Q, dtype=float)
    y, q = np.broadcast_arrays(y, q)
    if unloaded not in ("raise", "nan"):
        raise InputError(f"y_over_q: unloaded = {unloaded!r}: expected 'raise' or 'nan'")
    if not (np.all(np.isfinite(y)) and np.all(np.isfinite(q))):
        raise InputError("y_over_q: Y and Q must be finite")
    bad = q <= 0
    if np.any(bad) and unloaded == "raise":
        i = int(np.argmax(bad.ravel()))
        raise InputError(f"y_over_q: Q = {q.ravel()[i]:.6g} N <= 0 at sample {i}: the wheel is "
                         "unloaded and Y/Q is not defined (pass unloaded='nan' to mark such "
                         "samples)")
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(bad, np.nan, y / np.where(bad, 1.0, q))
    return float(out) if out.ndim == 0 else out


def count_unloaded(Q) -> int:
    """Number of samples with ``Q <= 0`` (where :func:`y_over_q` is not defined).

    Parameters
    ----------
    Q : float or array
        Vertical wheel force on the rail [N], positive downward.

    Returns
    -------
    int
        How many samples of ``Q`` are ``<= 0``.
    """
    return int(np.count_nonzero(np.asarray(Q, dtype=float) <= 0))


def sum_y(Y_left, Y_right):
    """The track-shift force ΣY of a wheelset [N]: ``Y_L - Y_R``.

    With Y positive outward on each rail (left rail: +Y, right rail: -Y) this is the net
    lateral force of the wheelset on the track, positive to the left (+Y) (EN 14363, UIC 518).

    Parameters
    ----------
    Y_left, Y_right : float or array
        Lateral force of the left and of the right wheel on its rail [N], each positive pushing
        its rail outward (away from the track centre).

    Returns
    -------
    float or ndarray
        ΣY [N], positive to the left (+Y).

    References
    ----------
    EN 14363:2016 and UIC 518 (track-shift force, against :func:`prudhomme_limit_N`).
    """
    yl = np.asarray(Y_left, dtype=float)
    yr = np.asarray(Y_right, dtype=float)
    out = yl - yr
    return float(out) if out.ndim == 0 else out


def delta_q_over_q0(Q, Q0):
    """The wheel unloading ΔQ/Q0 = (Q0 - Q) / Q0 [-].

    Positive when the wheel is unloaded, 1 when it carries nothing, negative when it carries
    more than its static force (EN 14363 twist test).

    Parameters
    ----------
    Q : float or array
        Vertical wheel force [N], positive downward.
    Q0 : float or array
        Static (nominal) vertical wheel force [N], positive.

    Returns
    -------
    float or ndarray
        ΔQ/Q0 [-].

    Raises
    ------
    InputError
        ``Q0`` not positive and finite.

    References
    ----------
    EN 14363:2016 (wheel unloading ΔQ/Q0 on twisted track).
    """
    q = np.asarray(Q, dtype=float)
    q0 = np.asarray(Q0, dtype=float)
    if not np.all(np.isfinite(q0)) or np.any(q0 <= 0):
        raise InputError(f"delta_q_over_q0: static wheel force Q0 = {Q0!r} N must be positive")
    out = (q0 - q) / q0
    return float(out) if out.ndim == 0 else out


def t_gamma(Tx, xi_x, Ty, xi_y, Mz=None, phi=None):
    """The wear number Tγ = |Tx ξx| + |Ty ξy| (+ |Mz φ|) [N] of one contact.

    The energy the creep forces dissipate per distance rolled [J/m = N], a track-loading and
    wear measure (e.g. the GB wear number; MODEL.md §18 lists it among the assessment
    quantities).

    Parameters
    ----------
    Tx, Ty : float or array
        Longitudinal and lateral creep forces in the contact plane [N].
    xi_x, xi_y : float or array
        Longitudinal and lateral creepages [-] (same frame).
    Mz, phi : float or array, optional
        Spin moment [N m] and spin creepage [1/m]: both or neither.

    Returns
    -------
    float or ndarray
        Tγ [N], non-negative (the signs of the forces and creepages do not matter).

    Raises
    ------
    InputError
        Only one of ``Mz`` and ``phi`` given.
    """
    if (Mz is None) != (phi is None):
        raise InputError("t_gamma: give both the spin moment Mz and the spin creepage phi, or "
                         "neither")
    out = np.abs(np.asarray(Tx, float) * np.asarray(xi_x, float)) \
        + np.abs(np.asarray(Ty, float) * np.asarray(xi_y, float))
    if Mz is not None:
        out = out + np.abs(np.asarray(Mz, float) * np.asarray(phi, float))
    return float(out) if np.ndim(out) == 0 else out
