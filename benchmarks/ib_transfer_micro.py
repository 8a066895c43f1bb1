"""Micro-benchmark: IB spreading and interpolation on a periodic 3D grid.

Times ``Transfer.spread`` and ``Transfer.interpolate`` (ibfsi.coupling.transfer) for
10^4, 10^5 and 10^6 points on a 128^3 grid and prints points per second for every
spreading method, for points in random order and sorted by cell ("cellsort", the best
case; the quadrature points of a mesh numbered element by element lie in between).
Spreading includes zeroing the 3 x 128^3 force array (the "zero f" row).  Last, a
bell-like shell of ~3e5 points at spacing h/2 in mesh order ("shell"), the realistic case.
The number to compare with the fluid step: one IB step does 1 spread and 2 interpolations
(explicit midpoint rule, NUMERICS.md sec. 3).

    python benchmarks/ib_transfer_micro.py [--arch cpu] [--precision f64] [--threads 2]
        [--cells 128] [--points 1e4 1e5 1e6] [--kernel ib4] [--repeat 3]

Timings are the best of ``--repeat`` interleaved rounds after one warm-up call (which
also compiles); on a shared machine compare numbers from the same run only.
"""

import argparse
import os
import time

import numpy as np

from ibfsi import backend
from ibfsi.grid import Grid


def best_times(ops, repeat: int, calls: int = 1) -> list[float]:
    """Best wall time of each op over ``repeat`` rounds (per call: the mean of ``calls``
    back-to-back calls, for ops of a few microseconds); the ops are interleaved within a
    round so that a burst of load from other processes does not hit one op only."""
    from ibfsi.kernel_lib import ti

    best = [np.inf] * len(ops)
    for fn in ops:  # warm-up (compiles)
        fn()
    ti.sync()
    for _ in range(repeat):
        for i, fn in enumerate(ops):
            t0 = time.perf_counter()
            for _ in range(calls):
                fn()
            ti.sync()
            best[i] = min(best[i], (time.perf_counter() - t0) / calls)
    return best


def shell_points(cells: int) -> np.ndarray:
    """A bell-like hemispherical shell (radius 0.3, 4 cells thick) in the unit box, points
    h/2 apart and numbered like a structured (polar, azimuth, thickness) mesh."""
    h = 1.0 / cells
    sp, R = h / 2, 0.3
    pts = []
    for t in np.arange(0.0, np.pi / 2, sp / R):
        nphi = max(1, int(2 * np.pi * R * np.sin(t) / sp))
        p, r = np.meshgrid(np.arange(nphi) * 2 * np.pi / nphi, np.arange(R, R + 4 * h, sp),
                           indexing="ij")
        z = np.broadcast_to(0.5 + r * np.cos(t), p.shape)
        pts.append(np.stack([0.5 + r * np.sin(t) * np.cos(p), 0.5 + r * np.sin(t) * np.sin(p), z],
                            axis=-1).reshape(-1, 3))
    return np.concatenate(pts)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--arch", default="cpu")
    p.add_argument("--precision", default="f64")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--cells", type=int, default=128)
    p.add_argument("--points", type=float, nargs="+", default=[1e4, 1e5, 1e6])
    p.add_argument("--kernel", default="ib4")
    p.add_argument("--methods", nargs="+", default=["colour", "sorted", "atomic"])
    p.add_argument("--repeat", type=int, default=3)
    args = p.parse_args(argv)

    backend.init(args.arch, args.precision, args.threads)
    from ibfsi.coupling.transfer import Transfer

    real = backend.real_dtype()
    grid = Grid((args.cells,) * 3, (1.0,) * 3)
    rng = np.random.default_rng(0)
    u = rng.standard_normal(grid.vector_shape).astype(real)
    f = np.zeros(grid.vector_shape, real)
    print(f"# {args.arch} {args.precision} threads={args.threads} grid={args.cells}^3 "
          f"kernel={args.kernel}; Mpoints/s (time per call); load average "
          f"{os.getloadavg()[0]:.2f}")
    print(f"{'points':>9} {'order':>8} {'op':>22} {'Mpts/s':>8} {'ms':>9}")
    transfers = {m: Transfer(grid, args.kernel, method=m) for m in args.methods}
    interp = {"interp sorted": Transfer(grid, args.kernel, sort_interp=True),
              "interp unsorted": Transfer(grid, args.kernel, sort_interp=False)}
    shell = shell_points(args.cells).astype(real)
    for npts in [int(v) for v in args.points] + [len(shell)]:
        is_shell = npts == len(shell) and npts not in [int(v) for v in args.points]
        X = shell if is_shell else rng.uniform(0.0, 1.0, (npts, 3)).astype(real)
        F = rng.standard_normal((npts, 3)).astype(real)
        out = np.empty_like(X)
        cell = np.floor(X * args.cells).astype(np.int64)
        coherent = X[np.argsort((cell[:, 0] * args.cells + cell[:, 1]) * args.cells + cell[:, 2])]
        orders = ((("shell", X),) if is_shell else
                  (("random", X), ("cellsort", np.ascontiguousarray(coherent))))
        rows = []
        for order, Xo in orders:
            rows += [(order, f"spread {m}", lambda T=T, Xo=Xo: T.spread(F, Xo, f))
                     for m, T in transfers.items()]
            rows += [(order, name, lambda T=T, Xo=Xo: T.interpolate(u, Xo, out))
                     for name, T in interp.items()]
        rows.append(("-", "zero f", lambda: f.fill(0.0)))
        times = best_times([r[2] for r in rows], args.repeat)
        for (order, name, _), t in zip(rows, times):
            rate = "-" if order == "-" else f"{npts / t / 1e6:.2f}"
            print(f"{npts:>9} {order:>8} {name:>22} {rate:>8} {t * 1e3:>9.2f}", flush=True)


if __name__ == "__main__":
    main()
