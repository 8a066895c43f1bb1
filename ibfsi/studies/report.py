"""``ibfsi report DIR [DIR...] --out RDIR``: a Markdown report of sweep results with figures.

Reads each DIR/results.csv (built by ``ibfsi sweep`` / ``ibfsi gather``) and, for time
series, the points' diagnostics.csv; writes RDIR/report.md and small PNG figures next
to it.  Sections, each written only when the data has what it needs (otherwise the
report says what is missing):

* wave-speed table: modulus, c_t (summary ``wave_speed_theory``), recorded c_r from the
  threshold arrival (``wave_speed_recorded``) and from the offset-free front fit
  (``wave_speed_front``), each with its range over thresholds x0.5 .. x2 (``*_min`` /
  ``*_max``) as error bar, and the paper's c_r (Hoover et al. 2021);
* turn angle versus the activation wave speed c_a = r pi / tau (``turn_angle_deg``;
  r = body.radius, tau = activation.passage_time), per modulus, with each modulus's
  material wave speed sqrt(mu/rho) marked (the paper's Fig. 7) and the summary numbers
  (best/worst turning, c_a at the peak turn over c_t);
* circulation inside/outside versus c_a (Fig. 5) and their ratio at its peak;
* hyperextension and contraction versus c_a (Fig. 3);
* turn angle versus time for three wave speeds (Fig. 6, from diagnostics.csv);
* turn angle per cycle of multi-cycle runs (Fig. 8, ``turn_angle_per_cycle_deg``).
"""

from __future__ import annotations

import csv
import json
import math
import sys
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

# Hoover et al. (PNAS 2021): recorded transverse wave speed c_r (m/s) per shear modulus (Pa)
PAPER_WAVE_SPEED = {25.0: 0.15906, 100.0: 0.32221, 400.0: 0.66139}
MU = "material.shear_modulus"
TAU = "activation.passage_time"
RADIUS = "body.radius"
RHO = "fluid.density"
CYCLES = "activation.cycles"
DONE = "completed"
DPI = 100
FIGSIZE = (6.0, 4.0)


# ---------------------------------------------------------------- reading
def _value(text: str):
    if text is None:
        return None
    s = text.strip()
    if s == "":
        return None
    if s[0] in "[{":
        try:
            return json.loads(s)
        except ValueError:
            return s
    try:
        v = float(s)
    except ValueError:
        return s
    return int(v) if s.lstrip("-").isdigit() else v


class SweepData:
    """One sweep directory's results: typed rows plus access to each point's files."""

    def __init__(self, path: Path, rows: list[dict], label: str, note: str = ""):
        self.path = Path(path)
        self.rows = rows
        self.label = label
        self.note = note
        self._cases: dict[str, dict | None] = {}
        for r in rows:
            r["_sweep"] = self

    def point_path(self, row) -> Path:
        return self.path / str(row.get("dir") or f"points/{int(row['index']):04d}")

    def case_value(self, row, key: str):
        """A case key of a point: its results.csv column, else its stored case.toml."""
        v = row.get(key)
        if v is not None:
            return v
        d = str(row.get("dir"))
        if d not in self._cases:
            f = self.point_path(row) / "case.toml"
            try:
                self._cases[d] = tomllib.loads(f.read_text())
            except (OSError, tomllib.TOMLDecodeError):
                self._cases[d] = None
        case = self._cases[d]
        if case is None:
            return None
        sec, k = key.split(".", 1)
        return case.get(sec, {}).get(k)


def read_results_csv(path) -> list[dict]:
    with open(path, newline="") as fh:
        return [{k: _value(v) for k, v in row.items()} for row in csv.DictReader(fh)]


def load_dir(path) -> SweepData:
    """Read DIR/results.csv (or gather the point dirs in memory if there is none)."""
    path = Path(path)
    label = path.name or str(path)
    sj = path / "sweep.json"
    if sj.exists():
        try:
            label = json.loads(sj.read_text()).get("name") or label
        except (OSError, ValueError):
            pass
    res = path / "results.csv"
    if res.exists():
        return SweepData(path, read_results_csv(res), label)
    from .sweep import SweepError, collect_rows, _points_of_dir

    try:
        rows = collect_rows(path, _points_of_dir(path))
    except SweepError as e:
        raise FileNotFoundError(f"{path}: no results.csv ({e.messages[0]})") from None
    typed = [{k: (v if not isinstance(v, str) else _value(v)) for k, v in r.items()} for r in rows]
    return SweepData(path, typed, label, note="no results.csv; gathered from the point directories "
                     f"(run `ibfsi gather {path}` to write it)")


