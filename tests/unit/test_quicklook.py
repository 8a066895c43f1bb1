"""Quick-look figures: every finished run writes figures/timeseries.png, snapshots.png and
animation.gif (one frame per snapshot),
and ``ibfsi plot RUN`` / ``ibfsi report RUN`` regenerate them (``ibfsi report RUN --out DIR``:
into DIR, with a report.md).  Checked: the files exist, are PNGs of reasonable size, and are
not blank (the pixels vary).

What the figures show is checked on a synthetic run directory (a case.toml, a diagnostics.csv
and seven snapshots, no simulation): every quantity of the time series on an axis that shows it
(max |div u| alone on a log axis, the solid's volume change apart from min J), the activation's
timing drawn (its span shaded, the far-side arrival tau a dashed line), snapshots with axis
labels in m, colour bars, the pacemaker marked, the ring not called a turn plane and the empty
t = 0 panel left out with a word why, an animation at least 640 pixels wide with a time stamp."""

import numpy as np
import pytest

from ibfsi import cli
from ibfsi.activation import Activation
from ibfsi.io import quicklook as ql
from ibfsi.io.case import load_case
from ibfsi.io.output import write_csv
from tests.helpers import CASES, run_case


def _not_blank(path):
    import matplotlib.image as mpimg

    img = mpimg.imread(path)
    return path.stat().st_size > 10_000 and float(np.std(img[..., :3])) > 0.02


def test_every_run_writes_quicklook_figures(tmp_path, figures):
    s, _ = run_case("bell_turn_2d", tmp_path, **{"grid.cells": [64, 64], "time.dt": 1e-3,
                                                 "time.t_end": 0.03, "output.diagnostics_every": 0.005})
    assert s["status"] == "completed"
    assert len(list((tmp_path / "snapshots").glob("snap_*.npz"))) == 7
    for name in ("timeseries.png", "snapshots.png"):
        p = tmp_path / "figures" / name
        assert p.exists() and _not_blank(p), name
        p.unlink()
    from PIL import Image

    gif = Image.open(tmp_path / "figures" / "animation.gif")      # one frame per snapshot
    assert gif.n_frames == 7
    frames = [np.asarray(gif.convert("RGB")) for _ in range(2) if not gif.seek(_ * 6)]
    assert float(np.abs(frames[0].astype(float) - frames[1]).mean()) > 0.5   # it changes over time
    assert cli.main(["plot", str(tmp_path)]) == 0
    assert (tmp_path / "figures" / "timeseries.png").exists()
    (tmp_path / "figures" / "snapshots.png").unlink()
    assert cli.main(["report", str(tmp_path)]) == 0          # a single run: the same figures
    assert _not_blank(tmp_path / "figures" / "snapshots.png")
    rep = tmp_path / "rep"                                   # --out: its report goes there
    assert cli.main(["report", str(tmp_path), "--out", str(rep)]) == 0
    for name in ("timeseries.png", "snapshots.png"):
        assert _not_blank(rep / name), name
    assert (rep / "animation.gif").exists()
    md = (rep / "report.md").read_text()
    assert "turn_angle_deg" in md and "](snapshots.png)" in md and "completed" in md
    assert "| hyperextension_inside_pct | 0 | 0 by construction: this margin fires at t = 0" in md
    assert cli.main(["plot", str(tmp_path / "nothing")]) == 1


def test_vorticity_colour_range_follows_the_wake_not_the_wall():
    """A weak wake (|omega| ~ 1 over a quarter of the plane) beside a thin wall layer of
    |omega| = 1000 (0.5 % of the cells): the panel's range is set by the wake (between 0.5 and 2),
    not by the wall; an empty field gets a positive tiny range (no division by zero)."""
    from ibfsi.io.quicklook import vorticity_range

    om = np.zeros((100, 100))
    om[:50, :50] = np.sin(np.linspace(0, 20, 2500)).reshape(50, 50)
    om[60, :50] = 1000.0
    lim = vorticity_range(om)
    assert 0.5 < lim < 2.0
    assert vorticity_range(np.zeros((4, 4))) > 0


def test_no_figures_when_the_environment_says_so(tmp_path, monkeypatch):
    """``IBFSI_FIGURES=0`` (what the suite sets for the runs that do not test figures): the run
    completes and leaves no quick-look figures; ``ibfsi plot`` draws them afterwards."""
    monkeypatch.setenv("IBFSI_FIGURES", "0")
    s, _ = run_case("bell_turn_2d", tmp_path, **{"grid.cells": [64, 64], "time.dt": 1e-3,
                                                 "time.t_end": 0.004, "output.diagnostics_every": 0.002})
    assert s["status"] == "completed"
    assert not list(tmp_path.glob("figures/*.png"))
    assert cli.main(["plot", str(tmp_path)]) == 0
    assert (tmp_path / "figures" / "timeseries.png").exists()


