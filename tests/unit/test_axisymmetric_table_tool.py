"""The axisymmetric sweeps' table tool (tools/axisymmetric_table.py): the placement statistics of
docs/axisymmetric/criteria.md, addendum 11, on rows whose answer is known by construction, and
the placement shift read back from a case."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))
from axisymmetric_table import placement_shift, placement_stats  # noqa: E402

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
