"""The solid of the axisymmetric (meridional r-z, no swirl) mode: P1 triangles of the meridional
section, with the hoop stretch, forces per radian.

Kinematics.  A node of the section has reference coordinates ``(R, Z)`` and current ``(r, z)``,
``R >= 0`` (the axis is ``R = 0``); the body is the section revolved about the axis and every
point keeps its azimuth (no swirl, no torsion).  In the orthonormal basis ``(e_r, e_z, e_theta)``
the deformation gradient is block diagonal,

    F = [[F_rR, F_rZ, 0], [F_zR, F_zZ, 0], [0, 0, F_tt]],     F_tt = r / R,

with the in-plane 2x2 block ``F_2D = D_s D_m^-1`` constant per triangle, exactly as the 2D P1
element (:mod:`ibfsi.solid.mesh`), and the hoop stretch ``F_tt = r / R`` taken at the element
centroid, ``F_tt,e = r_c / R_c`` with ``r_c = (r_0 + r_1 + r_2) / 3`` and
``R_c = (R_0 + R_1 + R_2) / 3`` (one-point quadrature).  A triangle touching the axis (one or two
nodes at ``R = 0``) still has ``R_c > 0``, so ``r_c / R_c`` is finite there: it is the centroid
value of ``r / R``, whose limit on the axis itself, ``dr/dR``, the element does not sample.  Only
a (degenerate) triangle lying on the axis would have ``R_c = 0``; the constructor refuses nodes
with ``R < 0``.

Energy and forces.  The 3D energy ``int (W(F) + W_a(F)) dV`` with ``dV = R dR dZ dtheta``, per
radian and with the centroid rule (exact for the ``R`` weight of a P1 triangle):

    E(x) = sum_e A_e R_c,e [W(F_e) + T_e/2 (|F_e f0_e|^2 - |f0_e|^2)]          (J / rad)

and the nodal force per radian ``f_a = -dE/dx_a`` (N / rad).  With ``P = dW/dF + T (F f0) (x) f0``
the 3x3 first Piola-Kirchhoff stress of the element, and since ``F_e`` depends on the nodes only
through ``F_2D`` (``dF_2D/dx_a = (x) grad N_a``) and ``F_tt`` (``dF_tt/dr_a = 1 / (3 R_c)``):

    f_a = - A_e R_c P_2D grad N_a  -  A_e P_tt / 3 e_r,                         (summed over e ∋ a)

where ``P_2D`` is the in-plane 2x2 block of ``P`` and ``P_tt = P[theta, theta]``; the first term
is the 2D element's force weighted by ``R_c`` (Bonet & Wood, "Nonlinear continuum mechanics for
finite element analysis", 2nd ed. 2008, ch. 9, eq. 9.15b, with constant-strain elements), the
second the hoop term, the finite-strain form of the ``u_r / r`` hoop strain of axisymmetric
elasticity (Zienkiewicz, Taylor & Zhu, "The Finite Element Method: Its Basis and Fundamentals",
the chapter on axisymmetric stress analysis; de Souza Neto, Peric & Owen 2008, "Computational
Methods for Plasticity", the axisymmetric large-strain formulation with ``F_tt = r / R``).  The
stress is the existing ``@ti.func`` of the case's material law (:mod:`ibfsi.solid.laws`) called
on the 3x3 ``F``, so a law is written once for 2D, 3D and this mode.

Consequences, which the tests check.  The energy is invariant under ``z -> z + c`` (so the
forces' total z component is zero), but not under ``r -> r + c`` (hoops stretch), so the total
r component is not zero: summing the forces, the in-plane terms cancel element by element and

    sum_a f_a,r = - sum_e A_e P_tt,e,

the hoop-stress resultant of the section (per radian; in 3D the neighbouring wedges balance it
through their ``e_theta`` forces).  A hoop tension ``P_tt > 0`` pulls every node toward the axis.

Fibres.  ``f0`` per element is a 3-vector in the basis ``(e_r, e_z, e_theta)``: ``(0, 0, 1)`` is
the hoop (circumferential, coronal) muscle of the bell, as ``e_theta`` in the 3D bell; it gives
``P_tt += T F_tt`` and pulls the margin inward as in 3D.  In-plane fibres ``(f_r, f_z, 0)`` (or
any mix) use the same :func:`~ibfsi.solid.materials.active_fibre_pk1`; an (n_el, 2) array is
read as in-plane fibres.

On the axis the solver must hold ``r = 0`` (a kinematic condition of the mode, not applied here):
the discrete energy depends on the axis nodes' r through ``r_c``, so their r forces are the
reactions of that condition.

Also here: a NumPy reference of the energy and forces (:func:`energy_np`, :func:`forces_np`), the
``R >= 0`` half of the bell section (:func:`meridional_half`) and the revolution of a section into
a 3D tetrahedral mesh (:func:`revolve`), for comparisons with the 3D solid.
"""