# ---------------------------------------------------------------- what the figures show
TAU, PULSE = 0.158489319246, 0.06   # ring_resonance_2d: passage time, rise + hold + release


def synthetic_run(root, case="ring_resonance_2d", t_end=0.3):
    """A run directory as a run leaves it, without running: the resolved case, diagnostics with
    quantities of very different sizes, seven snapshots (t = 0: no vorticity yet)."""
    root.mkdir(parents=True, exist_ok=True)
    dim = len(load_case(CASES / f"{case}.toml").grid.cells)
    c = load_case(CASES / f"{case}.toml", {"time.t_end": t_end, "grid.cells": [32] * dim})
    (root / "case.toml").write_text(c.to_toml())
    t = np.linspace(0.0, t_end, 61)
    rng = np.random.default_rng(0)
    cols = {"max_divergence": np.where(t > 0, 1e-14 * (1 + rng.random(t.size)), 0.0),
            "cfl": 0.03 * t / t_end, "min_J": 1.0 - 0.15 * t / t_end,
            "solid_volume_rel": 1e-4 * np.sin(20 * t), "kinetic_energy": 1e-3 * t,
            "margin_inside_pct": -2 * np.sin(10 * t), "margin_outside_pct": 3 * np.sin(10 * t)}
    write_csv(root / "diagnostics.csv",
              [{"t": float(ti), "step": i, **{k: float(v[i]) for k, v in cols.items()}}
               for i, ti in enumerate(t)])
    snaps = root / "snapshots"
    snaps.mkdir()
    s = np.linspace(-0.04, 0.04, 32)
    ang = np.linspace(0, 2 * np.pi, 90, endpoint=False)
    for k in range(7):
        tk = k * t_end / 6
        om = np.zeros((32, 32)) if k == 0 else rng.standard_normal((32, 32)) * 10 * k
        np.savez(snaps / f"snap_{k:08d}.npz", t=np.array(tk), omega=om.astype(np.float32),
                 s=s.astype(np.float32), v=s.astype(np.float32), e_p=np.array([1.0, 0.0]),
                 body_s=0.02 * np.cos(ang), body_v=0.02 * np.sin(ang), body_T=np.full(90, 5.0 * k),
                 pacemaker=np.array([0.02, 0.0]))
    return root


def _axes_of(fig, key):
    return [ax for ax in fig.axes if key in [ln.get_label() for ln in ax.get_lines()]]


def test_timeseries_gives_each_quantity_an_axis_that_shows_it(tmp_path):
    fig = ql.timeseries_figure(synthetic_run(tmp_path / "run"))
    (div,) = _axes_of(fig, "max_divergence")
    assert div.get_yscale() == "log" and not _axes_of(fig, "cfl")[0] is div
    lo, hi = div.get_ylim()
    assert 1e-16 < lo and hi < 1e-12                     # the round-off is what the axis spans
    (vol,) = _axes_of(fig, "solid_volume_rel")
    assert vol is not _axes_of(fig, "min_J")[0]
    lo, hi = vol.get_ylim()
    assert hi - lo < 1e-3                                # ~1e-4 fills its panel, not a sliver of [0, 1]
    assert "J/m" in _axes_of(fig, "kinetic_energy")[0].get_ylabel()   # 2D: energy per unit depth


def test_timeseries_marks_the_activation_pulse_and_the_passage_time(tmp_path):
    fig = ql.timeseries_figure(synthetic_run(tmp_path / "run"))
    for ax in _axes_of(fig, "margin_outside_pct") + _axes_of(fig, "cfl"):
        (span,) = ax.patches                             # the shaded activation
        x0, x1 = span.get_x(), span.get_x() + span.get_width()
        assert x0 == pytest.approx(0.0) and x1 == pytest.approx(TAU + PULSE)
        lines = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
        assert len(lines) == 1 and np.allclose(lines[0].get_xdata(), TAU)
    labels = [t.get_text() for leg in fig.legends for t in leg.get_texts()]
    assert any("activation on" in x for x in labels) and any(f"τ = {TAU:.3g} s" in x for x in labels)


def test_activation_marks_of_each_pattern():
    pulse = dict(rise=0.1, hold=0.0, release=0.25)
    assert ql.activation_marks(None, 1.0) == ([], [])
    spans, far = ql.activation_marks(Activation("bidirectional", passage_time=0.4, **pulse), 2.0)
    assert spans == [(0.0, pytest.approx(0.75))] and far == [0.4]
    spans, far = ql.activation_marks(Activation("bidirectional", passage_time=0.4, **pulse), 0.3)
    assert spans == [(0.0, 0.3)] and far == []           # the run ends before the wave arrives
    spans, far = ql.activation_marks(Activation("uniform", period=2.0, cycles=3, **pulse), 6.0)
    assert [a for a, _ in spans] == [0.0, 2.0, 4.0] and all(b - a == pytest.approx(0.35) for a, b in spans)
    assert far == []                                     # no travelling wave
    spans, far = ql.activation_marks(Activation("sector", sustained=True, cycles=1), 1.5)
    assert spans == [(0.0, 1.5)] and far == []           # sustained; the far side never fires


