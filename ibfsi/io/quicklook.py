"""Quick-look figures of one run: ``RUN/figures/timeseries.png``, ``snapshots.png`` and
``animation.gif``.

Written at the end of every run (completed, diverged or interrupted) and by
``ibfsi plot RUN``; matplotlib with the Agg backend, no display needed.  What each shows:

* ``timeseries.png``: the probes' time series from ``diagnostics.csv``, one panel per kind of
  quantity, each on an axis that shows it — turn angles, margin excursions, swim distance,
  circulations, kinetic energy, max |div u| (log scale: it is round-off, ~1e-14), CFL, min J,
  the solid's relative volume change, the wave's arrival.  The activation's timing (read from
  the run's ``case.toml``) is drawn on every panel: shaded while any muscle is active (from the
  pacemaker's onset to the far side's release, each cycle), and for a travelling wave a dashed
  line when it reaches the far side (the passage time tau);
* ``snapshots.png``: the vorticity at the snapshot times (``snapshots/*.npz``, seven evenly
  spaced times written during the run) with the body over it, coloured by its active tension,
  and the pacemaker's margin marked (a star).  2D: the vorticity omega_z of the plane
  (for the margin ring, the ring seen from above; for the bell, its axial section); 3D: the
  vorticity normal to the turn plane, the vertical plane through the body's centroid along the
  pacemaker's direction; axisymmetric: the meridional plane, both sides of the axis.  Lengths
  are offsets from the body's centroid (r: from the axis), in m; each panel has
  its own colour range (its colour bar), a robust one (:func:`vorticity_range`).  A panel with
  no vorticity at all (t = 0 of a fluid at rest) is not drawn; the title says so;
* ``animation.gif`` (and ``animation.mp4`` with ffmpeg): the same pictures, one frame per
  snapshot, 800 x 700 pixels, on one colour range for the whole run, each frame stamped
  with its time.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np

# (axis label, diagnostics columns, y scale): one panel each, so that no quantity shares an
# axis with another of a different size; "log" for a quantity that spans decades.
GROUPS = [
    ("turn (deg)", ["turn_angle_deg", "axis_turn_deg"], "linear"),
    ("margin excursion (% of r)", ["margin_inside_pct", "margin_outside_pct"], "linear"),
    ("axial swim distance (m)", ["swim_distance_axial"], "linear"),
    ("stopping-vortex circulation (m²/s)", ["circulation_inside", "circulation_outside"], "linear"),
    ("kinetic energy ({energy})", ["kinetic_energy"], "linear"),
    ("max |div u| (1/s), round-off", ["max_divergence"], "log"),
    ("CFL number", ["cfl"], "linear"),
    ("min J (solid's local volume ratio)", ["min_J"], "linear"),
    ("solid volume change (relative)", ["solid_volume_rel"], "linear"),
    ("wave arrival: margin displacement (m)", ["disp_sector_centre", "disp_opposite"], "linear"),
    # a structure (ibfsi.structure.probes, .drive_probes); "*" matches any diagnostics column
    ("deflection along the rod's normal (m)", ["*_deflection"], "linear"),
    ("drive voltage (V)", ["voltage_*"], "linear"),
    ("clamp's reaction along the rod, thrust (N)", ["thrust"], "linear"),
    ("actuators' power on the structure (W)", ["actuator_power"], "linear"),
    # a rigid core (ibfsi.structure.core): its motion and the forces on it
    ("core's displacement (m)", ["core_displacement_axial", "core_displacement_normal"], "linear"),
    ("core's velocity (m/s)", ["core_velocity_axial", "core_velocity_normal"], "linear"),
    ("core's pitch (deg)", ["core_pitch_deg"], "linear"),
    ("forces on the core along the rod's axis (N)",
     ["core_fluid_force_axial", "core_rod_force_axial", "core_support_force_axial"], "linear"),
]
N_SNAPSHOTS = 7
ACTIVE_COLOUR = "tab:orange"
ANIMATION_SIZE = (8.0, 7.0)   # inches at ANIMATION_DPI: 800 x 700 pixels
ANIMATION_DPI = 100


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


# ---------------------------------------------------------------- what the run was
def run_info(run: Path) -> SimpleNamespace:
    """What the figures need from the run's ``case.toml`` (read as plain TOML, so that a run of
    an older version still plots): ``dim``, body ``shape``, ``pacemaker_angle`` and the
    ``activation`` (:class:`ibfsi.activation.Activation`, None without one or when it cannot be
    formed).  Missing pieces are None."""
    from .toml import loads

    info = SimpleNamespace(dim=None, shape=None, pacemaker_angle=0.0, activation=None, axisymmetric=False)
    try:
        doc = loads((Path(run) / "case.toml").read_text())
    except (OSError, ValueError):
        return info
    cells = (doc.get("grid") or {}).get("cells")
    info.dim = len(cells) if isinstance(cells, list) else None
    info.axisymmetric = (doc.get("grid") or {}).get("geometry") == "axisymmetric"
    info.shape = (doc.get("body") or {}).get("shape")
    a = doc.get("activation") or {}
    info.pacemaker_angle = float(a.get("pacemaker_angle", 0.0) or 0.0)
    if info.shape and a.get("pattern", "none") != "none":
        try:
            from ..activation import Activation, from_section

            d = Activation()
            sec = SimpleNamespace(**{"rise": d.rise, "hold": d.hold, "release": d.release,
                                     "period": None, "cycles": 1, "profile": "pulse", **a})
            info.activation = from_section(sec, t_max=1.0)
        except Exception:  # noqa: BLE001  (an unknown pattern or key: no activation marks)
            info.activation = None
    return info


def activation_marks(act, t_end: float) -> tuple[list[tuple[float, float]], list[float]]:
    """The activation's timing over [0, t_end]: the spans while any muscle is active (each cycle
    from its pacemaker onset to the end of the far side's pulse; to t_end when sustained) and
    the times the wave reaches the far side (a travelling wave only: ``bidirectional``'s tau
    each cycle; none for ``uniform``, whose far side fires at once, nor ``sector``, whose far
    side never fires)."""
    if act is None:
        return [], []
    period = act.period if act.repeats else None
    n = 1 if not period else (int(act.cycles) if act.cycles is not None
                              else int(math.ceil(t_end / period)) + 1)
    from ..activation import ACTIVATION_PATTERNS

    far = act.far_side_time()
    last_onset = far if ACTIVATION_PATTERNS[act.pattern].finite_onsets and math.isfinite(far) else 0.0
    one = last_onset + act.duration   # one cycle's activity (inf when sustained)
    spans, arrivals = [], []
    for k in range(n):
        t0 = k * (period or 0.0)
        if t0 > t_end:
            break
        spans.append((t0, min(t0 + one, t_end)))
        if math.isfinite(far) and far > 0 and t0 + far <= t_end:
            arrivals.append(t0 + far)
    return spans, arrivals


def _mark_activation(ax, spans, arrivals):
    for t0, t1 in spans:
        ax.axvspan(t0, t1, color=ACTIVE_COLOUR, alpha=0.12, lw=0)
    for t in arrivals:
        ax.axvline(t, color="0.25", ls="--", lw=0.9)


def _activation_legend(fig, info, spans, arrivals):
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = []
    if spans:
        what = {"bidirectional": "from the pacemaker's onset to the far side's release",
                "uniform": "every muscle at once", "sector": "the sector about the pacemaker"}
        pattern = info.activation.pattern
        handles.append(Patch(color=ACTIVE_COLOUR, alpha=0.3,
                             label=f"activation on ({what.get(pattern, pattern)})"))
    far = info.activation.far_side_time() if info.activation is not None else math.inf
    if arrivals:
        handles.append(Line2D([], [], color="0.25", ls="--",
                              label=f"wave reaches the far side (τ = {far:.3g} s)"))
    elif spans and math.isfinite(far) and far > 0:   # a wave that the run ends before
        handles.append(Line2D([], [], color="none",
                              label=f"the wave would reach the far side at τ = {far:.3g} s, "
                                    "after the run's end"))
    if handles:
        fig.legend(handles=handles, loc="upper right", fontsize=8, frameon=False, ncols=len(handles))


# ---------------------------------------------------------------- timeseries.png
def _columns(keys, d) -> list[str]:
    """The diagnostics columns a group names (a key with ``*`` is a pattern), in file order."""
    from fnmatch import fnmatchcase

    out = []
    for k in keys:
        if "*" in k:
            out += [c for c in d if fnmatchcase(c, k) and c not in out]
        elif k in d and k not in out:
            out.append(k)
    return out


def timeseries_figure(run: Path):
    """The figure of ``timeseries.png`` (None without two diagnostics rows)."""
    run = Path(run)
    f = run / "diagnostics.csv"
    if not f.exists():
        return None
    d = read_diagnostics(f)
    if "t" not in d or len(d["t"]) < 2:
        return None
    info = run_info(run)
    energy = {2: "J/m", 3: "J"}.get(info.dim, "J or J/m")
    groups = [(lab.format(energy=energy), [k for k in _columns(keys, d) if np.isfinite(d[k]).any()], scale)
              for lab, keys, scale in GROUPS]
    groups = [g for g in groups if g[1]]
    plt = _plt()
    n = len(groups)
    cols = 2 if n > 1 else 1
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(11, 2.3 * rows + 0.6), squeeze=False, sharex=True,
                             layout="constrained")
    t = d["t"]
    spans, arrivals = activation_marks(info.activation, float(np.nanmax(t)))
    for ax, (lab, keys, scale) in zip(axes.ravel(), groups):
        _mark_activation(ax, spans, arrivals)
        for k in keys:
            y = d[k]
            if scale == "log":
                y = np.where(y > 0, y, np.nan)   # the exact zeros (t = 0) have no place on a log axis
            ax.plot(t, y, label=k)
        if scale == "log" and np.isfinite(np.where(d[keys[0]] > 0, 1.0, np.nan)).any():
            ax.set_yscale("log")
        ax.set_ylabel(lab, fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        ax.tick_params(labelsize=7)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    if n % cols:   # the bottom-right panel is empty: label the time axis of the one above it
        axes[-2, -1].set_xlabel("t (s)")
        axes[-2, -1].xaxis.set_tick_params(labelbottom=True)
    fig.suptitle(run.name, fontsize=10, x=0.01, ha="left")
    _activation_legend(fig, info, spans, arrivals)
    return fig


def timeseries(run: Path, out: Path) -> Path | None:
    fig = timeseries_figure(run)
    if fig is None:
        return None
    path = Path(out) / "timeseries.png"
    fig.savefig(path, dpi=100)
    _plt().close(fig)
    return path


# ---------------------------------------------------------------- snapshots
def snapshot_arrays(model, fields) -> dict:
    """What ``snapshots.png`` needs at one time: the turn-plane vorticity of ``fields``
    (:class:`ibfsi.output_fields.OutputFields`), the body nodes near that plane with their
    active tension, and (``pacemaker``, a body with a margin and a pacemaker) the in-plane
    position of the pacemaker's margin node."""
    g = model.grid
    out = {"t": np.array(model.t)}
    om, S, V, _ = fields.turn_plane
    out.update(omega=om.astype(np.float32), s=S[:, 0].astype(np.float32), v=V[0].astype(np.float32),
               e_p=np.asarray(fields.e_p, dtype=np.float32))
    if model.body is not None and getattr(g, "axisymmetric", False):
        # the meridional plane is drawn both sides of the axis (s = +r and its mirror -r)
        x = fields.body_x
        T = model.body.mesh.nodal_average(model.body.tension)
        v_b = (x[:, 1] - fields.centroid[1]).astype(np.float32)
        out.update(body_s=np.concatenate([x[:, 0], -x[:, 0]]).astype(np.float32),
                   body_v=np.concatenate([v_b, v_b]), body_T=np.concatenate([T, T]).astype(np.float32))
    elif model.body is not None:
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
        node = _pacemaker_node(model.body)
        if node is not None:
            out["pacemaker"] = np.array([s_b[node], v_b[node]], dtype=np.float32)
    elif getattr(model, "structure", None) is not None:   # a rod: its centreline (no tension)
        rel = model.structure.box_positions() - fields.centroid
        out.update(body_s=(rel @ fields.e_p).astype(np.float32), body_v=rel[:, -1].astype(np.float32),
                   body_T=np.zeros(len(rel), np.float32))
    return out