# ---------------------------------------------------------------- helpers
def _num(v) -> float | None:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def _has(rows, key) -> bool:
    return any(_num(r.get(key)) is not None for r in rows)


def _paper_cr(mu) -> float | None:
    for m, c in PAPER_WAVE_SPEED.items():
        if mu is not None and math.isclose(mu, m, rel_tol=1e-6):
            return c
    return None


def _fmt(v, spec=".4g", none="—"):
    if v is None:
        return none
    if isinstance(v, float) and math.isinf(v):
        return "∞"
    return format(v, spec)


def _range(lo, hi) -> str:
    return "—" if lo is None or hi is None else f"{lo:.4f} – {hi:.4f}"


def _cell(c) -> str:
    return str(c).replace("|", "\\|").replace("\n", " ")


def _table(head: list[str], rows: list[list]) -> list[str]:
    out = ["| " + " | ".join(map(_cell, head)) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for r in rows:
        out.append("| " + " | ".join(map(_cell, r)) + " |")
    return out + [""]


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path):
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    _plt().close(fig)


def _dirs_of(rows) -> list[str]:
    seen = []
    for r in rows:
        s = str(r["_sweep"].path)
        if s not in seen:
            seen.append(s)
    return seen


def _c_a(r) -> float | None:
    """Activation wave speed c_a = r pi / tau of a point (m/s)."""
    sw = r["_sweep"]
    rad, tau = _num(sw.case_value(r, RADIUS)), _num(sw.case_value(r, TAU))
    if rad is None or tau is None or tau <= 0:
        return None
    return rad * math.pi / tau


def _c_material(r) -> float | None:
    sw = r["_sweep"]
    mu, rho = _num(sw.case_value(r, MU)), _num(sw.case_value(r, RHO))
    if mu is None or rho is None or rho <= 0:
        return None
    return math.sqrt(mu / rho)


def _cycles(r) -> int:
    v = _num(r["_sweep"].case_value(r, CYCLES))
    per = r.get("turn_angle_per_cycle_deg")
    n = int(v) if v is not None else 1
    if isinstance(per, list) and len(per) > n:
        n = len(per)
    return n


class _Series:
    """The points of one modulus of one sweep directory, ordered by c_a."""

    def __init__(self, sweep, mu, pts):
        self.sweep, self.mu = sweep, mu
        self.pts = sorted(pts, key=lambda p: p[0])  # (c_a, row)
        self.c_mat = _c_material(self.pts[0][1]) if self.pts else None

    def label(self, many_dirs: bool) -> str:
        s = f"μ = {self.mu:g} Pa" if self.mu is not None else "μ unknown"
        return f"{s} ({self.sweep.label})" if many_dirs else s

    def xy(self, key):
        return [(c, _num(r.get(key))) for c, r in self.pts if _num(r.get(key)) is not None]


def _series(rows) -> list[_Series]:
    groups: dict[tuple, list] = {}
    for r in rows:
        mu = _num(r["_sweep"].case_value(r, MU))
        groups.setdefault((id(r["_sweep"]), mu), []).append((r["_c_a"], r))
    out = [_Series(pts[0][1]["_sweep"], mu, pts) for (_, mu), pts in groups.items()]
    return sorted(out, key=lambda s: (s.sweep.label, s.mu if s.mu is not None else math.inf))


