"""The implicit penalty coupling of a spatial strip on a core free in all six dofs (step 5
towards ``core_freedom = "free"``; docs/structures/free_core.md).

The scheme is :class:`ibfsi.coupling.penalty.PenaltyCoupling`'s implicit one unchanged (the
markers' half step, the free flow, the tie solve ``F = G (Y(q^{n+1}) - X~ - c)`` with the
mobility's correction c, the fluid step with F spread at ``X^{n+1/2}``); only the structure's
side differs:

* the markers are carried by rigid frames (:class:`ibfsi.structure.frame_markers.FrameMarkers`):
  the strip's at its nodes and across its width along each node's d3, the core's surface points
  in the core's frame, ``Y_m = x_b + R_b s_m``;
* the structure is :class:`ibfsi.structure.spatial_dynamics.CoredSpatialRodDynamics` (Lie-group
  generalised-alpha, the equations at t_{n+1}), whose step takes the ties' load ``J^T G (Y(q) -
  X~)`` with its exact derivative along the body-frame update;
* the box mean of the ties' force is kept along every translation (nothing holds the body), so
  the fluid receives at every step exactly the force the structure loses (and
  :meth:`PenaltyCoupling.fluid_response` removes none).

**Momentum.**  The fluid's momentum changes by ``dt sum_m F_m`` in a step (spreading keeps the
total force; no mean removed), and the structure's equations at t_{n+1} sum, over every
translation, to ``d/dt (sum_i mu_i x_i' + m_s X') = -sum_m F_m`` (``mu_i`` the consistent mass's
column sums; the rod's internal forces cancel): the exchange is exact at every step.  The scheme
integrates that rate with generalised-alpha's second-order weights; a clamped root's velocity
is the core's rigid one, not a generalised-alpha unknown of its own, so the total momentum is
conserved to second order in dt, not to round-off (tests/validation/test_spatial_coupling.py
measures both).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..structure.frame_markers import FrameMarkers
from ..structure.spatial_dynamics import CoredSpatialRodDynamics
from ..structure.spatial_rod import SpatialRod
from .penalty import PenaltyCoupling, chain_node_widths, tied_nodes


def strip_markers(rod, widths, spacing: float, center=None, radius: float = 0.0):
    """A spatial strip's markers, laid out as the planar rod's 3D sheet (:class:`PenaltyCoupling`:
    :func:`tied_nodes` about ``spacing`` of arc length apart, at each across the node's width
    (:func:`chain_node_widths`) at that spacing, cell-centred, along d3), each with its share of
    the strip's surface; none on the nodes (at the reference) within ``radius + spacing / 2`` of
    ``center`` (a core's surface carries them; the planar layout's rule).  Returns (body,
    offsets (body frame), areas)."""
    tied, ds = tied_nodes(rod.l0, spacing)
    if center is not None:
        keep = np.linalg.norm(rod.X0[tied] - np.asarray(center, float), axis=1) >= radius + 0.5 * spacing
        tied, ds = tied[keep], ds[keep]
    wn = chain_node_widths(np.broadcast_to(np.asarray(widths, float), (rod.n - 1,)))
    body, offs, area = [], [], []
    for i, dsi in zip(tied, ds):
        nw = max(1, int(np.ceil(wn[i] / spacing - 1e-9)))
        for w in (np.arange(nw) + 0.5) / nw * wn[i] - wn[i] / 2:
            body.append(i)
            offs.append([0.0, 0.0, w])                            # along d3, the width
            area.append(dsi * wn[i] / nw)
    return np.array(body), np.array(offs), np.array(area)


@dataclass
class FreeCoredStrip:
    """A thin strip (a :class:`SpatialRod`) clamped at its node 0 to a rigid core (a sphere, or a
    plate's sheet) whose surface points sit at ``core_offsets`` from its centre (box frame at the
    reference, each with its share ``core_areas`` of the surface); ``core_radius``: the sphere's
    radius or the plate's half-length (no strip markers within it plus half a spacing)."""
    rod: SpatialRod
    widths: np.ndarray
    core_center: np.ndarray
    core_offsets: np.ndarray
    core_areas: np.ndarray
    core_radius: float
    core = None                 # (PenaltyCoupling reads a planar core from here: none)


