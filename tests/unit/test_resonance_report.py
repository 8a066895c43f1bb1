"""The ring-resonance section of ``ibfsi report`` on a synthetic sweep with a known peak.

The synthetic outside contraction is a Gaussian in ln(c_a) peaked at c_a = 1.3 c_t
for three moduli, so the interpolated peaks must sit at 1.3 c_t (to the parabola's
accuracy on a 10^0.1 grid) and their fitted exponent against mu must be 0.5.
"""

import math

import numpy as np
import pytest

from ibfsi import cli
from ibfsi.io.output import write_csv
from ibfsi.studies.report.resonance import peak_vertex

R, RHO = 0.02, 1000.0


def _excursion(x):
    return 2.0 + 14.0 * math.exp(-(math.log(x / 1.3) / 0.6) ** 2)


def test_parabola_vertex_recovers_a_log_parabola():
    x = np.array([0.1, 0.2, 0.4, 0.8, 1.6])
    y = 5.0 - (np.log(x) - math.log(0.3)) ** 2
    xp, yp, interior = peak_vertex(x, y)
    assert interior and xp == pytest.approx(0.3, rel=1e-12) and yp == pytest.approx(5.0, rel=1e-12)
    assert peak_vertex([1.0, 2.0, 3.0], [1.0, 2.0, 3.0])[2] is False   # peak at the range end


def test_ring_resonance_section(tmp_path):
    d = tmp_path / "ring_resonance_2d"
    rows, i = [], 0
    for mu in (25.0, 100.0, 400.0):
        ct = math.sqrt(mu / RHO)
        for k in range(-6, 7):
            x = 10 ** (0.1 * k)
            tau = R * math.pi / (x * ct)
            rows.append({"index": i, "dir": f"points/{i:04d}", "status": "completed", "error": "",
                         "body.shape": "ring", "activation.pattern": "bidirectional", "body.radius": R,
                         "fluid.density": RHO, "material.shear_modulus": mu, "activation.passage_time": tau,
                         "contraction_pct": _excursion(x), "hyperextension_pct": 1.0,
                         "contraction_inside_pct": 3.0})
            i += 1
        rows.append({"index": i, "dir": f"points/{i:04d}", "status": "completed", "error": "",
                     "body.shape": "ring", "activation.pattern": "uniform", "body.radius": R,
                     "fluid.density": RHO, "material.shear_modulus": mu, "activation.passage_time": 0.01,
                     "contraction_pct": 2.0, "hyperextension_pct": 0.0, "contraction_inside_pct": 2.0})
        i += 1
    write_csv(d / "results.csv", rows)
    out = tmp_path / "rep"
    assert cli.main(["report", str(d), "--out", str(out)]) == 0
    md = (out / "report.md").read_text()
    png = out / "fig3_ring_resonance.png"
    assert png.exists() and png.stat().st_size > 10_000
    for mu in ("25", "100", "400"):
        line = [ln for ln in md.splitlines() if ln.startswith(f"| {mu} | 13 |")][0]
        cells = [c.strip() for c in line.strip("|").split("|")]
        assert float(cells[5]) == pytest.approx(1.3, rel=0.02)          # c_a,peak / c_t
        assert float(cells[8]) == pytest.approx(16.0 / 2.0, rel=0.02)   # peak / uniform
    b = float(md.split("c_a,peak ∝ μ^")[1].split()[0])
    assert b == pytest.approx(0.5, abs=0.01)
