"""Where two runs of the axisymmetric bell part: their azimuthal vorticity side by side at the
snapshot times (issue 34; docs/axisymmetric/report.md, section 3).

    python tools/placement_vorticity.py RUN_A RUN_B [--times 0.67 1 1.33 2] --out FIGURE.png

RUN_A, RUN_B: point directories with ``snapshots/snap_*.npz`` (written every
``output.snapshot_every``: ``omega`` on the plane, its coordinates ``s`` (r, signed: the
meridian's mirror image at s < 0) and ``v`` (z), both about the body's centroid, and the body's
nodes ``body_s``, ``body_v``) and ``summary.json``.  Each snapshot nearest a requested time is
drawn; rows are the runs, labelled with their first cycle's swim.  The colour scale is fixed
(+-20 1/s) so the two rows compare.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np


def snapshots(run: Path) -> list[tuple[float, Path]]:
    out = []
    for f in sorted((run / "snapshots").glob("snap_*.npz")):
        with np.load(f) as d:
            out.append((float(d["t"]), f))
    return out


def nearest(snaps, t):
    return min(snaps, key=lambda s: abs(s[0] - t))


def field(f: Path):
    """(t, s, z, omega[z, s], body_s, body_z) of a snapshot, in mm, with z sorted increasing (the
    runs write it wrapped about the centroid) and omega's rows permuted with it."""
    with np.load(f) as d:
        o = np.argsort(d["v"])
        return (float(d["t"]), 1e3 * d["s"], 1e3 * d["v"][o], d["omega"][:, o].T,
                1e3 * d["body_s"], 1e3 * d["body_v"])


def label(run: Path) -> str:
    s = json.loads((run / "summary.json").read_text())
    per = s.get("swim_distance_per_cycle") or [s["swim_distance_axial"]]
    return f"{run.parent.parent.name}/{run.name}: first cycle {1e3 * per[0]:+.3f} mm"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs=2, type=Path)
    ap.add_argument("--times", nargs="+", type=float, default=[0.67, 1.0, 1.33, 2.0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--half-width", type=float, default=0.04, help="the window's half-width (m)")
    a = ap.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = [r.expanduser() for r in a.runs]
    fig, axs = plt.subplots(len(runs), len(a.times), figsize=(3.0 * len(a.times) + 1.2, 3.3 * len(runs)),
                            squeeze=False, layout="constrained")
    w_mm = 1e3 * a.half_width
    for i, run in enumerate(runs):
        snaps = snapshots(run)
        for j, t in enumerate(a.times):
            _, f = nearest(snaps, t)
            tt, s, z, w, bs, bz = field(f)
            ax = axs[i, j]
            im = ax.pcolormesh(s, z, w, cmap="RdBu_r", vmin=-20, vmax=20, shading="nearest")
            ax.plot(bs, bz, ",", color="k", alpha=0.3)
            ax.set_aspect("equal")
            ax.set_xlim(-w_mm, w_mm)
            ax.set_ylim(-w_mm, w_mm)
            ax.set_title((label(run) + "\n" if j == 0 else "\n") + f"t = {tt:.2f} s", fontsize=8, loc="left")
            if j == 0:
                ax.set_ylabel("z from the centroid (mm)", fontsize=8)
            if i == len(runs) - 1:
                ax.set_xlabel("r (mm; mirrored at r < 0)", fontsize=8)
    fig.colorbar(im, ax=axs[:, -1], shrink=0.8, label="azimuthal vorticity (1/s)")
    fig.savefig(a.out, dpi=90)
    plt.close(fig)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