# ---------------------------------------------------------------- sections
def _section_runs(data: list[SweepData]) -> list[str]:
    lines = ["## Runs", ""]
    head = ["run dir", "sweep", "points", "completed", "other statuses"]
    body, failed = [], []
    for d in data:
        counts: dict[str, int] = {}
        for r in d.rows:
            counts[str(r.get("status"))] = counts.get(str(r.get("status")), 0) + 1
            if r.get("status") != DONE:
                failed.append((d, r))
        other = ", ".join(f"{n} {s}" for s, n in sorted(counts.items()) if s != DONE) or "—"
        body.append([f"`{d.path}`", d.label, len(d.rows), counts.get(DONE, 0), other])
    lines += _table(head, body)
    for d in data:
        if d.note:
            lines += [f"* `{d.path}`: {d.note}", ""]
    if failed:
        lines += ["Points that did not complete (left out of every table and figure below):", ""]
        lines += _table(["run dir", "point", "status", "error"],
                        [[d.label, r.get("dir"), r.get("status"), str(r.get("error") or "")[:160]]
                         for d, r in failed[:30]])
        if len(failed) > 30:
            lines += [f"... and {len(failed) - 30} more.", ""]
    return lines


def _missing(what: str, keys: list[str], rows) -> str | None:
    absent = [k for k in keys if not _has(rows, k)]
    if absent:
        return (f"*Not available:* the results have no {', '.join(f'`{k}`' for k in absent)} "
                f"values, which {what} needs.")
    return None


def _section_wave_speed(rows, out: Path, figs: dict) -> list[str]:
    lines = ["## Wave-speed table", "",
             "Recorded transverse wave speed c_r against the theoretical c_t, next to the paper's "
             "recorded values (Hoover et al. 2021: c_r = "
             + ", ".join(f"{c:.5f} m/s at {m:g} Pa" for m, c in PAPER_WAVE_SPEED.items()) + ").", ""]
    need = ["wave_speed_theory", "wave_speed_recorded"]
    miss = _missing("the wave-speed table", need, rows)
    wrows = [r for r in rows if all(_num(r.get(k)) is not None for k in need)]
    if miss or not wrows:
        return lines + [miss or "*Not available:* no completed point has both wave speeds.", ""]
    body, pts = [], []
    for r in sorted(wrows, key=lambda r: (r["_sweep"].label, _num(r["_sweep"].case_value(r, MU)) or 0)):
        mu = _num(r["_sweep"].case_value(r, MU))
        ct, cr = _num(r["wave_speed_theory"]), _num(r["wave_speed_recorded"])
        lo, hi = _num(r.get("wave_speed_recorded_min")), _num(r.get("wave_speed_recorded_max"))
        cf = _num(r.get("wave_speed_front"))
        flo, fhi = _num(r.get("wave_speed_front_min")), _num(r.get("wave_speed_front_max"))
        paper = _paper_cr(mu)
        body.append([_fmt(mu, "g"), _fmt(ct, ".4f"), _fmt(cr, ".4f"), _range(lo, hi),
                     _fmt(cr / ct if ct else None, ".3f"), _fmt(cf, ".4f"), _range(flo, fhi),
                     _fmt(cf / ct if cf and ct else None, ".3f"),
                     _fmt(paper, ".5f"), _fmt(paper / ct if paper and ct else None, ".3f"), r["_sweep"].label])
        pts.append((mu, ct, cr, r["_sweep"].label, lo, hi, cf, flo, fhi))
    lines += _table(["μ (Pa)", "c_t (m/s)", "c_r threshold (m/s)", "thresholds x0.5–x2", "c_r/c_t",
                     "c_r front fit (m/s)", "thresholds x0.5–x2", "front/c_t",
                     "paper c_r (m/s)", "paper c_r/c_t", "run"], body)
    lines += ["*c_r threshold*: r π / (arrival opposite the sector at the run's arrival threshold); "
              "*front fit*: slope of arc distance against arrival time over the margin outside the "
              "loaded sector (offset-free: a start-up delay drops out). Each range is the estimate "
              "for thresholds ×0.5 … ×2, the error bar in the figure.", ""]
    ratios = [p[2] / p[1] for p in pts if p[1]]
    if ratios:
        worst = max(abs(x - 1) for x in ratios)
        lines += [f"Threshold c_r/c_t ranges over {min(ratios):.4f} – {max(ratios):.4f} "
                  f"(largest deviation from 1: {100 * worst:.1f} %; the paper's stayed within 5 %).", ""]
    if any(mu is not None for mu, *_ in pts):
        plt = _plt()
        fig, ax = plt.subplots(figsize=FIGSIZE)
        xs = [p for p in pts if p[0] is not None]
        for k, lab in enumerate(dict.fromkeys(p[3] for p in xs)):  # one series per sweep (2D, 3D)
            sel = [p for p in xs if p[3] == lab]
            mus = np.array([p[0] for p in sel])
            for j, (c, lo, hi, what, mk) in enumerate(
                    [(2, 4, 5, "threshold", "o"), (6, 7, 8, "front fit", "s")]):
                y = np.array([np.nan if p[c] is None else p[c] for p in sel], dtype=float)
                if not np.isfinite(y).any():
                    continue
                err = np.array([[0.0 if p[lo] is None else max(p[c] - p[lo], 0.0) for p in sel],
                                [0.0 if p[hi] is None else max(p[hi] - p[c], 0.0) for p in sel]])
                ax.errorbar(mus * (1.0 + 0.04 * (2 * k + j - 1)), y, yerr=err, fmt=mk + "-",
                            capsize=3, mfc="none" if j else None, color=f"C{k}",
                            label=f"c_r {what} ({lab})")
        ax.plot([p[0] for p in xs], [p[1] for p in xs], "k+", ms=10, label="theory c_t")
        ax.plot(list(PAPER_WAVE_SPEED), list(PAPER_WAVE_SPEED.values()), "kD", mfc="none",
                label="paper c_r")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("shear modulus μ (Pa)")
        ax.set_ylabel("wave speed (m/s)")
        ax.legend(fontsize="small")
        ax.grid(True, which="both", alpha=0.3)
        _save(fig, out / "wave_speeds.png")
        figs["wave_speeds.png"] = _dirs_of(wrows)
        lines += ["![wave speeds](wave_speeds.png)", "",
                  f"*wave_speeds.png — data from {', '.join(f'`{d}`' for d in _dirs_of(wrows))}; "
                  "bars: thresholds ×0.5 … ×2.*", ""]
    return lines


