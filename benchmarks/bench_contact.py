"""Benchmark: cost of one contact evaluation (both wheels of one wheelset: geometry, eq. 9
normal forces, creepages, Hertz, Kalker, Polach with spin), in the form the simulation calls it,
beside a naive baseline (the same physics through the public NumPy functions, one call each),
and the scaling to many wheelsets in one vectorised call. All in one run, so the ratios hold on
a noisy machine.

    python benchmarks/bench_contact.py
"""

import math
import time

import numpy as np

from exurail.methods.contact_forces import N_OUT, many_wheelsets, material_vector, wheelset_kernel
from exurail.mechanics.hertz import hertz_ellipse
from exurail.mechanics.kalker import kalker_coefficients
from exurail.methods.constrained import N_GEOMETRY
from exurail.methods import make_method
from exurail.mechanics.normal_force import normal_forces
from exurail.mechanics.polach import polach
from exurail.geometry.placement import WheelsetTrack


def best_of(fn, n, repeats=5):
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(n)
        best = min(best, (time.perf_counter() - t0) / n)
    return best


def kernel_loop(method, mat):
    out = np.zeros(N_OUT)
    geo = np.empty(N_GEOMETRY)
    prev = np.zeros(4)
    ys = np.linspace(-0.004, 0.004, 1000).tolist()

    def run(n):
        for i in range(n):
            wheelset_kernel(method.kind, method.table, method.params, mat, ys[i % 1000], 0.0005,
                            0.01, 0.0, 0.01, 1e-3, 0.0, 10.87, 5.0, -17.8e3, 0.0, prev, geo, out)
    return run


def naive_loop(method):
    ys = np.linspace(-0.004, 0.004, 1000)

    def run(n):
        for i in range(n):
            g = method.geometry(ys[i % 1000], 0.0005)
            dl, dr = float(g["delta_left_rad"]), float(g["delta_right_rad"])
            nl = (0.0, -math.sin(dl), math.cos(dl))
            nr = (0.0, math.sin(dr), math.cos(dr))
            fl, fr = normal_forces(nl, nr, (0.0, float(g["cy_left_m"]), float(g["cz_left_m"])),
                                   (0.0, float(g["cy_right_m"]), float(g["cz_right_m"])),
                                   (0.0, 0.0, -17.8e3))
            for nf, side, d in ((fl, "left", dl), (fr, "right", dr)):
                h = hertz_ellipse(nf, math.cos(d) / float(g[f"r_{side}_m"]),
                                  float(g[f"curv_y_{side}_1pm"]))
                kalker_coefficients(h.a, h.b)
                polach(1e-3, -1e-3, 0.05, nf, h.a, h.b)
    return run


def main():
    track = WheelsetTrack()
    mat = material_vector()
    print("contact evaluation of one wheelset (both wheels), microseconds per evaluation")
    lut = None
    for name in ("lut", "expfit", "conicity"):
        m = make_method(name, track)
        lut = lut or m
        kernel_loop(m, mat)(10)          # compile / warm up
        t = best_of(kernel_loop(m, mat), 20000)
        print(f"  {name:9s} kernel (as the simulation calls it): {t * 1e6:7.2f} us")
    naive_loop(lut)(5)
    tb = best_of(naive_loop(lut), 300, repeats=3)
    tk = best_of(kernel_loop(lut, mat), 20000)
    print(f"  lut       naive NumPy baseline (public functions):  {tb * 1e6:7.1f} us "
          f"(kernel is {tb / tk:.0f}x faster)")
    print("many wheelsets in one vectorised call (LUT), microseconds per wheelset")
    for k in (1, 16, 128, 1024):
        states = np.tile([0.001, 0.0, 0.01, 0.0, 0.01, 1e-3, 0.0, 10.87, 5.0, -17.8e3, 0.0],
                         (k, 1))
        states[:, 0] = np.linspace(-0.004, 0.004, k)
        prev = np.zeros((k, 4))
        out = np.zeros((k, N_OUT))
        st = np.zeros(k, dtype=np.int64)
        many_wheelsets(lut.kind, lut.table, lut.params, mat, states, prev, out, st)

        def run(n, states=states, prev=prev, out=out, st=st):
            for _ in range(n):
                many_wheelsets(lut.kind, lut.table, lut.params, mat, states, prev, out, st)
        reps = max(10, 20000 // k)
        t = best_of(run, reps)
        print(f"  {k:5d} wheelsets: {t / k * 1e6:7.3f} us per wheelset ({t * 1e6:9.1f} us per call)")


if __name__ == "__main__":
    main()
