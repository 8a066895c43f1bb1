"""Quick-look figures of one run: ``RUN/figures/timeseries.png`` and ``snapshots.png``.

Written at the end of every run (completed, diverged or interrupted) and by
``ibfsi plot RUN``; matplotlib with the Agg backend, no display needed.

* ``timeseries.png``: the probes' time series from ``diagnostics.csv``, grouped —
  turn angles, margin excursions, swim distance, circulations, kinetic energy,
  max |div u| and CFL, min J;
* ``snapshots.png``: the body at the snapshot times (``snapshots/*.npz``, seven
  evenly spaced times written during the run) over the out-of-plane vorticity of
  the turn plane (2D: the plane; 3D: the plane through the body centroid that
  contains the pacemaker direction and the axis), the body coloured by active tension.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

GROUPS = [
    ("turn (deg)", ["turn_angle_deg", "axis_turn_deg"]),
    ("margin excursion (% of r)", ["margin_inside_pct", "margin_outside_pct"]),
    ("axial swim distance (m)", ["swim_distance_axial"]),
    ("stopping-vortex circulation (m²/s)", ["circulation_inside", "circulation_outside"]),
    ("kinetic energy (J or J/m)", ["kinetic_energy"]),
    ("max |div u| (1/s), CFL", ["max_divergence", "cfl"]),
    ("solid: min J, volume change", ["min_J", "solid_volume_rel"]),
    ("wave arrival: margin displacement (m)", ["disp_sector_centre", "disp_opposite"]),
]
N_SNAPSHOTS = 7


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def read_diagnostics(path) -> dict[str, np.ndarray]:
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    out = {}
    for k in (rows[0] if rows else {}):
        try:
            out[k] = np.array([float(r[k]) if r[k] not in ("", None) else np.nan for r in rows])
        except ValueError:
            continue
    return out


def timeseries(run: Path, out: Path) -> Path | None:
    f = run / "diagnostics.csv"
    if not f.exists():
        return None
    d = read_diagnostics(f)
    if "t" not in d or len(d["t"]) < 2:
        return None
    groups = [(lab, [k for k in keys if k in d and np.isfinite(d[k]).any()]) for lab, keys in GROUPS]
    groups = [g for g in groups if g[1]]
    plt = _plt()
    n = len(groups)
    cols = 2 if n > 1 else 1
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(11, 2.6 * rows), squeeze=False, sharex=True)
    for ax, (lab, keys) in zip(axes.ravel(), groups):
        for k in keys:
            ax.plot(d["t"], d[k], label=k)
        ax.set_ylabel(lab, fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    fig.suptitle(run.name, fontsize=10)
    fig.tight_layout()
    path = out / "timeseries.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def snapshot_arrays(model, fields) -> dict:
    """What ``snapshots.png`` needs at one time: the turn-plane vorticity of ``fields``
    (:class:`ibfsi.output_fields.OutputFields`) and the body nodes near that plane."""
    g = model.grid
    out = {"t": np.array(model.t)}
    om, S, V, _ = fields.turn_plane
    out.update(omega=om.astype(np.float32), s=S[:, 0].astype(np.float32), v=V[0].astype(np.float32))
    if model.body is not None:
        x, e_p = fields.body_x, fields.e_p
        rel = x - fields.centroid
        s_b, v_b = rel @ e_p, rel[:, -1]
        keep = np.ones(len(x), bool)
        if g.dim == 3:  # nodes within one cell of the plane
            n = np.cross(np.eye(3)[2], e_p)
            keep = np.abs(rel @ n) < max(g.h)
        T = model.body.mesh.nodal_average(model.body.tension)
        out.update(body_s=s_b[keep].astype(np.float32), body_v=v_b[keep].astype(np.float32),
                   body_T=T[keep].astype(np.float32))
    elif getattr(model, "structure", None) is not None:   # a rod: its centreline (no tension)
        rel = model.structure.box_positions() - fields.centroid
        out.update(body_s=(rel @ fields.e_p).astype(np.float32), body_v=rel[:, -1].astype(np.float32),
                   body_T=np.zeros(len(rel), np.float32))
    return out


VORTICITY_PERCENTILE = 99.0   # each panel's colour range: this percentile of its |omega| (robust)


def vorticity_range(omega) -> float:
    """A panel's symmetric colour limit: the ``VORTICITY_PERCENTILE`` of |omega| over the plane,
    so that the wake, not the few cells of the wall's shear layer, sets the scale."""
    a = np.abs(np.asarray(omega, dtype=np.float64))
    a = a[np.isfinite(a)]
    return float(np.percentile(a, VORTICITY_PERCENTILE)) if a.size and a.max() > 0 else 1e-30


