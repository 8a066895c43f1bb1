"""Each arm's state at a run's last checkpoint: a symmetry check of the robots with arms (issue 37).

    python tools/arm_tips.py RUN_DIR [RUN_DIR ...]

For a structure with ``arms`` (N copies of the rod turned about ``core_axis``), prints for each
arm k, from the run's ``checkpoint.npz`` (the state at its time ``t``): the tip's displacement
from its reference along the arm's own normal and axis (in the arm's frame, from the carried
root), and the tangent's turn at the root (a pinned root turns; a clamped one stays 0).  Arms that the
model makes alike but that the Cartesian grid sees at different angles (axis-aligned against
diagonal) differ here by the grid's anisotropy; the summary's ``max_arm_tip_spread`` is the
largest difference of the first column over the run.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np


def arm_tips(run_dir: Path) -> tuple[float, list[tuple[float, float, float]]]:
    from ibfsi import backend
    from ibfsi.build import build_model
    from ibfsi.io.case import load_case

    backend.init("cpu", "f64", threads=1)
    model = build_model(load_case(run_dir / "case.toml", {}))
    st = model.structure.st
    with np.load(run_dir / "checkpoint.npz") as z:
        q, t = z["structure_q"], float(z["structure_t"])
    X0 = st.rod.X0
    out = []
    for k in range(st.n_arms):
        qk = st.arm_local(q, k)
        out.append((float(qk[-2] - X0[-1, 1]), float(qk[-3] - X0[-1, 0]), float(np.degrees(qk[2]))))
    return t, out


def main(argv=None) -> int:
    for d in (argv if argv is not None else sys.argv[1:]):
        t, rows = arm_tips(Path(d))
        print(f"{d}: t = {t:.4g} s")
        print("arm  tip normal (mm)  tip axial (mm)  root tangent turn (deg)")
        for k, (w, u, th) in enumerate(rows):
            print(f"{k:3d}  {w * 1e3:15.3f}  {u * 1e3:14.3f}  {th:23.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
