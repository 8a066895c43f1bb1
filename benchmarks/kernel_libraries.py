"""Taichi vs Quadrants (``backend.kernels``), the same steps side by side in one run.

    python benchmarks/kernel_libraries.py [--rounds 2] [--json PATH] [--no-3d]

Each measurement runs in a fresh process per library (a process binds one kernel library,
``ibfsi.kernel_lib``), and the libraries alternate over ``--rounds`` rounds (taichi,
quadrants, taichi, quadrants, ...) so that a burst of load from other processes does not
land on one of them only; the best round of each is kept.  Measured per library:

* the launch cost of an empty kernel, and of one with 3 ndarray arguments (µs);
* the fluid step (AB2 + projection) at 256^2 and 64^3, f64, with launches per step;
* the whole 2D bell step (bell_turn_2d: fluid + IB + FE) at 256^2 and 512^2, in cell updates/s;
* the 3D bell step (bell_turn_3d at its default 64^3 grid) unless ``--no-3d``.

The figure is the ratio quadrants/taichi of each time (below 1: Quadrants is faster).
Needs the extra ``ibfsi[quadrants]``.
"""


import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(ROOT))

def worker(threads: int, with_3d: bool) -> None:
    """One library's measurements (this process binds the library of IBFSI_KERNELS)."""
    import time

    import numpy as np

    from ibfsi import backend, kernel_lib

    backend.init("cpu", "f64", threads)
    ti = kernel_lib.ti
    res = {"library": kernel_lib.bound(), "version": kernel_lib.version()}

    @ti.kernel
    def empty():
        pass

    @ti.kernel
    def three(a: ti.types.ndarray(), b: ti.types.ndarray(), c: ti.types.ndarray()):
        a[0] = b[0] + c[0]

    a, b, c = (np.zeros(4) for _ in range(3))

    def per_call(fn, n=2000):
        fn()
        ti.sync()
        best = 1e9
        for _ in range(3):
            t0 = time.perf_counter()
            for _ in range(n):
                fn()
            ti.sync()
            best = min(best, (time.perf_counter() - t0) / n)
        return best
    res["launch_empty_us"] = per_call(empty) * 1e6
    res["launch_3_ndarrays_us"] = per_call(lambda: three(a, b, c)) * 1e6

    from fluid_step import measure
    from run import fluid_launches
    for cells in [(256, 256), (64, 64, 64)]:
        r = measure(cells, "f64", repeats=5, numpy_ref=False, threads=threads)
        key = "fluid_" + "x".join(map(str, cells))
        res[key + "_step_ms"] = r["step_s"] * 1e3
        res[key + "_launches"] = fluid_launches(cells)

    from run import case_throughput
    cases = [("bell_256x256", "bell_turn_2d", {}, 40),
             ("bell_512x512", "bell_turn_2d", {"grid.cells": [512, 512], "time.dt": 2.5e-4}, 20)]
    if with_3d:
        cases.append(("bell_64x64x64", "bell_turn_3d", {}, 5))
    for key, case, ov, steps in cases:
        ov = dict(ov, **{"backend.threads": threads})
        r = case_throughput(case, steps, ov)
        n = 1
        for v in r["cells"]:
            n *= v
        res[key + "_step_ms"] = r["step_s"] * 1e3
        res[key + "_cell_updates_per_s"] = n / r["step_s"]
        res[key + "_launches"] = r["launches_per_step"]
    print("RESULT " + json.dumps(res))


LIBS = ("taichi", "quadrants")


def run_one(lib: str, threads: int, with_3d: bool) -> dict:
    env = dict(os.environ, IBFSI_KERNELS=lib)
    cmd = [sys.executable, __file__, "--worker", "--threads", str(threads)] + ([] if with_3d else ["--no-3d"])
    out = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if out.returncode != 0:
        raise SystemExit(f"{lib} worker failed:\n{out.stderr[-3000:]}")
    line = [s for s in out.stdout.splitlines() if s.startswith("RESULT ")][-1]
    return json.loads(line[7:])


def best_of(rounds: list[dict]) -> dict:
    best = dict(rounds[0])
    for r in rounds[1:]:
        for k, v in r.items():
            if isinstance(v, float):
                best[k] = max(best[k], v) if k.endswith("_per_s") else min(best[k], v)
    return best


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--rounds", type=int, default=2)
    p.add_argument("--threads", type=int, default=0, help="0: all cores")
    p.add_argument("--no-3d", action="store_true")
    p.add_argument("--json")
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.worker:
        return worker(a.threads, not a.no_3d)
    import importlib.util

    if importlib.util.find_spec("quadrants") is None:
        raise SystemExit("needs Quadrants: pip install 'ibfsi[quadrants]'")
    runs = {lib: [] for lib in LIBS}
    for i in range(a.rounds):
        for lib in LIBS:
            print(f"round {i + 1}/{a.rounds}: {lib} ...", file=sys.stderr, flush=True)
            runs[lib].append(run_one(lib, a.threads, not a.no_3d))
    res = {lib: best_of(runs[lib]) for lib in LIBS}
    t, q = res["taichi"], res["quadrants"]
    print(f"# kernel libraries on {os.cpu_count()} cores, f64, best of {a.rounds} alternating rounds: "
          f"taichi {t['version']} vs quadrants {q['version']}")
    print(f"{'measure':<34} {'taichi':>12} {'quadrants':>12} {'q/t':>7}")
    for k, v in t.items():
        if not isinstance(v, float):
            continue
        ratio = (v / q[k]) if k.endswith("_per_s") else (q[k] / v)  # time ratio either way
        fmt = "{:12.3e}" if k.endswith("_per_s") else "{:12.2f}"
        print(f"{k:<34} {fmt.format(v)} {fmt.format(q[k])} {ratio:7.2f}")
    print("(q/t: Quadrants' time over Taichi's; below 1 Quadrants is faster)")
    if a.json:
        Path(a.json).write_text(json.dumps({"taichi": t, "quadrants": q, "rounds": runs}, indent=1))


if __name__ == "__main__":
    main()