def _pacemaker_node(body) -> int | None:
    """The margin node at the pacemaker's azimuth (None: no margin, or no pacemaker: no
    activation, or ``uniform``, where every muscle fires at once)."""
    from ..activation import wrap_angle

    act = getattr(body, "activation", None)
    data = getattr(body, "body_data", None)
    mn = getattr(data, "margin_nodes", None) if data is not None else None
    if act is None or act.pattern == "uniform" or not mn or "index" not in mn or "angle" not in mn:
        return None
    idx, ang = np.atleast_1d(mn["index"]).astype(int), np.atleast_1d(mn["angle"]).astype(float)
    if not len(idx):
        return None
    return int(idx[int(np.argmin(np.abs(wrap_angle(ang - act.pacemaker_angle))))])


VORTICITY_PERCENTILE = 99.0   # each panel's colour range: this percentile of its |omega| (robust)
MAX_BODY_POINTS = 20_000      # a picture draws at most this many body nodes (every k-th node beyond)


def vorticity_range(omega) -> float:
    """A panel's symmetric colour limit: the ``VORTICITY_PERCENTILE`` of |omega| over the plane,
    so that the wake, not the few cells of the wall's shear layer, sets the scale."""
    a = np.abs(np.asarray(omega, dtype=np.float64))
    a = a[np.isfinite(a)]
    return float(np.percentile(a, VORTICITY_PERCENTILE)) if a.size and a.max() > 0 else 1e-30


