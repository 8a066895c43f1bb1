"""tools/tether_table.py: addendum 12's rule (docs/structures/swim_criteria.md) on made-up speeds
with known verdicts, and the reproduction check on two made-up diagnostics files."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))
from tether_table import growth_verdict, reproduction, speed_dt_verdict, verdict  # noqa: E402


def test_the_tether_verdicts():
    assert verdict(4.0, 4.3)[1] == "the tether does not set the speed"
    assert verdict(2.0, 4.3)[1] == "the tether sets the speed"
    assert verdict(6.0, 4.3)[1] == "the tether sets the speed"
    R, v = verdict(-1.0, 4.3)
    assert R < 0 and v == "the tether sets the direction"


def test_the_reproduction_matches_rows_by_time(tmp_path):
    for name, vals in (("a", [0.0, 0.01, 0.02, 0.5]), ("b", [0.0, 0.01, 0.0203])):
        d = tmp_path / name
        d.mkdir()
        lines = ["t,core_displacement_axial"] + [f"{0.05 * k},{v}" for k, v in enumerate(vals)]
        (d / "diagnostics.csv").write_text("\n".join(lines) + "\n")
    r = reproduction(tmp_path / "a", tmp_path / "b")
    assert r["rows"] == 3 and abs(r["largest_difference"] - 3e-4) < 1e-12 and r["scale"] == 0.5


def test_addendum_13s_verdicts():
    assert growth_verdict(2500.0, 3000.0)[1] == "the time step does not set the growth rate"
    assert growth_verdict(20.0, 3000.0)[1] == "the time step sets the growth rate"
    assert speed_dt_verdict(4.5, 4.388) == "dt does not move the speed"
    assert speed_dt_verdict(5.0, 4.388) == "within 20 %"
    assert speed_dt_verdict(7.0, 4.388) == "the time step sets the speed"