# No "from __future__ import annotations": Taichi reads the kernel annotations as objects.
import functools
import math
from dataclasses import dataclass, replace

import numpy as np

from ..kernel_lib import ti
from .. import backend
from .assembly import assembly_form
from .materials import J_FLOOR, ActiveFibre, active_fibre_pk1
from .mesh import SolidMesh, orient_positive

HOOP = np.array([0.0, 0.0, 1.0])      # e_theta in the (e_r, e_z, e_theta) basis of the fibres
_AXIS_RTOL = 1e-12                    # |R| <= this x the mesh size counts as on the axis


def hoop_fibres(n_elements: int) -> np.ndarray:
    """(n_el, 3) hoop fibres ``e_theta`` for every element."""
    return np.tile(HOOP, (int(n_elements), 1))


def fibres_3(fibres, n_elements: int) -> np.ndarray:
    """(n_el, 3) unit fibres in the basis ``(e_r, e_z, e_theta)`` from None (no fibres), an
    (n_el, 2) in-plane array or an (n_el, 3) array; zero rows stay zero (no fibre)."""
    if fibres is None:
        return np.zeros((n_elements, 3))
    f0 = np.array(fibres, dtype=np.float64)
    if f0.shape == (n_elements, 2):
        f0 = np.concatenate([f0, np.zeros((n_elements, 1))], axis=1)
    if f0.shape != (n_elements, 3):
        raise ValueError(f"axisymmetric: fibres must have shape ({n_elements}, 3) or ({n_elements}, 2), "
                         f"got {f0.shape}")
    norm = np.linalg.norm(f0, axis=1, keepdims=True)
    return np.divide(f0, norm, out=np.zeros_like(f0), where=norm > 0)


def _axis_tol(points: np.ndarray) -> float:
    return _AXIS_RTOL * max(float(np.abs(points).max()), 1e-300)


def centroid_radii(mesh: SolidMesh) -> np.ndarray:
    """(n_el,) reference centroid radius ``R_c`` of each triangle; raises ``ValueError`` on a 3D
    mesh or on nodes with ``R < 0`` (the first coordinate is the distance from the axis)."""
    if mesh.dim != 2:
        raise ValueError(f"axisymmetric: the section mesh must be 2D (R, Z), got dim {mesh.dim}")
    R = mesh.points[:, 0]
    tol = _axis_tol(mesh.points)
    if R.min() < -tol:
        raise ValueError(f"axisymmetric: nodes with R < 0 (min R = {R.min():.3g}); the axis is R = 0 "
                         "and the section must lie on one side of it")
    Rc = np.maximum(R, 0.0)[mesh.cells].mean(axis=1)
    if Rc.min() <= 0:
        raise ValueError("axisymmetric: an element lies on the axis (R_c = 0)")
    return Rc


def axis_nodes(mesh: SolidMesh) -> np.ndarray:
    """Node ids on the axis (``|R| <= 1e-12`` of the mesh size)."""
    return np.flatnonzero(np.abs(mesh.points[:, 0]) <= _axis_tol(mesh.points))


# -- NumPy reference ---------------------------------------------------------------------------
def deformation_gradients(mesh: SolidMesh, x, Rc=None) -> np.ndarray:
    """(n_el, 3, 3) ``F = diag-block(F_2D, r_c / R_c)`` at positions ``x`` (n_nodes, 2) (NumPy)."""
    x = np.asarray(x, dtype=np.float64)
    Rc = centroid_radii(mesh) if Rc is None else Rc
    F = np.zeros((mesh.n_elements, 3, 3))
    F[:, :2, :2] = mesh.deformation_gradients(x)
    F[:, 2, 2] = x[mesh.cells, 0].mean(axis=1) / Rc
    return F


