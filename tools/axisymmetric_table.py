"""Tables (and a figure) of the axisymmetric bell's sweeps (issue 34; criteria:
docs/axisymmetric/criteria.md, written before the runs).

    python tools/axisymmetric_table.py ~/ibfsi-runs/swim_converge_axisymmetric [MORE_SWEEPS ...] \
        --out docs/axisymmetric [--converge]

For each completed point: grid (cells, dx as a fraction of r), box (R x L_z), dt, swim per cycle
(mm, + = forward), contraction, flare (hyperextension), overshoot (% r), min J, the
stopping-vortex circulation, wall time.  With ``--converge`` (one sweep whose points differ in
the grid only): per cycle, the observed order from the three finest grids
``p = log2((S_4h - S_2h) / (S_2h - S_h))`` and the Richardson estimate
``S_inf = S_h + (S_h - S_2h) / (2^p - 1)`` where 0.5 <= p <= 4 (else none: not asymptotic), and
the criterion's verdict: converged for the sign when the two finest grids differ by less than
20 % of the finest value and the Richardson estimate has the finest grid's sign.

Writes OUT/<sweep>.md and OUT/<sweep>.csv, OUT/<sweep>.png (swim per cycle against dx) with
``--converge``, and copies each point's summary.json, case.toml and diagnostics.csv to
OUT/points/<sweep>_<index>/.
"""

from __future__ import annotations

import argparse
import cmath
import csv
import json
import math
import shutil
import tomllib
from pathlib import Path

R_BELL = 0.02


def load_points(sweep: Path) -> list[dict]:
    """The completed points of a sweep directory (SWEEP/points/NNNN/)."""
    rows = [load_point(p, sweep.name) for p in sorted((sweep / "points").iterdir())]
    return [r for r in rows if r is not None]


def load_point(p: Path, sweep_name: str | None = None) -> dict | None:
    """One run directory (summary.json, case.toml) as a table row; None unless completed."""
    f = p / "summary.json"
    if not f.exists():
        return None
    s = json.loads(f.read_text())
    if s.get("status") != "completed":
        return None
    case = tomllib.loads((p / "case.toml").read_text())
    g = case["grid"]
    nr = g["cells"][0]
    h = g["length"][0] / nr
    per = s.get("swim_distance_per_cycle") or [s["swim_distance_axial"]]
    act = case["activation"]
    hz = g["length"][1] / g["cells"][1]
    shift = placement_shift(case)
    return {"sweep": sweep_name or p.parent.name, "index": p.name, "dir": p, "cells": g["cells"],
            "r_over_dx": R_BELL / h, "box": g["length"], "dt": s["dt"],
            "mu": case["material"]["shear_modulus"], "rise": act["rise"], "hold": act["hold"],
            "release": act["release"],
            "swim_mm": [1e3 * v for v in per], "contraction_pct": s["contraction_pct"],
            "hyperextension_pct": s["hyperextension_pct"], "overshoot_pct": s["overshoot_pct"],
            "min_J": s["min_J"], "circulation": s.get("circulation_outside"),
            "wall_s": s["wall_seconds"],
            "point_density": float(case["body"].get("point_density", 1.0)),
            "shift_cells": cell_fraction(shift / hz), "tension_ratio": act.get("tension_ratio"),
            "viscosity": case.get("fluid", {}).get("viscosity"), "period": act.get("period", 2.0),
            "cycles": act.get("cycles")}


def cell_fraction(cells: float) -> float:
    """A shift in cells reduced to ``[0, 1)``: z is periodic, so a shift by whole cells maps the
    grid onto itself and only the placement inside a cell is a difference (a box of another
    ``L_z`` has another default centre, and the same ``body.center`` is then whole cells away)."""
    f = cells - math.floor(cells + 1e-9)          # in [-1e-9, 1 - 1e-9)
    return 0.0 if abs(f) < 1e-9 else f


def placement_shift(case: dict) -> float:
    """The bell's placement above its default centre (m): ``body.center``'s z less
    :func:`ibfsi.build.body_center` without it (0 where the case leaves the centre out)."""
    centre = case["body"].get("center")
    if centre is None:
        return 0.0
    from ibfsi.build import body_center
    from ibfsi.io.case import validate

    data = dict(case)
    data["body"] = {k: v for k, v in case["body"].items() if k != "center"}
    return float(centre[-1]) - float(body_center(validate(data))[-1])


