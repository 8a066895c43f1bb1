"""Diagnostics of immersed bodies (the probe protocol is :mod:`ibfsi.probe`).

* ``volume_change``: max over the output times of |V(t)/V(0) - 1|, V the solid's
  volume (sum of the P1 element volumes).
* ``enclosed_area_change``: max |A(t)/A(0) - 1|, A the area (3D: volume) enclosed by
  the body's outer boundary polygon (surface): solid plus any fluid it encloses.
  For an annulus ``inner_area_change`` is the same for the hole (the enclosed
  fluid): if fluid leaked through the wall this would drift.  Axisymmetric geometry: the
  volumes are those of revolution, V = 2 pi sum_e A_e r_c for the solid and, for the outer
  boundary polygon of the meridian, ``|sum pi (r_a^2 + r_a r_b + r_b^2) (z_b - z_a) / 3|``
  (the exact ``|oint pi r^2 dz|`` of a polygon; its segment on the axis adds nothing).
* ``pressure_jump``: mean pressure of the cells well inside the hole
  (r < R_i - 3h) minus that of the cells well outside (r > R_o + 4h), averaged
  over the last quarter of the output times; ``pressure_jump_theory`` =
  T ln(R_o / R_i), the exact jump across a thick ring under uniform hoop stress T
  (radial equilibrium d sigma_rr/dr = (sigma_tt - sigma_rr)/r = T/r).
* ``oscillation_period``: mean spacing of the successive maxima of the aspect
  ratio (x-extent / y-extent; axisymmetric: the axial extent over the diameter, so that a
  body stretched along its axis compares with a 3D one stretched along x) of a stretched,
  released body.
"""

from __future__ import annotations

import math

import numpy as np

from ..probe import PRESSURE, PROBES, WITH_BODY, Probe, ProbeEntry


class SolidProbe(Probe):
    name = "solid"

    def __init__(self, model):
        b = model.body
        self.V0 = b.volume()
        self.mesh = b.mesh
        self.dim = b.mesh.dim
        self.axisymmetric = bool(getattr(b, "axisymmetric", False))
        self.loops = self.mesh.boundary_loops() if self.dim == 2 else None
        self.A0 = self._enclosed(b.x)

    def _enclosed(self, x):
        x = x.astype(np.float64)
        if self.axisymmetric:
            out = []
            for lp in self.loops:
                a, b = x[lp], x[np.roll(lp, -1)]
                out.append(abs(float(np.sum(np.pi * (a[:, 0]**2 + a[:, 0] * b[:, 0] + b[:, 0]**2)
                                            * (b[:, 1] - a[:, 1]) / 3))))
            return out
        if self.dim == 2:
            return [abs(self.mesh.enclosed_area_of_loop(x, lp)) for lp in self.loops]
        return [self.mesh.enclosed_volume(x)]

    def row(self, model, fields):
        b = model.body
        A = self._enclosed(b.x)
        out = {"solid_volume_rel": b.volume() / self.V0 - 1.0,
               "enclosed_area_rel": max(A) / max(self.A0) - 1.0,
               "min_J": b.min_J}
        if self.dim == 2 and len(A) > 1:
            out["inner_area_rel"] = min(A) / min(self.A0) - 1.0
        return out

    def summary(self, model, rows):
        s = {"volume_change": max(abs(r["solid_volume_rel"]) for r in rows),
             "enclosed_area_change": max(abs(r["enclosed_area_rel"]) for r in rows),
             "min_J": min(r["min_J"] for r in rows)}
        if "inner_area_rel" in rows[0]:
            s["inner_area_change"] = max(abs(r["inner_area_rel"]) for r in rows)
        return s

    def get_state(self):
        return {"V0": self.V0, "A0": self.A0}

    def set_state(self, state):
        self.V0 = state.get("V0", self.V0)
        self.A0 = state.get("A0", self.A0)


class PressureJumpProbe(Probe):
    name = "pressure_jump"
    needs = frozenset({PRESSURE})

    def __init__(self, model, inner_radius: float, outer_radius: float):
        self.Ri, self.Ro = inner_radius, outer_radius
        act = model.body.activation
        self.T = act.t_max if act is not None else 0.0
        g = model.grid
        self.h = max(g.h)
        self.xc = g.coordinates(None)

    def row(self, model, fields):
        center = model.body.x.mean(axis=0)
        r2 = sum((xi - ci) ** 2 for xi, ci in zip(self.xc, center))
        r2 = np.broadcast_to(r2, model.grid.cells)
        p = model.state.p
        inside = r2 < (self.Ri - 3 * self.h) ** 2
        outside = r2 > (self.Ro + 4 * self.h) ** 2
        if not inside.any() or not outside.any():
            return {"pressure_jump": float("nan")}
        return {"pressure_jump": float(p[inside].mean() - p[outside].mean())}

    def summary(self, model, rows):
        vals = [r["pressure_jump"] for r in rows[len(rows) * 3 // 4:]]
        theory = self.T * math.log(self.Ro / self.Ri)
        pj = float(np.mean(vals))
        return {"pressure_jump": pj, "pressure_jump_theory": theory,
                "pressure_jump_rel_error": abs(pj - theory) / theory if theory else float("nan")}


class AspectProbe(Probe):
    name = "aspect"

    def row(self, model, fields):
        x = model.body.x
        ext = x.max(axis=0) - x.min(axis=0)
        if getattr(model.body, "axisymmetric", False):   # axial extent over diameter
            return {"aspect": float(ext[1] / (2 * x[:, 0].max()))}
        return {"aspect": float(ext[0] / ext[1])}

    def summary(self, model, rows):
        t = np.array([r["t"] for r in rows])
        a = np.array([r["aspect"] for r in rows])
        peaks = [i for i in range(1, len(a) - 1) if a[i] > a[i - 1] and a[i] >= a[i + 1]]
        out = {"aspect_initial": float(a[0]), "aspect_final": float(a[-1])}
        if len(peaks) >= 1:
            # include the release (t = 0, a maximum of the stretch) as the first peak
            tp = np.concatenate([[t[0]], t[peaks]]) if a[0] > a[1] else t[peaks]
            if len(tp) >= 2:
                out["oscillation_period"] = float(np.mean(np.diff(tp)))
        return out


def _pressure_jump(case, model, dt):
    if case.activation.pattern == "none":
        return None
    return PressureJumpProbe(model, case.body.inner_radius, case.body.outer_radius)


PROBES.register(ProbeEntry("solid", "solid volume, enclosed area/volume, min J",
                           lambda case, model, dt: SolidProbe(model), scope=WITH_BODY))
PROBES.register(ProbeEntry("pressure_jump", "pressure jump across a tensioned ring (Laplace)", _pressure_jump))
PROBES.register(ProbeEntry("aspect", "aspect ratio and oscillation period of a released stretch",
                           lambda case, model, dt: AspectProbe() if case.body.initial_stretch else None,
                           scope=WITH_BODY))
