"""Cost of the axisymmetric bell: one 2 s cycle at dx = r/64, timed (issue 34: under 10 minutes on 2 cores).

    python benchmarks/axisymmetric_cycle.py [--cells 128 256] [--dt 2.5e-4] [--t-end 2.0] [--threads 2]

Runs ``cases/bell_swim_axisymmetric.toml`` at the given grid for ``--t-end`` simulated seconds
in a fresh ``ibfsi run`` process (compile included, outputs as shipped but no rerun recording and
no figures) and prints, measured side by side in this run:

* the wall time of the run and its ratio to the 600 s target (below 1: within it);
* the fluid step alone on the same grid (``AxisymmetricNavierStokes.step``, 50 steps after 5 of
  warm-up) and the Cartesian 2D fluid step on a grid of as many cells, both in this process: the
  axisymmetric step's cost per cell against the periodic solver's (its banded solve per
  z-wavenumber against the Cartesian diagonal Fourier solve);
* the fluid's share of the whole run's step (the rest is the body: forces, spreading,
  interpolation, and the outputs).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
CASE = HERE.parent / "cases" / "bell_swim_axisymmetric.toml"


def fluid_step_seconds(cells, threads: int, axisymmetric: bool, steps: int = 50) -> float:
    import numpy as np

    from ibfsi.grid import Grid

    if axisymmetric:
        from ibfsi.fluid.axisymmetric import AxisymmetricNavierStokes as NS
        g = Grid(cells, (0.04, 0.08), geometry="axisymmetric")
    else:
        from ibfsi.fluid.navier_stokes import NavierStokes as NS
        g = Grid(cells, (0.04, 0.08))
    ns = NS(g, 1000.0, 1e-3)
    st = ns.new_state()
    ns.set_velocity(st, 1e-3 * np.random.default_rng(0).standard_normal(g.vector_shape))
    for _ in range(5):
        ns.step(st, 2.5e-4)
    t0 = time.perf_counter()
    for _ in range(steps):
        ns.step(st, 2.5e-4)
    return (time.perf_counter() - t0) / steps


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, nargs=2, default=[128, 256])
    ap.add_argument("--dt", type=float, default=2.5e-4)
    ap.add_argument("--t-end", type=float, default=2.0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--json", type=Path)
    a = ap.parse_args()
    nr, nz = a.cells
    r = 0.02
    print(f"axisymmetric bell, {nr} x {nz} cells (dx = r/{nr * r / 0.04:.0f}), dt = {a.dt:g} s, "
          f"t_end = {a.t_end:g} s, {a.threads} threads")
    with tempfile.TemporaryDirectory() as d:
        env = dict(os.environ, IBFSI_FIGURES="0")
        cmd = [sys.executable, "-m", "ibfsi.cli", "run", str(CASE), "--out", str(Path(d) / "run"),
               "--quiet", "--threads", str(a.threads),
               "--set", f"grid.cells=[{nr},{nz}]", "--set", f"time.dt={a.dt}",
               "--set", f"time.t_end={a.t_end}", "--set", "activation.cycles=1",
               "--set", "output.rerun=false"]
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
        wall = time.perf_counter() - t0
        summary = json.loads((Path(d) / "run" / "summary.json").read_text())
    steps = summary["steps"]
    from ibfsi import backend

    backend.init("cpu", "f64", threads=a.threads)
    axi = fluid_step_seconds((nr, nz), a.threads, True)
    cart = fluid_step_seconds((nr, nz), a.threads, False)
    per_step = summary["wall_seconds"] / steps
    out = {"cells": [nr, nz], "dt": a.dt, "t_end": a.t_end, "steps": steps, "run_wall_s": wall,
           "target_ratio": wall / 600.0, "per_step_s": per_step, "fluid_step_axisymmetric_s": axi,
           "fluid_step_cartesian_2d_s": cart, "axisymmetric_over_cartesian": axi / cart,
           "fluid_share": axi / per_step,
           "swim_distance_axial": summary.get("swim_distance_axial"), "min_J": summary.get("min_J")}
    print(f"  whole run (fresh process, compile included): {wall:.1f} s for {steps} steps "
          f"= {wall / 600:.2f} x the 600 s target")
    print(f"  per step in the run {1e3 * per_step:.2f} ms; the fluid step alone {1e3 * axi:.2f} ms "
          f"({100 * axi / per_step:.0f} % of it)")
    print(f"  fluid step per cell: axisymmetric {1e9 * axi / (nr * nz):.0f} ns, Cartesian 2D "
          f"{1e9 * cart / (nr * nz):.0f} ns on as many cells: ratio {axi / cart:.2f}")
    if a.json:
        a.json.write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