def test_snapshots_have_units_colour_bars_the_pacemaker_and_no_empty_panel(tmp_path):
    fig = ql.snapshots_figure(synthetic_run(tmp_path / "run"))
    panels = [ax for ax in fig.axes if ax.get_images()]
    assert len(panels) == 6                              # t = 0 (no vorticity yet) left out ...
    title = fig._suptitle.get_text()
    assert "t = 0 s not drawn" in title and "rest" in title   # ... and the title says why
    assert "turn plane" not in title and "ring seen from above" in title
    for ax in panels:
        assert "(m)" in ax.get_xlabel() and "(m)" in ax.get_ylabel()
        assert not ax.get_title().startswith("t = 0 s")
        assert any(ln.get_marker() == "*" for ln in ax.get_lines())   # the pacemaker
    bars = [ax.get_ylabel() or ax.get_xlabel() for ax in fig.axes if not ax.get_images()]   # colour bars
    assert bars.count("ω (1/s)") == 6 and "body: active tension T (Pa)" in bars
    assert "pacemaker" in [t.get_text() for t in panels[0].get_legend().get_texts()]


def test_snapshots_of_a_3d_run_name_the_turn_plane(tmp_path):
    run = synthetic_run(tmp_path / "run", "bell_turn_3d", 0.3)
    title = ql.snapshots_figure(run)._suptitle.get_text()
    assert "turn plane" in title
    assert "z − z_c (m)" in ql.plane_labels(ql.run_info(run), {})[1]


def test_animation_is_large_labelled_and_stamped(tmp_path, monkeypatch):
    from PIL import Image

    monkeypatch.setattr("shutil.which", lambda name: None)   # the GIF only
    run = synthetic_run(tmp_path / "run")
    (out,) = ql.animation(run, tmp_path)
    gif = Image.open(out)
    assert gif.size[0] >= 640 and gif.n_frames == 7
    data = ql._load_snapshots(run)
    fig, draw = ql.animation_figure(run, data)
    draw(data[3])
    ax = fig.axes[0]
    assert "t = 0.150 s" in [t.get_text() for t in ax.texts]
    assert "(m)" in ax.get_xlabel() and "pacemaker" in [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("ω (1/s)" in a.get_ylabel() for a in fig.axes[1:])
    assert "turn plane" not in fig._suptitle.get_text()


def test_snapshots_of_an_axisymmetric_run_show_the_meridional_plane(tmp_path):
    run = synthetic_run(tmp_path / "run", "bell_swim_axisymmetric", 0.3)
    fig = ql.snapshots_figure(run)
    assert "meridional plane" in fig._suptitle.get_text()
    assert [ax.get_xlabel() for ax in fig.axes if ax.get_images()][0].startswith("r (m), from the axis")


def test_a_refined_mesh_is_drawn_by_at_most_max_body_points_nodes_spread_over_the_body(tmp_path):
    """A refined axisymmetric bell has ~10^5 nodes; drawing each took a minute a figure. The
    picture draws every k-th node, k = ceil(n / MAX_BODY_POINTS), so at most that many, and
    still the whole body (first to last node's extent)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = 3 * ql.MAX_BODY_POINTS + 7
    ang = np.linspace(0, 2 * np.pi, n, endpoint=False)
    d = {"s": np.linspace(-0.04, 0.04, 16), "v": np.linspace(-0.04, 0.04, 16), "omega": np.zeros((16, 16)),
         "body_s": 0.02 * np.cos(ang), "body_v": 0.02 * np.sin(ang), "body_T": np.ones(n)}
    info = ql.run_info(synthetic_run(tmp_path / "run"))
    fig, ax = plt.subplots()
    try:
        _, sc = ql.draw_snapshot(ax, d, info, 1.0, 1.0)
        pts = sc.get_offsets()
        assert ql.body_stride(n) == 4 and len(pts) <= ql.MAX_BODY_POINTS and len(pts) == -(-n // 4)
        assert pts[:, 0].max() > 0.0199 and pts[:, 0].min() < -0.0199      # the whole ring is there
        assert pts[:, 1].max() > 0.0199 and pts[:, 1].min() < -0.0199
        assert ql.body_stride(ql.MAX_BODY_POINTS) == 1                     # a small mesh: every node
    finally:
        plt.close(fig)
