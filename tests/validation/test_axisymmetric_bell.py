"""The bell in the axisymmetric geometry, end to end (``cases/bell_swim_axisymmetric.toml``).

* **Axial momentum.** The solid's internal forces sum to zero along z (the energy does not
  change under z -> z + c), the transfer spreads ``2 pi sum F_z`` exactly, and a free-slip wall
  exerts no axial shear: so the fluid's axial momentum ``sum rho u_z 2 pi r h_r h_z`` stays at
  round-off of its scale (``rho |u| V``) through the stroke, while the bell moves.  Tolerance
  1e-12 of that scale, about eps x steps x sqrt(cells) = 2.2e-16 x 200 x 34 (a sum over 1152
  cells, each step's round-off added); measured -1.7e-19 kg m/s against 4.5e-4, 3.7e-16 of it.
* **The muscle.** The hoop tension pulls the margin toward the axis (contraction > 0), and the
  bell's volume of revolution is kept (the fluid is incompressible and the solid nearly so).
* **Checkpoint and resume.** SIGKILL after the first checkpoint, ``--resume``: diagnostics
  bit for bit those of the uninterrupted run (one thread).
"""

import json
import time

import numpy as np

from tests.helpers import CASES, run_case, run_killed_and_resumed

SMALL = {"grid.cells": [24, 48], "time.dt": 1e-3, "output.rerun": False, "output.mesh_every": 0.0}


def test_axial_momentum_is_conserved_through_the_stroke(tmp_path):
    s, sim = run_case("bell_swim_axisymmetric", tmp_path, **SMALL, **{"time.t_end": 0.2,
                                                                       "output.diagnostics_every": 0.05})
    assert s["status"] == "completed"
    m = sim.model
    f = m.fluid.fourier
    u = m.state.u
    P = 1000.0 * float(np.sum(u[1] * f.measure(1)))
    scale = 1000.0 * float(np.abs(u).max()) * float(np.sum(f.measure(1)))
    print(f"axial momentum after 0.2 s: {P:.3e} kg m/s against rho max|u| V = {scale:.3e}; "
          f"contraction {s['contraction_pct']:.2f} % of r, swim {s['swim_distance_axial']:.3e} m")
    assert abs(P) < 1e-12 * scale
    assert s["contraction_pct"] > 1.0
    assert s["volume_change"] < 0.01


def test_the_summary_splits_each_cycle_into_stroke_and_drift(tmp_path):
    """Two short cycles (period 0.05 s): the summary's ``swim_stroke_per_cycle`` and
    ``swim_drift_speed_per_cycle`` are :func:`~ibfsi.bodies.bell_metrics.stroke_and_drift` of the
    run's own diagnostics (the wiring; the split itself is checked on a known history in
    tests/unit/test_bell_metrics.py), one value a cycle, beside ``swim_distance_per_cycle``:
    two, though the run goes on past the second cycle (``activation.cycles`` caps them)."""
    import csv

    from ibfsi.bodies.bell_metrics import stroke_and_drift

    s, sim = run_case("bell_swim_axisymmetric", tmp_path, **SMALL, **{
        "time.t_end": 0.13, "output.diagnostics_every": 0.002, "activation.period": 0.05,
        "activation.rise": 0.01, "activation.release": 0.02, "activation.cycles": 2})
    assert s["status"] == "completed"
    rows = list(csv.DictReader((sim.out / "diagnostics.csv").open()))
    parts = stroke_and_drift([float(r["t"]) for r in rows], [float(r["swim_distance_axial"]) for r in rows], 0.05,
                             cycles=2)
    print("per cycle: swim", s["swim_distance_per_cycle"], "stroke", s["swim_stroke_per_cycle"],
          "drift speed", s["swim_drift_speed_per_cycle"])
    assert len(s["swim_stroke_per_cycle"]) == len(s["swim_drift_speed_per_cycle"]) == 2
    assert np.allclose(s["swim_stroke_per_cycle"], [c["stroke"] for c in parts], rtol=1e-9, atol=1e-15)
    assert np.allclose(s["swim_drift_speed_per_cycle"], [c["drift_speed"] for c in parts], rtol=1e-9, atol=1e-15)
    assert np.allclose(s["swim_distance_per_cycle"], [c["swim"] for c in parts], rtol=1e-6, atol=1e-12)
    assert any(abs(v) > 0 for v in s["swim_stroke_per_cycle"])


def test_sigkill_then_resume_is_bitwise(tmp_path):
    text = (CASES / "bell_swim_axisymmetric.toml").read_text()
    (tmp_path / "case.toml").write_text(text)
    sets = ["--set", "grid.cells=[24,48]", "--set", "time.dt=1e-3", "--set", "time.t_end=0.12",
            "--set", "output.checkpoint_every=0.03", "--set", "output.rerun=false",
            "--set", "output.mesh_every=0", "--set", "output.diagnostics_every=0.01"]

    full, out = run_killed_and_resumed(tmp_path / "case.toml", tmp_path, *sets)
    assert (full / "diagnostics.csv").read_text() == (out / "diagnostics.csv").read_text()
    a = json.loads((full / "summary.json").read_text())
    b = json.loads((out / "summary.json").read_text())
    for k in ("swim_distance_axial", "contraction_pct", "min_J", "kinetic_energy_final"):
        assert a[k] == b[k], k


def test_a_mesh_too_coarse_for_nodal_coupling_is_refused():
    """The axisymmetric transfer couples at the nodes: a mesh whose edges exceed h / point_density
    would leak, so it is refused with the key to change."""
    import pytest

    from ibfsi.build import build_model
    from ibfsi.io.case import load_case

    case = load_case(CASES / "bell_swim_axisymmetric.toml", {**SMALL, "body.mesh_spacing": 0.005})
    with pytest.raises(ValueError, match="body.mesh_spacing"):
        build_model(case)
