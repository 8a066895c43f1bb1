"""Tables and figures of the driven robots' sweeps (issue 36), the documents' points overlaid.

    python tools/drive_sweep_table.py SWEEP_DIR [--x structure.drive.fish.amplitude] [--doc fish_voltage]

For each completed point: the drive metrics of its summary.json; where the summary comes from a
code without the periodic split (ibfsi/structure/drive_probes.py, before 7bd2112), they are
recomputed from its diagnostics.csv by the same ``periodic_part`` over the same window.  Writes
SWEEP_DIR/<name>_table.md and <name>.png.  The documents' values (never fitted) are labelled
as such in the figure.
"""

from __future__ import annotations

import argparse
import csv
import json
import tomllib
from pathlib import Path

import numpy as np

from ibfsi.structure.drive_probes import analysis_window, periodic_part

DOCS = {
    # document 002 (DEA fish, head clamped): 49.1 mm peak to peak at 5 kV and 0.25 Hz, "almost
    # linear" in the voltage; thrust peaks near 1.25 and 2.75 Hz at 5 kV
    "fish_voltage": dict(points=[(5000.0, 49.1e-3)], label="document 002: 49.1 mm at 5 kV, 0.25 Hz"),
    "fish_frequency": dict(lines=[1.25, 2.75], label="document 002: thrust peaks (1.25, 2.75 Hz)"),
    # document 001 (piezo drive system in water): resonance about 2.9 Hz (measured), 2.89 Hz (theory)
    "piezo_frequency": dict(lines=[2.9], label="document 001: in-water resonance 2.9 Hz"),
}


def _window(t, case):
    """The probe's analysis window (``ibfsi.structure.drive_probes.analysis_window``) of the case's
    first drive: ``(start, periods, frequency, phase)`` or None."""
    d = case["structure"]["drive"][0]
    f = d["frequency"]
    win = analysis_window(t[-1], f, d.get("ramp_up", 0.0), case["time"]["t_end"])
    return None if win is None else (win[0], win[1], f, d.get("phase", 0.0))


