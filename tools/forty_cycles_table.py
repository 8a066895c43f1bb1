"""Forty cycles of the axisymmetric bell (docs/axisymmetric/criteria.md, addendum 27): the twenty-
cycle runs extended to forty (``ibfsi run --resume DIR --set time.t_end=80 --set
activation.cycles=40``), one table and one figure.

    python tools/forty_cycles_table.py RUN_DIR [RUN_DIR ...] --out docs/axisymmetric \
        --name swim_forty_axisymmetric

Per run: S_40 (the mean swim per cycle over cycles 31-40) with its sd, SE = sd / sqrt(10) and
sign (|S_40| > 2 SE), the means over cycles 21-30 and 31-40 with the least-squares slope over
31-40 and the settling verdict, and S_long over cycles 11-20 (addendum 25's window) beside it;
for two grids (nodes and dt scaled alike), the grid verdict over cycles 31-40 and whether
addendum 25's verdict for the pair held (only runs whose dt scales with the cell are grids);
for two runs on one grid at dt and dt/2, addendum 29's time-step verdict over cycles 31-40 and
whether both reverse.  Each value is recomputed from the run's
``summary.json`` (``swim_distance_per_cycle``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from axisymmetric_table import (copy_point_files, cycles_figure, dt_verdict, grid_verdict,  # noqa: E402
                                load_point, long_sign, long_state)


def slope(values: list[float]) -> float:
    """Least-squares slope of values against their index (per cycle)."""
    n = len(values)
    xm, ym = (n - 1) / 2, sum(values) / n
    return sum((k - xm) * (v - ym) for k, v in enumerate(values)) / sum((k - xm) ** 2 for k in range(n))


def settling(per_cycle: list[float]) -> dict:
    """Addendum 27: S over cycles 21-30 and 31-40 (mm per cycle), the slope over 31-40, and
    "periodic by cycle 40" if the two means differ by less than 0.3 mm or 10 % of the larger and
    |slope| <= 0.1 mm per cycle per cycle, else "still changing" (NaN means: fewer than 40
    cycles, "not run")."""
    if len(per_cycle) < 40:
        return {"s21_30": float("nan"), "s31_40": float("nan"), "slope": float("nan"), "verdict": "not run"}
    a, b = long_state(per_cycle, 21, 30)["long"], long_state(per_cycle, 31, 40)["long"]
    k = slope(per_cycle[30:40])
    close = abs(b - a) < max(0.3, 0.1 * max(abs(a), abs(b)))
    return {"s21_30": a, "s31_40": b, "slope": k,
            "verdict": "periodic by cycle 40" if close and abs(k) <= 0.1 else "still changing"}


def section(rows: list[dict]) -> list[str]:
    out = ["| run | grid | dt (ms) | cycles | S_long 11-20 | S 21-30 | S_40 31-40 (mm per cycle) | sd | SE | "
           "sign | slope 31-40 (mm per cycle^2) | settling | min J | wall (s) |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        st = long_state(r["swim_mm"], 31, 40)
        se = settling(r["swim_mm"])
        out.append(f"| {r['index']} | r/{r['r_over_dx']:.0f} | {1e3 * r['dt']:.4g} | {len(r['swim_mm'])} | "
                   f"{long_state(r['swim_mm'], 11, 20)['long']:+.3f} | {se['s21_30']:+.3f} | {st['long']:+.3f} | "
                   f"{st['sd']:.3f} | {st['se']:.3f} | {long_sign(st)} | {se['slope']:+.3f} | {se['verdict']} | "
                   f"{r['min_J']:.3f} | {r['wall_s']:.0f} |")
    # grids: neighbours among the runs whose dt scales with the cell (dt r/dx the same); a run
    # at half another's dt on the same grid is a time-step pair (addendum 29)
    scaled = {}
    for r in rows:
        scaled.setdefault(round(r["dt"] * r["r_over_dx"], 9), []).append(r)
    base = max(scaled.values(), key=len)
    grids = sorted(base, key=lambda r: r["r_over_dx"])
    for coarse, fine in zip(grids, grids[1:]):
        s_c, s_f = long_state(coarse["swim_mm"], 31, 40)["long"], long_state(fine["swim_mm"], 31, 40)["long"]
        l_c, l_f = long_state(coarse["swim_mm"], 11, 20)["long"], long_state(fine["swim_mm"], 11, 20)["long"]
        now, before = grid_verdict(s_f, s_c, "cycles 31-40"), grid_verdict(l_f, l_c)
        held = "held" if now.split(" over")[0] == before.split(" over")[0] else "a window effect"
        out += ["", f"**Grid over cycles 31-40** (r/{coarse['r_over_dx']:.0f}, r/{fine['r_over_dx']:.0f}): "
                f"S_40 {s_c:+.3f}, {s_f:+.3f}: **{now}**; over cycles 11-20 ({l_c:+.3f}, {l_f:+.3f}) "
                f"{before}: addendum 25's verdict **{held}**."]
    for a in rows:
        for b in rows:
            if abs(a["r_over_dx"] - b["r_over_dx"]) > 1e-6 or abs(b["dt"] / a["dt"] - 2.0) > 1e-9:
                continue
            half, whole = long_state(a["swim_mm"], 31, 40)["long"], long_state(b["swim_mm"], 31, 40)["long"]
            v = dt_verdict(half, whole, "cycles 31-40")
            flips = []
            for r in (b, a):
                early, late = long_sign(long_state(r["swim_mm"], 11, 20)), long_sign(long_state(r["swim_mm"], 31, 40))
                flips.append(early == "forward" and late == "backward")
            both = ("both reverse (forward over cycles 11-20, backward over 31-40)" if all(flips) else
                    "neither reverses" if not any(flips) else
                    f"only the run at dt {1e3 * (b if flips[0] else a)['dt']:.4g} ms reverses")
            out += ["", f"**Time step over cycles 31-40** (addendum 29, r/{a['r_over_dx']:.0f}): S_40 {half:+.3f} "
                    f"at dt {1e3 * a['dt']:.4g} ms against {whole:+.3f} at {1e3 * b['dt']:.4g} ms: difference "
                    f"{half - whole:+.3f} mm, ratio {half / whole:.3f}: **{v}**; {both}."]
    out += ["", "| run | swim per cycle (mm), cycles 21-40 |", "|---|---|"]
    for r in rows:
        out.append(f"| {r['index']} | " + ", ".join(f"{v:+.3f}" for v in r["swim_mm"][20:40]) + " |")
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--name", default="swim_forty_axisymmetric")
    a = ap.parse_args()
    rows = [r for r in (load_point(p, "forty") for p in a.runs) if r is not None]
    if not rows:
        raise SystemExit("no completed run among " + ", ".join(map(str, a.runs)))
    lines = [f"# {a.name}", "", "Forty cycles (docs/axisymmetric/criteria.md, addendum 27; "
             "tools/forty_cycles_table.py): the twenty-cycle runs of addenda 24 and 25 extended from "
             "t = 40 s. Swim in mm per cycle, + forward; SE = sd / sqrt(10), a lower bound (the cycles "
             "are correlated).", ""] + section(rows) + ["", f"![swim per cycle over the run]({a.name}_cycles.png)"]
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / f"{a.name}.md").write_text("\n".join(lines) + "\n")
    cycles_figure(rows, a.out / f"{a.name}_cycles.png")
    copy_point_files(rows, a.out)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
