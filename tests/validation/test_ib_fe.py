"""Validation of the IB/FE coupling.

* Pressurised ring: steady interior-minus-exterior pressure vs the exact
  T ln(R_o/R_i) (radial equilibrium under uniform hoop stress), within 5 % at 64^2
  and closer at 128^2; enclosed areas change < 1 % (no leak through the wall).
* Ellipse (2D) and ellipsoid (3D) released from rest: kinetic energy decays, the
  solid area/volume is conserved within 1 %, the boundary's enclosed area too.
* A stretched disk oscillates; its period converges under grid refinement.
"""

import numpy as np
import pytest

from tests.helpers import run_case


@pytest.fixture(scope="module")
def rings(tmp_path_factory):
    out = {}
    for n, dt in ((64, 1e-3), (128, 5e-4)):
        s, _ = run_case("pressurized_ring_2d", tmp_path_factory.mktemp(f"ring{n}"),
                        **{"grid.cells": [n, n], "time.dt": dt, "time.t_end": 0.15})
        out[n] = s
    return out


def test_pressurized_ring_pressure_jump(rings):
    errs = {}
    for n, s in rings.items():
        assert s["status"] == "completed"
        errs[n] = abs(s["pressure_jump"] - s["pressure_jump_theory"]) / s["pressure_jump_theory"]
        print(f"{n}^2: jump {s['pressure_jump']:.5f} Pa vs theory {s['pressure_jump_theory']:.5f} Pa, "
              f"rel. error {errs[n]:.2e}")
    assert errs[64] < 0.05
    assert errs[128] < errs[64] or errs[128] < 1e-3


def test_pressurized_ring_does_not_leak(rings):
    for n, s in rings.items():
        assert s["enclosed_area_change"] < 0.01
        assert s["inner_area_change"] < 0.01
        assert s["volume_change"] < 0.01
        assert s["max_divergence"] < 1e-10


def test_ellipse_relaxes_toward_disk(tmp_path):
    s, sim = run_case("ellipse_relax_2d", tmp_path)
    rows = sim.rows
    ke = np.array([r["kinetic_energy"] for r in rows])
    aspect = np.array([r["aspect"] for r in rows])
    print(f"KE max {ke.max():.3e}, final {ke[-1]:.3e}; aspect {aspect[0]:.3f} -> {aspect[-1]:.3f}; "
          f"area change {s['volume_change']:.2e}, enclosed {s['enclosed_area_change']:.2e}")
    assert s["status"] == "completed"
    assert ke[-1] < 0.01 * ke.max()                  # kinetic energy decays
    half = len(ke) // 2                               # and its late peaks are lower than the early ones
    assert ke[half:].max() < 0.5 * ke[:half].max()
    assert abs(aspect[-1] - 1) < 0.1 * abs(aspect[0] - 1)   # toward the disk
    assert s["volume_change"] < 0.01
    assert s["enclosed_area_change"] < 0.01


def test_ellipsoid_relaxes_toward_ball(tmp_path):
    s, sim = run_case("ellipsoid_relax_3d", tmp_path, **{"time.t_end": 0.2})
    ke = np.array([r["kinetic_energy"] for r in sim.rows])
    print(f"3D: KE max {ke.max():.3e}, final {ke[-1]:.3e}; volume change {s['volume_change']:.2e}, "
          f"enclosed {s['enclosed_area_change']:.2e}; aspect {sim.rows[0]['aspect']:.3f} -> {sim.rows[-1]['aspect']:.3f}")
    assert s["status"] == "completed"
    assert ke[-1] < 0.5 * ke.max()
    assert abs(sim.rows[-1]["aspect"] - 1) < abs(sim.rows[0]["aspect"] - 1)
    assert s["volume_change"] < 0.01
    assert s["enclosed_area_change"] < 0.01


def test_disk_oscillation_period_converges(tmp_path):
    periods = {}
    for n in (32, 64, 128):
        s, _ = run_case("ellipse_relax_2d", tmp_path / f"d{n}",
                        **{"grid.cells": [n, n], "time.dt": 5e-4, "time.t_end": 0.6,
                           "fluid.viscosity": 0.05, "body.initial_stretch": [1.1, 1 / 1.1]})
        periods[n] = s["oscillation_period"]
    print("oscillation periods:", periods)
    d1 = abs(periods[64] - periods[32])
    d2 = abs(periods[128] - periods[64])
    assert d2 < d1
    assert d2 / periods[128] < 0.05
