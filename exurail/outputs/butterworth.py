"""Zero-phase Butterworth filters of the EN 14363 processing: design by the bilinear transform
with pre-warped edges, second-order sections, forward and backward application.

Order 2 prototype per pass (``FILTER_ORDER``); applied forward and backward, so the phase is
zero and the gain is the square of one pass's (24 dB per octave outside the pass band, 1/2,
-6 dB, at a cut-off frequency), known in closed form (:func:`butterworth_gain`), which
``validation/assessment`` checks against an independent design. exurail's choice where the
standard's text was not available (:mod:`exurail.outputs.assessment`).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError

#: Order of the Butterworth prototype of each filter pass.
FILTER_ORDER = 2


def _prototype_poles(n):
    """Poles of the normalised analog Butterworth low-pass of order n (left half plane)."""
    k = np.arange(n)
    return np.exp(1j * math.pi * (0.5 + (2 * k + 1) / (2 * n)))


def _check_filter(kind, edges_Hz, fs_Hz):
    """Refuse an unknown filter kind or edges outside ``0 < f < fs/2`` (InputError)."""
    edges = np.atleast_1d(np.asarray(edges_Hz, dtype=float))
    want = {"lowpass": 1, "bandpass": 2}
    if kind not in want:
        raise InputError(f"filter kind '{kind}' is unknown; expected 'lowpass' or 'bandpass'")
    if edges.size != want[kind]:
        raise InputError(f"{kind} edges {edges.tolist()} Hz: expected {want[kind]} edge(s)")
    if not (np.all(np.isfinite(edges)) and np.all(edges > 0) and np.all(edges < fs_Hz / 2)
            and (edges.size == 1 or edges[0] < edges[1])):
        raise InputError(f"{kind} edges {edges.tolist()} Hz at a sampling rate of {fs_Hz:g} Hz: "
                         f"expected 0 < f1 < f2 < fs/2 = {fs_Hz / 2:g} Hz")


def _sos(kind, edges_Hz, fs_Hz, n=FILTER_ORDER):
    """Second-order sections ``[b0, b1, b2, 1, a1, a2]`` of a digital Butterworth low-pass
    (``edges_Hz = (fc,)``) or band-pass (``(f1, f2)``), bilinear transform with the edges
    pre-warped: analog frequencies ``W = tan(pi f / fs)`` (the bilinear map ``z = (1 + s) /
    (1 - s)``). Unit gain at DC (low-pass) or at the centre ``W0 = sqrt(W1 W2)`` (band-pass)."""
    _check_filter(kind, edges_Hz, fs_Hz)
    w = np.tan(np.pi * np.asarray(edges_Hz, dtype=float) / fs_Hz)
    p = _prototype_poles(n)
    if kind == "lowpass":
        poles = w[0] * p
        zeros_z = -np.ones(n)                       # analog zeros at infinity -> z = -1
    else:
        w0, bw = math.sqrt(w[0] * w[1]), w[1] - w[0]
        d = np.sqrt((p * bw) ** 2 - 4 * w0 ** 2 + 0j)
        poles = np.concatenate([(p * bw + d) / 2, (p * bw - d) / 2])
        zeros_z = np.concatenate([np.ones(n), -np.ones(n)])   # s = 0 -> 1, s = inf -> -1
    pz = (1 + poles) / (1 - poles)
    # conjugate pairs (upper half plane) -> one section each; zeros paired +1/-1 or -1/-1
    upper = sorted(pz[pz.imag > 1e-14], key=lambda z: abs(z))
    real = sorted(pz[np.abs(pz.imag) <= 1e-14].real)
    secs = []
    zs = list(np.sort(zeros_z))
    for z in upper:
        z1, z2 = zs.pop(0), zs.pop(-1)
        secs.append([1.0, -(z1 + z2), z1 * z2, 1.0, -2 * z.real, abs(z) ** 2])
    for i in range(0, len(real), 2):
        r = real[i:i + 2] + [0.0] * (2 - len(real[i:i + 2]))
        z1, z2 = zs.pop(0), (zs.pop(-1) if zs else 0.0)
        secs.append([1.0, -(z1 + z2), z1 * z2, 1.0, -(r[0] + r[1]), r[0] * r[1]])
    sos = np.array(secs, dtype=float)
    # normalise the gain
    om = 0.0 if kind == "lowpass" else 2 * math.atan(math.sqrt(w[0] * w[1]))
    g = abs(_response(sos, om))
    sos[0, :3] /= g
    return sos


def _response(sos, omega):
    """Complex response of the sections at digital angular frequency ``omega`` [rad/sample]."""
    z = np.exp(1j * np.asarray(omega, dtype=float))
    h = np.ones_like(z)
    for b0, b1, b2, _a0, a1, a2 in sos:
        h = h * (b0 + b1 / z + b2 / z ** 2) / (1 + a1 / z + a2 / z ** 2)
    return h


def butterworth_gain(kind, edges_Hz, fs_Hz, f_Hz, n=FILTER_ORDER):
    """Closed-form gain of the zero-phase filter of :func:`filtfilt` at ``f_Hz``.

    The square of the bilinear Butterworth magnitude (the filter runs forward and backward),
    ``1 / (1 + (W / Wc)^(2n))`` (low-pass) or ``1 / (1 + ((W^2 - W0^2) / (W B))^(2n))``
    (band-pass, ``W0^2 = W1 W2``, ``B = W2 - W1``), with ``W = tan(pi f / fs)`` and the edges
    pre-warped the same way; 1/2 at an edge frequency.

    Parameters
    ----------
    kind : {"lowpass", "bandpass"}
        The filter (another string raises :class:`InputError`).
    edges_Hz : sequence of float
        ``(fc,)`` for the low-pass, ``(f1, f2)`` with ``f1 < f2`` for the band-pass [Hz].
    fs_Hz : float
        Sampling rate [Hz].
    f_Hz : float or array
        Frequencies at which the gain is wanted [Hz], below ``fs_Hz / 2``.
    n : int
        Order of the Butterworth prototype (default :data:`FILTER_ORDER`).

    Returns
    -------
    float or ndarray
        The amplitude gain of the zero-phase filter [-] at each frequency (a NumPy scalar for
        a scalar ``f_Hz``).

    References
    ----------
    S. Butterworth, "On the theory of filter amplifiers", *Experimental Wireless and the
    Wireless Engineer* 7 (1930), 536-541; the bilinear transform with pre-warping as in
    A.V. Oppenheim & R.W. Schafer, *Discrete-Time Signal Processing* (the sections are
    checked against ``scipy.signal.butter`` in ``validation/assessment``).
    """
    _check_filter(kind, edges_Hz, fs_Hz)
    w = np.tan(np.pi * np.asarray(f_Hz, dtype=float) / fs_Hz)
    e = np.tan(np.pi * np.asarray(edges_Hz, dtype=float) / fs_Hz)
    if kind == "lowpass":
        r = w / e[0]
    else:
        with np.errstate(divide="ignore"):
            r = (w ** 2 - e[0] * e[1]) / (w * (e[1] - e[0]))
    return 1.0 / (1.0 + r ** (2 * n))


def _sosfilt(sos, x):
    """Filter ``x`` through the sections (transposed direct form II), each section starting in
    its steady state for the constant input ``x[0]`` (for a band-pass: at rest)."""
    y = np.array(x, dtype=float)
    for b0, b1, b2, _a0, a1, a2 in sos:
        u0 = y[0]
        dc = (b0 + b1 + b2) / (1.0 + a1 + a2)
        z1 = (dc - b0) * u0
        z2 = (b2 - a2 * dc) * u0
        out = np.empty_like(y)
        for i in range(y.size):
            xi = y[i]
            yi = b0 * xi + z1
            z1 = b1 * xi - a1 * yi + z2
            z2 = b2 * xi - a2 * yi
            out[i] = yi
        y = out
    return y


def filtfilt(kind, edges_Hz, fs_Hz, x):
    """Zero-phase Butterworth filter: forward and backward through the same sections.

    The signal is extended at both ends by its odd reflection (three periods of the lowest edge
    frequency, at most the signal's length less one sample) against start-up transients; each
    pass starts each section in its steady state for its first input. The gain is
    :func:`butterworth_gain`.

    Parameters
    ----------
    kind : {"lowpass", "bandpass"}
        The filter (another string raises :class:`InputError`).
    edges_Hz : sequence of float
        ``(fc,)`` for the low-pass, ``(f1, f2)`` with ``f1 < f2`` for the band-pass [Hz],
        below ``fs_Hz / 2`` (else :class:`InputError`).
    fs_Hz : float
        Sampling rate of ``x`` [Hz] (uniform samples).
    x : array
        The signal (1-D).

    Returns
    -------
    ndarray
        The filtered signal, as long as ``x`` (a copy of ``x`` when it has fewer than two
        samples).
    """
    x = np.asarray(x, dtype=float)
    sos = _sos(kind, edges_Hz, fs_Hz)
    if x.size < 2:
        return x.copy()
    pad = int(min(x.size - 1, math.ceil(3.0 * fs_Hz / min(edges_Hz))))
    ext = np.concatenate([2 * x[0] - x[pad:0:-1], x, 2 * x[-1] - x[-2:-pad - 2:-1]])
    y = _sosfilt(sos, ext)
    y = _sosfilt(sos, y[::-1])[::-1]
    return y[pad:pad + x.size]
