"""Derived fields at one output time, each computed at most once.

The simulation makes one :class:`OutputFields` for every step at which anything is
recorded and hands it to the probes' ``row``, the quick-look snapshot and the rerun
recorder, so that (for instance) the turn-plane vorticity behind the stopping-vortex
circulations, the snapshot and the recording's image is formed once.

* ``turn_plane`` (``plane_vorticity`` of :mod:`ibfsi.fluid.vorticity`): the vorticity on
  the vertical plane through the body's volume-weighted centroid (the box centre
  without a body) along the fixed horizontal direction ``e_p`` (the pacemaker's, x by
  default); ``(omega, S, V, dA)``.
* ``centroid``: that origin.
* ``cell_velocity`` and ``vorticity`` (:mod:`ibfsi.fluid.vorticity`): the velocity averaged to
  the cell centres (d, N...) and the vorticity there (2D and axisymmetric: a scalar field, 3D:
  the vector), float64, for the fluid fields (``output.fields_every``, :mod:`ibfsi.io.fields`).
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from .fluid.vorticity import cell_centred_velocity, cell_vorticity, plane_vorticity


class OutputFields:
    def __init__(self, model, e_p: np.ndarray):
        self.model = model
        self.e_p = np.asarray(e_p, dtype=np.float64)

    @cached_property
    def body_x(self) -> np.ndarray | None:
        b = self.model.body
        return None if b is None else b.x.astype(np.float64)

    @cached_property
    def centroid(self) -> np.ndarray:
        if self.body_x is None:
            st = getattr(self.model, "structure", None)
            if st is not None:   # a rod: the mean of its nodes (the plane through the rod)
                return st.box_positions().mean(axis=0)
            return np.asarray(self.model.grid.length, dtype=np.float64) / 2
        w = self.model.body.mesh.node_volumes
        return (w[:, None] * self.body_x).sum(axis=0) / w.sum()

    @cached_property
    def turn_plane(self):
        return plane_vorticity(self.model.state.u, self.model.grid, self.centroid, self.e_p)

    @cached_property
    def cell_velocity(self) -> np.ndarray:
        return cell_centred_velocity(self.model.state.u, self.model.grid)

    @cached_property
    def vorticity(self) -> np.ndarray:
        g = self.model.grid
        return cell_vorticity(self.model.state.u, g, None if g.axisymmetric else self.cell_velocity)