def _flip(values) -> bool:
    """Plot magnitudes when every turn is negative (the sign only says which side fired first)."""
    vals = [v for v in values if v is not None]
    return bool(vals) and all(v <= 0 for v in vals) and any(v < 0 for v in vals)


FLIP_NOTE = "|turn angle| (deg); every turn here is negative"


def _plot_vs_ca(series, keys_styles, ylabel, path, c_marks=True, title=None, sign=1.0):
    plt = _plt()
    many = len({id(s.sweep) for s in series}) > 1
    fig, ax = plt.subplots(figsize=FIGSIZE)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, s in enumerate(series):
        col = colors[i % len(colors)]
        for key, style, name in keys_styles:
            xy = s.xy(key)
            if not xy:
                continue
            lab = s.label(many) + (f" {name}" if name else "")
            ax.plot([x for x, _ in xy], [sign * y for _, y in xy], style, color=col, label=lab)
        if c_marks and s.c_mat:
            ax.axvline(s.c_mat, color=col, ls=":", lw=1)
    ax.set_xscale("log")
    ax.set_xlabel("activation wave speed $c_a = r\\pi/\\tau$ (m/s)")
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    _save(fig, path)


def _section_turning(rows, out: Path, figs: dict) -> tuple[list[str], list[_Series]]:
    lines = ["## Turning versus activation wave speed (Fig. 7)", ""]
    miss = _missing("the turning sweep", ["turn_angle_deg"], rows)
    if miss:
        return lines + [miss, ""], []
    cand = [r for r in rows if _num(r.get("turn_angle_deg")) is not None and _cycles(r) <= 1]
    if not cand:
        return lines + ["*Not available:* only multi-cycle runs have a turn angle (see Fig. 8).", ""], []
    for r in cand:
        r["_c_a"] = _c_a(r)
    no_ca = [r for r in cand if r["_c_a"] is None]
    trows = [r for r in cand if r["_c_a"] is not None]
    if not trows:
        return lines + ["*Not available:* c_a = r π / τ needs `body.radius` and "
                        "`activation.passage_time` (a results column or the point's case.toml); "
                        "no point has both.", ""], []
    if no_ca:
        lines += [f"{len(no_ca)} point(s) left out: no `body.radius` / `activation.passage_time`.", ""]
    series = _series(trows)
    flip = _flip([_num(r["turn_angle_deg"]) for r in trows])
    _plot_vs_ca(series, [("turn_angle_deg", "o-", "")], FLIP_NOTE if flip else "turn angle (deg)",
                out / "fig7_turn_vs_ca.png", title="dotted: material wave speed $\\sqrt{\\mu/\\rho}$",
                sign=-1.0 if flip else 1.0)
    figs["fig7_turn_vs_ca.png"] = _dirs_of(trows)
    lines += ["![turn angle vs c_a](fig7_turn_vs_ca.png)", "",
              "*fig7_turn_vs_ca.png — turn angle at the end of the run versus c_a"
              + (" (every turn angle is negative, so magnitudes are plotted)" if flip else "")
              + "; dotted lines mark each modulus's material wave speed sqrt(μ/ρ). Data from "
              + ", ".join(f"`{d}`" for d in _dirs_of(trows)) + ".*", ""]
    # summary numbers
    lines += ["### Summary figures", ""]
    body, peaks = [], []
    many = len({id(s.sweep) for s in series}) > 1
    for s in series:
        xy = s.xy("turn_angle_deg")
        mags = [abs(y) for _, y in xy]
        i_best = max(range(len(xy)), key=lambda i: mags[i])
        i_worst = min(range(len(xy)), key=lambda i: mags[i])
        best, worst = mags[i_best], mags[i_worst]
        ratio = best / worst if worst > 0 else math.inf
        ca_peak = xy[i_best][0]
        ct = s.c_mat
        edge = " (at the end of the sweep range)" if i_best in (0, len(xy) - 1) and len(xy) > 2 else ""
        body.append([s.label(many), len(xy), _fmt(ca_peak, ".4g") + edge, _fmt(xy[i_best][1], ".4g"),
                     _fmt(ct, ".4g"), _fmt(ca_peak / ct if ct else None, ".3g"), _fmt(ratio, ".3g")])
        if s.mu is not None:
            peaks.append((s.mu, ca_peak, ct, s))
    lines += _table(["series", "points", "c_a at peak |turn| (m/s)", "peak turn (deg)",
                     "c_t = sqrt(μ/ρ) (m/s)", "c_a,peak / c_t", "best/worst |turn|"], body)
    allmag = [abs(_num(r["turn_angle_deg"])) for r in trows]
    if allmag:
        lo, hi = min(allmag), max(allmag)
        lines += [f"Ratio of best to worst |turning| over all {len(allmag)} points: "
                  f"{_fmt(hi / lo if lo > 0 else math.inf, '.3g')} ({hi:.4g}° / {lo:.4g}°).", ""]
    for sw in {id(p[3].sweep): p[3].sweep for p in peaks}.values():
        pk = sorted([p for p in peaks if p[3].sweep is sw], key=lambda p: p[0])
        if len(pk) >= 2:
            import numpy as np

            slope = float(np.polyfit(np.log([p[0] for p in pk]), np.log([p[1] for p in pk]), 1)[0])
            rat = [p[1] / p[2] for p in pk if p[2]]
            xs = sorted(c for c, _ in pk[0][3].pts)
            step = (xs[-1] / xs[0]) ** (1 / (len(xs) - 1)) if len(xs) > 1 and xs[0] > 0 else None
            lines += [f"{sw.label}: the peak c_a scales as μ^{slope:.2f} across "
                      f"{', '.join(f'{p[0]:g}' for p in pk)} Pa (μ^0.5 if the peak moves with "
                      f"sqrt(μ), as the paper found in 3D); c_a,peak / c_t = "
                      + ", ".join(f"{x:.3g}" for x in rat)
                      + (f". The c_a grid steps by a factor {step:.3g}, so each peak is located "
                         "only to within that factor." if step else "."), ""]
    return lines, series


