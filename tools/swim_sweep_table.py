"""Tables and figures of the swimming robots' sweeps (issue 37), the documents' points overlaid.

    python tools/swim_sweep_table.py SWEEP_DIR [--x structure.drive.fish.frequency] [--doc fish]
                                     [--forward -1] [--length 0.15]

For each completed point (docs/structures/swim_criteria.md says what is reported and why):

* ``U``: the core's mean speed along its tether per cycle once periodic (``core_speed_axial`` of
  the summary, ``ibfsi/structure/probes.py``), times ``--forward`` (the fish's head is ahead of
  its root, against the rod's axis: -1; a robot whose speed is counted along the tether: +1);
* ``U_window``: the mean over the whole periods of the drive probe's analysis window
  ``[max(ramp-up, t_end / 2), t_end]``, ``(X(t_end) - X(start)) / (periods T)`` from
  ``core_displacement_axial`` (linear between samples), and its two halves' means (the
  resolution of U: their difference);
* ``A``: the tail's lateral peak to peak in the box's frame (``tip_lab_peak_to_peak``), the
  bending from the carried root (``tip_peak_to_peak``), the head's pitch range in the window;
* ``St = f A / |U|``, ``Re = l |U| / nu`` (``--length`` l, the fluid's nu = mu / rho);
* with a linkage (the DE jellyfish, addendum 5 of the criteria): the stroke's range over the
  window, the exhale time (:func:`exhale_time`) and the linkage's work in the last whole period;
* the cost: ``mobility_updates`` (where the summary has it) and the wall seconds.

Writes SWEEP_DIR/<name>_table.md and <name>.png (forward speed and St against the swept key,
and each point's core displacement against time).  The documents' values are labelled as such
and never fitted.
"""

from __future__ import annotations

import argparse
import csv
import json
import tomllib
from pathlib import Path

import numpy as np

from drive_sweep_table import _window, completed_points

DOCS = {
    # document 002 (DEA fish, tethered, 5 kV): 37.2 mm/s at 0.75 Hz, the peak; backward at 3 Hz
    # (its value is not printed); St = 0.47 with a tail amplitude of 23.5 mm at the peak
    "fish": dict(points=[(0.75, 37.2e-3)], label="document 002: peak 37.2 mm/s at 0.75 Hz",
                 signs=[(3.0, -1)], sign_label="document 002: backward at 3 Hz"),
    # document 001 (piezo jellyfish, 100 V): best 10 mm/s at 0.8 Hz, best band 0.7-1.1 Hz; with
    # rectangular tentacles at 2.9 Hz, 10 mm in 20 s
    "piezo_jelly": dict(points=[(0.8, 10e-3), (2.9, 0.5e-3)], band=(0.7, 1.1),
                        label="document 001: 10 mm/s at 0.8 Hz; 0.5 mm/s at 2.9 Hz (rect. tentacles)"),
    # document 000 (DE jellyfish, 5 kV sawtooth): upward 0.024, 1.6, 2.0, 2.05 mm/s at 1.4, 1.6,
    # 1.8, 2.0 Hz carrying its pressure sensor; 5 mm/s at 2 Hz without it
    "de_jelly": dict(points=[(1.4, 0.024e-3), (1.6, 1.6e-3), (1.8, 2.0e-3), (2.0, 2.05e-3)],
                     extra=[(2.0, 5e-3)], label="document 000: with its sensor",
                     extra_label="document 000: without the sensor"),
}