def _tension(tension, n_el) -> np.ndarray:
    if tension is None:
        return np.zeros(n_el)
    t = np.asarray(tension, dtype=np.float64)
    if t.shape != (n_el,):
        raise ValueError(f"axisymmetric: tension must have shape ({n_el},), got {t.shape}")
    return t


def energy_np(mesh: SolidMesh, material, x, fibres=None, tension=None) -> float:
    """``E = sum_e A_e R_c [W(F_e) + T_e/2 (|F_e f0|^2 - |f0|^2)]`` per radian (J/rad; NumPy,
    float64); ``material`` a NumPy law of :mod:`ibfsi.solid.materials` (evaluated on 3x3 F)."""
    Rc = centroid_radii(mesh)
    F = deformation_gradients(mesh, x, Rc)
    f0 = fibres_3(fibres, mesh.n_elements)
    w = material.energy_density(F) + ActiveFibre().energy_density(F, f0, _tension(tension, mesh.n_elements))
    return float(np.dot(mesh.volumes * Rc, w))


def forces_np(mesh: SolidMesh, material, x, fibres=None, tension=None):
    """NumPy reference of the kernel: ``(forces (n_nodes, 2) in N/rad, J (n_el,))``, the forces
    ``f_a = -sum_e [A_e R_c P_2D grad N_a + A_e P_tt / 3 e_r]`` and ``J = det F`` (hoop included)."""
    Rc = centroid_radii(mesh)
    F = deformation_gradients(mesh, x, Rc)
    f0 = fibres_3(fibres, mesh.n_elements)
    P = material.pk1(F) + ActiveFibre().pk1(F, f0, _tension(tension, mesh.n_elements))
    A = mesh.volumes
    fe = -(A * Rc)[:, None, None] * np.einsum("eij,eaj->eai", P[:, :2, :2], mesh.grad_N)  # (n_el, 3, 2)
    fe[:, :, 0] -= (A * P[:, 2, 2] / 3.0)[:, None]
    out = np.zeros((mesh.n_nodes, 2))
    np.add.at(out, mesh.cells, fe)
    return out, np.linalg.det(F)


# -- Taichi kernel -----------------------------------------------------------------------------
@functools.lru_cache(maxsize=None)
def _kernel(law: str):
    """The assembly kernel specialised on one material law's ``@ti.func`` stress (called on the
    3x3 F), compiled once per law."""
    from .laws import MATERIAL_LAWS

    passive_pk1 = MATERIAL_LAWS[law].stress_func()

    @ti.kernel
    def assemble(x: ti.types.ndarray(), cells: ti.types.ndarray(), Dm_inv: ti.types.ndarray(),
                 areas: ti.types.ndarray(), Rc: ti.types.ndarray(), fibres: ti.types.ndarray(),
                 tension: ti.types.ndarray(), mu: float, lam: float, J_floor: float,
                 force: ti.types.ndarray(), J: ti.types.ndarray(), serial: ti.template()):
        """Scatter: each element adds its 3 nodal forces per radian (atomic adds when parallel)."""
        ti.loop_config(serialize=serial)
        for a in range(force.shape[0]):
            force[a, 0] = 0.0
            force[a, 1] = 0.0
        ti.loop_config(serialize=serial)
        for e in range(cells.shape[0]):
            i0 = cells[e, 0]
            Ds = ti.Matrix.zero(float, 2, 2)
            B = ti.Matrix.zero(float, 2, 2)
            rc = x[i0, 0]
            for k in ti.static(range(2)):
                ik = cells[e, k + 1]
                rc += x[ik, 0]
                for c in ti.static(range(2)):
                    Ds[c, k] = x[ik, c] - x[i0, c]
                    B[k, c] = Dm_inv[e, k, c]
            F2 = Ds @ B
            F = ti.Matrix.zero(float, 3, 3)
            for i, j in ti.static(ti.ndrange(2, 2)):
                F[i, j] = F2[i, j]
            F[2, 2] = rc / (3.0 * Rc[e])
            f0 = ti.Vector([fibres[e, 0], fibres[e, 1], fibres[e, 2]])
            P = passive_pk1(F, mu, lam, J_floor) + active_fibre_pk1(F, f0, tension[e])
            J[e] = F.determinant()
            P2 = ti.Matrix.zero(float, 2, 2)
            for i, j in ti.static(ti.ndrange(2, 2)):
                P2[i, j] = P[i, j]
            H = -(areas[e] * Rc[e]) * (P2 @ B.transpose())   # columns: in-plane forces on nodes 1, 2
            hoop = -areas[e] * P[2, 2] / 3.0                    # r force on each of the 3 nodes
            ti.atomic_add(force[i0, 0], hoop)
            for k in ti.static(range(2)):
                ik = cells[e, k + 1]
                ti.atomic_add(force[ik, 0], hoop)
                for c in ti.static(range(2)):
                    ti.atomic_add(force[ik, c], H[c, k])
                    ti.atomic_add(force[i0, c], -H[c, k])

    return assemble


