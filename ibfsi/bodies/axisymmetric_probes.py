"""Jellyfish diagnostics in the axisymmetric geometry (``grid.geometry = "axisymmetric"``).

The same metrics, under the same names, as the 3D bell's (:mod:`ibfsi.bodies.bell_probes`),
measured on the meridional half ``(r, z)`` of a body of revolution:

* centroid: the volume-weighted mean of the node heights with the measure of revolution,
  ``w_a = sum_{e ∋ a} A_e R_c / 3`` (the lumped ``2 pi r dA``), in the reference configuration;
  ``swim_distance_axial`` = its z-displacement (m, positive = apex first = forward, +z),
  ``swim_speed`` = |displacement| / t_end, ``swim_speed_axial``, ``swim_distance_per_cycle``,
  ``swim_stroke_per_cycle``, ``swim_drift_speed_per_cycle``;
* margin excursion ``e(t) = (r_m(t) - r_m(0)) / r`` of the margin's mid-wall node (the bell
  cannot rotate or move off its axis, so no rigid motion is removed); ``contraction_pct``,
  ``overshoot_pct``, ``hyperextension_pct`` exactly as in 3D (``MarginExtremes``).  The bell is
  axisymmetric, so its inside and outside margins are the same ring: the ``*_inside_pct``
  metrics equal the outside ones;
* ``circulation_inside`` / ``_outside``: the stopping vortex's circulation, the positive part of
  ``omega_theta = du_r/dz - du_z/dr`` (the sense of the stopping vortex at the margin,
  the 3D probe's sign for the pacemaker's margin) over the disc of radius
  ``diagnostics.circulation_radius * r`` about the margin node, leaving out points within
  ``diagnostics.circulation_exclusion`` kernel radii of the solid; taken at
  ``far_side_time + circulation_delay`` as in 3D.
* There is no turn: an axisymmetric bell cannot turn (``turn_angle_deg`` is not reported).
"""

from __future__ import annotations

import math

import numpy as np

from ..probe import PROBE_EVERY, PROBES, ProbeEntry
from .bell_probes import CIRCULATION_KEYS, MarginExtremes


def revolution_weights(mesh) -> np.ndarray:
    """Lumped node weights of the measure 2 pi r dA (normalised): ``sum_e A_e R_c / 3``."""
    c = mesh.cells
    Rc = mesh.points[c, 0].mean(axis=1)
    w = np.bincount(c.ravel(), np.repeat(mesh.volumes * Rc / 3, 3), minlength=mesh.n_nodes)
    return w / w.sum()


def azimuthal_vorticity(u: np.ndarray, grid) -> np.ndarray:
    """``omega_theta = du_r/dz - du_z/dr`` at the edges ``(r_i, z_j)`` (0 on the axis row)."""
    hr, hz = grid.h
    om = (u[0] - np.roll(u[0], 1, axis=1)) / hz
    om[1:] -= (u[1, 1:] - u[1, :-1]) / hr
    om[0] = 0.0
    return om


class AxisymmetricBellProbe(MarginExtremes):
    name = "bell_axisymmetric"

    def __init__(self, model, *, radius: float, probe_every: int, circulation_radius: float,
                 circulation_exclusion: float, kernel_support: float, circulation_delay: float):
        b = model.body
        self.grid = model.grid
        self.r = radius
        self.w = revolution_weights(b.mesh)
        self.margin = int(b.body_data.margin_nodes["theta0"])
        x = b.x.astype(np.float64)
        self.rm0 = float(x[self.margin, 0])
        self.c0 = float(np.dot(self.w, x[:, 1]))
        act = b.activation
        self._init_extremes(probe_every, act)
        self.circ_radius = circulation_radius * radius
        self.exclusion = circulation_exclusion * 0.5 * kernel_support * max(self.grid.h)
        self._init_cycles(act, circulation_delay)

    def excursions(self, x) -> dict:
        e = (float(x[self.margin, 0]) - self.rm0) / self.r
        return {"inside": e, "outside": e}

    def swim(self, x) -> float:
        return float(np.dot(self.w, x[:, 1])) - self.c0

    def circulation(self, u, x) -> float:
        from scipy.spatial import cKDTree

        g = self.grid
        hr, hz = g.h
        om = azimuthal_vorticity(u, g)
        r = np.arange(g.cells[0]) * hr
        Lz = g.length[1]
        m = x[self.margin]
        dz = (np.arange(g.cells[1]) * hz - m[1] + 0.5 * Lz) % Lz - 0.5 * Lz   # periodic in z
        disc = (r[:, None] - m[0]) ** 2 + dz[None, :] ** 2 <= self.circ_radius ** 2
        ii, jj = np.nonzero(disc)
        if not ii.size:
            return 0.0
        pts = np.stack([r[ii], (m[1] + dz[jj])], axis=1)
        dist, _ = cKDTree(x).query(pts, distance_upper_bound=self.exclusion)
        free = ~np.isfinite(dist) | (dist >= self.exclusion)
        part = np.maximum(om[ii, jj], 0.0) * free
        return float(part.sum() * hr * hz)

    def row(self, model, fields):
        x = model.body.x.astype(np.float64)
        e = self._sample(x, model.t)
        gam = self.circulation(model.state.u, x)
        return {"centroid_z": self.c0 + self.swim(x), "swim_distance_axial": self.swim(x),
                "margin_inside_pct": 100.0 * e["inside"], "margin_outside_pct": 100.0 * e["outside"],
                "circulation_inside": gam, "circulation_outside": gam}

    def summary(self, model, rows):
        x = model.body.x.astype(np.float64)
        t_end = max(model.t, 1e-300)
        axial = self.swim(x)
        out = {**self.extremes_summary(), "swim_speed": abs(axial) / t_end,
               "swim_distance_axial": axial, "swim_speed_axial": axial / t_end}
        self._circulation_row(rows, out)
        if self.period and rows:
            out["swim_distance_per_cycle"] = self._per_cycle(rows, "swim_distance_axial")
            self._stroke_and_drift(rows, out)
        return out


def _bell_axisymmetric(case, model, dt):
    from ..coupling.delta import get_kernel

    d = case.diagnostics
    return AxisymmetricBellProbe(model, radius=case.body.radius, probe_every=d.probe_every,
                                 circulation_radius=d.circulation_radius,
                                 circulation_exclusion=d.circulation_exclusion,
                                 kernel_support=get_kernel(case.body.kernel).support,
                                 circulation_delay=d.circulation_delay)


PROBES.register(ProbeEntry("bell_axisymmetric", "axisymmetric bell: margin excursions, swimming, "
                           "stopping-vortex circulation", _bell_axisymmetric,
                           keys={**CIRCULATION_KEYS, "probe_every": PROBE_EVERY}))