def free_cored_strip(center, radius: float, axis, normal, length: float, width: float,
                     thickness: float, youngs_modulus: float, density: float, fluid_density: float,
                     core_density: float | None = None, n_elements: int = 16,
                     spacing: float | None = None, poisson_ratio: float = 0.3, rho_inf: float = 0.8):
    """A sphere of ``radius`` at ``center`` carrying a straight strip from its surface along
    ``axis`` (flapping along ``normal``), and its dynamics.  The core's mass and inertia are
    those *in excess of the fluid inside* (``m - rho V``, ``2/5 (m - rho V) a^2`` for a uniform
    sphere: in the IB method the fluid fills it; Kim & Peskin 2007), zero for a neutral core
    (``core_density`` default: the fluid's); the strip's are its own (``rho b t`` per length, its
    rotary inertia ``rho (b t^3 + t b^3, t b^3, b t^3) / 12``).  Surface points about
    ``spacing`` apart (default ``radius / 4``), as :func:`ibfsi.structure.held.held_ball`."""
    from ..structure.held import held_ball

    c = np.asarray(center, float)
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    root = c + radius * axis
    X0 = root + np.outer(np.linspace(0.0, length, n_elements + 1), axis)
    rod = SpatialRod.strip(X0, width, thickness, youngs_modulus, poisson_ratio, normal=normal)
    ball = held_ball(c, radius, spacing or radius / 4)
    volume = 4.0 / 3.0 * math.pi * radius ** 3
    m_s = ((core_density if core_density is not None else fluid_density) - fluid_density) * volume
    b, t = width, thickness
    dyn = CoredSpatialRodDynamics(rod, density * b * t,
                                  density * np.array([(b * t ** 3 + t * b ** 3) / 12, t * b ** 3 / 12,
                                                      b * t ** 3 / 12]),
                                  m_s, 0.4 * m_s * radius ** 2 * np.eye(3), c, rho_inf=rho_inf)
    st = FreeCoredStrip(rod, np.full(n_elements, width), c, ball.points - c, ball.areas, radius)
    return st, dyn