def _turning_prelude(title: str, fig: str, need: list[str], rows, trows_series, have, what: str):
    """Heading of a section over the turning series; (lines, series), series None when the
    section has nothing to show (missing metrics, or no series where ``have`` holds)."""
    lines = [f"## {title}", ""]
    miss = _missing(fig, need, rows)
    if miss:
        return lines + [miss, ""], None
    series = [s for s in trows_series if have(s.xy(k) for k in need)]
    if not series:
        return lines + [f"*Not available:* no single-cycle point with c_a has {what}.", ""], None
    return lines, series


def _section_circulation(trows_series, out: Path, figs: dict, rows) -> list[str]:
    need = ["circulation_inside", "circulation_outside"]
    lines, series = _turning_prelude("Circulation inside and outside the turn (Fig. 5)", "Fig. 5", need,
                                     rows, trows_series, all, "both circulations")
    if series is None:
        return lines
    _plot_vs_ca(series, [("circulation_inside", "o-", "inside"), ("circulation_outside", "s--", "outside")],
                "circulation (m²/s)", out / "fig5_circulation.png",
                title="solid: inside, dashed: outside")
    dirs = _dirs_of([r for s in series for _, r in s.pts])
    figs["fig5_circulation.png"] = dirs
    lines += ["![circulation vs c_a](fig5_circulation.png)", "",
              "*fig5_circulation.png — circulation of the vortex inside / outside the turn versus c_a. "
              "Data from " + ", ".join(f"`{d}`" for d in dirs) + ".*", ""]
    many = len({id(s.sweep) for s in series}) > 1
    body = []
    for s in series:
        pairs = [(c, _num(r.get(need[0])), _num(r.get(need[1])), _num(r.get("turn_angle_deg")))
                 for c, r in s.pts]
        pairs = [p for p in pairs if p[1] is not None and p[2] is not None]
        ratios = [(c, abs(go) / abs(gi) if gi else math.inf, t) for c, gi, go, t in pairs]
        c_pk, r_pk, _ = max(ratios, key=lambda x: x[1])
        turn = [x for x in ratios if x[2] is not None]
        at_turn = max(turn, key=lambda x: abs(x[2])) if turn else None
        body.append([s.label(many), _fmt(r_pk, ".3g"), _fmt(c_pk, ".4g"),
                     _fmt(at_turn[1], ".3g") if at_turn else "—",
                     _fmt(at_turn[0], ".4g") if at_turn else "—"])
    lines += ["Ratio of outside to inside circulation |Γ_out|/|Γ_in|: its peak over the sweep, and its "
              "value at the point of peak |turn|:", ""]
    lines += _table(["series", "peak |Γ_out|/|Γ_in|", "at c_a (m/s)", "ratio at peak turn",
                     "c_a of peak turn (m/s)"], body)
    return lines