def _halves(t, thrust, periods: int, f: float) -> dict:
    """The mean thrust over the last ``2 (periods // 2)`` whole periods of the window, split into
    two halves of whole periods, and whether it is resolved by the actuation criteria's addendum 1:
    the two halves' means differ by less than a quarter of their mean."""
    if periods < 2:
        return {}
    half = (periods // 2) / f
    t0 = t[-1] - 2 * half
    a = thrust[(t >= t0 - 1e-9) & (t < t0 + half - 1e-9)]
    b = thrust[t >= t0 + half - 1e-9]
    m1, m2 = float(a.mean()), float(b.mean())
    m = 0.5 * (m1 + m2)            # the mean over those 2 x (periods // 2) whole periods
    return {"thrust_mean_first_half": m1, "thrust_mean_second_half": m2,
            "thrust_resolved": bool(abs(m1 - m2) < 0.25 * abs(m))}


def point_metrics(p: Path, recompute: bool = False) -> dict | None:
    s = json.loads((p / "summary.json").read_text())
    if s.get("status") != "completed":
        return None
    case = tomllib.loads((p / "case.toml").read_text())
    if "drive_drift" in s and not recompute:      # the summary has the periodic split
        return s
    rows = list(csv.DictReader(open(p / "diagnostics.csv")))
    t = np.array([float(r["t"]) for r in rows])
    win = _window(t, case)
    if win is None:
        return s
    start, periods, f, phase = win
    sel = t >= start - 1e-9
    out = dict(s)
    for col in [c for c in rows[0] if c.endswith("_deflection")]:
        y = np.array([float(r[col]) for r in rows])[sel]
        pp, drift, _ = periodic_part(t[sel], y, f, phase)
        name = col[: -len("_deflection")]
        out[f"{name}_peak_to_peak"] = pp
        out[f"{name}_peak_to_peak_raw"] = float(y.max() - y.min())
        if name == "tip":
            out["drive_drift"] = drift / pp if pp > 0 else None
    th = np.array([float(r["thrust"]) for r in rows])[sel]
    out["thrust_mean"] = float(th.mean())
    out.update(_halves(t[sel], th, periods, f))
    out["thrust_oscillation"] = periodic_part(t[sel], th, f, phase)[0]
    out["drive_window_periods"] = periods
    out["recomputed_from_diagnostics"] = True
    return out


def _get(case: dict, dotted: str):
    parts = dotted.split(".")
    if len(parts) == 4:
        tables = case[parts[0]][parts[1]]
        return next(t for t in tables if t["name"] == parts[2])[parts[3]]
    return case[parts[0]][parts[1]]


def completed_points(root: Path, x_key: str, metrics):
    """Each completed point of the sweep directory ``root`` whose ``metrics(point_dir)`` is not
    None, as a row: point name, the swept key's value, the metrics, the case (plain TOML), its
    cells, dt and t_end (shared by the sweep tables of tools/)."""
    rows = []
    for p in sorted((root / "points").iterdir()):
        if not (p / "summary.json").exists():
            continue
        m = metrics(p)
        if m is None:
            continue
        case = tomllib.loads((p / "case.toml").read_text())
        rows.append(dict(point=p.name, x=_get(case, x_key), m=m, case=case, cells=case["grid"]["cells"],
                         dt=case["time"]["dt"], t_end=case["time"]["t_end"]))
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep")
    ap.add_argument("--x", required=True, help="the swept key, e.g. structure.drive.fish.frequency")
    ap.add_argument("--doc", choices=sorted(DOCS), help="the document's values to overlay")
    ap.add_argument("--name", default=None)
    ap.add_argument("--recompute", action="store_true",
                    help="recompute the drive metrics from diagnostics.csv (written every step)")
    a = ap.parse_args(argv)
    root = Path(a.sweep)
    name = a.name or root.name
    rows = completed_points(root, a.x, lambda p: point_metrics(p, a.recompute))
    for r in rows:
        r["amplitude"] = r["case"]["structure"]["drive"][0]["amplitude"]
    rows.sort(key=lambda r: (r["amplitude"] == 0, r["x"]))
    keys = ["tip_peak_to_peak", "tip_peak_to_peak_raw", "drive_drift", "thrust_mean", "thrust_mean_first_half",
            "thrust_mean_second_half", "thrust_resolved", "thrust_oscillation",
            "actuator_work_per_cycle", "tip_phase_deg", "drive_window_periods", "tip_frequency_hz", "wall_seconds"]
    lines = [f"# {name}", "", f"| point | {a.x} | V | grid | dt (s) | t_end (s) | " + " | ".join(keys) + " |",
             "|" + "---|" * (6 + len(keys))]
    for r in rows:
        vals = []
        for k in keys:
            v = r["m"].get(k)
            vals.append("" if v is None else f"{v:.4g}" if isinstance(v, float) else str(v))
        lines.append(f"| {r['point']} | {r['x']:g} | {r['amplitude']:g} | {'x'.join(map(str, r['cells']))} | "
                     f"{r['dt']:g} | {r['t_end']:.4g} | " + " | ".join(vals) + " |")
    (root / f"{name}_table.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    driven = [r for r in rows if r["amplitude"] > 0]
    if not driven:
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = np.array([r["x"] for r in driven])
    amp = np.array([r["m"]["tip_peak_to_peak"] for r in driven])
    thr = np.array([r["m"]["thrust_mean"] for r in driven])
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), layout="constrained")
    xl = {"amplitude": "voltage amplitude (V)", "frequency": "drive frequency (Hz)"}.get(a.x.split(".")[-1], a.x)
    axes[0].plot(x, amp * 1e3, "o-", label="ibfsi (this model)")
    axes[0].set_ylabel("tip peak to peak (mm)")
    axes[1].plot(x, thr * 1e3, "s-", color="tab:green", label="ibfsi (this model)")
    axes[1].set_ylabel("clamp's mean thrust (mN)")
    doc = DOCS.get(a.doc)
    if doc:
        for xd, yd in doc.get("points", []):
            axes[0].plot([xd], [yd * 1e3], "r*", ms=12, label=doc["label"])
        for xv in doc.get("lines", []):
            for ax in axes:
                ax.axvline(xv, color="r", ls="--", lw=1)
        if doc.get("lines"):
            axes[1].plot([], [], "r--", label=doc["label"])
    free = [r for r in rows if r["amplitude"] == 0 and r["m"].get("tip_frequency_hz")]
    for r in free:
        axes[0].axvline(r["m"]["tip_frequency_hz"], color="0.4", ls=":", lw=1)
        axes[0].plot([], [], ":", color="0.4", label=f"its own free in-water mode ({r['m']['tip_frequency_hz']:.2f} Hz)")
    c = driven[0]
    for ax in axes:
        ax.set_xlabel(xl)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"{name}: grid {'x'.join(map(str, c['cells']))}, dt {c['dt']:g} s (documents' values: not fitted)",
                 fontsize=9)
    fig.savefig(root / f"{name}.png", dpi=120)
    print(f"wrote {root / (name + '.png')}")


if __name__ == "__main__":
    main()