def _is_empty(d) -> bool:
    om = np.asarray(d["omega"])
    return not np.any(np.isfinite(om) & (om != 0))


def plane_labels(info, d) -> tuple[str, str, str]:
    """(x label, y label, what the picture is) of a snapshot ``d`` of a run ``info``: lengths are
    offsets from the body's centroid (m) along the plane's axes (axisymmetric: r from the axis);
    in 2D with the pacemaker at -x the view is mirrored (the plane's s axis points to the
    pacemaker)."""
    e_p = np.asarray(d.get("e_p", []), dtype=float)
    dim = info.dim or (len(e_p) if e_p.size else 2)
    if info.axisymmetric:
        return ("r (m), from the axis (left of 0: the same meridian mirrored)", "z − z_c (m)",
                "azimuthal vorticity of the meridional plane (the body of revolution cut through its axis)")
    if dim == 3:
        deg = math.degrees(info.pacemaker_angle)
        return (f"s (m): horizontal, from the centroid toward the pacemaker (azimuth {deg:.3g}°)",
                "z − z_c (m)",
                "vorticity normal to the turn plane (vertical, through the body's centroid, along the "
                "pacemaker's direction)")
    mirrored = (e_p[0] < 0) if e_p.size else math.cos(info.pacemaker_angle) < 0
    x = "x_c − x (m), mirrored: the pacemaker's side to the right" if mirrored else "x − x_c (m)"
    what = {"ring": "vorticity ω_z of the plane (the margin ring seen from above)",
            "bell_section": "vorticity ω_z of the bell's axial section"}.get(
        info.shape, "vorticity ω_z of the plane")
    return x, "y − y_c (m)", what


