"""Micro-benchmark: IB spreading and interpolation on a periodic 3D grid.

Times ``Transfer.spread`` and ``Transfer.interpolate`` (ibfsi.coupling.transfer) for
10^4, 10^5 and 10^6 points on a 128^3 grid and prints points per second for every
spreading method, for points in random order and in a spatially coherent order (sorted by
cell, as the quadrature points of a mesh numbered element by element roughly are).
The number to compare with the fluid step: one IB step does 1 spread and 2 interpolations
(explicit midpoint rule, NUMERICS.md sec. 3).

    python benchmarks/ib_transfer_micro.py [--arch cpu] [--precision f64] [--threads 2]
        [--cells 128] [--points 1e4 1e5 1e6] [--kernel ib4] [--repeat 3]

Timings are the best of ``--repeat`` calls after one warm-up call (which also compiles).
"""

import argparse
import time

import numpy as np

from ibfsi import backend
from ibfsi.grid import Grid


def best_time(fn, repeat: int) -> float:
    import taichi as ti

    fn()
    ti.sync()
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ti.sync()
        best = min(best, time.perf_counter() - t0)
    return best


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
          f"kernel={args.kernel}; Mpoints/s (time per call)")
    print(f"{'points':>9} {'order':>8} {'op':>22} {'Mpts/s':>8} {'ms':>9}")
    transfers = {m: Transfer(grid, args.kernel, method=m) for m in args.methods}
    interp = {"interp sorted": Transfer(grid, args.kernel, sort_interp=True),
              "interp unsorted": Transfer(grid, args.kernel, sort_interp=False)}
    for npts in (int(v) for v in args.points):
        X = rng.uniform(0.0, 1.0, (npts, 3)).astype(real)
        F = rng.standard_normal((npts, 3)).astype(real)
        out = np.empty_like(X)
        cell = np.floor(X * args.cells).astype(np.int64)
        coherent = X[np.argsort((cell[:, 0] * args.cells + cell[:, 1]) * args.cells + cell[:, 2])]
        for order, Xo in (("random", X), ("coherent", np.ascontiguousarray(coherent))):
            rows = [(f"spread {m}", lambda T=T: T.spread(F, Xo, f)) for m, T in transfers.items()]
            rows += [(name, lambda T=T: T.interpolate(u, Xo, out)) for name, T in interp.items()]
            for name, fn in rows:
                t = best_time(fn, args.repeat)
                print(f"{npts:>9} {order:>8} {name:>22} {npts / t / 1e6:>8.2f} {t * 1e3:>9.2f}",
                      flush=True)


if __name__ == "__main__":
    main()
