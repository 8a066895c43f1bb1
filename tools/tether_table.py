"""What the tether changes: a tethered run of the DEA fish against the same case with its head free
in six dofs (docs/structures/swim_criteria.md, addendum 12), one table, the rules applied.

    python tools/tether_table.py TETHERED_POINT REPRO_RUN FREE_RUN --out docs/structures/robots/de_fish_free \
        [--dt2 FREE_RUN_AT_HALF_DT]

TETHERED_POINT: the stored sweep point (summary.json, diagnostics.csv); REPRO_RUN: its case rerun
at this code to a shorter t_end (the reproduction check); FREE_RUN: the case with
``structure.core_freedom = "free"``.  U = -core_speed_axial (towards the head), St = f A_lab / |U|
(A_lab: ``tip_lab_peak_to_peak``), as tools/swim_sweep_table.py.  The free run's diagnostics and
summary are copied to OUT/free/.
"""

from __future__ import annotations

import argparse
import csv
import json
import shutil
from pathlib import Path


def rows(run: Path) -> list[dict]:
    with open(run / "diagnostics.csv") as f:
        return list(csv.DictReader(f))


def reproduction(stored: Path, rerun: Path, column: str = "core_displacement_axial") -> dict:
    """Largest |difference| of ``column`` over the rerun's rows (matched by time), and the stored
    run's largest |value| over the whole run (the rule's scale)."""
    a = {round(float(r["t"]), 9): float(r[column]) for r in rows(stored) if r.get(column)}
    b = {round(float(r["t"]), 9): float(r[column]) for r in rows(rerun) if r.get(column)}
    common = sorted(set(a) & set(b))
    diff = max(abs(a[t] - b[t]) for t in common) if common else float("nan")
    return {"rows": len(common), "largest_difference": diff, "scale": max(abs(v) for v in a.values())}


def verdict(u_free: float, u_tethered: float) -> tuple[float, str]:
    """Addendum 12: R = U_free / U_tethered; "the tether sets the direction" if the signs differ,
    "the tether does not set the speed" if 0.8 <= R <= 1.25, else "the tether sets the speed"."""
    R = u_free / u_tethered
    if R < 0:
        return R, "the tether sets the direction"
    return R, "the tether does not set the speed" if 0.8 <= R <= 1.25 else "the tether sets the speed"


def swim(summary: dict) -> dict:
    f = summary.get("drive_frequency_hz")
    U = -1e3 * summary["core_speed_axial"] if summary.get("core_speed_axial") is not None else float("nan")
    A = 1e3 * summary["tip_lab_peak_to_peak"] if summary.get("tip_lab_peak_to_peak") is not None else float("nan")
    return {"U": U, "A_lab": A, "St": f * A / abs(U) if f and U else float("nan"),
            "periodic": summary.get("core_periodic"), "cycles_to_periodic": summary.get("core_cycles_to_periodic"),
            "tip_bend": 1e3 * summary["tip_peak_to_peak"] if summary.get("tip_peak_to_peak") is not None else float("nan"),
            "wall": summary.get("wall_seconds"), "steps": summary.get("steps")}


def last_cycle_ranges(run: Path, period: float) -> dict:
    """The free run's ranges of pitch, roll and yaw (deg) over the run, and its mean drift speeds
    along the normal and the width over the last whole cycle (mm/s)."""
    rs = rows(run)
    t = [float(r["t"]) for r in rs]
    out = {}
    for k in ("pitch", "roll", "yaw"):
        col = f"core_{k}_deg"
        if col in rs[0]:
            v = [float(r[col]) for r in rs]
            out[f"{k}_range_deg"] = max(v) - min(v)
    t_end = t[-1]
    start = t_end - period
    i0 = min(range(len(t)), key=lambda i: abs(t[i] - start))
    for k in ("normal", "width"):
        col = f"core_displacement_{k}"
        if col in rs[0]:
            out[f"drift_{k}_mm_s"] = 1e3 * (float(rs[-1][col]) - float(rs[i0][col])) / (t_end - t[i0])
    return out


def growth(run: Path, column: str = "core_yaw_deg") -> float:
    """Addendum 13: G, the envelope (largest |value|) of ``column`` over [8, 12) s over that over
    [4, 8) s (cycles 3 and 2 at 0.25 Hz)."""
    rs = rows(run)

    def envelope(a, b):
        return max(abs(float(r[column])) for r in rs if a <= float(r["t"]) < b)

    return envelope(8.0, 12.0) / envelope(4.0, 8.0)


def growth_verdict(g_half: float, g_full: float) -> tuple[float, str]:
    """Addendum 13: ln G(dt/2) / ln G(dt) in 0.8-1.25: "the time step does not set the growth
    rate", else "the time step sets the growth rate"."""
    import math

    q = math.log(g_half) / math.log(g_full)
    return q, ("the time step does not set the growth rate" if 0.8 <= q <= 1.25
               else "the time step sets the growth rate")


