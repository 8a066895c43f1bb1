"""The axisymmetric bell's late swim over every ten-cycle point, in one figure (issue 34).

    python tools/late_swim_figure.py --points docs/axisymmetric/points \
        --out docs/axisymmetric/late_swim_summary.png

S_late is the mean swim per cycle over cycles 8-10 (criteria addendum 17), "settled" when each
of those three cycles is within 20 % of S_late (0.3 mm where |S_late| < 1.5 mm).  Both are recomputed here from each point's
``summary.json`` (``swim_distance_per_cycle``), not copied from a table.

Left: S_late against the cell, dx = r/N (nodes h/4, the base box R = 4 cm x L_z = 8 cm,
``body.center`` z = 0.034), with the r/64 placements, the r/64 point at dt/2 and the h/8 points
beside them.  Right: S_late at r/64 against the node spacing (h ... h/8), with the geometric
continuation of its changes (ratio of the last two) drawn dashed: an extrapolation, labelled so,
not a measurement.  Open markers: not settled.  Points missing from ``--points`` are skipped.
"""

from __future__ import annotations

import argparse
import json
import tomllib
from pathlib import Path

R_BELL = 0.02
BASE_BOX = (0.04, 0.08)


def late_swim(point: Path):
    """(S_late in mm per cycle, settled, cells, dt, point_density, center z, box) or None."""
    s = json.loads((point / "summary.json").read_text())
    per = s.get("swim_distance_per_cycle") or []
    if s.get("status") != "completed" or len(per) < 10:
        return None
    late = [1e3 * v for v in per[7:10]]
    S = sum(late) / 3.0
    tol = 0.3 if abs(S) < 1.5 else 0.2 * abs(S)          # addendum 17 (tools/axisymmetric_table.py)
    settled = all(abs(v - S) <= tol for v in late)
    case = tomllib.loads((point / "case.toml").read_text())
    g = case["grid"]
    box = tuple(g.get("size") or g.get("extent") or BASE_BOX)
    center = (case["body"].get("center") or [0.0, None])[1]
    return dict(S=S, settled=settled, cells=tuple(g["cells"]), dt=case["time"]["dt"],
                density=case["body"].get("point_density", 1.0), z=center, box=box)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=Path, default=Path("docs/axisymmetric/points"))
    ap.add_argument("--out", type=Path, default=Path("docs/axisymmetric/late_swim_summary.png"))
    a = ap.parse_args(argv)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pts = {}
    for p in sorted(a.points.iterdir()):
        if (p / "summary.json").exists() and p.name.startswith(("swim_periodic_axisymmetric_0",
                                                                 "swim_spacing_periodic_axisymmetric",
                                                                 "swim_grid_periodic_axisymmetric",
                                                                 "swim_dt_periodic_axisymmetric")):
            r = late_swim(p)
            if r is not None:
                r["N"] = round(r["cells"][0] * R_BELL / 0.04)   # dx = R / n_r, R = 4 cm: dx = r / (n_r / 2)
                pts[p.name] = r

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
    rows = []

    def mark(axis, x, r, **kw):
        axis.plot([x], [r["S"]], kw.pop("m", "o"), mfc=kw.get("color") if r["settled"] else "none", ms=7, **kw)

    base_dt = lambda r: abs(r["dt"] - 0.001 * 16 / r["N"]) < 1e-9
    h4 = sorted((r for r in pts.values() if r["density"] == 4.0 and abs(r["z"] - 0.034) < 1e-12
                 and base_dt(r)), key=lambda r: r["N"])
    ax.plot([r["N"] for r in h4], [r["S"] for r in h4], "-", color="C0", lw=1)
    for r in h4:
        mark(ax, r["N"], r, color="C0", label=None)
        rows.append(("h/4", r))
    for r in pts.values():
        if r["density"] == 4.0 and abs(r["z"] - 0.034) > 1e-12:
            mark(ax, r["N"] * 1.03, r, color="C7", m="s")
        if r["density"] == 4.0 and not base_dt(r):
            mark(ax, r["N"] * 0.97, r, color="C3", m="D")
        if r["density"] == 8.0:
            mark(ax, r["N"] * 1.06, r, color="C2", m="^")
    ax.plot([], [], "o", color="C0", label="nodes h/4, dt = (1 ms)(16/N)")
    ax.plot([], [], "s", color="C7", label="r/64, three other placements in a cell")
    ax.plot([], [], "D", color="C3", label="r/64, dt/2")
    ax.plot([], [], "^", color="C2", label="nodes h/8")
    ax.plot([], [], "o", color="k", mfc="none", label="open: not settled")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xscale("log", base=2)
    ax.set_xticks([16, 32, 48, 64, 96, 128])
    ax.set_xticklabels(["r/16", "r/32", "r/48", "r/64", "r/96", "r/128"])
    ax.set_xlabel("cell dx (R = 4 cm, L_z = 8 cm, ten 2 s cycles)")
    ax.set_ylabel("S_late, mean swim per cycle, cycles 8-10 (mm)")
    ax.set_title("late swim against the grid (+ forward)")
    ax.legend(fontsize=7, loc="upper left")

    sp = sorted((r for r in pts.values() if r["N"] == 64 and abs(r["z"] - 0.034) < 1e-12
                 and base_dt(r)), key=lambda r: r["density"])
    xs = [r["density"] for r in sp]
    bx.plot(xs, [r["S"] for r in sp], "-", color="C0", lw=1)
    for r in sp:
        mark(bx, r["density"], r, color="C0")
    if len(sp) >= 3:
        d1, d2 = sp[-2]["S"] - sp[-3]["S"], sp[-1]["S"] - sp[-2]["S"]
        q = d2 / d1 if d1 else 0.0
        if 0.0 < q < 1.0:
            lim = sp[-1]["S"] + d2 * q / (1 - q)
            bx.axhline(lim, color="C0", ls="--", lw=0.8)
            bx.text(xs[0], lim, f" geometric continuation (ratio {q:.2f}): {lim:+.2f} mm, not measured",
                    fontsize=7, va="bottom")
    bx.axhline(0, color="k", lw=0.6)
    bx.set_xscale("log", base=2)
    bx.set_xticks(xs)
    bx.set_xticklabels([{1.0: "h", 2.0: "h/2", 4.0: "h/4", 8.0: "h/8"}.get(x, f"h/{x:g}") for x in xs])
    bx.set_xlabel("node spacing (r/64, dt 0.25 ms)")
    bx.set_ylabel("S_late (mm per cycle)")
    bx.set_title("late swim at r/64 against the node spacing")
    fig.tight_layout()
    a.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(a.out, dpi=130)
    for name, r in sorted(pts.items()):
        print(f"{name:48s} r/{r['N']:<4d} dt {r['dt']*1e3:.4f} ms  nodes h/{r['density']:g}  "
              f"z {r['z']:.6f}  S_late {r['S']:+.3f}  {'settled' if r['settled'] else 'not settled'}")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