def placement_stats(rows: list[dict], cycle: int = 0) -> list[dict]:
    """Per grid, node spacing and dt: the swim of ``cycle`` over the bell's placements (one value
    per distinct shift; docs/axisymmetric/criteria.md, addendum 11): mean S, standard deviation
    sd (n - 1), range, and the sign rule |S| > sd (the mean beyond twice its standard error for
    four placements); and (addendum 12) the standard error SE = sd / sqrt(n), the interval
    S +- 2 SE and whether it excludes zero, and, the swim being periodic in the shift with period
    one cell (a whole-cell shift is an exact symmetry of the discretisation), the amplitude of its
    first Fourier harmonic over equally spaced shifts, ``A1 = (2/n) |sum_j v_j exp(-2 pi i s_j)|``
    (None unless the shifts are ``j/n``, j = 0..n-1)."""
    groups: dict = {}
    for r in rows:
        if len(r["swim_mm"]) <= cycle:
            continue
        key = (tuple(r["cells"]), r["point_density"], r["dt"], r["r_over_dx"])
        groups.setdefault(key, {}).setdefault(round(r["shift_cells"], 6), r["swim_mm"][cycle])
    out = []
    for (cells, pd, dt, r_dx), by_shift in sorted(groups.items()):
        v = [by_shift[k] for k in sorted(by_shift)]
        mean = sum(v) / len(v)
        sd = math.sqrt(sum((x - mean) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else float("nan")
        shifts = sorted(by_shift)
        n = len(v)
        se = sd / math.sqrt(n) if n > 1 else float("nan")
        a1 = None
        if n > 2 and all(abs(x - j / n) < 1e-6 for j, x in enumerate(shifts)):
            z = sum(x * cmath.exp(-2j * math.pi * t) for x, t in zip(v, shifts))
            a1 = 2 * abs(z) / n
        out.append({"cells": cells, "r_over_dx": r_dx, "point_density": pd, "dt": dt, "shifts": shifts, "values": v,
                    "mean": mean, "sd": sd, "range": max(v) - min(v),
                    "sign_given": n > 1 and abs(mean) > sd, "se": se,
                    "interval": (mean - 2 * se, mean + 2 * se),
                    "excludes_zero": n > 1 and abs(mean) > 2 * se, "harmonic1": a1})
    return out


def drift_fit(first_cycles: list[tuple[float, float]]) -> dict:
    """The least-squares line ``swim = a + b U_d`` through (U_d, swim) pairs, its correlation,
    the residual sd (n - 2) and the swim's own sd (n - 1)."""
    import numpy as np

    u = np.array([p[0] for p in first_cycles], float)
    y = np.array([p[1] for p in first_cycles], float)
    b, a = np.polyfit(u, y, 1)
    res = y - (a + b * u)
    return {"n": len(u), "intercept": float(a), "slope": float(b), "corr": float(np.corrcoef(u, y)[0, 1]),
            "residual_sd": float(np.sqrt(np.sum(res ** 2) / (len(u) - 2))), "sd": float(np.std(y, ddof=1))}


def distinct_first_cycles(rows: list[dict], histories: list | None = None) -> list[tuple[dict, dict, tuple]]:
    """(row, first cycle's parts, (t, x) history) once per distinct first cycle: the same case run
    twice (addendum 9's three-cycle runs repeat the one-cycle points of addendum 5 through their
    first cycle, to round-off) counts once, the first listed.  Two first cycles are the same if
    their swim and drift speed agree to 1e-6 (of their unit).  ``histories``: the rows'
    :func:`point_history`, if already read."""
    from ibfsi.bodies.bell_metrics import stroke_and_drift

    seen, out = set(), []
    for i, r in enumerate(rows):
        t, x = point_history(r) if histories is None else histories[i]
        parts = stroke_and_drift(t, x, r["period"], cycles=r["cycles"])
        if not parts:
            continue
        key = (round(parts[0]["swim"], 6), round(parts[0]["drift_speed"], 6))
        if key not in seen:
            seen.add(key)
            out.append((r, parts[0], (t, x)))
    return out


def point_history(row: dict):
    """(t, swim distance in mm) of a point from its diagnostics.csv."""
    with (row["dir"] / "diagnostics.csv").open() as f:
        rd = csv.DictReader(f)
        tx = [(float(r["t"]), 1e3 * float(r["swim_distance_axial"])) for r in rd]
    return [a for a, _ in tx], [b for _, b in tx]


def late_state(per_cycle: list[float], last: int = 3) -> dict:
    """The late swim of docs/axisymmetric/criteria.md, addendum 17: S_late, the mean of the last
    ``last`` cycles' swims, and whether they have **settled**: each within 20 % of S_late, or
    within 0.3 (mm) of it when |S_late| < 1.5."""
    v = per_cycle[-last:]
    if len(v) < last:
        return {"late": float("nan"), "settled": False}
    m = sum(v) / len(v)
    tol = 0.3 if abs(m) < 1.5 else 0.2 * abs(m)
    return {"late": m, "settled": all(abs(x - m) <= tol for x in v)}


def long_state(per_cycle: list[float], first: int = 11, last: int = 20) -> dict:
    """The long-window swim of docs/axisymmetric/criteria.md, addendum 23: S_long, the mean swim
    per cycle over cycles ``first``..``last`` (1-based), its sd (n - 1) and standard error
    sd / sqrt(n). NaN when the run has fewer than ``last`` cycles."""
    v = per_cycle[first - 1:last]
    n = last - first + 1
    if len(v) < n:
        return {"long": float("nan"), "sd": float("nan"), "se": float("nan"), "n": len(v)}
    m = sum(v) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in v) / (n - 1))
    return {"long": m, "sd": sd, "se": sd / math.sqrt(n), "n": n}