def speed_dt_verdict(u_half: float, u_full: float) -> str:
    """Addendum 13 (addendum 23's rule): |difference| < 0.3 mm/s "dt does not move the speed";
    ratio 0.8-1.25 "within 20 %"; else "the time step sets the speed"."""
    if abs(u_half - u_full) < 0.3:
        return "dt does not move the speed"
    if u_full != 0 and 0.8 <= u_half / u_full <= 1.25:
        return "within 20 %"
    return "the time step sets the speed"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("tethered", type=Path)
    ap.add_argument("repro", type=Path)
    ap.add_argument("free", type=Path)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--dt2", type=Path, help="the free case at dt/2 (addendum 13)")
    a = ap.parse_args()
    st = json.loads((a.tethered / "summary.json").read_text())
    sf = json.loads((a.free / "summary.json").read_text())
    rep = reproduction(a.tethered, a.repro)
    tet, fre = swim(st), swim(sf)
    R, v = verdict(fre["U"], tet["U"])
    same = rep["largest_difference"] <= 1e-6 * rep["scale"]
    extra = last_cycle_ranges(a.free, 1.0 / sf["drive_frequency_hz"])
    lines = ["# The DEA fish, tethered and free", "",
             "docs/structures/swim_criteria.md, addendum 12 (tools/tether_table.py). U towards the head, "
             "mm/s; A_lab the tail's peak to peak in the box, mm; St = f A_lab / |U|. One grid "
             "(96 x 48 x 48, h = 3.33 mm), box 320 x 160 x 160 mm, dt = 10 ms, 20 s: not converged.", "",
             "| run | U (mm/s) | periodic | cycles to periodic | A_lab (mm) | tip bend (mm) | St | steps | wall (s) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name, r in (("tethered (sweep point 0008)", tet), ("free (six dofs)", fre)):
        lines.append(f"| {name} | {r['U']:+.4g} | {r['periodic']} | {r['cycles_to_periodic']} | {r['A_lab']:.4g} | "
                     f"{r['tip_bend']:.4g} | {r['St']:.4g} | {r['steps']} | {r['wall']:.0f} |")
    lines += ["", f"**Verdict** (R = U_free / U_tethered = {R:.3f}): **{v}**.", "",
              f"Reproduction of the tethered point at this code: {rep['rows']} rows, largest |difference| of "
              f"core_displacement_axial {rep['largest_difference']:.3g} m against the run's largest "
              f"{rep['scale']:.4g} m: " + ("the stored tethered run is this code's." if same else
                                            "**not this code's: the comparison carries that caveat.**"), "",
              "The free fish, no verdict: " + ", ".join(f"{k} {val:.4g}" for k, val in extra.items()) + "."]
    if a.dt2 is not None:
        sh = json.loads((a.dt2 / "summary.json").read_text())
        half = swim(sh)
        g, gh = growth(a.free), growth(a.dt2)
        q, gv = growth_verdict(gh, g)
        lines += ["", "## The free fish at dt/2 (addendum 13)", "",
                  "| run | dt (ms) | U (mm/s) | periodic | A_lab (mm) | G (yaw, cycle 3 / cycle 2) | steps | wall (s) |",
                  "|---|---|---|---|---|---|---|---|",
                  f"| free | {1e3 * sf['dt']:.3g} | {fre['U']:+.4g} | {fre['periodic']} | {fre['A_lab']:.4g} | {g:.4g} | "
                  f"{fre['steps']} | {fre['wall']:.0f} |",
                  f"| free, dt/2 | {1e3 * sh['dt']:.3g} | {half['U']:+.4g} | {half['periodic']} | {half['A_lab']:.4g} | "
                  f"{gh:.4g} | {half['steps']} | {half['wall']:.0f} |", "",
                  f"**Growth** (ln G(dt/2) / ln G(dt) = {q:.3f}): **{gv}**. **Speed**: "
                  f"{half['U']:+.4g} against {fre['U']:+.4g} mm/s: **{speed_dt_verdict(half['U'], fre['U'])}**.", "",
                  "The free fish at dt/2, no verdict: " + ", ".join(
                      f"{k} {val:.4g}" for k, val in last_cycle_ranges(a.dt2, 1.0 / sh["drive_frequency_hz"]).items()) + "."]
        (a.out / "free_dt2").mkdir(exist_ok=True)
        for f in ("summary.json", "diagnostics.csv", "case.toml"):
            shutil.copy(a.dt2 / f, a.out / "free_dt2" / f)
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "de_fish_free_table.md").write_text("\n".join(lines) + "\n")
    (a.out / "free").mkdir(exist_ok=True)
    for f in ("summary.json", "diagnostics.csv", "case.toml"):
        shutil.copy(a.free / f, a.out / "free" / f)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