class SpatialPenaltyCoupling(PenaltyCoupling):
    """The implicit penalty coupling (module docstring) of a :class:`FreeCoredStrip` stepped by
    a :class:`CoredSpatialRodDynamics` (``integrator``), in a 3D periodic box.  The keywords are
    :class:`PenaltyCoupling`'s; the box mean is kept (``remove_mean_force`` False)."""

    spatial = True                  # (the probes, rerun and the drive probe read this)

    def __init__(self, fluid, structure: FreeCoredStrip, grid, dt: float, *, integrator, **kw):
        if grid.dim != 3:
            raise ValueError("a spatial strip on a free core: 3D grids only")
        if kw.setdefault("remove_mean_force", False) is not False:
            raise ValueError("a free core: the ties' box mean is kept (nothing holds the body)")
        if kw.get("scheme", "implicit") != "implicit":
            raise ValueError("a free core uses the implicit coupling")
        super().__init__(fluid, structure, grid, dt, integrator=integrator, **kw)

    # ------------------------------------------------------------------ markers
    def _layout(self):
        st = self.st
        spacing = self.marker_spacing or self.h
        body, offs, area = strip_markers(st.rod, st.widths, spacing, center=st.core_center, radius=st.core_radius)
        n = st.rod.n
        self.n_rod_markers = len(body)
        # the strip's offsets are in each node's frame (along d3); the core's in the core's,
        # which is the box's at the reference (R_c = I)
        self.markers = FrameMarkers(np.concatenate([body, np.full(len(st.core_areas), n)]),
                                    np.concatenate([offs, st.core_offsets]), n + 1)
        self.node = self.markers.body
        self.area = np.concatenate([area, st.core_areas])
        self.k = np.repeat(self.kappa * self.area, 3)
        self.e = np.repeat(self.eta * self.area, 3)
        self.depth = np.ones(3 * len(self.area))
        self.P = None
        self.y0 = None
        self.core_turns = False

    def targets(self, q=None) -> np.ndarray:
        return self.markers.positions(*self.ga.bodies())

    # ------------------------------------------------------------------ the structure's step
    def _structure_snapshot(self):
        return self.ga.state()

    def _structure_restore(self, snap) -> None:
        self.ga.set_state(snap)

    def _ties_load(self, Xt):
        """``dyn -> (J^T G (Y - Xt), () -> J^T G J + H)`` (ibfsi.structure.frame_markers); the
        derivative, one solve with G per column of J, only when Newton asks for it."""
        mk, G = self.markers, self.G

        def load(dyn):
            x, R = dyn.bodies()
            w = G @ (mk.positions(x, R).ravel() - Xt)

            def tangent():
                J = mk.jacobian(R)
                return sp.csr_matrix(J.T @ (G @ J.toarray())) + mk.geometric(R, w)

            return mk.load(R, w), tangent

        return load

    def _structure_solve(self, Xt, dt) -> np.ndarray:
        dyn = self.ga
        dyn.set_load(self._ties_load(Xt))
        dyn.step(dt)
        F = self.G @ (self.targets().ravel() - Xt)
        self.F = F.reshape(-1, 3)
        return F

    # ------------------------------------------------------------------ diagnostics
    def carried_displacement(self) -> np.ndarray:
        """Each node's displacement in the core's frame, from where the core carries it (the
        planar ``rod_local``'s): ``R_c^T (x_i - X) - (X0_i - X_0)``, (n, 3)."""
        dyn = self.ga
        local = (dyn.rod.x - dyn.X) @ dyn.Rc          # rows: R_c^T (x_i - X)
        return local - (dyn.rod.X0 - self.st.core_center)

    def carried_normal_deflection(self) -> np.ndarray:
        """Each node's :meth:`carried_displacement` along the reference normal, (n,)."""
        return self.carried_displacement() @ self.ga.rod.R0[0][:, 1]

    def lab_normal_deflection(self) -> np.ndarray:
        """Each node's displacement along the reference normal in the box (fixed axes), (n,)."""
        rod = self.ga.rod
        return (rod.x - rod.X0) @ rod.R0[0][:, 1]

    def root_thrust(self) -> float:
        """The core's force on the strip's root along the axis it carries: the root node's
        translational equation ``(M x'')_0 + f_int,0 + f_ties,0`` (the planar clamp's reaction
        ``R = M a + f_int - f_ext``; positive pushes the root from the tip towards it)."""
        dyn = self.ga
        x, R = dyn.bodies()
        acc = dyn._full(dyn.vdz, accel=True).reshape(-1, 6)[:, :3]
        f = (dyn.M_nodes @ acc)[0] + dyn.rod.internal_force(body=True)[:3] + self.markers.load(R, self.F)[0, :3]
        return float(f @ (dyn.Rc @ dyn.rod.R0[0][:, 0]))

    def actuator_power(self) -> float:
        """``-f_a . v``: the actuators' power on the strip (W)."""
        dyn = self.ga
        return -float(dyn.rod.active_force(body=True) @ dyn.v)

    def core_fluid_load(self) -> np.ndarray:
        """The fluid's force and moment (about the centre, both in the box frame) on the core,
        from its ties at the step's end: ``-J^T F`` on its points."""
        x, R = self.ga.bodies()
        F_core = np.zeros_like(self.F)
        F_core[self.n_rod_markers:] = self.F[self.n_rod_markers:]
        f = self.markers.load(R, F_core)[-1]
        return -np.concatenate([f[:3], R[-1] @ f[3:]])

    def box_positions(self) -> np.ndarray:
        return self.ga.rod.x.copy()

    def _n_arms(self) -> int:
        return 1

    def _arm_box(self, k: int):
        """The strip's nodes and their velocities in the box (one arm)."""
        return self.ga.rod.x.copy(), self.ga.v.reshape(-1, 6)[:, :3].copy()

    def to_meshio(self):
        """The strip's centre line (VTU line cells) and the core's surface points (vertices), with
        each point's velocity and, on the strip, its width axis d3 scaled by its width (a glyph
        in ParaView draws the ribbon's turn)."""
        import meshio

        dyn, rod = self.ga, self.ga.rod
        v = dyn.v.reshape(-1, 6)[:, :3]
        core = self.targets()[self.n_rod_markers:]
        omega = dyn.Rc @ dyn.vz[3:6]
        v_core = dyn.vz[:3] + np.cross(omega, core - dyn.X)
        wn = chain_node_widths(self.st.widths)
        width = np.concatenate([rod.R[:, :, 2] * wn[:, None], np.zeros_like(core)])
        cells = [("line", np.stack([np.arange(rod.n - 1), np.arange(1, rod.n)], axis=1)),
                 ("vertex", (rod.n + np.arange(len(core)))[:, None])]
        return meshio.Mesh(np.concatenate([rod.x, core]), cells,
                           point_data={"velocity": np.concatenate([v, v_core]), "width_axis": width})

    # ------------------------------------------------------------------ state
    def state_arrays(self) -> dict:
        out = {f"dyn_{k}": v for k, v in self.ga.state().items()}
        out["markers"] = self.X.copy()
        out["markers_mobility"] = self.X_mob.copy() if self.X_mob is not None else np.full_like(self.X, np.nan)
        return out

    def load_state_arrays(self, arrays: dict):
        self.ga.set_state({k[4:]: arrays[k] for k in arrays if k.startswith("dyn_")})
        self.X = np.array(arrays["markers"], float)
        self.X_mob = None
        xm = np.array(arrays["markers_mobility"], float)
        self._mob_at = None if np.isnan(xm).all() else xm