class AxisymmetricForces:
    """Elastic (passive + active) nodal forces per radian of an axisymmetric section mesh.

    ``mesh``: a 2D :class:`SolidMesh` of the meridional section, coordinates ``(R, Z)`` with the
    axis at ``R = 0`` and ``R >= 0`` everywhere (e.g. :func:`meridional_half` of the bell section).
    ``material``: a NumPy law of :mod:`ibfsi.solid.materials` (its ``law`` names the registry entry
    whose ``@ti.func`` stress the kernel calls on the 3x3 F).  ``fibres``: per element, (n_el, 3)
    in ``(e_r, e_z, e_theta)`` or (n_el, 2) in-plane, normalised here, zero rows for no fibre;
    default the hoop fibre ``e_theta`` everywhere (the bell's muscle), ``fibres=False`` for none.
    Arrays are stored in ``backend.real_dtype()``, so build this after ``backend.init``.
    """

    def __init__(self, mesh: SolidMesh, material, fibres=None, J_floor: float = J_FLOOR):
        self.mesh = mesh
        self.material = material
        self.J_floor = float(J_floor)
        n_el = mesh.n_elements
        self.Rc64 = centroid_radii(mesh)
        if fibres is None:
            fibres = hoop_fibres(n_el)
        elif fibres is False:
            fibres = None
        self.fibres64 = fibres_3(fibres, n_el)
        self.dtype = dtype = backend.real_dtype()
        self.cells = np.ascontiguousarray(mesh.cells, dtype=np.int32)
        self.Dm_inv = np.ascontiguousarray(mesh.Dm_inv, dtype=dtype)
        self.areas = np.ascontiguousarray(mesh.volumes, dtype=dtype)
        self.Rc = np.ascontiguousarray(self.Rc64, dtype=dtype)
        self.fibres = np.ascontiguousarray(self.fibres64, dtype=dtype)
        self.J = np.ones(n_el, dtype=dtype)
        # small meshes on the CPU assemble on one thread (ibfsi.solid.assembly); otherwise the
        # parallel scatter with atomic adds (no gather form here: sums differ at round-off only)
        self.serial = assembly_form(backend.current().arch, n_el) == "serial"
        self._no_tension = np.zeros(n_el, dtype=dtype)

    @property
    def axis_nodes(self) -> np.ndarray:
        """Node ids on the axis (where the solver must hold r = 0)."""
        return axis_nodes(self.mesh)

    def zeros(self) -> np.ndarray:
        """A nodal array (n_nodes, 2) of the working dtype, e.g. for ``out``."""
        return np.zeros((self.mesh.n_nodes, 2), dtype=self.dtype)

    def _tension(self, tension) -> np.ndarray:
        if tension is None:
            return self._no_tension
        t = np.ascontiguousarray(tension, dtype=self.dtype)
        if t.shape != (self.mesh.n_elements,):
            raise ValueError(f"AxisymmetricForces: tension must have shape ({self.mesh.n_elements},), "
                             f"got {t.shape}")
        return t

    def nodal_forces(self, x, tension, out) -> float:
        """Write the nodal forces per radian (N/rad) at positions ``x`` (n_nodes, 2) = (r, z) into
        ``out`` and return min J.

        ``tension``: (n_el,) active fibre tension T in Pa, or None.  ``out``: a C-contiguous
        (n_nodes, 2) array of the working dtype.  The per-element ``J = det F`` (hoop stretch
        included, ``det F_2D * r_c / R_c``) is left in ``self.J``; a value ``<= 0`` means an
        inverted element (its stress is then computed with J clamped: finite, meaningless)."""
        shape = (self.mesh.n_nodes, 2)
        x = np.ascontiguousarray(x, dtype=self.dtype)
        if x.shape != shape:
            raise ValueError(f"AxisymmetricForces: x must have shape {shape}, got {x.shape}")
        if (not isinstance(out, np.ndarray) or out.shape != shape or out.dtype != self.dtype
                or not out.flags.c_contiguous):
            raise ValueError(f"AxisymmetricForces: out must be a C-contiguous {self.dtype.__name__} "
                             f"array {shape}")
        kernel = _kernel(getattr(self.material, "law", "neo_hookean"))
        kernel(x, self.cells, self.Dm_inv, self.areas, self.Rc, self.fibres, self._tension(tension),
               self.material.shear_modulus, self.material.lame_lambda, self.J_floor, out, self.J,
               self.serial)
        return float(self.J.min())

    def forces(self, x, tension=None) -> np.ndarray:
        """The nodal forces per radian (n_nodes, 2) as a new array (see :meth:`nodal_forces`)."""
        out = self.zeros()
        self.nodal_forces(x, tension, out)
        return out

    def deformation_gradients(self, x) -> np.ndarray:
        """(n_el, 3, 3) per-element F (NumPy, float64)."""
        return deformation_gradients(self.mesh, x, self.Rc64)

    def energy(self, x, tension=None) -> float:
        """The discrete energy per radian (J/rad; NumPy, float64, :func:`energy_np`)."""
        return energy_np(self.mesh, self.material, x, self.fibres64,
                         None if tension is None else np.asarray(tension, dtype=np.float64))

    def reference_forces(self, x, tension=None):
        """``(forces, J)`` from the NumPy reference :func:`forces_np` (float64)."""
        return forces_np(self.mesh, self.material, x, self.fibres64,
                         None if tension is None else np.asarray(tension, dtype=np.float64))