def dt_verdict(s_half: float, s_full: float, window: str = "cycles 11-20") -> str:
    """Addendum 23's rule for the time step over the long window: "dt does not move the
    long-window swim" if |S(dt/2) - S(dt)| < 0.3 mm, "within 20 %" if S(dt/2) / S(dt) lies in
    0.8-1.25, else "the time step sets the size over cycles 11-20" (``window``)."""
    if abs(s_half - s_full) < 0.3:
        return "dt does not move the long-window swim"
    if s_full != 0 and 0.8 <= s_half / s_full <= 1.25:
        return "within 20 %"
    return f"the time step sets the size over {window}"


def grid_verdict(s_fine: float, s_coarse: float, window: str = "cycles 11-20") -> str:
    """Addendum 25's rule for two neighbouring grids: "reverses" if the signs differ; else
    "within 20 %" if S(fine) / S(coarse) lies in 0.8-1.25; else "the grid sets the size"."""
    if s_fine * s_coarse < 0:
        return "reverses"
    if s_coarse != 0 and 0.8 <= s_fine / s_coarse <= 1.25:
        return "within 20 %"
    return f"the grid sets the size over {window}"


def long_sign(state: dict) -> str:
    """Addendum 25: forward or backward if |S_long| > 2 SE, else "not given"."""
    if not abs(state["long"]) > 2 * state["se"]:
        return "not given"
    return "forward" if state["long"] > 0 else "backward"


