"""The direction map of the axisymmetric bell (issue 34, run 3; criteria: docs/axisymmetric/criteria.md):
swim per cycle for each (pulse length, modulus) cell against the group T_pulse c_t / r.

    python tools/direction_map.py ~/ibfsi-runs/direction_map_axisymmetric_r32 --out docs/axisymmetric

T_pulse = rise + hold + release, c_t = sqrt(mu / rho) (the shear wave speed), r = body.radius.
Writes OUT/<sweep>_map.md (a table per modulus and the group) and OUT/<sweep>_map.png (swim per
cycle against the group, one marker per modulus; the first cycle filled, the last open).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from axisymmetric_table import load_points  # noqa: E402

RHO, R_BELL = 1000.0, 0.02


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep", type=Path)
    ap.add_argument("--out", type=Path, required=True)
    a = ap.parse_args()
    sweep = a.sweep.expanduser()
    rows = load_points(sweep)
    for r in rows:
        r["T"] = r["rise"] + r["hold"] + r["release"]
        r["group"] = r["T"] * math.sqrt(r["mu"] / RHO) / R_BELL
    rows.sort(key=lambda r: (r["mu"], r["T"]))
    lines = [f"# Direction map: {sweep.name}", "", "tools/direction_map.py; grid "
             f"{rows[0]['cells'][0]}x{rows[0]['cells'][1]} (r/{rows[0]['r_over_dx']:.0f}), box "
             f"{100 * rows[0]['box'][0]:.0f} x {100 * rows[0]['box'][1]:.0f} cm, T = 2.5 mu.", "",
             "| mu (Pa) | pulse x | rise/release (s) | T_pulse (s) | T_pulse c_t / r | dt (ms) "
             "| swim per cycle (mm) | contraction % r | min J |", "|" + "---|" * 9]
    for r in rows:
        lines.append(f"| {r['mu']:g} | {r['T'] / 0.35:g} | {r['rise']:g}/{r['release']:g} | {r['T']:g} "
                     f"| {r['group']:.2f} | {1e3 * r['dt']:.4g} | "
                     + ", ".join(f"{v:+.3f}" for v in r["swim_mm"])
                     + f" | {r['contraction_pct']:.2f} | {r['min_J']:.3f} |")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.8, 4.4))
    for (mu, marker), colour in zip(((25.0, "o"), (100.0, "s"), (400.0, "^")), ("C0", "C1", "C2")):
        sel = [r for r in rows if r["mu"] == mu]
        g = [r["group"] for r in sel]
        ax.plot(g, [r["swim_mm"][0] for r in sel], marker, ls="-", color=colour, label=f"{mu:g} Pa, cycle 1")
        ax.plot(g, [r["swim_mm"][-1] for r in sel], marker, ls=":", mfc="none", color=colour,
                label=f"{mu:g} Pa, cycle {len(sel[0]['swim_mm'])}")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xscale("log")
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    ax.set_xticks([1.5, 3, 6, 12, 24])
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("T_pulse c_t / r")
    ax.set_ylabel("swim per cycle (mm, + forward)")
    ax.set_title(f"axisymmetric bell, r/{rows[0]['r_over_dx']:.0f}: direction map")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    a.out.mkdir(parents=True, exist_ok=True)
    fig.savefig(a.out / f"{sweep.name}_map.png", dpi=120)
    lines += ["", f"![direction map]({sweep.name}_map.png)"]
    (a.out / f"{sweep.name}_map.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
