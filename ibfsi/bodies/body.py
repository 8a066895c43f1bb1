"""ImmersedBody: a P1 finite-element solid immersed in the fluid.

State: nodal positions ``x`` (n_nodes, d).  The solid is neutrally buoyant (no
mass of its own): its nodal elastic forces ``F = -dE/dx`` (``solid.fem``) are
spread to the fluid, and its nodes move with the interpolated fluid velocity
(Boffi, Gastaldi, Heltai & Peskin 2008; Griffith & Luo 2017).  The fibres of the
active stress, the muscle mask and the activation azimuth come with the mesh
(``mesh.body_data``, :class:`ibfsi.bodies.geometry.BodyData`; None: a passive body).
"""

from __future__ import annotations

import numpy as np

from .. import backend
from ..solid.fem import ElasticForces
from ..solid.mesh import SolidMesh


class ImmersedBody:
    def __init__(self, mesh: SolidMesh, material, grid, *, activation=None,
                 x0=None, kernel="ib4", transfer="auto", point_density=2.0, name="body",
                 viscosity=0.0):
        self.name = name
        self.mesh = mesh
        self.grid = grid
        data = mesh.body_data
        if activation is not None and data is None:
            raise ValueError(f"body {name!r}: an activation needs a mesh with fibres (mesh.body_data)")
        self.dtype = backend.real_dtype()
        self.axisymmetric = bool(getattr(grid, "axisymmetric", False))
        if self.axisymmetric:
            # the meridional half of a body of revolution: forces per radian with the hoop
            # stretch, hoop fibres (solid.axisymmetric); coupled at the nodes through the
            # theta-integrated kernel (coupling.axisymmetric)
            from ..solid.axisymmetric import AxisymmetricForces

            if viscosity:
                raise ValueError("material.viscosity: the axisymmetric solid has no Kelvin-Voigt stress")
            self.forces = AxisymmetricForces(mesh, material, fibres=None)
            self.axis_nodes = self.forces.axis_nodes
        else:
            self.forces = ElasticForces(mesh, material, None if data is None else data.fibres,
                                        viscosity=viscosity)
        self.activation = activation       # ibfsi.activation.Activation or None
        # t -> (n_el,) tension in Pa, with the onsets of this body's elements precomputed
        self.tension_of_t = activation.bind(data) if activation is not None else None
        self.x = np.ascontiguousarray(mesh.points if x0 is None else x0, dtype=self.dtype).copy()
        self.x_ref = np.asarray(mesh.points, dtype=np.float64)
        self.velocity = np.zeros_like(self.x)
        self.force = np.zeros_like(self.x)
        self.tension = np.zeros(mesh.n_elements, dtype=self.dtype)
        self.min_J = 1.0
        from ..coupling.points import TransferPoints

        target = grid
        if self.axisymmetric:
            from ..coupling.axisymmetric import AxisymmetricTransfer

            target = AxisymmetricTransfer(grid, kernel)
            target.check_points(self.x, f"body {name!r}")
            if np.any(self.x[self.axis_nodes, 0] != 0.0):
                raise ValueError(f"body {name!r}: nodes of the axis moved off it in the initial "
                                 f"configuration (a stretch about a centre off the axis?)")
            self._axi_transfer = target
        self.transfer = TransferPoints(target, mesh.points, mesh.cells, point_density=point_density,
                                       mode=transfer, volumes=mesh.volumes, kernel=kernel)
        if self.axisymmetric and self.transfer.mode != "nodal":
            raise ValueError(f"body.mesh_spacing: the axisymmetric transfer couples at the nodes, and "
                             f"this mesh's edges (up to {self.transfer._ref_edges.max():.3g} m) exceed "
                             f"the grid's h / point_density = {self.transfer.spacing:.3g} m, which "
                             f"would leak: use a finer mesh_spacing (or none: the default)")

    @property
    def body_data(self):
        """The mesh's :class:`~ibfsi.bodies.geometry.BodyData` (fibres, muscle, margin nodes,
        apex, ...), or None for a passive body."""
        return self.mesh.body_data

    # -------------------------------------------------------------- physics
    def tension_at(self, t: float) -> np.ndarray | None:
        if self.tension_of_t is None:
            return None
        self.tension[...] = self.tension_of_t(t)
        return self.tension

    def elastic_forces(self, x: np.ndarray, t: float, velocity=None) -> np.ndarray:
        """Nodal forces F(x, t) = -dE/dx (passive law + active fibres), plus the Kelvin-Voigt
        viscous forces at the nodal ``velocity`` where ``material.viscosity > 0``; in self.force."""
        if self.axisymmetric:
            self.min_J = self.forces.nodal_forces(x, self.tension_at(t), self.force)
        else:
            self.min_J = self.forces.nodal_forces(x, self.tension_at(t), self.force, velocity)
        return self.force

    def spread(self, F, x, f):
        """f (+)= S(x) F: nodal forces -> Eulerian force density (d, N...)."""
        self.transfer.nodes_to_grid(F, x, f, accumulate=True)

    def interpolate(self, u, x, out):
        """out = J(x) u: Eulerian velocity -> nodal velocities.  Axisymmetric: the nodes on
        the axis get u_r = 0 exactly (the interpolant's odd part cancels there to round-off)."""
        self.transfer.grid_to_nodes(u, x, out)
        if self.axisymmetric:
            out[self.axis_nodes, 0] = 0.0

    def health(self) -> str | None:
        if not np.isfinite(self.x).all():
            return f"non-finite node positions in body {self.name!r}"
        if self.min_J <= 0:
            n_bad = int((self.forces.J <= 0).sum())
            return f"inverted element in body {self.name!r}: {n_bad} element(s) with J <= 0 (min J = {self.min_J:.3g})"
        if self.axisymmetric:
            try:
                self._axi_transfer.check_points(self.x, f"body {self.name!r}")
            except ValueError as e:   # it reached the wall's kernel reach (or crossed the axis)
                return str(e)
        return None

    # -------------------------------------------------------------- output
    def volume(self) -> float:
        """The solid's volume: sum of the P1 element volumes; axisymmetric, of revolution,
        ``2 pi sum_e A_e(x) r_c(x)`` (Pappus)."""
        if self.axisymmetric:
            from ..solid.mesh import simplex_volumes

            x = self.x.astype(np.float64)
            r_c = self.mesh.centroids(x)[:, 0]
            return float(2 * np.pi * np.sum(simplex_volumes(x, self.mesh.cells) * r_c))
        return float(self.mesh.current_volume(self.x))

    def to_meshio(self):
        cd = {"J": self.forces.J.astype(np.float64), "tension": self.tension.astype(np.float64)}
        if self.body_data is not None:
            cd["muscle"] = self.body_data.muscle.astype(np.float64)
        return self.mesh.to_meshio(self.x.astype(np.float64),
                                   point_data={"velocity": self.velocity.astype(np.float64),
                                               "displacement": (self.x - self.x_ref).astype(np.float64)},
                                   cell_data=cd)

    def state_arrays(self) -> dict:
        return {"x": self.x, "velocity": self.velocity}

    def load_state_arrays(self, arrays: dict):
        self.x[...] = arrays["x"]
        self.velocity[...] = arrays["velocity"]