def _pacemaker_word(info) -> str:
    act = info.activation
    return "sector centre" if act is not None and act.pattern == "sector" else "pacemaker"


def body_stride(n: int) -> int:
    """The stride k with which a picture draws ``n`` body nodes: every k-th, at most
    ``MAX_BODY_POINTS`` (a refined mesh's 10^5 nodes overlap on a page and took a minute to draw)."""
    return max(1, math.ceil(n / MAX_BODY_POINTS))


def draw_snapshot(ax, d, info, lim: float, tmax: float, *, marker_size=1.0):
    """One picture of a snapshot ``d`` on ``ax``: the vorticity (colour range ±``lim``), the body
    nodes coloured by tension (0 .. ``tmax``; every :func:`body_stride`-th node of a large mesh),
    the pacemaker's margin (a star), axis labels.  Returns (vorticity image, tension scatter or None)."""
    s, v = d["s"], d["v"]
    hs = (s.max() - s.min()) / max(len(s) - 1, 1)
    hv = (v.max() - v.min()) / max(len(v) - 1, 1)
    ext = [s.min() - hs / 2, s.max() + hs / 2, v.min() - hv / 2, v.max() + hv / 2]   # cell edges
    img = np.asarray(d["omega"])[np.ix_(np.argsort(s), np.argsort(v))].T
    im = ax.imshow(img, origin="lower", extent=ext, cmap="RdBu_r", vmin=-lim, vmax=lim, aspect="equal",
                   interpolation="nearest")
    sc = None
    if "body_s" in d:
        k = body_stride(len(d["body_s"]))
        sc = ax.scatter(d["body_s"][::k], d["body_v"][::k], c=d["body_T"][::k], s=marker_size, cmap="Greens",
                        vmin=0, vmax=tmax if tmax > 0 else 1.0, edgecolors="k", linewidths=0.03 * marker_size)
    if "pacemaker" in d:
        p = np.asarray(d["pacemaker"], dtype=float)
        ax.plot([p[0]], [p[1]], ls="none", marker="*", ms=9, mfc="gold", mec="k", mew=0.6,
                label=_pacemaker_word(info))
    ax.set_xlim(ext[0], ext[1])
    ax.set_ylim(ext[2], ext[3])
    xl, yl, _ = plane_labels(info, d)
    ax.set_xlabel(xl, fontsize=7)
    ax.set_ylabel(yl, fontsize=7)
    ax.tick_params(labelsize=6)
    return im, sc


