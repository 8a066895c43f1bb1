"""The ibfsi benchmark suite: one command, ratios measured side by side in one run.

    python benchmarks/run.py [--quick] [--json PATH] [--no-3d-bell]

Measures, on this machine, in this run:
* the fluid step (2D 256^2/512^2, 3D 64^3/96^3/128^3; f64 and f32): seconds per
  step, cell updates per second, breakdown (stencil kernel, Fourier solve, rest);
  the same step in plain NumPy (same algorithm, same FFT library): speed-up;
  the FFT floor (the step's d forward + d inverse real FFTs alone, with the library the
  step uses: ducc0 when installed; the scipy.fft floor beside it): step/FFT;
  the memory-bandwidth bound (an estimate of the bytes the step must move,
  11 vector fields, over the copy bandwidth measured now): step/bandwidth-bound;
* the IB part (elastic forces + spreading + two interpolations) of the 3D bell at
  ~1e4, ~7e4 (and ~5e5 unless --quick) nodes on a 128^3 grid and of the 2D section,
  in points per second, beside the fluid step of the same grid;
* whole-case throughput: simulated seconds per wall-clock hour for bell_turn_2d and
  bell_turn_3d at their default grids (and the 2D section on 512^2: fluid + IB
  cell updates per second), each in a fresh process, with its peak memory (RSS).

``--quick`` (CI): 2D 128^2/256^2, 3D 32^3/64^3, a short 2D bell run; it exits
non-zero only if a same-run ratio regresses past a generous bound (step/FFT floor
above 12 where that floor is at least 0.5 ms, or the Taichi step under half the speed of the NumPy one), never on an
absolute time.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))

from fluid_step import measure, print_table  # noqa: E402

# generous: a shared CI machine can halve either ratio; these catch a real regression
# (e.g. a kernel that falls back to serial or to a per-step copy), not noise
BOUNDS = {"step_over_fft_max": 12.0, "taichi_speedup_min": 0.5,
          # below this FFT floor the step is launch-bound (a launch costs ~0.1-0.15 ms on this
          # CPU), so step/FFT measures launch overhead, not a regression: printed, not checked
          "fft_floor_checked_min_s": 0.5e-3}


def copy_bandwidth(nbytes=256 * 2 ** 20, repeats=5) -> float:
    """Bytes/s of a large array copy (read + write), the streaming bandwidth of this machine."""
    a = np.ones(nbytes // 8)
    b = np.empty_like(a)
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        np.copyto(b, a)
        best = min(best, time.perf_counter() - t0)
    return 2 * nbytes / best


def step_bytes(cells, itemsize) -> float:
    """Bytes one fluid step must move at least: the stencil pass reads u, f, N_old and writes
    s, N_old (5 fields); the forward FFT reads s and writes s^ (2); the Stokes kernel reads and
    writes s^ (2); the inverse FFT reads s^ and writes u (2): 11 vector fields."""
    return 11 * len(cells) * float(np.prod(cells)) * itemsize


CASE_SCRIPT = r'''
import json, sys, time
sys.path.insert(0, {root!r})
from ibfsi import backend
from ibfsi.io.case import load_case
from ibfsi.build import build_model
from ibfsi.profiling import launches_per_step
case = load_case({case!r}, {overrides!r})
backend.init("cpu", case["backend.precision"], case["backend.threads"])
t0 = time.perf_counter()
m = build_model(case)
build = time.perf_counter() - t0
dt = case["time.dt"]
for _ in range(3):
    m.step(dt)
n = {steps}
t0 = time.perf_counter()
for _ in range(n):
    m.step(dt)
wall = (time.perf_counter() - t0) / n
launches = launches_per_step(lambda: m.step(dt)).total
# peak RSS of this process: VmHWM (ru_maxrss would include the parent's high-water mark,
# which Linux carries across fork + exec)
rss = [int(l.split()[1]) * 1024 for l in open("/proc/self/status") if l.startswith("VmHWM")][0]
print(json.dumps({{"step_s": wall, "dt": dt, "sim_s_per_hour": dt / wall * 3600, "peak_rss_bytes": rss,
                  "build_s": build, "launches_per_step": launches, "cells": list(m.grid.cells), "n_nodes": m.body.mesh.n_nodes,
                  "n_points": m.body.transfer.n_points}}))
'''


def case_throughput(case, steps, overrides=None):
    code = CASE_SCRIPT.format(root=str(HERE.parent), case=str(HERE.parent / "cases" / f"{case}.toml"),
                              overrides=overrides or {}, steps=steps)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def fluid_launches(cells) -> float:
    """Taichi kernel launches per (AB2) fluid step on ``cells`` (ibfsi.profiling)."""
    from ibfsi.fluid.navier_stokes import NavierStokes
    from ibfsi.grid import Grid
    from ibfsi.profiling import launches_per_step

    ns = NavierStokes(Grid(cells, (1.0,) * len(cells)), 1.0, 1e-3)
    st = ns.new_state()
    ns.step(st, 1e-3)
    return launches_per_step(lambda: ns.step(st, 1e-3)).total


def ib_part(grid_cells, bell_h_list, repeats=3):
    """Force + spread + 2 interpolations of the bell on a periodic grid: the 3D bell in a 0.16 m
    box (``grid_cells`` of length 3) or the 2D section in the bell_turn_2d box (length 2)."""
    from ibfsi import backend
    from ibfsi.bodies import bell, section
    from ibfsi.coupling.points import TransferPoints
    from ibfsi.grid import Grid
    from ibfsi.solid.fem import ElasticForces
    from ibfsi.solid.materials import NeoHookean

    backend.init("cpu", "f64")
    L = 0.16
    d = len(grid_cells)
    g = Grid(grid_cells, (L,) * d)
    rows = []
    for h in bell_h_list:
        if d == 3:
            mesh = bell.bell_3d(h=h, center=(L / 2, L / 2, L / 2 - 0.006))
        else:
            mesh = section.bell_section(h=h, center=(L / 2, L / 2))
        forces = ElasticForces(mesh, NeoHookean(100.0, 200.0), mesh.body_data.fibres)
        tp = TransferPoints(g, mesh.points, mesh.cells, mode="nodal", volumes=mesh.volumes)
        x = mesh.points.copy()
        F = forces.zeros()
        U = np.zeros_like(F)
        u = np.random.default_rng(0).normal(size=g.vector_shape) * 1e-3
        f = np.zeros(g.vector_shape)
        T = np.full(mesh.n_elements, 100.0)

        def one():
            tp.grid_to_nodes(u, x, U)
            forces.nodal_forces(x, T, F)
            tp.nodes_to_grid(F, x, f)
            tp.grid_to_nodes(u, x, U)

        one()
        t0 = time.perf_counter()
        for _ in range(repeats):
            one()
        t = (time.perf_counter() - t0) / repeats
        rows.append({"n_points": mesh.n_nodes, "n_elements": mesh.n_elements, "ib_s": t,
                     "points_per_s": mesh.n_nodes / t})
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true")
    p.add_argument("--json", help="write the results here")
    p.add_argument("--no-3d-bell", action="store_true", help="skip the 3D whole-case throughput")
    a = p.parse_args(argv)
    res = {"machine": {"cpu_count": os.cpu_count(), "platform": platform.platform(),
                       "processor": platform.processor(), "python": platform.python_version()},
           "quick": a.quick}
    bw = copy_bandwidth(64 * 2 ** 20 if a.quick else 256 * 2 ** 20)
    res["copy_bandwidth_GBps"] = bw / 1e9
    grids = ["128x128", "256x256", "32x32x32", "64x64x64"] if a.quick else \
        ["256x256", "512x512", "64x64x64", "96x96x96", "128x128x128"]
    precisions = ["f64"] if a.quick else ["f64", "f32"]
    rows = []
    for prec in precisions:
        for gs in grids:
            cells = tuple(int(v) for v in gs.split("x"))
            r = measure(cells, prec, repeats=3 if a.quick else 5)
            r["launches_per_step"] = fluid_launches(cells)
            itemsize = 8 if prec == "f64" else 4
            r["bandwidth_bound_s"] = step_bytes(cells, itemsize) / bw
            r["step_over_bandwidth"] = r["step_s"] / r["bandwidth_bound_s"]
            rows.append(r)
            key = f"fluid_{len(cells)}d_{cells[0]}" + ("" if prec == "f64" else "_f32")
            res[f"{key}_step_s"] = r["step_s"]
            res[f"{key}_numpy_step_s"] = r.get("numpy_step_s")
            res[f"{key}_fft_floor_s"] = r["fft_floor_s"]
            res[f"{key}_fft_floor_scipy_s"] = r["fft_floor_scipy_s"]
            res[f"{key}_bandwidth_bound_s"] = r["bandwidth_bound_s"]
            res[f"{key}_cell_updates_per_s"] = r["cell_updates_per_s"]
            res[f"{key}_launches_per_step"] = r["launches_per_step"]
    res["fluid"] = rows
    res["fft_library"] = rows[0]["fft"] if rows else None
    print(f"# ibfsi benchmarks on {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
          f"copy bandwidth {bw / 1e9:.1f} GB/s")
    print_table(rows)
    print(f"{'grid':>12} {'prec':>4} {'BW-bound ms':>11} {'step/BW':>8} {'launches/step':>13}")
    for r in rows:
        print(f"{r['cells']:>12} {r['precision']:>4} {r['bandwidth_bound_s'] * 1e3:11.2f} "
              f"{r['step_over_bandwidth']:8.2f} {r['launches_per_step']:13.0f}")

    # ---- IB part
    if not a.quick:
        hs = [0.02 / 16, 0.02 / 32, 0.02 / 64]
        ib = ib_part((128, 128, 128), hs)
        res["ib_3d_128"] = ib
        fl = res.get("fluid_3d_128_step_s")
        print("\n# IB part (forces + spread + 2 interpolations), 3D bell on 128^3, f64")
        print(f"{'points':>9} {'elements':>9} {'IB ms':>8} {'Mpoints/s':>10} {'fluid ms':>9} {'IB/fluid':>8}")
        for r in ib:
            print(f"{r['n_points']:>9} {r['n_elements']:>9} {r['ib_s'] * 1e3:8.1f} {r['points_per_s'] / 1e6:10.2f} "
                  f"{fl * 1e3:9.1f} {r['ib_s'] / fl:8.2f}")
        if len(ib) >= 2:
            n = np.array([r["n_points"] for r in ib], float)
            t = np.array([r["ib_s"] for r in ib])
            res["ib_scaling_exponent"] = float(np.polyfit(np.log(n), np.log(t), 1)[0])
        ib2 = ib_part((512, 512), [0.16 / 512 / 2], repeats=10)
        res["ib_2d_512"] = ib2
        fl2 = res.get("fluid_2d_512_step_s")
        print("\n# IB part, 2D bell section on 512^2 (bell_turn_2d box, nodal at dx/2), f64")
        for r in ib2:
            print(f"{r['n_points']:>9} {r['n_elements']:>9} {r['ib_s'] * 1e3:8.2f} {r['points_per_s'] / 1e6:10.2f} "
                  f"{fl2 * 1e3:9.2f} {r['ib_s'] / fl2:8.2f}")
        if "fluid_3d_64_step_s" in res and fl:
            res["fluid_scaling_exponent_64_128"] = float(np.log(fl / res["fluid_3d_64_step_s"]) / np.log(8.0))
            print(f"scaling: fluid 64^3 -> 128^3 time ratio {fl / res['fluid_3d_64_step_s']:.2f} "
                  f"(N^3 log N predicts {8 * np.log(128 ** 3) / np.log(64 ** 3):.2f}); "
                  f"IB time ~ points^{res.get('ib_scaling_exponent', float('nan')):.2f}")

    # ---- whole cases
    print("\n# whole-case throughput (fresh process each)")
    cases = [("bell_turn_2d", {}, 20 if a.quick else 100)]
    if not a.quick:
        cases.append(("bell_turn_2d", {"grid.cells": [512, 512], "time.dt": 2.5e-4}, 50))
        if not a.no_3d_bell:
            cases.append(("bell_turn_3d", {}, 10))
            # the same bell and dx in a box twice as wide (fewer periodic-image effects)
            cases.append(("bell_turn_3d", {"grid.cells": [128, 128, 128], "grid.length": [0.16, 0.16, 0.16]}, 3))
    res["cases"] = []
    for name, ov, steps in cases:
        r = case_throughput(name, steps, ov)
        r.update(case=name, overrides=ov)
        r["cell_updates_per_s"] = float(np.prod(r["cells"])) / r["step_s"]
        res["cases"].append(r)
        tag = "x".join(map(str, r["cells"]))
        print(f"{name:>14} {tag:>12}: {r['step_s'] * 1e3:8.1f} ms/step, {r['sim_s_per_hour']:8.2f} simulated s per "
              f"wall hour, {r['cell_updates_per_s']:.3g} cell updates/s, peak RSS {r['peak_rss_bytes'] / 2 ** 30:.2f} GiB, "
              f"{r['n_nodes']} nodes, {r['launches_per_step']:.0f} launches/step")
        res[f"{name}_{tag}_launches_per_step"] = r["launches_per_step"]
        if not ov:
            res[f"{name}_sim_s_per_hour"] = r["sim_s_per_hour"]
            res[f"{name}_peak_rss_bytes"] = r["peak_rss_bytes"]
        elif ov.get("grid.cells") == [512, 512]:
            res["bell_turn_2d_512_cell_updates_per_s"] = r["cell_updates_per_s"]
        elif ov.get("grid.cells") == [128, 128, 128]:
            res["bell_turn_3d_128_peak_rss_bytes"] = r["peak_rss_bytes"]

    # ---- regression check (ratios only)
    failures = []
    for r in rows:
        if (r["step_over_fft"] > BOUNDS["step_over_fft_max"]
                and r["fft_floor_s"] >= BOUNDS["fft_floor_checked_min_s"]):
            failures.append(f"{r['cells']} {r['precision']}: step/FFT floor {r['step_over_fft']:.2f} > "
                            f"{BOUNDS['step_over_fft_max']}")
        if r.get("taichi_speedup", np.inf) < BOUNDS["taichi_speedup_min"]:
            failures.append(f"{r['cells']} {r['precision']}: Taichi/NumPy speed-up {r['taichi_speedup']:.2f} < "
                            f"{BOUNDS['taichi_speedup_min']}")
    res["failures"] = failures
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=2, default=float) + "\n")
        print(f"\nwrote {a.json}")
    if failures:
        print("REGRESSION:\n  " + "\n  ".join(failures), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
