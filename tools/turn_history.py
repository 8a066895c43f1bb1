"""Turn angle (and outside-margin excursion) against time for the points of one or more sweep
directories: ``python tools/turn_history.py ~/ibfsi-runs/turn_tau02_grids_3d --out FIG.png``.
Each point is labelled by its grid, box and dt (from its case.toml and summary.json)."""

from __future__ import annotations

import argparse
import csv
import json
import sys
import tomllib
from pathlib import Path

import numpy as np


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("dirs", nargs="+")
    ap.add_argument("--out", required=True)
    ap.add_argument("--title", default="")
    a = ap.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    for d in a.dirs:
        for p in sorted((Path(d).expanduser() / "points").glob("*")):
            if not (p / "diagnostics.csv").exists():
                continue
            rows = list(csv.DictReader((p / "diagnostics.csv").open()))
            case = tomllib.loads((p / "case.toml").read_text())
            summ = json.loads((p / "summary.json").read_text()) if (p / "summary.json").exists() else {}
            t = np.array([float(r["t"]) for r in rows])
            g = case["grid"]
            dt = summ.get("dt", case["time"]["dt"])
            lab = (f"{g['cells'][0]}^{len(g['cells'])}, {100 * g['length'][0]:.0f} cm, dt {1e3 * dt:.3g} ms, "
                   f"T/mu {case['activation'].get('tension_ratio', '?')}")
            ax[0].plot(t, [float(r["turn_angle_deg"]) for r in rows], label=lab)
            ax[1].plot(t, [float(r["margin_outside_pct"]) for r in rows], label=lab)
    ax[0].axhline(0, color="k", lw=0.5)
    ax[0].set(xlabel="t (s)", ylabel="turn angle (deg; + = away from the pacemaker)", title=a.title)
    ax[1].set(xlabel="t (s)", ylabel="outside margin excursion (% of r)")
    ax[0].legend(fontsize=7)
    fig.tight_layout()
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(a.out, dpi=120)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
