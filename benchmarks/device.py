"""Device benchmark of the device-resident path (``backend.arrays = "torch"``), one run, side by side.

    python benchmarks/device.py [--arch cuda|cpu] [--quick] [--json PATH]

Measures, on the chosen arch (cuda by default: an NVIDIA GPU; ``--arch cpu`` runs the same
code on torch CPU tensors, for checking the script itself):

* the fluid step (Taylor-Green field, no body) at 128^3 and 256^3 in f32 and f64 (``--quick``:
  32^3 and 64^3): milliseconds per step after warm-up, and the device FFT floor measured the
  same way: the step's own d forward + d inverse real transforms (``torch.fft.rfftn`` /
  ``irfftn`` over the spatial axes of a (d, N, N, N) tensor) alone; their ratio;
* launches per step (``ibfsi.profiling``);
* ``bell_turn_3d`` at 64^3 on 8 cm and at 128^3 on a 16 cm box (the same bell and dx = r/16 in
  a box twice as wide), simulated seconds per wall-clock hour from a short run (``--quick``:
  64^3 only, fewer steps);
* peak device memory (``torch.cuda.max_memory_allocated``; on the CPU the process peak RSS).

Writes the JSON (``--json``) and prints a Markdown table.  Exits non-zero if a run fails.
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def _sync(arch):
    from ibfsi.kernel_lib import ti
    import torch

    ti.sync()
    if arch == "cuda":
        torch.cuda.synchronize()


def _timed(fn, arch, n):
    fn()                      # warm-up (kernel compilation, FFT plans)
    _sync(arch)
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    _sync(arch)
    return (time.perf_counter() - t0) / n


def fluid_step(arch, precision, n_cells, steps):
    import torch

    from ibfsi import backend
    from ibfsi.build import build_model
    from ibfsi.io.case import load_case
    from ibfsi.profiling import launches_per_step

    backend.init(arch, precision, 0, "auto", "torch", force=True)
    case = load_case(ROOT / "cases" / "taylor_green_3d.toml",
                     {"grid.cells": [n_cells] * 3, "time.allow_unstable_dt": True, "backend.arch": arch,
                      "backend.precision": precision, "backend.arrays": "torch"})
    m = build_model(case)
    dt = case.time.dt
    step_s = _timed(lambda: m.step(dt), arch, steps)
    launches = launches_per_step(lambda: m.step(dt)).total
    dtype = torch.float32 if precision == "f32" else torch.float64
    dev = backend.torch_device()
    u = torch.randn((3, n_cells, n_cells, n_cells), dtype=dtype, device=dev)

    def ffts():
        uh = torch.fft.rfftn(u, dim=(1, 2, 3))
        torch.fft.irfftn(uh, s=u.shape[1:], dim=(1, 2, 3))

    fft_s = _timed(ffts, arch, steps)
    return {"cells": n_cells, "precision": precision, "step_ms": 1e3 * step_s, "fft_floor_ms": 1e3 * fft_s,
            "step_over_fft": step_s / fft_s, "launches_per_step": int(launches)}


def bell_run(arch, cells, box, steps):
    from ibfsi import backend
    from ibfsi.build import build_model
    from ibfsi.io.case import load_case

    backend.init(arch, "f64", 0, "auto", "torch", force=True)
    ov = {"grid.cells": [cells] * 3, "grid.length": [box] * 3, "backend.arch": arch, "backend.arrays": "torch"}
    case = load_case(ROOT / "cases" / "bell_turn_3d.toml", ov)
    m = build_model(case)
    dt = case.time.dt
    s = _timed(lambda: m.step(dt), arch, steps)
    return {"cells": cells, "box_m": box, "dt": dt, "step_ms": 1e3 * s,
            "simulated_s_per_hour": 3600.0 * dt / s, "nodes": m.body.mesh.n_nodes}


def peak_memory_gb(arch):
    if arch == "cuda":
        import torch

        return torch.cuda.max_memory_allocated() / 1024 ** 3
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024 ** 2


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arch", default="cuda", choices=("cuda", "cpu"))
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    sizes = (32, 64) if a.quick else (128, 256)
    out = {"arch": a.arch, "fluid": [], "bell": []}
    for n in sizes:
        for prec in ("f32", "f64"):
            out["fluid"].append(fluid_step(a.arch, prec, n, 3 if a.quick else 10))
    for cells, box in ((64, 0.08),) if a.quick else ((64, 0.08), (128, 0.16)):
        out["bell"].append(bell_run(a.arch, cells, box, 2 if a.quick else 20))
    out["peak_memory_gb"] = peak_memory_gb(a.arch)
    print(f"| grid | prec | step ms | FFT floor ms | step/FFT | launches/step |  (arch {a.arch})")
    print("|---|---|---|---|---|---|")
    for r in out["fluid"]:
        print(f"| {r['cells']}^3 | {r['precision']} | {r['step_ms']:.2f} | {r['fft_floor_ms']:.2f} | "
              f"{r['step_over_fft']:.2f} | {r['launches_per_step']} |")
    for r in out["bell"]:
        print(f"bell_turn_3d {r['cells']}^3 on {r['box_m']:g} m ({r['nodes']} nodes): {r['step_ms']:.1f} ms/step, "
              f"{r['simulated_s_per_hour']:.1f} simulated s per wall hour")
    print(f"peak memory: {out['peak_memory_gb']:.2f} GB ({'device' if a.arch == 'cuda' else 'host RSS'})")
    if a.json:
        Path(a.json).write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
