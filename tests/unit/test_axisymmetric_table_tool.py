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


def test_placement_shift_of_a_case():
    import tomllib

    case = tomllib.loads((CASES / "bell_swim_axisymmetric.toml").read_text())
    assert placement_shift(case) == 0.0                          # no centre given: the default
    case["body"]["center"] = [0.0, 0.034 + 1.5625e-4]
    assert placement_shift(case) == pytest.approx(1.5625e-4, abs=1e-15)
