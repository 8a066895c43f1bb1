"""Fluid-step benchmark: Taichi step vs the plain-NumPy step vs the FFT floor, measured side by side.

    python benchmarks/fluid_step.py [--grids 256x256 64x64x64 128x128x128] [--precision f64]

For each grid: seconds per step of the ibfsi (Taichi) step, cell updates per
second, the breakdown (convection/stencil kernel, Fourier solve), the same step
in NumPy (same algorithm, same FFT library, same threads) and the FFT floor: the
step's d forward + d inverse real FFTs alone, with the library and buffers the step
uses (``backend.fft``: ducc0 when installed); the scipy.fft floor is printed beside it.
The figures are the ratios.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np
import scipy.fft as sfft

sys.path.insert(0, os.path.dirname(__file__))

from ibfsi import backend  # noqa: E402
from ibfsi.fluid import initial  # noqa: E402
from ibfsi.fluid.navier_stokes import NavierStokes  # noqa: E402
from ibfsi.grid import Grid  # noqa: E402
from numpy_reference import NumpyNavierStokes  # noqa: E402


def _best(fn, repeats, min_time=0.3):
    fn()
    times = []
    t_start = time.perf_counter()
    while len(times) < repeats or (time.perf_counter() - t_start < min_time and len(times) < 50):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def measure(cells, precision="f64", repeats=5, numpy_ref=True, threads=None, fft="auto"):
    backend.init("cpu", precision, threads=threads, fft=fft)
    workers = backend.fft_workers()
    g = Grid(cells, (1.0,) * len(cells))
    dt = 1e-3
    ns = NavierStokes(g, 1.0, 1e-3)
    st = ns.new_state()
    ns.set_velocity(st, initial.random_field(g, 1.0, seed=1))
    u0 = st.u.copy()
    ns.step(st, dt)
    ns.timings = {"convection": 0.0, "fourier": 0.0}
    count = [0]

    def taichi_step():
        ns.step(st, dt)
        count[0] += 1

    t_step = _best(taichi_step, repeats)
    brk = {k: v / count[0] for k, v in ns.timings.items()}
    x = st.u.copy()
    axes = tuple(range(1, g.dim + 1))

    xbuf = np.empty_like(x)

    def ffts():  # exactly the step's transforms: into its buffers, inverse over its input
        ns.fourier.inverse(ns.fourier.forward(x, ns._sh), xbuf, overwrite_input=True)

    def ffts_scipy():
        sfft.irfftn(sfft.rfftn(x, axes=axes, workers=workers), s=g.cells, axes=axes, workers=workers)

    t_fft = _best(ffts, repeats)
    t_fft_scipy = _best(ffts_scipy, repeats) if backend.fft_library() != "scipy" else t_fft
    out = {"cells": "x".join(map(str, cells)), "precision": precision, "fft": backend.fft_library(),
           "step_s": t_step,
           "cell_updates_per_s": g.n_cells / t_step, "convection_s": brk["convection"],
           "fourier_s": brk["fourier"], "other_s": max(0.0, t_step - brk["convection"] - brk["fourier"]),
           "fft_floor_s": t_fft, "step_over_fft": t_step / t_fft, "fft_floor_scipy_s": t_fft_scipy}
    if numpy_ref:
        ref = NumpyNavierStokes(g.cells, g.length, 1.0, 1e-3, workers=workers,
                                library=backend.fft_library())
        ur = u0.astype(st.u.dtype)
        ref.step(ur, dt)
        t_np = _best(lambda: ref.step(ur, dt), max(2, repeats // 2), min_time=0.0)
        out["numpy_step_s"] = t_np
        out["taichi_speedup"] = t_np / t_step
    return out


def print_table(rows):
    hdr = f"{'grid':>12} {'prec':>4} {'fft':>5} {'step ms':>9} {'Mcell/s':>8} {'conv ms':>8} " \
          f"{'fft-solve ms':>12} {'FFT floor ms':>12} {'(scipy)':>8} {'step/FFT':>8} {'NumPy ms':>9} {'speed-up':>8}"
    print(hdr)
    for r in rows:
        print(f"{r['cells']:>12} {r['precision']:>4} {r['fft']:>5} {r['step_s'] * 1e3:9.2f} "
              f"{r['cell_updates_per_s'] / 1e6:8.1f} "
              f"{r['convection_s'] * 1e3:8.2f} {r['fourier_s'] * 1e3:12.2f} {r['fft_floor_s'] * 1e3:12.2f} "
              f"{r['fft_floor_scipy_s'] * 1e3:8.2f} "
              f"{r['step_over_fft']:8.2f} {r.get('numpy_step_s', float('nan')) * 1e3:9.1f} "
              f"{r.get('taichi_speedup', float('nan')):8.2f}")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--grids", nargs="+", default=["256x256", "64x64x64", "128x128x128"])
    p.add_argument("--precision", nargs="+", default=["f64"])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--fft", default="auto", choices=backend.FFT_LIBRARIES)
    a = p.parse_args(argv)
    rows = []
    for prec in a.precision:
        for gs in a.grids:
            rows.append(measure(tuple(int(v) for v in gs.split("x")), prec, a.repeats, fft=a.fft))
    print(f"# fluid step on {os.cpu_count()} cores, {backend.fft_workers()} threads")
    print_table(rows)
    return rows


if __name__ == "__main__":
    main()