# -- sections and revolutions ------------------------------------------------------------------
def meridional_half(section: SolidMesh) -> SolidMesh:
    """The ``R >= 0`` half of a bell section (:func:`ibfsi.bodies.section.bell_section`): its +x
    half (``theta = 0``), nodes renumbered, with ``R = x - x_axis`` (the axis through the apex)
    and ``Z = y``.  The ``body_data`` (``kind = "bell_meridian"``) keeps the half's in-plane fibres,
    muscle, sigma, xi and arc fraction; ``margin_nodes`` is the +x margin's mid-thickness node;
    ``apex`` and ``axis = (0, 1)`` as in the section.  For the hoop muscle use
    :func:`hoop_fibres` (the default of :class:`AxisymmetricForces`)."""
    data = section.body_data
    if data is None or data.kind != "bell_section":
        raise ValueError("meridional_half: needs a bell_section mesh (ibfsi.bodies.section.bell_section)")
    keep = np.flatnonzero(data.theta == 0.0)
    used = np.unique(section.cells[keep])
    new_id = np.full(section.n_nodes, -1, dtype=np.int64)
    new_id[used] = np.arange(used.size)
    x_axis = section.points[data.apex, 0]
    points = section.points[used].copy()
    points[:, 0] -= x_axis
    points[np.abs(points[:, 0]) <= _axis_tol(section.points), 0] = 0.0   # exactly on the axis
    m0 = int(new_id[data.margin_nodes["theta0"]])
    half = replace(data, kind="bell_meridian", fibres=data.fibres[keep], muscle=data.muscle[keep],
                   theta=data.theta[keep],
                   arc_fraction=None if data.arc_fraction is None else data.arc_fraction[keep],
                   element_data={k: v[keep] for k, v in data.element_data.items()},
                   margin_nodes={"index": np.array([m0]), "angle": np.array([0.0]), "theta0": m0},
                   apex=int(new_id[data.apex]), mirror=None)
    return SolidMesh(points, new_id[section.cells[keep]], body_data=half)