def _load_snapshots(run: Path) -> list[dict]:
    return [dict(np.load(f)) for f in sorted((Path(run) / "snapshots").glob("snap_*.npz"))]


def _max_tension(data) -> float:
    return max((float(d["body_T"].max()) for d in data if "body_T" in d and d["body_T"].size), default=0.0)


def snapshots_figure(run: Path):
    """The figure of ``snapshots.png`` (None without snapshots)."""
    run = Path(run)
    data = _load_snapshots(run)
    if not data:
        return None
    info = run_info(run)
    empty = [d for d in data if _is_empty(d)]
    shown = [d for d in data if not _is_empty(d)] or data   # every panel empty: draw them all
    skipped = [d for d in empty if not any(d is x for x in shown)]
    tmax = _max_tension(data)
    plt = _plt()
    n = len(shown)
    cols = n if n <= 4 else (3 if n <= 6 else 4)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.9 * cols + 1.0, 3.7 * rows + 0.8), squeeze=False,
                             layout="constrained")
    sc = None
    for i, (ax, d) in enumerate(zip(axes.ravel(), shown)):
        lim = vorticity_range(d["omega"])
        im, s = draw_snapshot(ax, d, info, lim, tmax)
        sc = s if s is not None else sc
        cb = fig.colorbar(im, ax=ax, fraction=0.046, pad=0.02)
        cb.set_label("ω (1/s)", fontsize=7)
        cb.ax.tick_params(labelsize=6)
        ax.set_title(f"t = {float(d['t']):.3g} s" + ("  (no vorticity yet)" if _is_empty(d) else ""),
                     fontsize=9)
        if i == 0 and "pacemaker" in d:   # one legend, on the first panel
            ax.legend(loc="upper left", fontsize=7, framealpha=0.7)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    if sc is not None and tmax > 0:
        cb = fig.colorbar(sc, ax=axes.ravel().tolist(), location="bottom", fraction=0.03, pad=0.02,
                          aspect=60)
        cb.set_label("body: active tension T (Pa)", fontsize=8)
        cb.ax.tick_params(labelsize=7)
    _, _, what = plane_labels(info, shown[0])
    note = ""
    if skipped:
        note = ("\n" + ", ".join(f"t = {float(d['t']):.3g} s" for d in skipped)
                + " not drawn: no vorticity yet (the fluid starts at rest)")
    fig.suptitle(f"{run.name}: {what}\nred > 0: counter-clockwise as drawn; each panel's colour range "
                 f"is the {VORTICITY_PERCENTILE:g}th percentile of its |ω|; the body coloured by its active "
                 f"tension (green){note}", fontsize=9)
    return fig