def window_speed(t, X, start: float, periods: int, f: float) -> dict:
    """The mean speed over the window and over its two halves (whole periods each, where the
    window has at least two)."""
    def mean(t0, t1):
        return float((np.interp(t1, t, X) - np.interp(t0, t, X)) / (t1 - t0))
    end = start + periods / f
    out = {"U_window": mean(start, end)}
    if periods >= 2:
        h = (periods // 2) / f
        out["U_first_half"] = mean(end - 2 * h, end - h)
        out["U_second_half"] = mean(end - h, end)
    return out


def exhale_time(t, stroke, period: float) -> float | None:
    """The DE jellyfish's exhale (docs/structures/swim_criteria.md, addendum 5): in the last whole
    period whose stroke maximum has a following minimum inside the data, the time from that
    maximum to the minimum after it (within one period); None if no such period."""
    t, stroke = np.asarray(t, float), np.asarray(stroke, float)
    n = int(np.floor(t[-1] / period + 1e-9))
    for k in range(n - 1, max(n - 3, -1), -1):
        sel = (t >= k * period - 1e-9) & (t <= (k + 1) * period + 1e-9)
        if sel.sum() < 3:
            continue
        i_max = np.flatnonzero(sel)[np.argmax(stroke[sel])]
        after = np.flatnonzero((t >= t[i_max]) & (t <= t[i_max] + period + 1e-9))
        i_min = after[np.argmin(stroke[after])]
        if after[0] < i_min < after[-1]:          # an interior minimum: the stroke came back
            return float(t[i_min] - t[i_max])
    return None


def point_metrics(p: Path, forward: float, length: float) -> dict | None:
    s = json.loads((p / "summary.json").read_text())
    if s.get("status") != "completed":
        return None
    case = tomllib.loads((p / "case.toml").read_text())
    rows = list(csv.DictReader(open(p / "diagnostics.csv")))
    t = np.array([float(r["t"]) for r in rows])
    X = np.array([float(r["core_displacement_axial"]) for r in rows])
    pitch = np.array([float(r["core_pitch_deg"]) for r in rows])
    t, X = np.concatenate([[0.0], t]), np.concatenate([[0.0], X])
    out = {"t": t, "X": forward * X}
    win = _window(t, case)
    f = case["structure"]["drive"][0]["frequency"]
    if win is not None:
        start, periods, f, _ = win
        out.update({k: forward * v for k, v in window_speed(t, X, start, periods, f).items()})
        sel = t[1:] >= start - 1e-9
        out["pitch_range_deg"] = float(pitch[sel].max() - pitch[sel].min())
    U = s.get("core_speed_axial")
    out["U"] = forward * U if U is not None else None
    out["periodic"] = s.get("core_periodic")
    out["cycles_to_periodic"] = s.get("core_cycles_to_periodic")
    out["A_lab"] = s.get("tip_lab_peak_to_peak")
    out["A_bend"] = s.get("tip_peak_to_peak")
    nu = case["fluid"]["viscosity"] / case["fluid"]["density"]
    Uref = out["U"] if out["periodic"] else out.get("U_window")
    out["U_reported"] = Uref
    if Uref and out["A_lab"]:
        out["St"] = f * out["A_lab"] / abs(Uref)
        out["Re"] = length * abs(Uref) / nu
    if "linkage_stroke" in rows[0]:               # the DE jellyfish's linkage (addendum 5)
        stroke = np.array([float(r["linkage_stroke"]) for r in rows])
        if win is not None:                       # over the window's samples (sel, above)
            out["stroke_range"] = float(stroke[sel].max() - stroke[sel].min())
        out["exhale_s"] = exhale_time(t[1:], stroke, 1.0 / f)
        work = s.get("linkage_work_per_cycle") or []
        out["linkage_work"] = work[-1] if work else None
    out["mobility_updates"] = s.get("mobility_updates")
    out["wall_seconds"] = s.get("wall_seconds")
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep")
    ap.add_argument("--x", default="structure.drive.fish.frequency", help="the swept key")
    ap.add_argument("--doc", choices=sorted(DOCS), help="the document's values to overlay")
    ap.add_argument("--forward", type=float, default=-1.0,
                    help="sign of forward along the tether (the fish, head at the root: -1)")
    ap.add_argument("--length", type=float, default=0.15, help="the length l of Re = l U / nu, m")
    ap.add_argument("--name", default=None)
    a = ap.parse_args(argv)
    root = Path(a.sweep)
    name = a.name or root.name
    rows = completed_points(root, a.x, lambda p: point_metrics(p, a.forward, a.length))
    rows.sort(key=lambda r: r["x"])
    keys = ["U_reported", "U", "periodic", "cycles_to_periodic", "U_window", "U_first_half", "U_second_half",
            "A_lab", "A_bend", "pitch_range_deg", "St", "Re", "wall_seconds"]
    if any("stroke_range" in r["m"] or "exhale_s" in r["m"] for r in rows):
        keys[-1:-1] = ["stroke_range", "exhale_s", "linkage_work"]
    if any(r["m"].get("mobility_updates") is not None for r in rows):
        keys.insert(len(keys) - 1, "mobility_updates")
    unit = {"U_reported": 1e3, "U": 1e3, "U_window": 1e3, "U_first_half": 1e3, "U_second_half": 1e3,
            "A_lab": 1e3, "A_bend": 1e3, "stroke_range": 1e3, "linkage_work": 1e3}
    suffix = {"stroke_range": " (mm)", "linkage_work": " (mJ)"}
    head = [k + suffix.get(k, " (mm/s)" if k.startswith("U") else " (mm)" if k.startswith("A_") else "")
            for k in keys]
    lines = [f"# {name}", "", "Forward speed U (towards the head for the fish), the tail's peak to peak A; "
             "U_reported is U where the run became periodic, else U_window (docs/structures/swim_criteria.md).", "",
             f"| point | {a.x} | grid | dt (s) | t_end (s) | " + " | ".join(head) + " |",
             "|" + "---|" * (5 + len(keys))]
    for r in rows:
        vals = []
        for k in keys:
            v = r["m"].get(k)
            if isinstance(v, float):
                v = v * unit.get(k, 1.0)
            vals.append("" if v is None else f"{v:.4g}" if isinstance(v, float) else str(v))
        lines.append(f"| {r['point']} | {r['x']:g} | {'x'.join(map(str, r['cells']))} | {r['dt']:g} | "
                     f"{r['t_end']:.4g} | " + " | ".join(vals) + " |")
    (root / f"{name}_table.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    if not rows:
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(14, 3.9), layout="constrained")
    x = np.array([r["x"] for r in rows])
    U = np.array([np.nan if r["m"]["U_reported"] is None else r["m"]["U_reported"] for r in rows])
    per = np.array([bool(r["m"]["periodic"]) for r in rows])
    axes[0].plot(x, U * 1e3, "-", color="tab:blue")
    axes[0].plot(x[per], U[per] * 1e3, "o", color="tab:blue", label="ibfsi: periodic")
    axes[0].plot(x[~per], U[~per] * 1e3, "o", mfc="none", color="tab:blue", label="ibfsi: not periodic (window mean)")
    axes[0].axhline(0.0, color="0.5", lw=0.8)
    axes[0].set_ylabel("forward speed (mm/s)")
    doc = DOCS.get(a.doc)
    if doc:
        xs = [p[0] for p in doc.get("points", [])]
        ys = [p[1] * 1e3 for p in doc.get("points", [])]
        ours = np.nanmax(np.abs(U)) * 1e3 if np.isfinite(U).any() else 0.0
        if ours > 0 and max(ys) > 5 * ours:      # the document's points would flatten ours: inset them
            axes[0].set_ylim(-1.5 * ours, 1.5 * ours)
            lo, hi = min(x.min(), min(xs)), max(x.max(), max(xs))
            for i, (xd, yd) in enumerate(zip(xs, ys)):
                # near an edge of the axis the label runs inwards, so that it is not clipped; labels
                # alternate in height, so that two of them do not overlap
                ha = "left" if xd < lo + 0.2 * (hi - lo) else "right" if xd > hi - 0.2 * (hi - lo) else "center"
                axes[0].annotate(f"document: {yd:.3g} mm/s at {xd:g} Hz\n(off scale: {yd / ours:.0f} x our max |U|)",
                                 (xd, 1.5 * ours), xytext=(xd, (0.95 - 0.45 * (i % 2)) * ours), color="r",
                                 fontsize=7, ha=ha,
                                 va="center", arrowprops=dict(arrowstyle="->", color="r"))
            axes[0].plot([], [], "r*", ms=11, label=doc["label"] + " (off scale)")
        else:
            axes[0].plot(xs, ys, "r*", ms=11, label=doc["label"])
        if doc.get("extra"):
            axes[0].plot([p[0] for p in doc["extra"]], [p[1] * 1e3 for p in doc["extra"]], "m^", ms=9,
                         label=doc["extra_label"])
        if doc.get("band"):
            axes[0].axvspan(*doc["band"], color="r", alpha=0.1, label="document: best band")
        for xv, sgn in doc.get("signs", []):
            lo = axes[0].get_ylim()[0]
            axes[0].annotate("document: backward", (xv, 0.0), xytext=(xv, 0.6 * lo),
                             arrowprops=dict(arrowstyle="->", color="r"), color="r", fontsize=7, ha="center")
    St = np.array([np.nan if r["m"].get("St") is None else r["m"]["St"] for r in rows])
    if np.isfinite(St).any():
        axes[1].plot(x, St, "s-", color="tab:green", label="ibfsi: St = f A / |U|")
        if a.doc == "fish":
            axes[1].plot([0.75], [0.47], "r*", ms=11, label="document 002: St = 0.47 at 0.75 Hz")
            axes[1].axhspan(0.25, 0.40, color="0.85", label="fish, 0.25-0.40")
        axes[1].set_ylabel("Strouhal number")
        axes[1].set_yscale("log")
    elif any(r["m"].get("exhale_s") is not None for r in rows):
        # no tail amplitude (a linkage drive): the exhale against the document's 0.15 s instead
        ex = np.array([np.nan if r["m"].get("exhale_s") is None else r["m"]["exhale_s"] for r in rows])
        axes[1].plot(x, ex, "s-", color="tab:green", label="ibfsi: exhale (stroke max to min)")
        axes[1].axhline(0.15, color="r", ls="--", label="document 000: exhale 0.15 s")
        axes[1].set_ylabel("exhale (s)")
        axes[1].set_ylim(0.0, max(0.3, 1.2 * np.nanmax(ex)))
    for r in rows:
        axes[2].plot(r["m"]["t"], r["m"]["X"] * 1e3, lw=1, label=f"{r['x']:g}")
    axes[2].set_xlabel("t (s)")
    axes[2].set_ylabel("forward displacement (mm)")
    axes[2].legend(fontsize=6, ncol=2, title=a.x.split(".")[-1], title_fontsize=6)
    xl = {"frequency": "drive frequency (Hz)", "amplitude": "voltage amplitude (V)"}.get(a.x.split(".")[-1], a.x)
    for ax in axes[:2]:
        ax.set_xlabel(xl)
        ax.legend(fontsize=7)
    for ax in axes:
        ax.grid(alpha=0.3)
    def common(key, fmt, unit=""):      # one value for all points, or "per point" (the table)
        vals = {str(r[key]) for r in rows}
        return fmt(rows[0][key]) + unit if len(vals) == 1 else "per point (table)"

    fig.suptitle(f"{name}: grid {common('cells', lambda v: 'x'.join(map(str, v)))}, "
                 f"dt {common('dt', lambda v: f'{v:g}', ' s')}, t_end {common('t_end', lambda v: f'{v:g}', ' s')} "
                 "(documents' values: not fitted)", fontsize=9)
    fig.savefig(root / f"{name}.png", dpi=120)
    print(f"wrote {root / (name + '.png')}")


if __name__ == "__main__":
    main()