def snapshots(run: Path, out: Path) -> Path | None:
    """``snapshots.png``: the turn-plane vorticity over the whole box section at each snapshot
    time (equal axes, the panel = the box), each panel on its own robust colour range (its title
    gives it), the body nodes near the plane coloured by their active tension."""
    files = sorted((run / "snapshots").glob("snap_*.npz"))
    if not files:
        return None
    plt = _plt()
    data = [dict(np.load(f)) for f in files]
    tmax = max((float(d["body_T"].max()) for d in data if "body_T" in d and d["body_T"].size), default=0.0)
    n = len(data)
    cols = min(n, 4)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.3 * cols, 3.4 * rows), squeeze=False)
    for ax, d in zip(axes.ravel(), data):
        s, v = d["s"], d["v"]
        hs = (s.max() - s.min()) / max(len(s) - 1, 1)
        hv = (v.max() - v.min()) / max(len(v) - 1, 1)
        ext = [s.min() - hs / 2, s.max() + hs / 2, v.min() - hv / 2, v.max() + hv / 2]   # cell edges
        order_s, order_v = np.argsort(s), np.argsort(v)
        img = d["omega"][np.ix_(order_s, order_v)].T
        lim = vorticity_range(img)
        ax.imshow(img, origin="lower", extent=ext, cmap="RdBu_r", vmin=-lim, vmax=lim, aspect="equal",
                  interpolation="nearest")
        if "body_s" in d:
            ax.scatter(d["body_s"], d["body_v"], c=d["body_T"], s=1.0, cmap="Greens", vmin=0,
                       vmax=tmax if tmax > 0 else 1.0, edgecolors="k", linewidths=0.03)
        ax.set_xlim(ext[0], ext[1])
        ax.set_ylim(ext[2], ext[3])
        ax.set_title(f"t = {float(d['t']):.3g} s   |ω| ≤ {lim:.2g} 1/s", fontsize=8)
        ax.tick_params(labelsize=6)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    fig.suptitle(f"{run.name}: vorticity in the turn plane (red > 0; each panel's colour range is its "
                 f"{VORTICITY_PERCENTILE:g}th percentile of |ω|), body coloured by active tension (green)",
                 fontsize=9)
    fig.tight_layout()
    path = out / "snapshots.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def animation(run: Path, out: Path) -> list[Path]:
    """``animation.gif`` (Pillow) of the snapshots, one frame each at 2 frames/s, and
    ``animation.mp4`` when ffmpeg is on the PATH."""
    import shutil

    files = sorted((run / "snapshots").glob("snap_*.npz"))
    if len(files) < 2:
        return []
    plt = _plt()
    from matplotlib.animation import FFMpegWriter, PillowWriter

    data = [dict(np.load(f)) for f in files]
    lim = max(float(np.nanpercentile(np.abs(d["omega"]), 99.5)) for d in data) or 1e-30
    tmax = max((float(d["body_T"].max()) for d in data if "body_T" in d and d["body_T"].size), default=0.0)
    fig, ax = plt.subplots(figsize=(4.0, 3.6))
    written = []
    writers = [(PillowWriter(fps=2), out / "animation.gif")]
    if shutil.which("ffmpeg"):
        writers.append((FFMpegWriter(fps=2), out / "animation.mp4"))
    for writer, path in writers:
        with writer.saving(fig, str(path), dpi=80):
            for d in data:
                ax.clear()
                s, v = d["s"], d["v"]
                img = d["omega"][np.ix_(np.argsort(s), np.argsort(v))].T
                ax.imshow(img, origin="lower", extent=[s.min(), s.max(), v.min(), v.max()], cmap="RdBu_r",
                          vmin=-lim, vmax=lim, aspect="equal")
                if "body_s" in d:
                    ax.scatter(d["body_s"], d["body_v"], c=d["body_T"], s=1.5, cmap="Greens", vmin=0,
                               vmax=tmax if tmax > 0 else 1.0, edgecolors="k", linewidths=0.05)
                ax.set_title(f"{run.name}: t = {float(d['t']):.3g} s", fontsize=9)
                ax.tick_params(labelsize=6)
                writer.grab_frame()
        written.append(path)
    plt.close(fig)
    return written


def make_figures(run) -> list[Path]:
    run = Path(run)
    out = run / "figures"
    out.mkdir(exist_ok=True)
    figs = [p for p in (timeseries(run, out), snapshots(run, out)) if p is not None]
    return figs + animation(run, out)