def snapshots(run: Path, out: Path) -> Path | None:
    """``snapshots.png``: see :func:`snapshots_figure` and the module doc."""
    fig = snapshots_figure(run)
    if fig is None:
        return None
    path = Path(out) / "snapshots.png"
    fig.savefig(path, dpi=100)
    _plt().close(fig)
    return path


# ---------------------------------------------------------------- animation
def animation_figure(run: Path, data: list[dict]):
    """The animation's figure and ``draw(d)``, which draws snapshot ``d`` as a frame: the
    picture of :func:`draw_snapshot` on one colour range for the whole run, with colour bars,
    the labels and a time stamp."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    info = run_info(run)
    lim = max(float(np.nanpercentile(np.abs(d["omega"]), 99.5)) for d in data) or 1e-30
    tmax = _max_tension(data)
    plt = _plt()
    fig = plt.figure(figsize=ANIMATION_SIZE)
    with_t = tmax > 0 and any("body_s" in d for d in data)
    ax = fig.add_axes([0.11, 0.2 if with_t else 0.1, 0.7, 0.68 if with_t else 0.78])
    cax = fig.add_axes([0.85, 0.2 if with_t else 0.1, 0.025, 0.68 if with_t else 0.78])
    cb = fig.colorbar(ScalarMappable(Normalize(-lim, lim), "RdBu_r"), cax=cax)
    cb.set_label("ω (1/s), red > 0: counter-clockwise as drawn", fontsize=9)
    if with_t:
        tax = fig.add_axes([0.11, 0.07, 0.7, 0.02])
        tb = fig.colorbar(ScalarMappable(Normalize(0, tmax), "Greens"), cax=tax, orientation="horizontal")
        tb.set_label("body: active tension T (Pa)", fontsize=9)
    _, _, what = plane_labels(info, data[0])
    fig.suptitle(f"{run.name}\n{what}", fontsize=10)

    def draw(d):
        ax.clear()
        draw_snapshot(ax, d, info, lim, tmax, marker_size=3.0)
        ax.xaxis.label.set_fontsize(9)
        ax.yaxis.label.set_fontsize(9)
        ax.tick_params(labelsize=8)
        if "pacemaker" in d:
            ax.legend(loc="upper right", fontsize=9, framealpha=0.7)
        stamp = f"t = {float(d['t']):.3f} s" + ("  (no vorticity yet)" if _is_empty(d) else "")
        ax.text(0.02, 0.97, stamp, transform=ax.transAxes, ha="left", va="top", fontsize=14,
                bbox=dict(facecolor="white", alpha=0.8, edgecolor="0.6"))

    return fig, draw


def animation(run: Path, out: Path) -> list[Path]:
    """``animation.gif`` (Pillow) of the snapshots, one frame each at 2 frames/s, and
    ``animation.mp4`` when ffmpeg is on the PATH (see :func:`animation_figure`)."""
    import shutil

    data = _load_snapshots(run)
    if len(data) < 2:
        return []
    plt = _plt()
    from matplotlib.animation import FFMpegWriter, PillowWriter

    fig, draw = animation_figure(Path(run), data)
    written = []
    writers = [(PillowWriter(fps=2), Path(out) / "animation.gif")]
    if shutil.which("ffmpeg"):
        writers.append((FFMpegWriter(fps=2), Path(out) / "animation.mp4"))
    for writer, path in writers:
        with writer.saving(fig, str(path), dpi=ANIMATION_DPI):
            for d in data:
                draw(d)
                writer.grab_frame()
        written.append(path)
    plt.close(fig)
    return written


def make_figures(run, out=None) -> list[Path]:
    """Draw the quick-look figures of the run directory ``run`` into ``out`` (default
    ``RUN/figures``); returns the files written."""
    run = Path(run)
    out = Path(out) if out is not None else run / "figures"
    out.mkdir(parents=True, exist_ok=True)
    figs = [p for p in (timeseries(run, out), snapshots(run, out)) if p is not None]
    return figs + animation(run, out)