def _section_deformation(trows_series, out: Path, figs: dict, rows) -> list[str]:
    need = ["hyperextension_pct", "contraction_pct"]
    lines, series = _turning_prelude("Hyperextension and contraction (Fig. 3)", "Fig. 3", need,
                                     rows, trows_series, any, "deformation metrics")
    if series is None:
        return lines
    plt = _plt()
    many = len({id(s.sweep) for s in series}) > 1
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.8))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, key, name in zip(axes, need, ("hyperextension (%)", "contraction (%)")):
        for i, s in enumerate(series):
            xy = s.xy(key)
            if xy:
                ax.plot([x for x, _ in xy], [y for _, y in xy], "o-", color=colors[i % len(colors)],
                        label=s.label(many))
            if s.c_mat:
                ax.axvline(s.c_mat, color=colors[i % len(colors)], ls=":", lw=1)
        ax.set_xscale("log")
        ax.set_xlabel("$c_a$ (m/s)")
        ax.set_ylabel(name)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    _save(fig, out / "fig3_deformation.png")
    dirs = _dirs_of([r for s in series for _, r in s.pts])
    figs["fig3_deformation.png"] = dirs
    return lines + ["![deformation vs c_a](fig3_deformation.png)", "",
                    "*fig3_deformation.png — outside-margin hyperextension and contraction (% of r; outside = opposite the pacemaker) "
                    "versus c_a. Data from " + ", ".join(f"`{d}`" for d in dirs) + ".*", ""]


