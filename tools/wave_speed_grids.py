"""The 3D wave-speed table on several grids (issue 34, run 5; criteria: docs/axisymmetric/criteria.md,
addenda 3 and 4): c_r per modulus and grid, against c_t and the paper's c_r.

    python tools/wave_speed_grids.py ~/ibfsi-runs/wave_speed_grids_3d [~/ibfsi-runs/wave_speed_grids_3d_128] \
        --out docs/axisymmetric

Per point: the threshold c_r with its bar (thresholds x0.5 ... x2) and the front fit with its bar,
each also over c_t.  Per modulus, the change between the two finest grids and the criterion's
verdict: converged when they agree within the half-width of the finest grid's threshold bar,
then the finest value with that half-width as its uncertainty.  Writes OUT/wave_speed_grids_3d.md
and copies each point's summary.json and case.toml to OUT/points/<sweep>_<index>/.
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import tomllib
from pathlib import Path

PAPER = {25.0: 0.15906, 100.0: 0.32221, 400.0: 0.66139}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweeps", nargs="+", type=Path)
    ap.add_argument("--out", type=Path, required=True)
    a = ap.parse_args()
    rows = []
    for sweep in a.sweeps:
        sweep = sweep.expanduser()
        for p in sorted((sweep / "points").iterdir()):
            if not (p / "summary.json").exists():
                continue
            s = json.loads((p / "summary.json").read_text())
            if s.get("status") != "completed":
                continue
            c = tomllib.loads((p / "case.toml").read_text())
            rows.append({"point": f"{sweep.name}/{p.name}", "dir": p, "n": c["grid"]["cells"][0],
                         "mu": c["material"]["shear_modulus"], "dt": s["dt"], "s": s})
            dst = a.out / "points" / f"{sweep.name}_{p.name}"
            dst.mkdir(parents=True, exist_ok=True)
            for name in ("summary.json", "case.toml"):
                shutil.copy2(p / name, dst / name)
    rows.sort(key=lambda r: (r["mu"], r["n"]))
    lines = ["# The 3D wave-speed table on three grids (run 5)", "",
             "tools/wave_speed_grids.py; `bell_wave_speed_3d` (a sustained stress on 1/8 of the margin), "
             "8 cm box, nodes one cell apart, dt from the stability estimate.", "",
             "| mu (Pa) | grid | dt (ms) | c_t (m/s) | c_r threshold [x0.5 ... x2] | / c_t | front fit [x0.5 ... x2] "
             "| / c_t | paper c_r (/ c_t) | wall (s) |", "|" + "---|" * 10]
    for r in rows:
        s = r["s"]
        ct = s["wave_speed_theory"]
        lines.append(f"| {r['mu']:g} | {r['n']}^3 (r/{r['n'] * 0.02 / 0.08:.0f}) | {1e3 * r['dt']:.3g} | {ct:.4f} "
                     f"| {s['wave_speed_recorded']:.4f} [{s['wave_speed_recorded_min']:.4f} ... "
                     f"{s['wave_speed_recorded_max']:.4f}] | {s['wave_speed_recorded'] / ct:.3f} "
                     f"| {s['wave_speed_front']:.4f} [{s['wave_speed_front_min']:.4f} ... {s['wave_speed_front_max']:.4f}] "
                     f"| {s['wave_speed_front'] / ct:.3f} | {PAPER[r['mu']]:.5f} ({PAPER[r['mu']] / ct:.3f}) "
                     f"| {s['wall_seconds']:.0f} |")
    lines += ["", "| mu (Pa) | finest two grids | threshold c_r change | finest bar's half-width "
              "| converged (criterion) | value |", "|---|---|---|---|---|---|"]
    for mu in sorted({r["mu"] for r in rows}):
        sel = [r for r in rows if r["mu"] == mu]
        if len(sel) < 2:
            continue
        a2, a1 = sel[-2]["s"], sel[-1]["s"]
        d = a1["wave_speed_recorded"] - a2["wave_speed_recorded"]
        half = 0.5 * (a1["wave_speed_recorded_max"] - a1["wave_speed_recorded_min"])
        ok = abs(d) <= half
        ct = a1["wave_speed_theory"]
        val = (f"{a1['wave_speed_recorded']:.4f} ± {half:.4f} m/s ({a1['wave_speed_recorded'] / ct:.3f} "
               f"± {half / ct:.3f} c_t)") if ok else "none"
        lines.append(f"| {mu:g} | {sel[-2]['n']}^3, {sel[-1]['n']}^3 | {d:+.4f} | {half:.4f} | "
                     f"{'yes' if ok else 'no'} | {val} |")
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "wave_speed_grids_3d.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