def long_section(rows: list[dict], references: dict[str, dict] | None = None) -> list[str]:
    """Addenda 23 and 25's tables: per point S_long (cycles 11-20) with sd, SE and its sign, S_late
    over cycles 18-20 and its settled flag, the reproduction check of the first ten cycles against
    a reference run (largest |difference| per cycle); for two points at one grid whose dt differ
    by a factor 2, the time-step verdict; for neighbouring grids at one node spacing with dt
    scaled with the cell, the grid verdict on cycles 11-20 beside the same rule on cycles 8-10."""
    references = references or {}
    out = ["| point | grid | nodes | dt (ms) | cycles | S_long 11-20 (mm per cycle) | sd | SE | sign "
           "| S_late 18-20 | settled | first ten cycles vs reference: largest difference (mm) |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        L = long_state(r["swim_mm"])
        late = late_state(r["swim_mm"][:20])
        ref = references.get(f"{r['sweep']}/{r['index']}")
        rep = ""
        if ref is not None:
            k = min(10, len(ref["swim_mm"]), len(r["swim_mm"]))
            rep = (f"{max(abs(a - b) for a, b in zip(r['swim_mm'][:k], ref['swim_mm'][:k])):.3g} "
                   f"(against {ref['dir'].name if 'dir' in ref else ref['sweep'] + '/' + ref['index']})")
        sign = long_sign(L) if L["n"] == 10 else ""
        out.append(f"| {r['sweep']}/{r['index']} | r/{r['r_over_dx']:.0f} | h/{r['point_density']:g} "
                   f"| {1e3 * r['dt']:.4g} | {len(r['swim_mm'])} | {L['long']:+.3f} | {L['sd']:.3f} "
                   f"| {L['se']:.3f} | {sign} | {late['late']:+.3f} | {'yes' if late['settled'] else 'no'} | {rep} |")
    full = [r for r in rows if len(r["swim_mm"]) >= 20]
    for a in full:
        for b in full:
            same = abs(a["r_over_dx"] - b["r_over_dx"]) < 1e-6 and a["point_density"] == b["point_density"]
            if not (same and abs(b["dt"] / a["dt"] - 2.0) < 1e-9):
                continue
            half, whole = long_state(a["swim_mm"])["long"], long_state(b["swim_mm"])["long"]
            v = dt_verdict(half, whole)
            held = "held on the long window" if v.startswith("the time step sets") else "a window effect"
            out += ["", f"**Time step over cycles 11-20** (addendum 23, r/{a['r_over_dx']:.0f}): S_long {half:+.3f} "
                    f"at dt {1e3 * a['dt']:.4g} ms against {whole:+.3f} at {1e3 * b['dt']:.4g} ms: difference "
                    f"{half - whole:+.3f} mm, ratio {half / whole:.3f}: **{v}**. Addendum 21's verdict "
                    f"(\"the time step sets the size\", cycles 8-10): **{held}**."]
    scaled = {}
    for r in full:
        key = (r["point_density"], round(r["dt"] * r["r_over_dx"], 9))
        scaled.setdefault(key, []).append(r)
    for (pd, _), group in scaled.items():
        group = sorted(group, key=lambda r: r["r_over_dx"])
        if len(group) < 2:
            continue
        out += ["", f"**Grid over cycles 11-20** (addendum 25; nodes h/{pd:g}, dt scaled with the cell), each "
                "neighbouring pair by the same rule on cycles 11-20 (S_long) and on cycles 8-10 (S_late, "
                "addendum 22's window):", "",
                "| grids | S_long coarser, finer | ratio | cycles 11-20 | S_late 8-10 coarser, finer | cycles 8-10 "
                "| addendum 22's verdict |", "|---|---|---|---|---|---|---|"]
        for c, f in zip(group, group[1:]):
            lc, lf = long_state(c["swim_mm"])["long"], long_state(f["swim_mm"])["long"]
            sc, sf = late_state(c["swim_mm"][:10])["late"], late_state(f["swim_mm"][:10])["late"]
            vl = grid_verdict(lf, lc)
            vs = grid_verdict(sf, sc, "cycles 8-10")
            held = "held on the long window" if vl.split(" over ")[0] == vs.split(" over ")[0] else "a window effect"
            out.append(f"| r/{c['r_over_dx']:.0f}, r/{f['r_over_dx']:.0f} | {lc:+.3f}, {lf:+.3f} | {lf / lc:.3f} "
                       f"| {vl} | {sc:+.3f}, {sf:+.3f} | {vs} | {held} |")
    return out


def late_section(rows: list[dict]) -> list[str]:
    """Addendum 17's table: each point's late swim and whether it settled, and per grid and node
    spacing over its placements the mean, sd, SE and mean +- 2 SE of S_late."""
    rows = [r for r in rows if len(r["swim_mm"]) >= 4]
    if not rows:
        return []
    out = ["", "Late swim (docs/axisymmetric/criteria.md, addendum 17: S_late = the mean of the last three "
           "cycles; settled if each lies within 20 % of it, or 0.3 mm when |S_late| < 1.5 mm):", "",
           "| point | grid | nodes | shift (cells) | cycles | S_late (mm per cycle) | (mm/s) | settled |",
           "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ls = late_state(r["swim_mm"])
        out.append(f"| {r['sweep']}/{r['index']} | r/{r['r_over_dx']:.0f} | h/{r['point_density']:g} "
                   f"| {r['shift_cells']:g} | {len(r['swim_mm'])} | {ls['late']:+.3f} "
                   f"| {ls['late'] / r['period']:+.3f} | {'yes' if ls['settled'] else 'no'} |")
    late_rows = [dict(r, swim_mm=[late_state(r["swim_mm"])["late"]]) for r in rows]
    groups = [g for g in placement_stats(late_rows) if len(g["values"]) > 1]
    if groups:
        out += ["", "| grid | nodes | placements | S_late per placement | mean | sd | SE | mean +- 2 SE | excludes 0 |",
                "|---|---|---|---|---|---|---|---|---|"]
        for g in groups:
            lo, hi = g["interval"]
            out.append(f"| r/{g['r_over_dx']:.0f} | h/{g['point_density']:g} | {len(g['values'])} "
                       f"| {', '.join(f'{x:+.3f}' for x in g['values'])} | {g['mean']:+.3f} | {g['sd']:.3f} "
                       f"| {g['se']:.3f} | {lo:+.3f} to {hi:+.3f} | {'yes' if g['excludes_zero'] else 'no'} |")
    return out


def cycles_figure(rows: list[dict], path: Path):
    """Swim per cycle against the cycle, one line per point (runs of four cycles or more)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.8, 4.4))
    for r in rows:
        if len(r["swim_mm"]) < 4:
            continue
        k = list(range(1, len(r["swim_mm"]) + 1))
        ax.plot(k, r["swim_mm"], "o-", ms=3,
                label=f"r/{r['r_over_dx']:.0f}, nodes h/{r['point_density']:g}, dt {1e3 * r['dt']:.4g} ms, "
                      f"raised {r['shift_cells']:g} cell")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("cycle")
    ax.set_ylabel("swim in the cycle (mm, + forward)")
    ax.set_title("axisymmetric bell, shipped pulse: swim per cycle over the run")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def richardson(values_coarse_to_fine: list[float]) -> dict:
    """Observed order and Richardson estimate from the last three values (h halving)."""
    if len(values_coarse_to_fine) < 3:
        return {"note": "needs three grids"}
    s4, s2, s1 = values_coarse_to_fine[-3:]
    d_coarse, d_fine = s2 - s4, s1 - s2
    out = {"diff_finest": d_fine}
    if d_fine != 0 and d_coarse / d_fine > 0:
        p = math.log2(d_coarse / d_fine)
        out["p"] = p
        if 0.5 <= p <= 4:
            out["richardson"] = s1 + d_fine / (2 ** p - 1)
    out["converged"] = (abs(d_fine) < 0.2 * abs(s1) and "richardson" in out
                        and math.copysign(1, out["richardson"]) == math.copysign(1, s1))
    return out


def table(rows: list[dict]) -> list[str]:
    head = ("| point | cells | dx | box R x L_z (cm) | dt (ms) | mu (Pa) | pulse rise/hold/release (s) "
            "| swim per cycle (mm) | contraction % r | flare % r | overshoot % r | min J "
            "| circulation (m^2/s) | wall (s) |")
    out = [head, "|" + "---|" * head.count("|")[:-1] if False else "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        swim = ", ".join(f"{v:+.3f}" for v in r["swim_mm"])
        circ = f"{r['circulation']:.3g}" if r["circulation"] is not None else ""
        out.append(f"| {r['sweep']}/{r['index']} | {r['cells'][0]}x{r['cells'][1]} | r/{r['r_over_dx']:.0f} "
                   f"| {100 * r['box'][0]:.2f} x {100 * r['box'][1]:.0f} | {1e3 * r['dt']:.4g} | {r['mu']:g} "
                   f"| {r['rise']:g}/{r['hold']:g}/{r['release']:g} | {swim} | {r['contraction_pct']:.2f} "
                   f"| {r['hyperextension_pct']:.2f} | {r['overshoot_pct']:.2f} | {r['min_J']:.3f} | {circ} "
                   f"| {r['wall_s']:.0f} |")
    return out


def convergence(rows: list[dict]) -> list[str]:
    rows = sorted(rows, key=lambda r: r["r_over_dx"])
    rows = [r for r in rows if r["r_over_dx"] >= 15.9]      # the h-halving sequence r/16, r/32, ...
    n_cyc = min(len(r["swim_mm"]) for r in rows)
    out = ["", "Convergence (grids r/16, r/32, ... halving; the three finest):", "",
           "| cycle | " + " | ".join(f"r/{r['r_over_dx']:.0f}" for r in rows)
           + " | finest difference | observed order p | Richardson | converged (criterion) |",
           "|" + "---|" * (len(rows) + 5)]
    for c in range(n_cyc):
        vals = [r["swim_mm"][c] for r in rows]
        rc = richardson(vals)
        p = f"{rc['p']:.2f}" if "p" in rc else rc.get("note", "none (not monotone)")
        ri = f"{rc['richardson']:+.3f}" if "richardson" in rc else "none"
        out.append(f"| {c + 1} | " + " | ".join(f"{v:+.3f}" for v in vals)
                   + f" | {rc.get('diff_finest', float('nan')):+.3f} | {p} | {ri} | "
                   + ("yes" if rc.get("converged") else "no") + " |")
    for key, name in (("contraction_pct", "contraction % r"), ("overshoot_pct", "overshoot % r"),
                      ("min_J", "min J")):
        vals = [r[key] for r in rows]
        rc = richardson(vals)
        p = f"{rc['p']:.2f}" if "p" in rc else "none"
        ri = f"{rc['richardson']:.3f}" if "richardson" in rc else "none"
        out.append(f"| {name} | " + " | ".join(f"{v:.3f}" for v in vals)
                   + f" | {rc.get('diff_finest', float('nan')):+.3f} | {p} | {ri} | |")
    return out


def figure(rows: list[dict], path: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = sorted(rows, key=lambda r: r["r_over_dx"])
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    n_cyc = min(len(r["swim_mm"]) for r in rows)
    x = [r["r_over_dx"] for r in rows]
    for c in range(n_cyc):
        ax.plot(x, [r["swim_mm"][c] for r in rows], "o-", label=f"cycle {c + 1}")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xscale("log", base=2)
    ax.set_xticks(x, [f"r/{v:.0f}" for v in x])
    ax.set_xlabel("grid spacing dx")
    ax.set_ylabel("swim per cycle (mm, + forward)")
    ax.set_title("axisymmetric bell, shipped pulse: swim per cycle against the grid")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def placement_figure(groups: list[dict], path: Path):
    """The first cycle's swim against the bell's shift inside a cell, one line per grid and node
    spacing with at least three placements; the value at shift 0 is drawn again at 1 (open
    marker): a whole-cell shift is an exact symmetry.  Dashed: each line's mean."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    for g in (g for g in groups if len(g["values"]) >= 3):
        label = f"r/{g['r_over_dx']:.0f}, nodes h/{g['point_density']:g} (mean {g['mean']:+.2f})"
        line, = ax.plot(g["shifts"], g["values"], "o-", label=label)
        if g["shifts"][0] == 0:
            ax.plot([g["shifts"][-1], 1.0], [g["values"][-1], g["values"][0]], "-", color=line.get_color())
            ax.plot([1.0], [g["values"][0]], "o", mfc="none", color=line.get_color())
        ax.axhline(g["mean"], color=line.get_color(), ls="--", lw=0.8)
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("bell raised by (cells)")
    ax.set_ylabel("first cycle's swim (mm, + forward)")
    ax.set_title("axisymmetric bell: swim against its placement on the grid")
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def drift_figure(distinct: list[tuple[dict, dict, tuple]], path: Path):
    """From :func:`distinct_first_cycles`.  Left: the first cycle's swim against its drift speed
    U_d, every distinct run, one colour per grid.
    Right: the first cycle's swim history of every point at r/64 and finer with the nodes h/4
    (placements and 1 % changes alike), one colour per grid: the histories agree through the
    stroke and fan out in the coast."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.4))
    grids = sorted({round(r["r_over_dx"]) for r, _, _ in distinct})
    colour = {g: f"C{i}" for i, g in enumerate(grids)}
    seen = set()
    for r, c, (t, x) in distinct:
        g = round(r["r_over_dx"])
        ax.plot(c["drift_speed"], c["swim"], "o", color=colour[g], label=None if g in seen else f"r/{g}")
        seen.add(g)
        if g >= 64 and r["point_density"] == 4.0:
            m = [i for i, v in enumerate(t) if v <= r["period"] + 1e-9]
            bx.plot([t[i] for i in m], [x[i] for i in m], "-", lw=0.8, color=colour[g])
    for g in grids:
        if g >= 64:
            bx.plot([], [], "-", color=colour[g], label=f"r/{g}, nodes h/4")
    ax.axhline(0, color="k", lw=0.6)
    ax.axvline(0, color="k", lw=0.6)
    ax.set_xlabel("drift speed over the last 0.8 s, U_d (mm/s)")
    ax.set_ylabel("first cycle's swim (mm, + forward)")
    ax.set_title("first cycle: its net follows the drift")
    ax.legend(fontsize=8)
    bx.axhline(0, color="k", lw=0.6)
    bx.axvline(0.5, color="k", lw=0.6, ls=":")
    bx.set_xlabel("t (s)")
    bx.set_ylabel("swim distance (mm, + forward)")
    bx.set_title("first cycle's histories: one stroke, many coasts")
    bx.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def copy_point_files(rows: list[dict], out: Path):
    """Each point's summary.json, case.toml and diagnostics.csv to OUT/points/<sweep>_<index>/."""
    for r in rows:
        dst = out / "points" / f"{r['sweep']}_{r['index']}"
        dst.mkdir(parents=True, exist_ok=True)
        for name in ("summary.json", "case.toml", "diagnostics.csv"):
            shutil.copy2(r["dir"] / name, dst / name)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweeps", nargs="+", type=Path)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--converge", action="store_true")
    ap.add_argument("--placement", metavar="NAME", help="pool the sweeps' points and write NAME.md: the first "
                    "cycle's mean, sd and range over the bell's placements per grid and node spacing")
    ap.add_argument("--drift", metavar="NAME", help="pool the sweeps' points and write NAME.md: each cycle's "
                    "stroke, coast and drift speed (ibfsi.bodies.bell_metrics.stroke_and_drift), and NAME.png")
    ap.add_argument("--long", metavar="NAME", help="pool the sweeps' points and write NAME.md: addendum 23's "
                    "long-window swim (cycles 11-20) per point and the time-step verdict")
    ap.add_argument("--reference", nargs="*", default=[], metavar="SWEEP/INDEX=DIR", help="with --long: "
                    "compare that point's first ten cycles with the run stored in DIR (a point directory)")
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    if a.long:
        rows = [r for sweep in a.sweeps for r in load_points(sweep.expanduser())]
        refs = {}
        for item in a.reference:
            key, d = item.split("=", 1)
            d = Path(d).expanduser()
            refs[key] = load_point(d, d.name)
            if refs[key] is None:
                raise SystemExit(f"--reference {item}: {d} holds no completed run")
        lines = [f"# {a.long}", "", "Twenty cycles (docs/axisymmetric/criteria.md, addenda 23-25; "
                 "tools/axisymmetric_table.py --long). Swim in mm per cycle, + forward. S_long: the mean over "
                 "cycles 11-20; SE = sd / sqrt(10), a lower bound (the cycles are correlated).", ""]
        lines += long_section(rows, refs)
        lines += ["", "| point | swim per cycle (mm) |", "|---|---|"]
        lines += [f"| {r['sweep']}/{r['index']} | {', '.join(f'{x:+.3f}' for x in r['swim_mm'])} |" for r in rows]
        cycles_figure(rows, a.out / f"{a.long}_cycles.png")
        lines += ["", f"![swim per cycle over the run]({a.long}_cycles.png)"]
        (a.out / f"{a.long}.md").write_text("\n".join(lines) + "\n")
        copy_point_files(rows, a.out)
        print("\n".join(lines))
        return
    if a.drift:
        from ibfsi.bodies.bell_metrics import stroke_and_drift

        rows = [r for sweep in a.sweeps for r in load_points(sweep.expanduser())]
        histories = [point_history(r) for r in rows]     # each diagnostics.csv read once
        lines = [f"# {a.drift}", "", "Each cycle of each point split into its stroke (the first quarter of the "
                 "cycle: 0-0.5 s, the pulse and the recoil) and its coast (the rest), with the drift speed U_d "
                 "(the least-squares slope of the swim over the last 0.8 s of the cycle) and the stroke's peak "
                 "speeds (tools/axisymmetric_table.py --drift; `ibfsi.bodies.bell_metrics.stroke_and_drift`). Swim in mm (+ forward), speeds "
                 "in mm/s. Shift: the bell raised by that many cells above its default centre.", "",
                 "| point | grid | nodes | dt (ms) | shift (cells) | tension ratio | viscosity (Pa s) | mu (Pa) "
                 "| cycle | swim | stroke | coast | drift speed U_d | U_d x 0.75 T | peak speeds in the stroke |",
                 "|" + "---|" * 15]
        for r, (t, x) in zip(rows, histories):
            for c in stroke_and_drift(t, x, r["period"], cycles=r["cycles"]):
                lines.append(f"| {r['sweep']}/{r['index']} | r/{r['r_over_dx']:.0f} | h/{r['point_density']:g} "
                             f"| {1e3 * r['dt']:.4g} | {r['shift_cells']:g} | {r['tension_ratio']:g} "
                             f"| {r['viscosity']:g} | {r['mu']:g} | {c['cycle']} | {c['swim']:+.3f} "
                             f"| {c['stroke']:+.3f} | {c['coast']:+.3f} | {c['drift_speed']:+.3f} "
                             f"| {0.75 * r['period'] * c['drift_speed']:+.3f} "
                             f"| {c['peak_forward']:+.2f} / {c['peak_backward']:+.2f} |")
        distinct = distinct_first_cycles(rows, histories)
        fine = [(c["drift_speed"], c["swim"]) for r, c, _ in distinct if r["r_over_dx"] >= 63.9]
        if len(fine) > 2:
            f = drift_fit(fine)
            lines += ["", f"**The first cycle against its drift speed**, {f['n']} distinct runs at r/64 and finer "
                      f"(a first cycle run twice counted once): swim = {f['intercept']:+.3f} mm + "
                      f"{f['slope']:.3f} s x U_d, correlation {f['corr']:.3f}; residual sd {f['residual_sd']:.3f} mm "
                      f"against the swim's own sd {f['sd']:.3f} mm."]
        drift_figure(distinct, a.out / f"{a.drift}.png")
        lines += ["", f"![the first cycle's stroke and drift]({a.drift}.png)"]
        (a.out / f"{a.drift}.md").write_text("\n".join(lines) + "\n")
        print("\n".join(lines))
        return
    if a.placement:
        rows = [r for sweep in a.sweeps for r in load_points(sweep.expanduser())]
        lines = [f"# {a.placement}", "", "The first cycle's swim (mm, + forward) over the bell's placements on the "
                 "grid (shift in cells above the default centre; docs/axisymmetric/criteria.md, addenda 11 and 12; "
                 "tools/axisymmetric_table.py --placement). Sign given (addendum 11) where |mean| > sd; SE = sd / "
                 "sqrt(n); A1: the first Fourier harmonic's amplitude of the swim against the shift (equally "
                 "spaced shifts only).", "",
                 "| grid | nodes | dt (ms) | shifts (cells) | first cycle per shift (mm) | mean (mm) | sd (mm) "
                 "| range (mm) | sign given | SE (mm) | mean +- 2 SE (mm) | A1 (mm) |",
                 "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        groups = placement_stats(rows)
        for g in groups:
            lo, hi = g["interval"]
            a1 = "" if g["harmonic1"] is None else f"{g['harmonic1']:.3f}"
            iv = "" if math.isnan(g["se"]) else f"{lo:+.3f} to {hi:+.3f}"
            se = "" if math.isnan(g["se"]) else f"{g['se']:.3f}"
            lines.append(f"| {g['cells'][0]}x{g['cells'][1]} (r/{g['r_over_dx']:.0f}) | h/{g['point_density']:g} "
                         f"| {1e3 * g['dt']:.4g} | {', '.join(f'{x:g}' for x in g['shifts'])} "
                         f"| {', '.join(f'{x:+.3f}' for x in g['values'])} | {g['mean']:+.3f} | {g['sd']:.3f} "
                         f"| {g['range']:.3f} | {'yes' if g['sign_given'] else 'no'} | {se} | {iv} | {a1} |")
        placement_figure(groups, a.out / f"{a.placement}.png")
        lines += ["", f"![swim against the placement]({a.placement}.png)"]
        (a.out / f"{a.placement}.md").write_text("\n".join(lines) + "\n")
        print("\n".join(lines))
        return
    for sweep in a.sweeps:
        rows = load_points(sweep.expanduser())
        if not rows:
            print(f"{sweep}: no completed point")
            continue
        lines = [f"# {sweep.name}", "", f"Completed points: {len(rows)} (tools/axisymmetric_table.py).", ""]
        lines += table(rows)
        late = late_section(rows)
        if late:
            lines += late
            cycles_figure(rows, a.out / f"{sweep.name}_cycles.png")
            lines += ["", f"![swim per cycle over the run]({sweep.name}_cycles.png)"]
        if a.converge:
            lines += convergence(rows)
            figure(rows, a.out / f"{sweep.name}.png")
            lines += ["", f"![swim per cycle against the grid]({sweep.name}.png)"]
        (a.out / f"{sweep.name}.md").write_text("\n".join(lines) + "\n")
        with (a.out / f"{sweep.name}.csv").open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["point", "cells", "r_over_dx", "R", "L_z", "dt", "mu", "rise", "hold", "release",
                        "swim_per_cycle_mm", "contraction_pct", "hyperextension_pct", "overshoot_pct",
                        "min_J", "circulation", "wall_s"])
            for r in rows:
                w.writerow([f"{r['sweep']}/{r['index']}", "x".join(map(str, r["cells"])), f"{r['r_over_dx']:.3f}",
                            r["box"][0], r["box"][1], r["dt"], r["mu"], r["rise"], r["hold"], r["release"],
                            " ".join(f"{v:.6f}" for v in r["swim_mm"]), r["contraction_pct"],
                            r["hyperextension_pct"], r["overshoot_pct"], r["min_J"], r["circulation"], r["wall_s"]])
        copy_point_files(rows, a.out)
        print("\n".join(lines))


if __name__ == "__main__":
    main()
