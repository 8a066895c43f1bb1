"""The axisymmetric sweeps' table tool (tools/axisymmetric_table.py): the placement statistics of
docs/axisymmetric/criteria.md, addendum 11, on rows whose answer is known by construction, and
the placement shift read back from a case."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))
from axisymmetric_table import (cell_fraction, distinct_first_cycles, drift_fit, dt_verdict, grid_verdict,  # noqa: E402
                                late_state, long_section, long_sign, long_state, placement_shift, placement_stats, point_history)

from ibfsi.bodies.bell_metrics import stroke_and_drift  # noqa: E402

from tests.helpers import CASES  # noqa: E402


def row(cells, pd, shift, swim, dt=2.5e-4):
    return {"cells": cells, "point_density": pd, "dt": dt, "r_over_dx": cells[0] / 2, "shift_cells": shift,
            "swim_mm": swim}


def test_placement_mean_sd_range_and_the_sign_rule():
    rows = [row([128, 256], 4.0, s, [v]) for s, v in ((0, 1.0), (0.25, 2.0), (0.5, 3.0), (0.75, 4.0))]
    rows += [row([128, 256], 4.0, 0.5, [99.0])]                   # a second point at a placement: the first kept
    rows += [row([256, 512], 2.0, s, [v], dt=1.25e-4) for s, v in ((0, 0.5), (0.5, -0.5))]
    g = {(x["cells"][0], x["point_density"]): x for x in placement_stats(rows)}
    a = g[(128, 4.0)]
    assert a["values"] == [1.0, 2.0, 3.0, 4.0] and a["mean"] == pytest.approx(2.5)
    assert a["sd"] == pytest.approx((5 / 3) ** 0.5) and a["range"] == pytest.approx(3.0)
    assert a["sign_given"]                                       # 2.5 > 1.29
    b = g[(256, 2.0)]
    assert b["mean"] == pytest.approx(0.0) and not b["sign_given"]   # the placements disagree in sign


def test_standard_error_interval_and_first_harmonic_of_a_known_placement_curve():
    """Eight equally spaced shifts of v(s) = 0.2 + 0.7 cos(2 pi s - 1) + 0.1 cos(4 pi s): the mean
    0.2 and the first harmonic's amplitude 0.7 come back to round-off (the discrete Fourier sum
    is exact for harmonics below n/2); SE = sd / sqrt(8) and the interval mean +- 2 SE contains
    zero here (no sign by addendum 12).  Unequal shifts give no harmonic."""
    import math

    v = lambda s: 0.2 + 0.7 * math.cos(2 * math.pi * s - 1) + 0.1 * math.cos(4 * math.pi * s)
    rows = [row([128, 256], 4.0, j / 8, [v(j / 8)]) for j in range(8)]
    g = placement_stats(rows)[0]
    assert g["mean"] == pytest.approx(0.2, abs=1e-14)
    assert g["harmonic1"] == pytest.approx(0.7, abs=1e-14)
    assert g["se"] == pytest.approx(g["sd"] / math.sqrt(8))
    assert g["interval"][0] < 0 < g["interval"][1] and not g["excludes_zero"]
    g2 = placement_stats([row([128, 256], 4.0, s, [1.0 + s]) for s in (0, 0.1, 0.5)])[0]
    assert g2["harmonic1"] is None and g2["excludes_zero"]     # 1.2 +- 2 x 0.15


def test_placement_shift_of_a_case():
    import tomllib

    case = tomllib.loads((CASES / "bell_swim_axisymmetric.toml").read_text())
    assert placement_shift(case) == 0.0                          # no centre given: the default
    case["body"]["center"] = [0.0, 0.034 + 1.5625e-4]
    assert placement_shift(case) == pytest.approx(1.5625e-4, abs=1e-15)


def test_the_drift_table_splits_a_known_history_and_reads_it_back(tmp_path):
    """Two 2 s cycles of x(t): a back-and-forth stroke A sin(2 pi t / 0.5) over each cycle's first
    0.5 s (net 0), then a steady drift at U_k (0.7, then -0.4 mm/s): the stroke comes back 0,
    the coast U_k x 1.5 s and the drift speed U_k, to the samples' round-off (x is exactly linear
    over the last 0.8 s); the stroke's peak speeds are +-2 pi A / 0.5 to the centred
    differences' O(dt^2).  The history read back from a diagnostics.csv (m, as the runs write
    it) comes in mm."""
    import csv
    import math

    import numpy as np

    A, T, dt, U = 1.2, 2.0, 1e-3, (0.7, -0.4)
    t = np.arange(0, 2 * T + dt / 2, dt)
    x = np.zeros_like(t)
    for i, ti in enumerate(t):
        k = min(int(ti // T), 1)
        tau = ti - k * T
        base = 1.5 * U[0] if k == 1 else 0.0
        x[i] = base + (A * math.sin(2 * math.pi * tau / 0.5) if tau <= 0.5 else U[k] * (tau - 0.5))
    parts = stroke_and_drift(t, x, T)
    assert [c["cycle"] for c in parts] == [1, 2]
    for c, u in zip(parts, U):
        assert c["stroke"] == pytest.approx(0.0, abs=1e-12)
        assert c["coast"] == pytest.approx(1.5 * u, abs=1e-12)
        assert c["swim"] == pytest.approx(1.5 * u, abs=1e-12)
        assert c["drift_speed"] == pytest.approx(u, abs=1e-10)
        assert c["peak_forward"] == pytest.approx(2 * math.pi * A / 0.5, rel=1e-4)
        assert c["peak_backward"] == pytest.approx(-2 * math.pi * A / 0.5, rel=1e-4)
    with (tmp_path / "diagnostics.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "step", "swim_distance_axial"])
        w.writerows([[a, i, 1e-3 * b] for i, (a, b) in enumerate(zip(t[::100], x[::100]))])
    tt, xx = point_history({"dir": tmp_path})
    assert tt[5] == pytest.approx(t[500]) and xx[5] == pytest.approx(x[500], abs=1e-12)


def test_drift_fit_recovers_a_known_line_and_duplicates_count_once(tmp_path):
    """Points on swim = 0.1 + 1.2 U_d +- 0.05 (alternating): the fit returns the line, the
    residual sd the scatter's (n - 2 normalised), the correlation below 1.  Two rows with the
    same history (one run listed under two sweeps) count once; a different run does not."""
    import csv

    u = [-1.0, -0.5, 0.0, 0.5, 1.0, 1.5]
    pts = [(x, 0.1 + 1.2 * x + (0.05 if i % 2 else -0.05)) for i, x in enumerate(u)]
    f = drift_fit(pts)
    assert f["n"] == 6 and 0.95 < f["corr"] < 1.0
    assert f["slope"] == pytest.approx(1.2, abs=0.05) and f["intercept"] == pytest.approx(0.1, abs=0.05)
    res = [y - (f["intercept"] + f["slope"] * x) for x, y in pts]
    assert f["residual_sd"] == pytest.approx((sum(r * r for r in res) / 4) ** 0.5, rel=1e-12)

    def run(name, drift):
        d = tmp_path / name
        d.mkdir()
        with (d / "diagnostics.csv").open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["t", "swim_distance_axial"])
            w.writerows([[0.02 * i, 1e-6 * drift * 0.02 * i] for i in range(101)])
        return {"dir": d, "period": 2.0, "cycles": 1}

    rows = [run("a", 0.5), run("b", 0.5), run("c", -0.3)]
    got = distinct_first_cycles(rows)
    assert [r["dir"].name for r, _, _ in got] == ["a", "c"]
    assert got[1][1]["drift_speed"] == pytest.approx(-0.3e-3, rel=1e-9)   # mm/s from m


def test_late_state_by_addendum_17s_rule():
    """S_late is the mean of the last three cycles; settled if each lies within 20 % of it, or
    within 0.3 mm when |S_late| < 1.5 mm."""
    a = late_state([1.0, -2.0, 5.0, 9.0, 10.0, 11.0])
    assert a["late"] == pytest.approx(10.0) and a["settled"]            # within 2 of 10
    assert not late_state([9.0, 10.0, 13.0])["settled"]                   # 13 is 2.33 from 10.67
    b = late_state([0.1, 0.3, 0.5])
    assert b["late"] == pytest.approx(0.3) and b["settled"]              # within 0.3 mm of 0.3
    assert not late_state([0.0, 0.3, 0.9])["settled"]                    # 0.9 is 0.5 from 0.4
    assert not late_state([1.0, 2.0])["settled"]                         # fewer than three cycles


def test_long_state_by_addendum_23s_rule():
    """S_long is the mean of cycles 11-20 (1-based) with its sd (n - 1) and SE = sd / sqrt(10);
    the first ten cycles do not enter it, and a run of fewer than twenty cycles gives NaN."""
    per = [100.0] * 10 + [float(k) for k in range(1, 11)]                 # cycles 11-20 are 1..10
    a = long_state(per)
    assert a["long"] == pytest.approx(5.5) and a["n"] == 10
    assert a["sd"] == pytest.approx(3.0276503540974917)                   # sd of 1..10, n - 1
    assert a["se"] == pytest.approx(a["sd"] / 10 ** 0.5)
    assert long_state(per[:19])["long"] != long_state(per[:19])["long"]   # NaN: cycle 20 missing


def test_dt_verdict_by_addendum_23s_rule():
    """|difference| < 0.3 mm: does not move; else ratio 0.8-1.25: within 20 %; else the time step
    sets the size (the ratio is S(dt/2) / S(dt))."""
    assert dt_verdict(5.2, 5.0).startswith("dt does not move")
    assert dt_verdict(5.0, 4.5) == "within 20 %"                          # 0.5 mm apart, ratio 1.11
    assert dt_verdict(3.194, 5.363).startswith("the time step sets")     # addendum 21's ratio 0.60
    assert dt_verdict(-5.0, 5.0).startswith("the time step sets")        # opposite signs
    assert dt_verdict(1.0, 0.0).startswith("the time step sets")         # no ratio from a zero


def test_long_section_applies_the_rule_to_a_dt_pair_and_checks_reproduction():
    """Two points at dt and dt/2: the verdict line names both S_long values; the reproduction
    column gives the largest first-ten-cycle difference against the reference run."""
    base = {"r_over_dx": 64.0, "point_density": 4.0}
    full = dict(base, sweep="long", index="0000", dt=2.5e-4, swim_mm=[1.0] * 10 + [5.0] * 10)
    half = dict(base, sweep="long_dt2", index="0000", dt=1.25e-4, swim_mm=[2.0] * 10 + [3.0] * 10)
    ref = {"sweep": "ten", "index": "0002", "swim_mm": [1.0] * 9 + [1.25]}
    text = "\n".join(long_section([full, half], {"long/0000": ref}))
    assert "S_long +3.000 at dt 0.125 ms against +5.000 at 0.25 ms" in text
    assert "the time step sets the size over cycles 11-20" in text and "held on the long window" in text
    assert "| 0.25 (against ten/0002) |" in text
    same = dict(half, swim_mm=[2.0] * 10 + [5.1] * 10)
    assert "a window effect" in "\n".join(long_section([full, same]))


def test_grid_verdict_and_long_sign_by_addendum_25s_rule():
    """Opposite signs reverse; else the finer / coarser ratio 0.8-1.25 is within 20 %; a sign
    over the long window needs |S_long| > 2 SE."""
    assert grid_verdict(5.0, -11.0) == "reverses"
    assert grid_verdict(5.5, 5.0) == "within 20 %"
    assert grid_verdict(13.4, 5.4).startswith("the grid sets the size")
    assert long_sign({"long": 1.0, "se": 0.4}) == "forward"
    assert long_sign({"long": -1.0, "se": 0.4}) == "backward"
    assert long_sign({"long": 1.0, "se": 0.6}) == "not given"


def test_long_section_compares_neighbouring_grids_on_both_windows():
    """Grids at one node spacing with dt scaled with the cell are paired in order of the cell;
    the verdict on cycles 11-20 is set beside the same rule on cycles 8-10."""
    g48 = {"sweep": "g", "index": "0001", "r_over_dx": 48.0, "point_density": 4.0, "dt": 1 / 3 * 1e-3,
           "swim_mm": [-10.0] * 20}
    g64 = {"sweep": "l", "index": "0000", "r_over_dx": 64.0, "point_density": 4.0, "dt": 0.25e-3,
           "swim_mm": [5.0] * 10 + [4.0] * 10}
    g96 = {"sweep": "g", "index": "0000", "r_over_dx": 96.0, "point_density": 4.0, "dt": 1 / 6 * 1e-3,
           "swim_mm": [13.0] * 10 + [4.4] * 10}
    text = "\n".join(long_section([g96, g48, g64]))
    assert "| r/48, r/64 | -10.000, +4.000 | -0.400 | reverses | -10.000, +5.000 | reverses | held on the long window |" in text
    assert ("| r/64, r/96 | +4.000, +4.400 | 1.100 | within 20 % | +5.000, +13.000 "
            "| the grid sets the size over cycles 8-10 | a window effect |") in text


def test_cell_fraction_keeps_the_placement_inside_a_cell():
    """z is periodic: a shift by whole cells is the same placement (another L_z's default centre
    puts the same body.center whole cells away), so only the fraction in [0, 1) is reported."""
    assert cell_fraction(-128.0) == 0.0 and cell_fraction(0.0) == 0.0 and cell_fraction(3.0 - 1e-12) == 0.0
    assert abs(cell_fraction(0.25) - 0.25) < 1e-12 and abs(cell_fraction(-0.5) - 0.5) < 1e-12
    assert abs(cell_fraction(2.75) - 0.75) < 1e-12