@dataclass
class Revolution:
    """A section revolved into a 3D tetrahedral mesh (:func:`revolve`).

    ``mesh``: the 3D :class:`SolidMesh` (axis = z, section plane at azimuth 0 is x-z);
    ``ids`` (n_section_nodes, n_az): the 3D node of section node a at azimuth ``2 pi j / n_az``
    (one node for all j on the axis); ``owner`` (n_tets,): the section element of each tet;
    ``fibres`` (n_tets, 3): ``e_theta`` at each tet's reference centroid."""

    mesh: SolidMesh
    ids: np.ndarray
    owner: np.ndarray
    fibres: np.ndarray

    @property
    def n_az(self) -> int:
        return self.ids.shape[1]

    def positions(self, x) -> np.ndarray:
        """(n_3d, 3) 3D positions of the axisymmetric configuration ``x`` (n_section, 2) = (r, z):
        ``(r cos phi_j, r sin phi_j, z)`` (axis nodes take the r of their section node, 0 for a
        configuration that keeps the axis)."""
        return _revolve_positions(np.asarray(x, dtype=np.float64), self.ids)


def _revolve_positions(x: np.ndarray, ids: np.ndarray) -> np.ndarray:
    n_az = ids.shape[1]
    phi = 2.0 * math.pi * np.arange(n_az) / n_az
    out = np.empty((int(ids.max()) + 1, 3))
    r, z = x[:, :1], x[:, 1:2]
    out[ids.ravel(), 0] = (r * np.cos(phi)).ravel()
    out[ids.ravel(), 1] = (r * np.sin(phi)).ravel()
    out[ids.ravel(), 2] = np.broadcast_to(z, ids.shape).ravel()
    return out


def revolve(mesh: SolidMesh, n_az: int) -> Revolution:
    """Revolve a section mesh (R >= 0) about its axis into ``n_az`` wedges of tetrahedra.

    Each triangle and wedge make a prism (the triangle at azimuths ``phi_j`` and ``phi_{j+1}``),
    cut into 3 tetrahedra conformingly by :func:`ibfsi.bodies.geometry.split_prisms`; a node on
    the axis is one node for every azimuth, so the prisms of triangles touching the axis collapse
    into pyramids (one node on the axis) or tetrahedra (an edge on the axis) and their zero-volume
    tetrahedra (a repeated node) are dropped.  The mesh is chordal (straight edges between
    azimuths), so it converges to the solid of revolution as ``n_az`` grows, at O(n_az^-2)."""
    from ..bodies.geometry import e_theta, split_prisms

    n_az = int(n_az)
    if n_az < 3:
        raise ValueError("revolve: n_az must be >= 3")
    centroid_radii(mesh)                                      # checks R >= 0
    on_axis = np.zeros(mesh.n_nodes, dtype=bool)
    on_axis[axis_nodes(mesh)] = True
    n_axis = int(on_axis.sum())
    ids = np.empty((mesh.n_nodes, n_az), dtype=np.int64)
    ids[on_axis] = np.arange(n_axis)[:, None]
    off = np.flatnonzero(~on_axis)
    ids[off] = n_axis + np.arange(n_az)[None, :] * off.size + np.arange(off.size)[:, None]
    x0 = mesh.points.copy()
    x0[on_axis, 0] = 0.0
    points = _revolve_positions(x0, ids)

    tri_ids = ids[mesh.cells]                                 # (n_el, 3, n_az)
    j = np.arange(n_az)
    bottom = np.moveaxis(tri_ids, 2, 0)                       # (n_az, n_el, 3)
    top = np.moveaxis(tri_ids[:, :, (j + 1) % n_az], 2, 0)
    prisms = np.concatenate([bottom, top], axis=2).reshape(-1, 6)
    tets, prism = split_prisms(prisms)
    s = np.sort(tets, axis=1)
    keep = np.all(s[:, 1:] != s[:, :-1], axis=1)
    tets, owner = tets[keep], prism[keep] % mesh.n_elements
    tets = orient_positive(points, tets)
    cent = points[tets].mean(axis=1)
    fibres = e_theta(np.arctan2(cent[:, 1], cent[:, 0]), 3)
    return Revolution(SolidMesh(points, tets), ids, owner, fibres)
