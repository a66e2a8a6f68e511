"""Benchmark: building the contact table of the foundation issue (601 x 21 points:
y' = -15 ... 15 mm at 0.05 mm, ga = -10 ... 10 mm at 1 mm) for S1002 on 60E1 1/40, beside a
baseline (the same search point by point, one query per call, as a non-vectorised code would).

    python benchmarks/bench_table.py
"""

import time

import numpy as np

from exurail.geometry.contact_search import contact_search
from exurail.geometry.placement import WheelsetTrack
from exurail.geometry.tables import ContactTable


def main(repeats: int = 3):
    track = WheelsetTrack()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        tab = ContactTable.build(track)
        times.append(time.perf_counter() - t0)
    n = tab.y.size * tab.ga.size
    best = min(times)
    # baseline: one query per call (50 points, extrapolated per point)
    yq = np.linspace(-0.015, 0.015, 50)
    t0 = time.perf_counter()
    for y in yq:
        contact_search(track, np.array([y]), 0.0)
    per_point_base = (time.perf_counter() - t0) / yq.size
    print(f"contact table {tab.ga.size} x {tab.y.size} = {n} points")
    print(f"  vectorised build: best {best:.2f} s of {repeats} ({best / n * 1e6:.0f} us/point)")
    print(f"  baseline, one point per call: {per_point_base * 1e3:.1f} ms/point "
          f"(=> {per_point_base * n:.0f} s for the table)")
    print(f"  speed-up {per_point_base * n / best:.0f}x")


if __name__ == "__main__":
    main()
