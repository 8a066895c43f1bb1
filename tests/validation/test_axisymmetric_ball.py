"""An elastic ball relaxing from an ellipsoid: the axisymmetric geometry against 3D at the same dx.

``cases/ellipsoid_relax_3d.toml`` (a neo-Hookean ball of radius 2 cm stretched 1.2 along x and
1/sqrt(1.2) across, released in a viscous fluid, 32^3 in a 10 cm box, dt 2 ms, 0.3 s) and the
same ball as a body of revolution stretched along its axis (``grid.geometry = "axisymmetric"``,
R = 5 cm = half the box, L_z = 10 cm, 16 x 32 cells: the same dx; its meridian, the half disk,
at the same node spacing rule).  The two differ in their surroundings (a free-slip cylinder
against periodic images) and in their meshes, not in the physics: the semi-axes of the released
ball must agree within 2 % at every output time, and the aspect ratio's oscillation period too.
"""

import numpy as np

from tests.helpers import run_case

AXI = {"grid.geometry": "axisymmetric", "grid.cells": [16, 32], "grid.length": [0.05, 0.1],
       "body.initial_stretch": [0.9128709291752769, 1.2], "output.rerun": False,
       "output.mesh_every": 0.0}


def _axes_3d(x):
    ext = x.max(axis=0) - x.min(axis=0)
    return 0.5 * ext[0], 0.5 * ext[1]                 # along the stretch, across it


def _axes_axi(x):
    return 0.5 * (x[:, 1].max() - x[:, 1].min()), x[:, 0].max()


def test_stretch_keeps_the_axis(tmp_path):
    """The stretch is about the centre on the axis: the axis nodes stay at r = 0 and the hoop
    stretch of every element is s_r at t = 0 (a stretch about the nodes' mean, off the axis,
    moved them to r = 0.72 mm and gave F_theta_theta of 0.95 to 2.79)."""
    from ibfsi.build import build_model
    from ibfsi.io.case import load_case
    from tests.helpers import CASES

    case = load_case(CASES / "ellipsoid_relax_3d.toml", AXI)
    b = build_model(case).body
    assert np.all(b.x[b.axis_nodes, 0] == 0.0) and len(b.axis_nodes) >= 2
    F = b.forces.deformation_gradients(b.x)
    assert np.allclose(F[:, 2, 2], 0.9128709291752769, rtol=1e-12)


def test_ball_relaxes_as_in_3d(tmp_path):
    s3, sim3 = run_case("ellipsoid_relax_3d", tmp_path / "3d", **{"output.rerun": False,
                                                                  "output.diagnostics_every": 0.01})
    sa, sima = run_case("ellipsoid_relax_3d", tmp_path / "axi", **AXI, **{"output.diagnostics_every": 0.01})
    assert s3["status"] == sa["status"] == "completed"
    a3, aa = _axes_3d(sim3.model.body.x), _axes_axi(sima.model.body.x)
    rel = [abs(p - q) / q for p, q in zip(aa, a3)]
    print(f"released ball at t = 0.3 s, semi-axes along / across the stretch: 3D {a3[0]*1e3:.3f} / "
          f"{a3[1]*1e3:.3f} mm, axisymmetric {aa[0]*1e3:.3f} / {aa[1]*1e3:.3f} mm "
          f"(differences {100*rel[0]:.2f} / {100*rel[1]:.2f} %); aspect 3D {s3['aspect_final']:.4f}, "
          f"axisymmetric {sa['aspect_final']:.4f}; period {s3.get('oscillation_period')} / "
          f"{sa.get('oscillation_period')} s")
    assert max(rel) < 0.02
    assert abs(sa["aspect_final"] - s3["aspect_final"]) / s3["aspect_final"] < 0.02
    assert abs(sa["oscillation_period"] - s3["oscillation_period"]) <= 0.01 + 1e-12   # one sample
    assert abs(sa["aspect_initial"] - s3["aspect_initial"]) < 0.01   # the meshes' stretched extents
