"""The memory estimate (``ibfsi.memory``) against the measured peak RSS, side by side.

    python benchmarks/memory.py [--quick]

Runs each case for a few steps in a fresh process (``ibfsi run``, one thread) and reads
the child's peak resident set size (``wait4`` rusage ``ru_maxrss``); prints the estimate,
the measurement and their ratio, and exits non-zero if any ratio leaves [0.75, 1.25]
(issue 16: "within 25 %").  The process baseline (interpreter + NumPy + SciPy + Taichi
runtime) is measured first with a 16^2 fluid-only run, and printed beside
``ibfsi.memory.PROCESS_BASELINE``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ibfsi import memory  # noqa: E402
from ibfsi.io.case import load_case  # noqa: E402

SIZES = [  # (case, overrides)
    ("taylor_green_3d", {"grid.cells": [64, 64, 64]}),
    ("taylor_green_3d", {"grid.cells": [96, 96, 96]}),
    ("taylor_green_3d", {"grid.cells": [128, 128, 128]}),
    ("bell_turn_3d", {}),
    ("taylor_green_3d", {"grid.cells": [64, 64, 64], "backend.precision": "f32"}),
    ("taylor_green_3d", {"grid.cells": [128, 128, 128], "backend.precision": "f32"}),
    ("bell_turn_3d", {"backend.precision": "f32"}),
    ("robots/de_fish_swim", {}),           # a rod on a plate core (issue 37)
    ("robots/piezo_jelly_swim", {}),       # three arms on a sphere core
    ("robots/de_jelly_swim", {}),          # eight pinned fins and the diaphragm's linkage
]
ROBOTS = SIZES[-3:]
QUICK = [SIZES[0], SIZES[1], ("bell_swim_2d", {})]


def peak_rss(case: str, overrides: dict) -> float:
    """Peak RSS (bytes) of ``ibfsi run`` for 3 steps of the case."""
    c = load_case(ROOT / "cases" / f"{case}.toml", overrides)
    ov = dict(overrides, **{"time.t_end": 3 * c.time.dt, "output.diagnostics_every": c.time.dt,
                            "output.mesh_every": 0.0, "backend.threads": 1, "backend.memory_limit_gb": 0})
    args = []
    for k, v in ov.items():
        args += ["--set", f"{k}={json.dumps(v)}"]
    with tempfile.TemporaryDirectory() as tmp:
        proc = subprocess.Popen([sys.executable, "-m", "ibfsi.cli", "run", str(ROOT / "cases" / f"{case}.toml"),
                                 "--out", str(Path(tmp) / "run"), "--quiet", *args],
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        _, status, usage = os.wait4(proc.pid, 0)
        if os.waitstatus_to_exitcode(status) != 0:
            raise RuntimeError(f"{case} {overrides}: the run failed: {proc.stderr.read().decode()[-500:]}")
    return usage.ru_maxrss * 1024.0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--robots", action="store_true", help="only the cored robots (issue 37)")
    args = ap.parse_args(argv)
    GB = memory.GB
    base = peak_rss("taylor_green_2d", {"grid.cells": [16, 16], "output.rerun": False})
    with_rr = peak_rss("taylor_green_2d", {"grid.cells": [16, 16], "output.rerun": True})
    print(f"process baseline: measured {base / GB:.3f} GB (16^2 fluid-only run, no recording), "
          f"{with_rr / GB:.3f} GB with the rerun recorder; PROCESS_BASELINE = "
          f"{memory.PROCESS_BASELINE / GB:.3f} GB, + RERUN_SDK = {memory.RERUN_SDK / GB:.3f} GB")
    print(f"{'case':<24} {'cells':<14} {'estimate GB':>12} {'measured GB':>12} {'ratio':>7}")
    ok = True
    for case, ov in (QUICK if args.quick else ROBOTS if args.robots else SIZES):
        c = load_case(ROOT / "cases" / f"{case}.toml", ov)
        est = memory.estimate(c)["total"]
        meas = peak_rss(case, ov)
        ratio = est / meas
        ok &= 0.75 <= ratio <= 1.25
        cells = "x".join(map(str, c.grid.cells)) + (" f32" if c.backend.precision == "f32" else "")
        print(f"{case:<24} {cells:<14} {est / GB:>12.3f} {meas / GB:>12.3f} {ratio:>7.2f}")
    print("all within 25 %" if ok else "SOME ESTIMATES ARE OFF BY MORE THAN 25 %")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
