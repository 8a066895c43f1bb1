"""A rigid core with mass and inertia that a rod's root is clamped to (a swimming robot's head).

**Unknowns.**  The core moves in the rod's bending plane: its centre ``(X, Y)`` in the rod-plane
coordinates of :mod:`ibfsi.structure.build` (along the rod's reference axis and normal, from the
root's reference position) and its pitch ``Theta`` (rotation from the reference, about the
plane's normal).  They are appended to the rod's unknowns, ``q = (q_rod, X, Y, Theta)``, so the
mass matrix stays constant (Newton-Euler about the centre):

    M = blockdiag(M_rod, m_s, m_s, I_s),     m_s = m - rho V,   I_s = I - I_fluid,

``m_s, I_s`` the core's mass and moment of inertia *in excess of the fluid that fills it*: in the
immersed-boundary method the fluid is everywhere, also inside the core's surface, and carries
``rho V`` (and, once spun up, ``I_fluid``; a circle ``rho V a^2 / 2``, a sphere ``2/5 rho V a^2``)
itself (Kim & Peskin 2007, Phys. Fluids 19:053103, sec. II: the boundary's mass is the excess
over the fluid it displaces; Uhlmann 2005, J. Comput. Phys. 209:448, eq. 11-12, for rigid
particles).  A neutrally buoyant uniform core has ``m_s = I_s = 0``: its translation's inertia
is then entirely the fluid's (the fluid inside plus the added mass), which the implicit coupling
carries inside the Newton solve (:mod:`ibfsi.coupling.penalty`).  *Rotation:* the fluid inside
a rotating shell is spun up by viscosity, not at once, so a core whose angular acceleration
changes faster than ``a^2 / nu`` has less rotational inertia than ``I`` (Kempe & Froehlich 2012,
J. Comput. Phys. 231:3663, sec. 2.3); that is not corrected here.

**The clamp.**  The rod's root (node 0) sits at ``o`` from the centre (``structure.core_offset``,
rod-plane components at the reference) and turns with the core:

    g(Q) = (X + cos(Theta) o_x - sin(Theta) o_y,  Y + sin(Theta) o_x + cos(Theta) o_y,  Theta),

exact for any pitch: node 0's dofs are slaves, ``q_0 = g(Q)``, eliminated from the Newton solve
(:meth:`CoreConstraints.reduction`).  This is the Lagrange-multiplier constraint ``q_0 - g(Q) = 0``
at position level (the index-3 formulation of generalised-alpha, Arnold & Bruls 2007, Multibody
Syst. Dyn. 18:185) with the multiplier eliminated: the core's rows of the residual become
``R_Q + T^T R_0`` (``T = dg/dQ``; ``R_0`` node 0's residual, the force the core puts on the rod),
and the Newton matrix ``L^T A L + d(T^T R_0)/dQ|_{R_0}``, ``L`` the map from the independent
unknowns to all of them (identity, and ``T`` in node 0's rows).  Node 0's velocity and
acceleration follow from its positions by the same Newmark formulas as every other dof.

**Freedoms** (``structure.core_freedom``): ``clamped`` (all three fixed: today's clamped root,
with the core's surface held), ``tethered`` (free along the rod's reference axis only, the
fish's tether), ``tethered_pitch`` (along that axis and in pitch: the tethered fish's head, which
the document's video shows turning), ``planar`` (X, Y and pitch).  ``free`` (six dofs) is not this module's: a spatial strip on a
sphere (:mod:`ibfsi.coupling.spatial_penalty`, :mod:`ibfsi.structure.spatial_build`).

**Arms** (``structure.arms = N > 1``, or a ``structure.core_axis`` given; 3D only;
:class:`ArmedCore`, :class:`ArmedRods`): the rod as the case places it is arm 0; arm k is its
copy turned by ``phi_k = 2 pi k / N`` about the core's axis ``e`` (unit, ``structure.core_axis``,
in arm 0's bending plane) through the core's centre ``c``,

    R_k = cos(phi_k) I + sin(phi_k) [e]_x + (1 - cos(phi_k)) e e^T        (Rodrigues),
    root_k = c + R_k (root_0 - c),  axis_k = R_k axis_0,  normal_k = R_k normal_0,  e_w,k = R_k e_y,

so every arm's bending plane ``(axis_k, normal_k)`` contains ``e``.  The core does not turn; it
translates along ``e`` only, by ``X`` (one dof, ``tethered``; none, ``clamped``).  Unknowns
``q = (q_arm0, ..., q_arm(N-1), X)``, mass ``M = blockdiag(M_rod, ..., M_rod, m_s)``.  Each
arm's root (its node 0) is a slave of X, in that arm's plane coordinates

    q_0,k = g_k(X) = q_0,ref + X (e . axis_k, e . normal_k, 0)       (rotation unchanged),

linear (``T_k = dg_k/dX`` constant, no curvature term), eliminated by the same reduction
``L`` as the single rod's clamp (:class:`CoreConstraints` takes any list of slaves).  The
reactions: ``root`` is arm 0's ``R_0`` (as a single rod's), ``roots`` all arms' (3 N), and
``core_structure = -sum_k T_k^T R_0,k`` the arms' force on the core along ``e``.

**Pinned roots** (``structure.root_joint = "pin"``, arms only): each arm's root is a hinge
on the core.  Only its position is slaved,

    (x_0,k, y_0,k) = g_k(X) = (x_0,ref, y_0,ref) + X (e . axis_k, e . normal_k),

and its rotation ``theta_0,k`` is a free unknown like any other node's, so the core transmits a
force to the arm but no moment: the moment row of node 0 is solved to zero (the pin's moment
reaction is the Newton residual of that row, zero to the solve's tolerance).  A pinned arm
with no other support than its pin has a zero-stiffness mode (its rigid turn about the pin);
something else must hold it statically (the linkage, :mod:`ibfsi.structure.linkage_load`,
or, in time, its inertia and the fluid's).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

FREEDOMS = ("clamped", "tethered", "tethered_pitch", "planar", "free")
FREE_DOFS = {"clamped": (), "tethered": (0,), "tethered_pitch": (0, 2), "planar": (0, 1, 2)}
ARMED_FREE_DOFS = {"clamped": (), "tethered": (0,)}     # ArmedCore: X along the axis only


@dataclass
class RigidCore:
    radius: float               # a sphere's radius; a plate's half-length (its half-extent in the rod's plane)
    center: np.ndarray          # (dim,) the centre in the box at the reference
    offsets: np.ndarray         # (n, dim) surface points from the centre, in the box
    areas: np.ndarray           # (n,) each point's share of the surface (2D: of the perimeter)
    mass: float                 # the core's own mass (2D: of its span), kg
    inertia: float              # about its centre, about the pitch axis, kg m^2
    fluid_mass: float           # rho V of the fluid it displaces (2D: over its span)
    fluid_inertia: float        # that fluid's moment of inertia about the centre
    freedom: str
    offset: np.ndarray          # (2,) the rod's root from the centre, rod-plane components
    span: float = 1.0           # 2D: the depth the core spans (the root segment's width); 3D: 1
    force: np.ndarray = field(default_factory=lambda: np.zeros(2))   # constant load (rod plane), N

    @property
    def mass_excess(self) -> float:
        return self.mass - self.fluid_mass

    @property
    def inertia_excess(self) -> float:
        return self.inertia - self.fluid_inertia

    turns = True                # its targets turn with a pitch (coupling/penalty.py)
    n_arms = 1

    @property
    def free_dofs(self) -> tuple:
        return FREE_DOFS[self.freedom]

    def reference(self) -> np.ndarray:
        return np.array([-self.offset[0], -self.offset[1], 0.0])

    def curvature_entries(self, Q, w) -> list:
        """The nonzero entries ``(j, k, value)`` of ``d(T^T w)/dQ`` (core dofs j, k)."""
        return [(2, 2, self.root_curvature(Q, w)[2, 2])]

    # ------------------------------------------------------------------ the clamp of the root
    def root(self, Q) -> np.ndarray:
        c, s = math.cos(Q[2]), math.sin(Q[2])
        ox, oy = self.offset
        return np.array([Q[0] + c * ox - s * oy, Q[1] + s * ox + c * oy, Q[2]])

    def root_jacobian(self, Q) -> np.ndarray:
        c, s = math.cos(Q[2]), math.sin(Q[2])
        ox, oy = self.offset
        return np.array([[1.0, 0.0, -s * ox - c * oy], [0.0, 1.0, c * ox - s * oy], [0.0, 0.0, 1.0]])

    def root_curvature(self, Q, w) -> np.ndarray:
        """``d(T(Q)^T w)/dQ`` at fixed ``w`` (3, 3): only the pitch-pitch entry."""
        c, s = math.cos(Q[2]), math.sin(Q[2])
        ox, oy = self.offset
        H = np.zeros((3, 3))
        H[2, 2] = w[0] * (-c * ox + s * oy) + w[1] * (-s * ox - c * oy)
        return H


def plate_points(center, axis, e_w, length: float, height: float, spacing: float, dim: int):
    """A flat plate's surface points: cell-centred on its ``length x height`` rectangle in the
    plane of ``axis`` and ``e_w`` (3D; in 2D the segment of ``length`` along ``axis``), about
    ``spacing`` apart, each with its share of the area (2D: of the length).  One sheet: a thin
    plate in the IB method (the rod's ribbon is the same)."""
    n_l = max(2, math.ceil(length / spacing - 1e-9))
    u = (np.arange(n_l) + 0.5) / n_l * length - 0.5 * length
    if dim == 2:
        return center + np.outer(u, axis), np.full(n_l, length / n_l)
    n_b = max(1, math.ceil(height / spacing - 1e-9))
    w = (np.arange(n_b) + 0.5) / n_b * height - 0.5 * height
    U, W = np.meshgrid(u, w, indexing="ij")
    pts = center + np.outer(U.ravel(), axis) + np.outer(W.ravel(), e_w)
    return pts, np.full(n_l * n_b, length * height / (n_l * n_b))


def build_core(s: dict, fluid_density: float, dim: int, root: np.ndarray, axis: np.ndarray,
               normal: np.ndarray, span: float, spacing: float) -> RigidCore:
    """The ``structure.core_*`` keys (``s``: the plain ``[structure]`` dict) as a core whose
    surface points are about ``spacing`` apart: a sphere (a circle in 2D, a Fibonacci sphere in
    3D, as :func:`ibfsi.structure.held.held_ball`), or a plate (:func:`plate_points`: length
    ``l`` along the rod's axis, height ``b`` across its width, thickness ``t`` along its normal,
    volume ``l b t`` (2D: ``l t`` times the span); moment of inertia about the pitch axis, the
    width direction through its centre, ``m (l^2 + t^2) / 12``, a uniform cuboid's).

    The plate's sheet of points carries the fluid's response to a plate moving normal to itself
    or turning in pitch, which a sphere of the same volume lacks: a flat plate of chord ``l``
    pitching about its middle has the added moment of inertia ``pi rho l^4 / 128`` per unit span
    (strip theory; Newman 1977, *Marine Hydrodynamics*, sec. 4.13), a sphere none."""
    from .held import held_ball

    if s.get("core_shape") == "plate":
        l, b, t = (float(x) for x in s["core_size"])
        a = 0.5 * l                                 # the half-extent in the rod's plane (rod markers start past it)
        off = np.asarray(s["core_offset"] if s["core_offset"] is not None else (a, 0.0), float)
        center = np.asarray(root, float) - off[0] * axis - off[1] * normal
        e_w = np.eye(dim)[1] if dim == 3 else np.zeros(dim)
        pts, areas = plate_points(center, axis, e_w, l, b, spacing, dim)
        volume = l * t * (span if dim == 2 else b)
        k_inertia = (l * l + t * t) / 12.0           # I = m (l^2 + t^2) / 12
    else:
        a = float(s["core_radius"])
        off = np.asarray(s["core_offset"] if s["core_offset"] is not None else (a, 0.0), float)
        center = np.asarray(root, float) - off[0] * axis - off[1] * normal
        body = held_ball(center, a, spacing)
        pts, areas = body.points, body.areas
        volume = math.pi * a * a * span if dim == 2 else 4.0 / 3.0 * math.pi * a ** 3
        k_inertia = (0.5 if dim == 2 else 0.4) * a * a     # I = k m a^2: a solid cylinder, a solid sphere
    density = s["core_density"] if s["core_density"] is not None else fluid_density
    mass = s["core_mass"] if s["core_mass"] is not None else density * volume
    inertia = s["core_inertia"] if s["core_inertia"] is not None else k_inertia * mass
    fluid_mass = fluid_density * volume
    F = np.zeros(dim)
    if s["core_force"] is not None:
        F += np.asarray(s["core_force"], float)
    if s["gravity"] is not None:                   # its weight less its buoyancy
        F += (mass - fluid_mass) * np.asarray(s["gravity"], float)
    return RigidCore(a, center, pts - center, areas, float(mass), float(inertia),
                     fluid_mass, k_inertia * fluid_mass, s["core_freedom"] or "clamped", off, span,
                     np.array([F @ axis, F @ normal]))


class CoredRod:
    """A rod and its core as one system for :class:`ibfsi.structure.integrator.GeneralizedAlpha`:
    ``q = (q_rod, X, Y, Theta)``, the same interface as :class:`ibfsi.structure.rod.PlanarRod`."""

    def __init__(self, rod, core: RigidCore):
        self.rod, self.core = rod, core
        self.n_rod = rod.ndof
        self.n_core = 3
        self.ndof = rod.ndof + 3
        self.l0 = rod.l0
        self.M = sp.block_diag([rod.M, sp.diags([core.mass_excess, core.mass_excess, core.inertia_excess])],
                               format="csr")
        self.load = np.zeros(self.ndof)            # the core's constant external load
        self.load[self.n_rod:self.n_rod + 2] = core.force

    def reference(self) -> np.ndarray:
        return np.concatenate([self.rod.reference(), self.core.reference()])

    def positions(self, q) -> np.ndarray:
        return self.rod.positions(q[:self.n_rod])

    def set_active(self, N_active, M_active) -> None:
        self.rod.set_active(N_active, M_active)

    def _pad(self, f):
        return np.concatenate([f, np.zeros(3)])

    def internal_force(self, q) -> np.ndarray:
        return self._pad(self.rod.internal_force(q[:self.n_rod]))

    def active_force(self, q) -> np.ndarray:
        return self._pad(self.rod.active_force(q[:self.n_rod]))

    def force_and_tangent(self, q):
        f, K = self.rod.force_and_tangent(q[:self.n_rod])
        return self._pad(f), sp.block_diag([K, sp.csr_matrix((3, 3))], format="csr")

    def strain_energy(self, q) -> float:
        return self.rod.strain_energy(q[:self.n_rod])

    def kinetic_energy(self, v) -> float:
        return 0.5 * float(v @ (self.M @ v))

    def total_mass(self) -> float:
        return self.rod.total_mass() + self.core.mass_excess

    def arc_length(self):
        return self.rod.arc_length()


def rotation(e, phi: float) -> np.ndarray:
    """The rotation by ``phi`` about the unit vector ``e`` (Rodrigues's formula)."""
    e = np.asarray(e, float)
    ex = np.array([[0.0, -e[2], e[1]], [e[2], 0.0, -e[0]], [-e[1], e[0], 0.0]])
    c, s = math.cos(phi), math.sin(phi)
    return c * np.eye(3) + s * ex + (1 - c) * np.outer(e, e)


def symmetric_sphere(center, radius: float, spacing: float, e, p1, n_sym: int):
    """Surface points of a sphere about ``spacing`` apart that the turn by ``2 pi / n_sym``
    about ``e`` maps onto themselves (a Fibonacci sphere, :func:`ibfsi.structure.held.held_ball`,
    does not): ``n_r = max(2, round(pi a / spacing))`` rings at the polar angles
    ``theta_j = (j + 1/2) pi / n_r`` from ``e``, ring j with ``n_j = n_sym max(1, round(2 pi a
    sin theta_j / (n_sym spacing)))`` points at ``phi = (m + (j mod 2) / 2) 2 pi / n_j`` from
    ``p1`` (alternate rings staggered by half a spacing), each with the share ``2 pi a^2 (cos
    theta_j- - cos theta_j+) / n_j`` of its band's area (the areas sum to ``4 pi a^2``).
    Returns (points (n, 3), areas (n,))."""
    e = np.asarray(e, float)
    p1 = np.asarray(p1, float)
    p2 = np.cross(e, p1)
    n_r = max(2, round(math.pi * radius / spacing))
    pts, areas = [], []
    for j in range(n_r):
        t0, t1 = j * math.pi / n_r, (j + 1) * math.pi / n_r
        th = 0.5 * (t0 + t1)
        n_j = n_sym * max(1, round(2 * math.pi * radius * math.sin(th) / (n_sym * spacing)))
        phi = (np.arange(n_j) + 0.5 * (j % 2)) * 2 * math.pi / n_j
        ring = (math.sin(th) * (np.cos(phi)[:, None] * p1 + np.sin(phi)[:, None] * p2) + math.cos(th) * e)
        pts.append(np.asarray(center, float) + radius * ring)
        areas.append(np.full(n_j, 2 * math.pi * radius ** 2 * (math.cos(t0) - math.cos(t1)) / n_j))
    return np.concatenate(pts), np.concatenate(areas)


@dataclass
class ArmedCore:
    """A rigid core carrying ``n_arms`` copies of the rod turned about its axis (module
    docstring, *Arms*); it translates along ``axis`` only (``tethered``) or not at all."""
    radius: float
    center: np.ndarray          # (3,) the centre in the box at the reference
    offsets: np.ndarray         # (n, 3) surface points from the centre (symmetric_sphere; one arm: held_ball)
    areas: np.ndarray           # (n,)
    mass: float
    inertia: float
    fluid_mass: float
    fluid_inertia: float
    freedom: str
    offset: np.ndarray          # (2,) arm 0's root from the centre, along its axis and normal
    axis: np.ndarray            # (3,) the unit axis e: the tether and the arms' turn
    frames: list                # per arm (root, axis, normal, e_w) in the box
    rod_ndof: int               # one arm's dofs
    force: float = 0.0          # constant load along e, N
    span: float = 1.0
    turns = False
    root_ref: np.ndarray = field(default_factory=lambda: np.zeros(3))   # node 0's reference dofs
    joint: str = "clamped"      # the arms' roots: clamped (x, y, theta slaved) or pin (x, y only)

    @property
    def per_root(self) -> int:
        """Slaved dofs per arm root: 3 (clamped) or 2 (pin: the rotation free)."""
        return 2 if self.joint == "pin" else 3

    @property
    def n_arms(self) -> int:
        return len(self.frames)

    @property
    def mass_excess(self) -> float:
        return self.mass - self.fluid_mass

    @property
    def free_dofs(self) -> tuple:
        return ARMED_FREE_DOFS[self.freedom]

    @property
    def plane_rate(self) -> np.ndarray:
        """``(e . axis_k, e . normal_k)``: the root's motion per unit X in any arm's plane (the
        same for all: the turns keep e)."""
        return np.array([self.axis @ self.frames[0][1], self.axis @ self.frames[0][2]])

    def slave_dofs(self) -> np.ndarray:
        return np.concatenate([k * self.rod_ndof + np.arange(self.per_root) for k in range(self.n_arms)])

    def reference(self) -> np.ndarray:
        return np.zeros(1)

    def root(self, Q) -> np.ndarray:
        ca, cn = self.plane_rate
        p = self.per_root
        one = self.root_ref[:p] + Q[0] * np.array([ca, cn, 0.0])[:p]
        return np.tile(one, self.n_arms)

    def root_jacobian(self, Q) -> np.ndarray:
        ca, cn = self.plane_rate
        return np.tile(np.array([[ca], [cn], [0.0]])[:self.per_root], (self.n_arms, 1))

    def curvature_entries(self, Q, w) -> list:
        return []                                   # g_k is linear in X


def build_armed_core(s: dict, fluid_density: float, root: np.ndarray, axis: np.ndarray,
                     normal: np.ndarray, spacing: float, rod_ndof: int) -> ArmedCore:
    """The ``structure.core_*`` keys with ``structure.arms`` and ``structure.core_axis`` (3D):
    the arms' frames (module docstring) and the core's symmetric surface points."""
    a = float(s["core_radius"])
    off = np.asarray(s["core_offset"] if s["core_offset"] is not None else (a, 0.0), float)
    center = np.asarray(root, float) - off[0] * axis - off[1] * normal
    e = np.asarray(s["core_axis"] if s.get("core_axis") is not None else axis, float)
    e = e / np.linalg.norm(e)
    n = int(s.get("arms") or 1)
    e_y = np.array([0.0, 1.0, 0.0])
    frames = []
    for k in range(n):
        R = rotation(e, 2 * math.pi * k / n) if k else np.eye(3)
        frames.append((center + R @ (np.asarray(root, float) - center), R @ axis, R @ normal, R @ e_y))
    p1 = axis - (axis @ e) * e                       # the first ring's start: towards arm 0
    if np.linalg.norm(p1) < 1e-9:
        p1 = normal - (normal @ e) * e
    p1 /= np.linalg.norm(p1)
    if n > 1:
        pts, areas = symmetric_sphere(center, a, spacing, e, p1, n)
    else:                        # one arm: the single rod's core points (held_ball), no symmetry to keep
        from .held import held_ball

        body = held_ball(center, a, spacing)
        pts, areas = body.points, body.areas
    volume = 4.0 / 3.0 * math.pi * a ** 3
    density = s["core_density"] if s["core_density"] is not None else fluid_density
    mass = s["core_mass"] if s["core_mass"] is not None else density * volume
    inertia = s["core_inertia"] if s["core_inertia"] is not None else 0.4 * mass * a * a
    fluid_mass = fluid_density * volume
    F = np.zeros(3)
    if s["core_force"] is not None:
        F += np.asarray(s["core_force"], float)
    if s["gravity"] is not None:
        F += (mass - fluid_mass) * np.asarray(s["gravity"], float)
    return ArmedCore(a, center, pts - center, areas, float(mass), float(inertia), fluid_mass,
                     0.4 * fluid_mass * a * a, s["core_freedom"] or "clamped", off, e, frames,
                     rod_ndof, float(F @ e), joint=s.get("root_joint") or "clamped")


class ArmedRods:
    """The arms and their core as one system for :class:`ibfsi.structure.integrator.
    GeneralizedAlpha`: ``q = (q_arm0, ..., q_arm(N-1), X)``; the arms share one
    :class:`ibfsi.structure.rod.PlanarRod` (identical, driven in phase: its active resultants
    are set once per step), each with its own block of ``q``."""

    def __init__(self, rod, core: ArmedCore):
        self.rod, self.core = rod, core
        self.n_arms = core.n_arms
        self.n_arm = rod.ndof
        self.n_rod = rod.ndof * self.n_arms        # all arms' dofs
        self.n_core = 1
        self.ndof = self.n_rod + 1
        self.l0 = rod.l0
        self.M = sp.block_diag([rod.M] * self.n_arms + [sp.diags([core.mass_excess])], format="csr")
        self.load = np.zeros(self.ndof)
        self.load[-1] = core.force

    def arm(self, q, k: int) -> np.ndarray:
        return q[k * self.n_arm:(k + 1) * self.n_arm]

    def reference(self) -> np.ndarray:
        return np.concatenate([self.rod.reference()] * self.n_arms + [self.core.reference()])

    def positions(self, q) -> np.ndarray:
        return self.rod.positions(q[:self.n_arm])

    def set_active(self, N_active, M_active) -> None:
        self.rod.set_active(N_active, M_active)

    def _each(self, fn, q):
        return np.concatenate([fn(self.arm(q, k)) for k in range(self.n_arms)] + [np.zeros(1)])

    def internal_force(self, q) -> np.ndarray:
        return self._each(self.rod.internal_force, q)

    def active_force(self, q) -> np.ndarray:
        return self._each(self.rod.active_force, q)

    def force_and_tangent(self, q):
        fs, Ks = [], []
        for k in range(self.n_arms):
            f, K = self.rod.force_and_tangent(self.arm(q, k))
            fs.append(f)
            Ks.append(K)
        return np.concatenate(fs + [np.zeros(1)]), sp.block_diag(Ks + [sp.csr_matrix((1, 1))], format="csr")

    def strain_energy(self, q) -> float:
        return sum(self.rod.strain_energy(self.arm(q, k)) for k in range(self.n_arms))

    def kinetic_energy(self, v) -> float:
        return 0.5 * float(v @ (self.M @ v))

    def total_mass(self) -> float:
        return self.n_arms * self.rod.total_mass() + self.core.mass_excess

    def arc_length(self):
        return self.rod.arc_length()


class CoreConstraints:
    """The core's fixed dofs (by its freedom) and the roots as slaves of the core (module
    docstring): one rod's root (:class:`CoredRod`, core dofs ``(X, Y, Theta)``) or every arm's
    (:class:`ArmedRods`, core dof ``X``); the interface of
    :class:`ibfsi.structure.constraints.Constraints`."""

    def __init__(self, system):
        self.sys, self.core = system, system.core
        allowed = ARMED_FREE_DOFS if isinstance(self.core, ArmedCore) else FREE_DOFS
        if self.core.freedom not in allowed:
            raise ValueError(f"core freedom {self.core.freedom!r} is not built (use {', '.join(allowed)})")
        n, nc = system.n_rod, system.n_core
        self.ndof = system.ndof
        self.master = n + np.arange(nc)
        self.slave = self.core.slave_dofs() if isinstance(self.core, ArmedCore) else np.arange(3)
        free_core = set(self.core.free_dofs)
        self.fixed = np.array([n + c for c in range(nc) if c not in free_core], int)
        mask = np.ones(self.ndof, bool)
        mask[self.fixed] = False
        mask[self.slave] = False
        self.indep = np.flatnonzero(mask)            # the Newton unknowns
        self.free = self.indep
        self.link = True
        self.Q_ref = self.core.reference()

    def apply(self, q: np.ndarray) -> None:
        n = self.sys.n_rod
        q[self.fixed] = self.Q_ref[self.fixed - n]
        q[self.slave] = self.core.root(q[self.master])

    def values(self) -> np.ndarray:
        return self.Q_ref[self.fixed - self.sys.n_rod]

    def reduction(self, q, R):
        """``L`` (ndof, n_indep) and the curvature term ``d(T^T R_0)/dQ`` on the independent
        unknowns (module docstring)."""
        n, Q = self.sys.n_rod, q[self.master]
        T = self.core.root_jacobian(Q)
        cols = {int(d): j for j, d in enumerate(self.indep)}
        r, c, v = [], [], []
        for j, d in enumerate(self.indep):
            r.append(d)
            c.append(j)
            v.append(1.0)
            if d >= n:                               # a free core dof moves the roots by T[:, k]
                k = d - n
                for a in range(len(self.slave)):
                    if T[a, k] != 0.0:
                        r.append(self.slave[a])
                        c.append(j)
                        v.append(T[a, k])
        L = sp.csr_matrix((v, (r, c)), shape=(self.ndof, len(self.indep)))
        ents = [(cols[n + a], cols[n + b], h) for a, b, h in self.core.curvature_entries(Q, R[self.slave])
                if n + a in cols and n + b in cols]
        Hr = sp.csr_matrix(([e[2] for e in ents], ([e[0] for e in ents], [e[1] for e in ents])),
                           shape=(len(self.indep),) * 2) if ents else sp.csr_matrix((len(self.indep),) * 2)
        return L, Hr

    def update(self, q, dz) -> None:
        q[self.indep] += dz
        q[self.slave] = self.core.root(q[self.master])

    def reactions(self, R, q) -> dict[str, np.ndarray]:
        """``root``: the force and moment the core puts on the rod's root (rod-plane axes, as a
        clamp's; with arms, arm 0's, and ``roots`` every arm's, 3 N, each in its own plane);
        ``core_structure``: the rod's (arms') on the core, about its centre (with arms: along the
        axis); ``core_support``: the support's (tether's) on the core, ``R_Q + T^T R_0`` (zero
        along its free dofs, to the solve's tolerance)."""
        T = self.core.root_jacobian(q[self.master])
        R0 = R[self.slave].copy()
        on_core = -(T.T @ R0)
        if getattr(self.core, "per_root", 3) == 2:     # pins: the moment rows are free (residual ~0)
            n = self.core.rod_ndof
            R0 = np.concatenate([R[k * n:k * n + 3] for k in range(self.core.n_arms)])
        out = {"root": R0[:3], "core_structure": on_core, "core_support": R[self.master] - on_core}
        if len(R0) > 3:
            out["roots"] = R0
        return out