def _read_series(path: Path, xkey="t", ykey="turn_angle_deg"):
    try:
        with open(path, newline="") as fh:
            rd = csv.DictReader(fh)
            if not rd.fieldnames or xkey not in rd.fieldnames or ykey not in rd.fieldnames:
                return None
            pts = []
            for row in rd:
                x, y = _value(row[xkey]), _value(row[ykey])
                if _num(x) is not None and _num(y) is not None:
                    pts.append((float(x), float(y)))
            return pts or None
    except OSError:
        return None


def _section_time(trows_series, out: Path, figs: dict) -> list[str]:
    lines = ["## Turn angle versus time (Fig. 6)", ""]
    if not trows_series:
        return lines + ["*Not available:* needs the turning sweep (turn angle versus c_a).", ""]
    # the series at the reference modulus (100 Pa) if there is one, else the longest
    ser = sorted(trows_series, key=lambda s: (not (s.mu and math.isclose(s.mu, 100.0)), -len(s.pts)))[0]
    pts = ser.pts
    with_ts = [(c, r, _read_series(r["_sweep"].point_path(r) / "diagnostics.csv")) for c, r in pts]
    with_ts = [x for x in with_ts if x[2]]
    if not with_ts:
        return lines + [f"*Not available:* no point of {ser.label(True)} has a diagnostics.csv with "
                        "`t` and `turn_angle_deg` columns.", ""]
    pk = max(with_ts, key=lambda x: abs(_num(x[1].get("turn_angle_deg")) or 0.0))
    mid = with_ts[len(with_ts) // 2]
    chosen = [with_ts[0], pk, with_ts[-1]]
    if pk[1] is with_ts[0][1] or pk[1] is with_ts[-1][1]:  # the peak is at an end: show the middle
        chosen.insert(1, mid)
    uniq = []
    for x in chosen:
        if all(x[1] is not u[1] for u in uniq):
            uniq.append(x)
    uniq.sort(key=lambda x: x[0])
    plt = _plt()
    fig, ax = plt.subplots(figsize=FIGSIZE)
    names = {id(mid[1]): "middle", id(with_ts[0][1]): "slowest", id(with_ts[-1][1]): "fastest"}
    names[id(pk[1])] = names.get(id(pk[1]), "") + (", " if id(pk[1]) in names else "") + "peak turn"
    flip = _flip([ts[-1][1] for _, _, ts in uniq])
    for c, r, ts in uniq:
        ax.plot([t for t, _ in ts], [(-y if flip else y) for _, y in ts],
                label=f"$c_a$ = {c:.3g} m/s ({names.get(id(r), '')})")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("−turn angle (deg); the turns here are negative" if flip else "turn angle (deg)")
    ax.set_title(ser.label(True), fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    _save(fig, out / "fig6_turn_vs_time.png")
    dirs = [str(r["_sweep"].point_path(r)) for _, r, _ in uniq]
    figs["fig6_turn_vs_time.png"] = dirs
    lines += ["![turn angle vs time](fig6_turn_vs_time.png)", "",
              f"*fig6_turn_vs_time.png — {ser.label(True)}: "
              + "; ".join(f"c_a = {c:.3g} m/s ({names[id(r)]})" for c, r, _ in uniq) + ". Data from " + ", ".join(f"`{d}`" for d in dirs) + ".*", ""]
    if len(uniq) < 3:
        lines += [f"(only {len(uniq)} distinct point(s) with a time series were available)", ""]
    return lines


def _section_cycles(rows, out: Path, figs: dict) -> list[str]:
    lines = ["## Turn angle per cycle (Fig. 8)", ""]
    key = "turn_angle_per_cycle_deg"
    mrows = [r for r in rows if isinstance(r.get(key), list) and len(r[key]) >= 2]
    if not mrows:
        have = any(r.get(key) is not None for r in rows)
        return lines + [f"*Not available:* no point has a `{key}` list of two or more cycles"
                        + (" (the single-cycle runs have one entry each)." if have else "."), ""]
    plt = _plt()
    fig, ax = plt.subplots(figsize=FIGSIZE)
    body = []
    many = len({id(r["_sweep"]) for r in mrows}) > 1
    flip = _flip([_num(v) for r in mrows for v in r[key]])
    for r in sorted(mrows, key=lambda r: (_c_a(r) or 0.0)):
        per = [_num(v) for v in r[key]]
        shown = [(-v if flip else v) if v is not None else math.nan for v in per]
        c = _c_a(r)
        mu = _num(r["_sweep"].case_value(r, MU))
        lab = (f"$c_a$ = {c:.3g} m/s" if c else str(r.get("dir"))) + (f", μ = {mu:g} Pa" if mu else "")
        if many:
            lab += f" ({r['_sweep'].label})"
        ax.plot(range(1, len(per) + 1), shown, "o-", label=lab)
        vals = [v for v in per if v is not None]
        body.append([r["_sweep"].label, r.get("dir"), _fmt(c, ".4g"), _fmt(mu, "g"),
                     ", ".join(_fmt(v, ".3g") for v in per),
                     _fmt(sum(vals) / len(vals) if vals else None, ".3g")])
    ax.set_xlabel("cycle")
    ax.set_ylabel("−turn angle in the cycle (deg); all negative" if flip else "turn angle in the cycle (deg)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    _save(fig, out / "fig8_turn_per_cycle.png")
    dirs = _dirs_of(mrows)
    figs["fig8_turn_per_cycle.png"] = dirs
    lines += ["![turn angle per cycle](fig8_turn_per_cycle.png)", "",
              "*fig8_turn_per_cycle.png — turn angle in each activation cycle. Data from "
              + ", ".join(f"`{d}`" for d in dirs) + ".*", ""]
    lines += _table(["run", "point", "c_a (m/s)", "μ (Pa)", "turn per cycle (deg)", "mean (deg)"], body)
    return lines


# ---------------------------------------------------------------- the report
def make_report(dirs, out=None) -> Path:
    """Write ``out``/report.md (default: first DIR/report) and its figures; returns the report path."""
    dirs = [Path(d) for d in dirs]
    out = Path(out) if out else dirs[0] / "report"
    out.mkdir(parents=True, exist_ok=True)
    data, problems = [], []
    for d in dirs:
        try:
            data.append(load_dir(d))
        except (OSError, ValueError) as e:
            problems.append(f"* `{d}`: {e}")
    if not data:
        raise FileNotFoundError("no readable sweep directory:\n" + "\n".join(problems))
    rows = [r for d in data for r in d.rows if r.get("status") == DONE]
    figs: dict[str, list[str]] = {}
    lines = ["# ibfsi study report", "",
             f"Generated {datetime.now(timezone.utc).isoformat(timespec='seconds')} by `ibfsi report "
             + " ".join(str(d) for d in dirs) + f" --out {out}`.", ""]
    if problems:
        lines += ["Directories that could not be read:", ""] + problems + [""]
    lines += _section_runs(data)
    lines += _section_wave_speed(rows, out, figs)
    turn_lines, series = _section_turning(rows, out, figs)
    lines += turn_lines
    lines += _section_circulation(series, out, figs, rows)
    lines += _section_deformation(series, out, figs, rows)
    lines += _section_time(series, out, figs)
    lines += _section_cycles(rows, out, figs)
    from . import resonance

    lines += resonance.section(rows, out, figs, _plt(), _table, _fmt)
    lines += ["## Figures and their run directories", ""]
    if figs:
        lines += _table(["figure", "data from"],
                        [[f"[{f}]({f})", "<br>".join(f"`{d}`" for d in ds)] for f, ds in figs.items()])
    else:
        lines += ["No figure could be drawn from these results.", ""]
    from ..io.output import atomic_write_text

    atomic_write_text(out / "report.md", "\n".join(lines))
    (out / "report.md").chmod(0o644)
    return out / "report.md"


def main(args) -> int:
    """``ibfsi report DIR [DIR...] [--out RDIR]``."""
    try:
        path = make_report(args.dir, getattr(args, "out", None))
    except FileNotFoundError as e:
        print(f"ibfsi report: {e}", file=sys.stderr)
        return 1
    print(f"wrote {path}")
    return 0
