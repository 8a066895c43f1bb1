"""tools/forty_cycles_table.py: addendum 27's settling rule and the slope it uses
(docs/axisymmetric/criteria.md), on made-up swim histories with known answers."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))
from forty_cycles_table import section, settling, slope  # noqa: E402


def test_slope_of_a_line_and_of_a_constant():
    assert slope([1.0 + 0.25 * k for k in range(10)]) == pytest.approx(0.25)
    assert slope([3.0] * 10) == 0.0


def test_a_periodic_swim_and_a_changing_one():
    flat = [5.0] * 20 + [4.0 + 0.01 * (k % 2) for k in range(20)]      # 21-30 = 31-40 = ~4.005
    s = settling(flat)
    assert s["verdict"] == "periodic by cycle 40" and abs(s["slope"]) < 0.1
    drift = [5.0] * 20 + [4.0 - 0.15 * k for k in range(20)]            # slope -0.15 per cycle
    assert settling(drift)["verdict"] == "still changing"
    jump = [5.0] * 20 + [2.0] * 10 + [4.0] * 10                         # means 2 and 4 apart
    assert settling(jump)["verdict"] == "still changing"
    assert settling([1.0] * 30)["verdict"] == "not run"


def test_the_grid_verdict_and_its_window():
    rows = [{"index": "r48", "r_over_dx": 48, "dt": 1 / 3000, "swim_mm": [-10.0] * 40, "min_J": 0.1, "wall_s": 1.0},
            {"index": "r64", "r_over_dx": 64, "dt": 1 / 4000, "swim_mm": [4.0] * 40, "min_J": 0.1, "wall_s": 1.0}]
    text = "\n".join(section(rows))
    assert "**reverses**" in text and "addendum 25's verdict **held**" in text
    rows[1]["swim_mm"] = [4.0] * 20 + [-9.0] * 20                      # backward late: no longer a reversal
    text = "\n".join(section(rows))
    assert "**within 20 %**" in text and "**a window effect**" in text


def test_a_time_step_pair_is_not_a_grid_pair_and_gets_addendum_29s_verdict():
    """r/48 and r/64 at dt scaled with the cell, and r/64 at dt/2: one grid pair (r/48, r/64 at
    its scaled dt), one time-step pair with addendum 23's rule over cycles 31-40 and the
    reversal of each run."""
    def run(name, n, dt, swim):
        return {"index": name, "r_over_dx": n, "dt": dt, "swim_mm": swim, "min_J": 0.1, "wall_s": 1.0}

    rows = [run("r48", 48, 1 / 3000, [-10.0] * 40), run("r64", 64, 1 / 4000, [4.0] * 20 + [-9.0] * 20),
            run("r64dt2", 64, 1 / 8000, [4.0] * 20 + [-9.1] * 20)]
    text = "\n".join(section(rows))
    assert text.count("**Grid over cycles 31-40**") == 1 and "(r/48, r/64)" in text
    assert "**dt does not move the long-window swim**" in text
    assert "both reverse" in text
    rows[2]["swim_mm"] = [4.0] * 40                                  # dt/2 stays forward
    text = "\n".join(section(rows))
    assert "**the time step sets the size over cycles 31-40**" in text
    assert "only the run at dt 0.25 ms reverses" in text
