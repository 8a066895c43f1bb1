"""The implicit coupling's refresh: explicit inverse against Cholesky factor, side by side in one run.

    python benchmarks/coupling_refresh.py [--rows 6957] [--case cases/robots/de_jelly_swim.toml]
                                          [--threads 1] [--steps 20] [--json PATH]

When the markers of a moving structure have moved ``mobility_refresh`` h, the coupling
(:mod:`ibfsi.coupling.penalty`) sets up ``G = A^(-1)``, ``A = 1/k + dt/2 (Mob + eps I)``, and
then applies it twice a step (the ties' load and force).  Two ways, timed here on the same A:

* ``inverse``: LAPACK dpotrf + dpotri (the explicit inverse, ``n^3`` flops), then a dense
  matrix-vector product per use (``spd_inverse``; what held bodies use, set up once);
* ``factor``: dpotrf alone (``n^3 / 3``), then dpotrs per use, two triangular solves
  (:class:`ibfsi.coupling.penalty.SPDSolve`; what moving structures use).

Printed: each one's set-up time and per-step time (two products) and the tie stiffness
``P^T G P`` with ``--columns`` columns, their ratios, the break-even refresh interval (steps
between refreshes above which the inverse would pay for itself), and the two's agreement.
A is a random SPD matrix of ``--rows`` rows (default the DE jellyfish's 2,319 markers x 3) with
a spectrum like a mobility's, or with ``--case`` the real one of that case at its start (its
mobility computed first, which takes a while).  BLAS threads: ``--threads``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np


def spd_matrix(case: str | None, rows: int) -> tuple[np.ndarray, int]:
    if case:
        from ibfsi import backend
        from ibfsi.build import build_model
        from ibfsi.io.case import load_case

        backend.init("cpu", "f64", threads=1)
        pc = build_model(load_case(case, {"output.rerun": False})).ib
        return pc.ties_matrix(pc.mobility(pc.X, pc.dt_built), pc.dt_built), pc.P.shape[1]
    rng = np.random.default_rng(0)
    B = rng.standard_normal((rows, 200)) / np.sqrt(200)
    return B @ B.T + 1e-3 * np.eye(rows), 456


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=6957)
    ap.add_argument("--case")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--columns", type=int, default=None, help="columns of P (default: the case's, or 456)")
    ap.add_argument("--json", type=Path)
    a = ap.parse_args()
    from threadpoolctl import threadpool_limits

    from ibfsi.coupling.penalty import SPDSolve, spd_inverse

    A, ncol = spd_matrix(a.case, a.rows)
    ncol = a.columns or ncol
    n = len(A)
    rng = np.random.default_rng(1)
    x = rng.standard_normal(n)
    P = rng.standard_normal((n, ncol))
    out = {"rows": n, "columns": ncol, "threads": a.threads}
    with threadpool_limits(a.threads, user_api="blas"):
        for name, make in (("inverse", lambda M: spd_inverse(M, overwrite=True)), ("factor", SPDSolve)):
            M = A.copy()
            t0 = time.perf_counter()
            G = make(M)
            setup = time.perf_counter() - t0
            t0 = time.perf_counter()
            for _ in range(a.steps):
                y = G @ x
                y = G @ x
            step = (time.perf_counter() - t0) / a.steps
            t0 = time.perf_counter()
            K = P.T @ (G @ P)
            tie = time.perf_counter() - t0
            out[name] = {"setup_s": setup, "step_s": step, "tie_stiffness_s": tie}
            out[name + "_y"], out[name + "_K"] = y, K
    yi, yf = out.pop("inverse_y"), out.pop("factor_y")
    Ki, Kf = out.pop("inverse_K"), out.pop("factor_K")
    out["agreement_product"] = float(np.abs(yi - yf).max() / np.abs(yi).max())
    out["agreement_tie_stiffness"] = float(np.abs(Ki - Kf).max() / np.abs(Ki).max())
    inv, fac = out["inverse"], out["factor"]
    refresh_i = inv["setup_s"] + inv["tie_stiffness_s"]
    refresh_f = fac["setup_s"] + fac["tie_stiffness_s"]
    extra = fac["step_s"] - inv["step_s"]
    out["refresh_ratio_factor_over_inverse"] = refresh_f / refresh_i
    out["step_ratio_factor_over_inverse"] = fac["step_s"] / inv["step_s"]
    out["break_even_steps"] = (refresh_i - refresh_f) / extra if extra > 0 else float("inf")
    print(f"G = A^-1 of {n} rows, P with {ncol} columns, {a.threads} BLAS thread(s)")
    print(f"{'':10s} {'set-up (s)':>11s} {'P^T G P (s)':>12s} {'a step: 2 products (s)':>23s}")
    for name in ("inverse", "factor"):
        r = out[name]
        print(f"{name:10s} {r['setup_s']:11.3f} {r['tie_stiffness_s']:12.3f} {r['step_s']:23.4f}")
    print(f"refresh (set-up + P^T G P), factor / inverse: {out['refresh_ratio_factor_over_inverse']:.3f}")
    print(f"a step's products, factor / inverse:          {out['step_ratio_factor_over_inverse']:.3f}")
    print(f"break-even: the factor is cheaper while refreshes come less than "
          f"{out['break_even_steps']:.0f} steps apart")
    print(f"agreement (relative, max): products {out['agreement_product']:.1e}, "
          f"P^T G P {out['agreement_tie_stiffness']:.1e}")
    if a.json:
        a.json.write_text(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
