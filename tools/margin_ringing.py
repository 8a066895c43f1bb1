"""The bell's own time scales from a squeeze-and-release run (issue 34, run 2; criteria:
docs/axisymmetric/criteria.md): the margin's ringing after the tension is let go.

    python tools/margin_ringing.py ~/ibfsi-runs/squeeze_release_axisymmetric [--out docs/axisymmetric]

From each completed point's diagnostics.csv (``margin_outside_pct`` e(t), % of r, at every row):
* ``t_let_go`` = rise + hold + release (the tension is zero from then on);
* the ringing: the successive local maxima of e(t) after t_let_go; frequency = 1 / the mean
  spacing of the maxima (Hz), damping = the log decrement ln(e_1 / e_2) of the first two
  maxima (e measured from rest, 0), and the damping ratio zeta = delta / sqrt(4 pi^2 + delta^2);
* the contraction speed: the largest inward margin speed -de/dt before t_let_go, and the
  recoil speed: the largest outward speed de/dt after it (central differences of e; % r/s and
  m/s with r = 2 cm).
Writes OUT/squeeze_release.md with a row per point.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import tomllib
from pathlib import Path

import numpy as np

R_BELL = 0.02


def analyse(point: Path) -> dict | None:
    s = json.loads((point / "summary.json").read_text())
    if s.get("status") != "completed":
        return None
    case = tomllib.loads((point / "case.toml").read_text())
    a = case["activation"]
    t_go = a["rise"] + a["hold"] + a["release"]
    rows = list(csv.DictReader((point / "diagnostics.csv").open()))
    t = np.array([float(r["t"]) for r in rows])
    e = np.array([float(r["margin_outside_pct"]) for r in rows])
    v = np.gradient(e, t)
    after = t > t_go
    idx = [i for i in range(1, len(t) - 1) if after[i] and e[i] > e[i - 1] and e[i] >= e[i + 1]]
    out = {"point": point.name, "cells": case["grid"]["cells"], "dt": s["dt"],
           "r_over_dx": R_BELL / (case["grid"]["length"][0] / case["grid"]["cells"][0]),
           "t_let_go": t_go, "contraction_pct": s["contraction_pct"],
           "contraction_speed_pct_s": float(-v[~after].min()), "recoil_speed_pct_s": float(v[after].max()),
           "maxima": [(float(t[i]), float(e[i])) for i in idx]}
    if len(idx) >= 2:
        out["frequency_hz"] = 1.0 / float(np.mean(np.diff(t[idx])))
        if e[idx[0]] > 0 and e[idx[1]] > 0:
            d = math.log(e[idx[0]] / e[idx[1]])
            out["log_decrement"] = d
            out["damping_ratio"] = d / math.sqrt(4 * math.pi ** 2 + d * d)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep", type=Path)
    ap.add_argument("--out", type=Path)
    a = ap.parse_args()
    res = [r for p in sorted((a.sweep.expanduser() / "points").iterdir())
           if (p / "summary.json").exists() and (r := analyse(p)) is not None]
    lines = ["| point | grid | dt (ms) | contraction % r | contraction speed (% r/s; m/s) "
             "| recoil speed (% r/s; m/s) | ringing frequency (Hz) | log decrement | damping ratio "
             "| first maxima (t s, e % r) |", "|" + "---|" * 10]
    for r in res:
        f = lambda k, fmt: (fmt % r[k]) if k in r else "n/a"   # noqa: E731
        mx = "; ".join(f"{tt:.3f}, {ee:+.2f}" for tt, ee in r["maxima"][:3])
        lines.append(f"| {r['point']} | {r['cells'][0]}x{r['cells'][1]} (r/{r['r_over_dx']:.0f}) | "
                     f"{1e3 * r['dt']:.3g} | {r['contraction_pct']:.2f} | "
                     f"{r['contraction_speed_pct_s']:.1f}; {r['contraction_speed_pct_s'] * R_BELL / 100:.4f} | "
                     f"{r['recoil_speed_pct_s']:.1f}; {r['recoil_speed_pct_s'] * R_BELL / 100:.4f} | "
                     f"{f('frequency_hz', '%.3f')} | {f('log_decrement', '%.3f')} | "
                     f"{f('damping_ratio', '%.3f')} | {mx} |")
    text = "\n".join(lines)
    print(text)
    if a.out:
        a.out.mkdir(parents=True, exist_ok=True)
        (a.out / "squeeze_release.md").write_text("# Squeeze and release: the margin's ringing\n\n"
                                                  "tools/margin_ringing.py\n\n" + text + "\n")


if __name__ == "__main__":
    main()
