"""Penalty immersed-boundary coupling of a structure with its own mass and stiffness (Kim &
Peskin 2007, "Penalty immersed boundary method for an elastic boundary with mass", Phys.
Fluids 19:053103; the target points of IBAMR's IBFE examples, examples/IBFE/explicit/ex5).

Massless markers ``X_m`` move with the fluid, as in the IB method.  Each is tied to its point
``Y_m(q)`` of the structure (a rod node, or a point across the strip's width in 3D: ``Y_m =
root + x axis + y normal + w_m e_width``, affine in the rod's unknowns, ``Y = P q + y0``) by a
spring and a damper,

    F_m = k_m (Y_m - X_m) + eta_m (V_m - U_m),     k_m = kappa A_m,  eta_m = eta A_m,
    kappa = c_k rho h / dt^2,   eta = c_e rho h / dt   (IBAMR: c_k = 2.5, c_e = 1.5),

``A_m`` the marker's share of the structure's surface (3D; its length in 2D), ``rho`` the fluid
density and ``h`` the grid spacing.  The fluid receives ``+F_m`` at ``X_m``, the structure
``-P^T F_m``, so the pair exchanges momentum exactly.  In 2D the fluid is a slice of unit depth
while the rod's resultants (EA, EI, rho A) are those of its whole width ``b``: the structure
then receives ``-b P^T F_m`` (the strip spans ``b`` of depth), and its ties are ``b k_m``, ``b
eta_m``.  One step:

    X^{n+1/2} = X^n + dt/2 J(X^n) u^n                            (markers, explicit)
    q^{n+1}   : generalised-alpha with the ties' load -(K_p q + C_p v - r),
                K_p = P^T k P, C_p = P^T eta P, r = P^T (k (X^{n+1/2} - y0) + eta U^n)
                (implicit in the structure: its stiffness and density do not limit dt)
    F         = (1 - alpha_f) F(q^{n+1}) + alpha_f F(q^n)        (the force the structure felt)
    f         = S(X^{n+1/2}) F - <S F>                           (spread; the box mean removed)
    u^{n+1}   = NavierStokes(u^n, f, dt)
    X^{n+1}   = X^n + dt J(X^{n+1/2}) (u^n + u^{n+1}) / 2

``implicit`` (the default): the same ties, with the fluid's response to their forces inside
the structure's solve (the immersed-boundary projection idea of Taira & Colonius 2007, J.
Comput. Phys. 225:2118, regularised by the penalty).  The Navier-Stokes step is affine in the
force, ``u^{n+1} = u_free + B f`` (B: the Crank-Nicolson Stokes solve with the exact
projection, :mod:`ibfsi.fluid.fourier`), so the markers' midpoint velocity is
``U = U_free + 1/2 Mob F`` with the mobility ``Mob = J B (S F - <S F>)`` (one column per
marker and component, from one FFT pair each; recomputed when the markers have moved by
``mobility_refresh`` h).  The ties act at the step's end on the markers' end positions
``X^n + dt U``:

    F = G (Y(q^{n+1}) - X~),   G = (1/k + dt/2 (Mob + eps I))^(-1),   X~ = X^n + dt U_free

so the structure feels the fluid's added mass within its own Newton solve (the load
``-P^T G (P q + y0 - X~)``, applied at the step's end).  G is never formed for a moving
structure: it is applied through the Cholesky factor of its inverse (:class:`SPDSolve`), a
third of the explicit inverse's cost at each refresh; a held body, set up once, keeps the
explicit inverse.

A moving structure's mobility is a few steps old, so its prediction is corrected by the fluid's
current response: the solve's targets are ``X~ + c``, ``c = dt/2 (Mob_now - Mob) F`` (Mob_now:
at ``X^{n+1/2}``, applied with one Stokes solve), found by fixed-point iteration, Mob the
preconditioner (:meth:`PenaltyCoupling._solve_ties`, with the stability argument: without c a
structure heavier than the fluid it drags, such as a spherical core turning in pitch, has a
period-2 dt mode that grows wherever the fluid's current mobility exceeds the ties' ``Mob +
eps``).  The markers end at the solve's prediction ``X~ + dt/2 Mob F + c`` (so ``Y - X = (1/k +
dt/2 eps) F``); the *slip*, the distance between that and where the fluid's own velocity carries
them, is what that iteration leaves.  The step is stable however light
the structure is against the fluid it moves (the partitioned scheme above is not: a thin strip
in water diverged at dt = T/16).  ``k -> infinity`` is the exact no-slip constraint.  Markers
closer than a kernel width make Mob nearly singular; in those directions the fluid hardly
moves, G would be the bare penalty k, and a mobility a little out of date then feeds back (a
k = 2.5e4 rho h / dt^2 tie diverged within 300 steps with the mobility refreshed every 0.25 h).
The floor ``eps = mobility_floor * max eig(Mob)`` bounds G there.  Defaults (chosen on
numerical criteria only, before comparing with any reference): the brass strip of
tests/validation/test_structure_fluid.py must run stably at its fluid CFL step (CFL ~ 0.5) and
its frequency must change by < 2 % when dt is halved, in 2D and 3D.  A floor of 0.01 ran stably
but put a spurious beat into the 3D strip (its frequency 17.0 Hz at dt = 3e-4 s); 0.001 with
the mobility refreshed every 0.1 h met both (3D: 21.61 and 21.74 Hz at dt = 3e-4 and
1.5e-4 s; 2D: 22.47 and 22.27 Hz at dt = 1.2e-3 and 6e-4 s).

A rod carried by a rigid core (:mod:`ibfsi.structure.core`: ``q = (q_rod, X, Y, Theta)``): the
core's surface points (one cell apart, as a held body's) are tied to targets that move and turn
with it, ``Y_m = root + (X + c s_a - s s_n) axis + (Y + s s_a + c s_n) normal + s_w e_w``
(``c, s = cos, sin Theta``; ``s_a, s_n, s_w`` the point's reference offset from the centre), so
the targets are ``Y(q) = P q + y0 + Y_turn(Theta)``, nonlinear in the pitch.  The ties' load on
the structure at the step's end is then ``-J(q)^T D G (Y(q) - X~)``, ``J = dY/dq``, re-linearised
at each Newton iterate with its exact Jacobian (``_core_load``; the penalty form of the rigid-body
constraint of Bhalla et al. 2013, J. Comput. Phys. 250:446, and of the direct-forcing rigid
particles of Uhlmann 2005, with the fluid's response inside the structure's solve as in Taira &
Colonius 2007).  The fluid still receives ``+F`` at the markers and the structure ``-J^T D F``:
the pair exchanges momentum exactly; the core's rows of ``-J^T D F`` are the fluid's force and
moment on it (:meth:`core_fluid_load`).  The rod's markers within half a spacing of the core's
surface are dropped (its surface carries the root).

A core carrying arms (:class:`ibfsi.structure.core.ArmedCore`: ``q = (q_arm0, ..., X)``): each
arm's markers have their own frame, ``Y_m = root_k + x axis_k + y normal_k + w e_w,k`` on arm k's
block of unknowns, and the core, which translates along its axis e only, has the affine targets
``Y_m = c + s_m + X e``: all targets are ``P q + y0`` and the linear implicit path serves them
(``core_turns`` false); :meth:`core_fluid_load` is then the fluid's force along e.

A clamped structure pushes on the fluid with a net force that its support balances; in a
periodic box that net force would accelerate all the fluid for ever, so its mean (the k = 0
mode) is removed, as a uniform pressure gradient would (the support's reaction is reported).
A free core's net force is no support's: along its free directions the mean is kept, so that
fluid, rod and core conserve their total momentum (the mean is removed only along the
directions its support holds: ``remove_mean_force`` as a projector, :func:`ibfsi.build.
core_mean_projector`; tests/validation/test_free_core.py).
The gap ``max |Y_m - X_m| / h`` measures how well the markers follow the structure.

A held body moving at a constant velocity ``V`` (``body_velocity``; the axisymmetric geometry
only): the run is in the body's frame, where its targets stay fixed on the grid, while the
fluid's unknown stays the lab frame's velocity ``v`` (so the wall r = R and the fluid far from
the body are at rest).  The markers then move relative to the body, ``dX/dt = J v - V``:

    X^{n+1/2} = X^n + dt/2 (J u^n - V),    X~ = X^n + dt (J u_mid,free - V),   F = G (Y - X~),

and the tie holds ``J v = V`` at the steady state: the body's surface moves at V through the
fluid.  This is the body-frame problem (body at rest, wall and far fluid moving at -V) written
for ``v = u_body + V``, exactly but for the convective term, which the fluid step forms as
``(v . grad) v`` where the body frame has ``((v - V) . grad) v``: a change of order Re = V a / nu
in the momentum equation.  For a body and a geometry symmetric fore and aft (a sphere in a
pipe) the O(Re) part of either term's response is odd in z, so the drag differs at O(Re^2) only
(measured at a/h = 4: K moved by 1.1e-5 between Re = 0.005 and 0.02; docs/axisymmetric/
report.md, section 1).

V is ramped up from rest, ``V(t) = V (1 - cos(pi t / T)) / 2`` for ``t < T`` (``velocity_ramp``,
default 100 dt), and taken at each step's midpoint.  The ties hold the markers' *mean* velocity
over a step, ``J (u^n + u^{n+1}) / 2``, so a body started impulsively (``u^0 = 0`` at its
surface, ``V`` asked for) answers with ``J u^{n+1} = 2 V - J u^n``, a velocity that alternates
by ``+-V`` from step to step and decays slowly.  The default, chosen on that alternation alone
(a sphere in a pipe, a/h = 4, a/R = 0.2, dt = 0.002 R^2/nu, 600 steps): impulsive, the force
still alternated by 8x its mean after 100 steps; ramped over 20 dt, by 0.07 % of it after 600;
over 100 dt, by 0.004 %.  The two-step mean of the force, and so the steady state, was the same
in all three to 1e-6.

The axisymmetric geometry (``grid.geometry = "axisymmetric"``, a held body only: a sphere on the
axis, :func:`ibfsi.structure.held.held_sphere_meridian`): the markers are points of the meridian
(r, z), each standing for its ring; the transfer is :class:`ibfsi.coupling.axisymmetric.
AxisymmetricTransfer`, whose forces are per radian (the ring's force is ``2 pi F``), so each tie
is ``k_m = kappa A_m / (2 pi)``, ``A_m`` the ring's area (``2 pi F = kappa A_m (Y - X)``, the
Cartesian tie per unit area).  The grid is not shift-invariant in r, so the mobility is built
column by column (:meth:`mobility_columns`: ``2 n`` solves, each through the fluid's
``linear_response``, which holds the net flux if ``fluid.axial_flux`` is set), symmetric as in
Cartesian (S = 2 pi J^*, in the r-weighted inner product).  The box mean of the force is not
removed (there is no periodic box in r: a no-slip wall takes a net force, and ``fluid.axial_flux``
holds the flux against it).
"""

from __future__ import annotations

import contextlib
import math

import numpy as np
import scipy.sparse as sp

from .. import backend
from .transfer import Transfer


def largest_eigenvalue(A: np.ndarray) -> float:
    """The largest eigenvalue of the symmetric matrix A: LAPACK's full solve for small A, the
    Lanczos iteration (ARPACK, from a fixed start so that runs repeat bit for bit) above 1000
    rows, where the full solve costs seconds (3888 rows: ~10 s)."""
    if len(A) <= 1000:
        return float(np.linalg.eigvalsh(A)[-1])
    from scipy.sparse.linalg import eigsh

    return float(eigsh(A, k=1, which="LA", v0=np.ones(len(A)), tol=1e-10)[0][0])


BIG_SPD = 12000      # rows above which the dense Cholesky runs on one BLAS thread (spd_inverse, SPDSolve)


def _blas_guard(n: int):
    """One BLAS thread for a dense Cholesky of more than BIG_SPD rows, else no limit.  OpenBLAS's
    threaded Cholesky crashes on large matrices (a segfault at 21,390 rows with 2 threads, in
    scipy's and NumPy's builds alike; OpenBLAS issues #352, #2562, #2821)."""
    if n <= BIG_SPD:
        return contextlib.nullcontext()
    from threadpoolctl import threadpool_limits

    return threadpool_limits(1, user_api="blas")


def spd_inverse(A: np.ndarray, overwrite: bool = False) -> np.ndarray:
    """The inverse of the symmetric positive definite matrix A, exactly symmetric: LAPACK's
    Cholesky factorisation and its inverse (dpotrf, dpotri: n^3 flops, half of a general
    inverse's 2 n^3); a general inverse, symmetrised, if A is not numerically positive definite.
    ``overwrite``: A's storage is reused (no copy: the held sphere array at 128^3 has 21,000
    rows, 3.7 GB a copy); A is then destroyed, and a matrix that is not positive definite raises."""
    from scipy.linalg import lapack

    with _blas_guard(len(A)):
        # A is symmetric, so its C-ordered storage is A^T in Fortran order: LAPACK can work in place
        c, info = lapack.dpotrf(A.T if overwrite else A, lower=False, clean=False, overwrite_a=overwrite)
        if info == 0:
            inv, info = lapack.dpotri(c, lower=False, overwrite_c=True)
    if info == 0:              # mirror the upper triangle, block by block (no full-size temporaries)
        n = len(inv)
        for i0 in range(0, n, 512):
            i1 = min(n, i0 + 512)
            blk = inv[i0:i1, i0:i1]
            blk[...] = np.triu(blk) + np.triu(blk, 1).T
            inv[i1:, i0:i1] = inv[i0:i1, i1:].T
        return inv
    if overwrite:              # A is gone: no general inverse to fall back on
        raise np.linalg.LinAlgError("the ties' matrix 1/k + dt/2 (Mob + eps I) is not positive definite")
    G = np.linalg.inv(A)
    return 0.5 * (G + G.T)


class SPDSolve:
    """``G = A^(-1)`` applied through A's Cholesky factor ``A = U^T U`` (LAPACK dpotrf, then dpotrs
    for each product: two triangular solves, ``2 n^2`` flops a vector, as a product with the
    explicit inverse): ``G @ x`` for a vector or a matrix of columns.  Factoring is a third of
    the explicit inverse's work (``n^3 / 3`` against ``n^3``: dpotri's ``2 n^3 / 3`` is saved),
    so a structure whose mobility is refreshed often pays a third for each refresh; each
    product then reads the factor twice instead of the inverse once.  Measured with 6,957 rows
    (the DE jellyfish's markers) on one thread, benchmarks/coupling_refresh.py: set-up 2.47 s
    against 8.74 s, a step's two products 0.119 s against 0.047 s, so the factor is the cheaper
    while refreshes come less than ~90 steps apart (a moving structure's come every few steps).
    The factor lives in A's own storage (no copy)."""

    def __init__(self, A: np.ndarray):
        from scipy.linalg import lapack

        self.n = len(A)
        self._potrs = lapack.dpotrs
        with _blas_guard(self.n):
            # A is symmetric, so its C-ordered storage is A^T in Fortran order: in place
            self.c, info = lapack.dpotrf(A.T, lower=False, clean=False, overwrite_a=True)
        if info != 0:
            raise np.linalg.LinAlgError("the ties' matrix 1/k + dt/2 (Mob + eps I) is not positive definite")
        self.shape = (self.n, self.n)

    def __matmul__(self, x):
        x = np.asarray(x, dtype=np.float64)
        with _blas_guard(self.n):
            y, info = self._potrs(self.c, x, lower=False)
        if info != 0:
            raise np.linalg.LinAlgError(f"dpotrs failed (info {info})")
        return y

    def toarray(self) -> np.ndarray:
        """The explicit inverse (a copy; tests and diagnostics)."""
        return self @ np.eye(self.n)


def tied_nodes(l0, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """The nodes of a chain of elements of lengths ``l0`` that carry markers, and each one's
    share of the arc length: the first, the last, and between them each node at least
    ``spacing`` of arc length past the previous tied one (less 1e-9 of it), so every node where
    the elements are that long or longer; each tied node takes half the arc to its neighbours."""
    s_node = np.concatenate([[0.0], np.cumsum(l0)])        # arc length of each node
    n = len(s_node)
    tied = [0]
    for i in range(1, n - 1):
        if s_node[i] - s_node[tied[-1]] >= spacing * (1 - 1e-9):
            tied.append(i)
    tied.append(n - 1)
    tied = np.array(tied)
    gaps = l0 if len(tied) == n else np.diff(s_node[tied])
    ds = np.zeros(len(tied))
    ds[:-1] += gaps / 2
    ds[1:] += gaps / 2
    return tied, ds


def chain_node_widths(widths) -> np.ndarray:
    """A chain's node widths from its elements' (n - 1): the mean of the elements at each node."""
    widths = np.asarray(widths, float)
    wn = np.zeros(len(widths) + 1)
    cnt = np.zeros(len(widths) + 1)
    for k in (0, 1):
        np.add.at(wn, np.arange(len(widths)) + k, widths)
        np.add.at(cnt, np.arange(len(widths)) + k, 1)
    return wn / cnt


class PenaltyCoupling:
    def __init__(self, fluid, structure, grid, dt: float, *, density: float, kernel: str = "ib4",
                 stiffness_factor: float = 2.5, damping_factor: float = 1.5, integrator=None,
                 scheme: str = "implicit", mobility_refresh: float = 0.1, mobility_floor: float = 0.001,
                 mobility_tolerance: float = 0.5, mobility_max_iter: int = 10,
                 remove_mean_force: bool = True, driving_force=None, marker_spacing: float | None = None,
                 body_velocity=None, velocity_ramp: float | None = None):
        from ..structure.held import HeldBody

        self.fluid, self.st, self.grid = fluid, structure, grid
        self.held = isinstance(structure, HeldBody)
        self.axisymmetric = bool(getattr(grid, "axisymmetric", False))
        if self.held and scheme != "implicit":
            raise ValueError("a held body uses the implicit coupling")
        if self.axisymmetric and not self.held:
            raise ValueError("the axisymmetric geometry couples held bodies only")
        if self.axisymmetric and remove_mean_force:
            raise ValueError("axisymmetric: the force's box mean is not removed (hold the flux with "
                             "fluid.axial_flux instead)")
        # the directions along which the box mean of the ties' force is removed: all (True), none
        # (False), or a projector (d, d) onto those the structure cannot move in as a whole (a core)
        if isinstance(remove_mean_force, (bool, np.bool_)):
            self.mean_projector = np.eye(grid.dim) if remove_mean_force else None
        else:
            Pc = np.asarray(remove_mean_force, float)
            self.mean_projector = None if not np.any(Pc) else Pc
        self.remove_mean = self.mean_projector is not None
        self._mean_all = self.mean_projector is not None and np.array_equal(self.mean_projector, np.eye(grid.dim))
        self.marker_spacing = marker_spacing
        self.dim = grid.dim
        self.V_final = np.zeros(self.dim) if body_velocity is None else np.asarray(body_velocity, float)
        if self.V_final.shape != (self.dim,):
            raise ValueError(f"body_velocity: {self.dim} components expected")
        if np.any(self.V_final) and not (self.held and self.axisymmetric):
            raise ValueError("body_velocity: a held body in the axisymmetric geometry only")
        self.velocity_ramp = 100 * dt if velocity_ramp is None else float(velocity_ramp)
        self.V = self.body_velocity(0.0)          # the current step's (at its midpoint)
        if self.axisymmetric:
            from .axisymmetric import AxisymmetricTransfer

            self.transfer = AxisymmetricTransfer(grid, kernel)
            self.transfer.check_points(structure.points, "held body")
        else:
            self.transfer = Transfer(grid, kernel)
        self.h = min(grid.h)
        self.kappa = stiffness_factor * density * self.h / dt ** 2
        self.eta = damping_factor * density * self.h / dt
        self.dt_built = dt
        self.ga = integrator
        self.core = getattr(structure, "core", None) if not self.held else None
        if self.core is not None and scheme != "implicit":
            raise ValueError("a rigid core uses the implicit coupling")
        self._layout()
        self.X = self.targets(getattr(self.ga, "q", None))
        dtype = backend.real_dtype()
        self.f = np.zeros(grid.vector_shape, dtype=dtype)
        self.f_drive = None
        if driving_force is not None and any(driving_force):
            self.f_drive = np.zeros(grid.vector_shape, dtype=dtype)
            for a in range(self.dim):
                self.f_drive[a] = driving_force[a]
        self.u_mid = np.zeros(grid.vector_shape, dtype=dtype)
        self.F = np.zeros_like(self.X)
        self.gap = 0.0
        self.slip = 0.0
        if scheme not in ("implicit", "explicit"):
            raise ValueError(f"coupling scheme {scheme!r}: use implicit or explicit")
        self.scheme = scheme
        self.mobility_refresh = mobility_refresh
        self.mobility_floor = mobility_floor
        self.mobility_tolerance = mobility_tolerance    # _solve_ties (0: the stale mobility alone)
        self.mobility_max_iter = mobility_max_iter
        self.tie_iterations = 0
        self.X_mob = None
        self._mob_dt = None
        self._green = self._green_dt = None      # the Green's tensor and its dt (mobility)
        self.mobility_updates = 0
        self._scratch_state = None

    # ------------------------------------------------------------------ markers
    def _layout(self):
        if self.held:   # fixed targets: Y = y0, no structure unknowns
            b, d = self.st, self.dim
            self.node = np.arange(len(b.points))
            # axisymmetric: a ring's tie per radian (the transfer's forces are per radian)
            self.area = b.areas / (2 * math.pi) if self.axisymmetric else b.areas
            self.y0 = b.points.ravel().copy()
            self.P = sp.csr_matrix((len(b.points) * d, 0))
            self.k = np.repeat(self.kappa * self.area, d)
            self.e = np.repeat(self.eta * self.area, d)
            self.depth = np.ones(len(b.points) * d)
            return
        self._layout_rod()

    def _layout_rod(self):
        """Markers at the rod's nodes about ``marker_spacing`` apart along it (default h; every
        node where the elements are longer; the nodes themselves are h/2 apart by default), and
        in 3D at each of them across the width at that spacing (along the box axis that is
        neither the rod's axis nor its normal: a sheet); each marker with its share of the rod's
        length (2D) or surface (3D).

        Spacing h, not h/2 (docs/structures/marker_criteria.md): markers h/2 apart ask for more
        constraints than the IB_4 kernel resolves.  The mobility then has near-null modes (2D
        strip: 42 % of its eigenvalues below 1e-6 of the largest; 3D strip: more than half), and
        the coupled strip's frequency depends on the tie stiffness, a numerical parameter (3D,
        40 x 20 x 40: 21.6 Hz at the default, 26.6 Hz at 1/100 of it), where at spacing h it
        does not (29.38 and 29.37 Hz)."""
        st, rod, d = self.st, self.st.rod, self.dim
        nodes, ds = tied_nodes(rod.l0, self.marker_spacing or self.h)
        wn = chain_node_widths(st.widths)
        node, offs, area, depth, arm = [], [], [], [], []
        core = self.core
        if core is not None:        # the core's surface carries the root: no rod markers within it
            c0 = -np.asarray(core.offset, float)     # the centre in the (any) arm's plane coordinates
            keep = np.hypot(*(rod.X0[nodes] - c0).T) >= core.radius + 0.5 * (self.marker_spacing or self.h)
            nodes, ds = nodes[keep], ds[keep]
        frames = st.frames() if hasattr(st, "frames") else [(st.root, st.axis, st.normal, np.eye(d)[1] if d == 3
                                                                else np.zeros(d))]
        for k_arm, (root_k, _, _, e_w) in enumerate(frames):
            for i, dsi in zip(nodes, ds):
                if d == 2:
                    ws, a = [0.0], [dsi]
                else:
                    nw = max(1, math.ceil(wn[i] / (self.marker_spacing or self.h) - 1e-9))
                    ws = list((np.arange(nw) + 0.5) / nw * wn[i] - wn[i] / 2)
                    a = [dsi * wn[i] / nw] * nw
                for w, am in zip(ws, a):
                    node.append(i)
                    offs.append(root_k + w * e_w)
                    area.append(am)
                    depth.append(wn[i] if d == 2 else 1.0)   # the strip's span of the 2D slice's depth
                    arm.append(k_arm)
        n_rod_markers = len(node)
        e_w = frames[0][3]
        self.core_turns = core is not None and core.turns
        if core is not None:        # Y_m = root + (X + R(Theta) s_m) in the rod plane (+ s_w e_w)
            for s_m, a_m in zip(core.offsets, core.areas):   # with arms: Y_m = c + s_m + X e
                node.append(-1)
                offs.append(st.root + (s_m @ e_w) * e_w if self.core_turns else core.center + s_m)
                area.append(a_m)
                depth.append(core.span if d == 2 else 1.0)
                arm.append(-1)
            if self.core_turns:
                self.core_sa = core.offsets @ st.axis     # each point's reference components in the plane
                self.core_sn = core.offsets @ st.normal
        self.n_rod_markers = n_rod_markers
        m = len(node)
        self.node = np.array(node)
        self.marker_arm = np.array(arm)
        self.area = np.array(area)
        self.y0 = np.array(offs).ravel()
        n_arms = len(frames)
        n_struct = rod.ndof * n_arms
        ndof = n_struct + ((3 if self.core_turns else 1) if core is not None else 0)
        r, c, v = [], [], []
        for j, i in enumerate(self.node):       # Y_m = root_k + x axis_k + y normal_k (+ w e_w,k)
            if i >= 0:
                _, ax_k, nm_k, _ = frames[self.marker_arm[j]]
                base = rod.ndof * self.marker_arm[j] + 3 * i
                cols = ((base, ax_k), (base + 1, nm_k))
            elif self.core_turns:
                cols = ((n_struct, st.axis), (n_struct + 1, st.normal))
            else:
                cols = ((n_struct, core.axis),)
            for a in range(d):
                for col, vec in cols:
                    if vec[a] != 0.0:
                        r.append(j * d + a)
                        c.append(col)
                        v.append(vec[a])
        self.P = sp.csr_matrix((v, (r, c)), shape=(m * d, ndof))
        k = np.repeat(self.kappa * self.area, d)
        e = np.repeat(self.eta * self.area, d)
        self.k, self.e = k, e
        self.depth = np.repeat(np.array(depth), d)
        self.K_p = (self.P.T @ sp.diags(k * self.depth) @ self.P).tocsr()
        self.C_p = (self.P.T @ sp.diags(e * self.depth) @ self.P).tocsr()

    @property
    def n_markers(self) -> int:
        return len(self.node)

    def targets(self, q) -> np.ndarray:
        if self.held:
            return self.y0.reshape(-1, self.dim).copy()
        return self._Y(q).reshape(-1, self.dim)

    def _Y(self, q) -> np.ndarray:
        """All targets (flat): ``P q + y0``, and for a core's points their turned offsets."""
        Y = self.P @ q + self.y0
        if self.core is not None and self.core_turns:
            Y += self._core_turn(q[-1], 0)
        return Y

    def _core_turn(self, theta, order: int) -> np.ndarray:
        """The core points' turned offsets ``R(Theta) s`` in the rod plane (flat over all
        markers; zero on the rod's), or their first / second derivative in Theta (``order``)."""
        st, d = self.st, self.dim
        c, s_ = math.cos(theta), math.sin(theta)
        sa, sn = self.core_sa, self.core_sn
        if order == 0:
            ua, un = c * sa - s_ * sn, s_ * sa + c * sn
        elif order == 1:
            ua, un = -s_ * sa - c * sn, c * sa - s_ * sn
        else:
            ua, un = -c * sa + s_ * sn, -s_ * sa - c * sn
        out = np.zeros((self.n_markers, d))
        out[self.n_rod_markers:] = ua[:, None] * st.axis + un[:, None] * st.normal
        return out.ravel()

    def _core_load(self, X_tilde):
        """The core's ties' load on the structure at the step's end, ``q -> (J^T D G (Y(q) - X~),
        its Jacobian)``, ``J = dY/dq = P + j(Theta) e_Theta^T`` (the points turn with the core):

            K = P^T D G P + P^T D G j e^T + e j^T D G P + e e^T (j^T D G j + j' . w),
            w = D G (Y(q) - X~),   j' = d^2 Y / dTheta^2      (e: the pitch's unit vector)

        exact Newton for any pitch; ``P^T D G P`` is the coupling's ``K_imp``."""
        G, K_imp, P, D = self.G, self.K_imp, self.P, self.depth
        n = P.shape[1]
        it = n - 1

        def load(q):
            th = q[-1]
            j, jj = self._core_turn(th, 1), self._core_turn(th, 2)
            w = D * (G @ (self._Y(q) - X_tilde))
            f = P.T @ w
            f[it] += j @ w
            Gj = G @ j
            col = P.T @ (D * Gj)
            row = P.T @ (G @ (D * j))
            corner = (D * j) @ Gj + jj @ w
            idx = np.arange(n)
            extra = sp.csr_matrix((np.concatenate([col, row, [corner]]),
                                   (np.concatenate([idx, np.full(n, it), [it]]),
                                    np.concatenate([np.full(n, it), idx, [it]]))), shape=(n, n))
            return f, K_imp + extra

        return load

    def core_fluid_load(self) -> np.ndarray:
        """The fluid's force (along the rod's reference axis and normal) and moment about the
        centre on the core, from its ties at the step's end: the core rows of ``-J^T D F``."""
        if self.core is None:
            return np.zeros(3)
        q = self.ga.q
        w = self.depth * self.F.ravel()
        w[: self.n_rod_markers * self.dim] = 0.0
        if not self.core_turns:             # arms: the force along the core's axis only
            return np.array([-float((self.P.T @ w)[-1]), 0.0, 0.0])
        f = -(self.P.T @ w)[-3:]
        f[2] = -(self._core_turn(q[-1], 1) @ w)
        return f

    def _tie_force(self, q, v, X, U) -> np.ndarray:
        Y = self.P @ q + self.y0
        V = self.P @ v
        return (self.k * (Y - X.ravel()) + self.e * (V - U.ravel())).reshape(-1, self.dim)

    # ------------------------------------------------------------------ the fluid's response
    def _spread(self, F, X, drive: bool = False):
        self.f.fill(0.0)
        self.transfer.spread(np.ascontiguousarray(F, dtype=self.f.dtype), X, self.f)
        if self._mean_all:
            for a in range(self.dim):                   # remove the box mean (k = 0 mode)
                self.f[a] -= self.f[a].mean()
        elif self.remove_mean:                          # along the projector's directions only
            means = [float(self.f[b].mean()) for b in range(self.dim)]
            for a in range(self.dim):
                self.f[a] -= sum(self.mean_projector[a, b] * means[b] for b in range(self.dim))
        if drive and self.f_drive is not None:
            self.f += self.f_drive
        return self.f

    def mobility(self, X, dt) -> np.ndarray:
        """``Mob[(i, a), (j, b)]``: the velocity of marker i along a per unit force on marker j
        along b, through one linear Stokes step (``J B (S - <S>)``) at the positions X, from
        the grid's Green's tensor (:mod:`ibfsi.coupling.mobility`; computed once per dt)."""
        from . import mobility as green

        if self.axisymmetric:      # not shift-invariant in r: column by column
            return self.mobility_columns(X, dt)
        fl = self.fluid
        if self._green_dt != dt:
            self._green = green.green_tensor(fl.fourier, self.grid, fl.rho / dt, fl.mu,
                                             self.mean_projector if not self._mean_all else True,
                                             self.f.dtype)
            self._green_dt = dt
        return green.mobility(X, self._green, self.grid, self.transfer.kernel)

    def mobility_columns(self, X, dt) -> np.ndarray:
        """The same matrix column by column (spread each unit force, solve, interpolate): the
        reference that :meth:`mobility` is tested against (``n d`` FFT solves)."""
        n = X.shape[0] * self.dim
        mob = np.zeros((n, n))
        e = np.zeros_like(X)
        for col in range(n):
            e.fill(0.0)
            e.flat[col] = 1.0
            mob[:, col] = self.fluid_response(e, X, dt).ravel()
        return 0.5 * (mob + mob.T)                       # symmetric up to round-off (S = J^T)

    def _coupling_matrix(self, X, dt):
        """G and the structure's tie stiffness P^T D G P, from the mobility at the positions of
        its last computation (refreshed once the markers have moved mobility_refresh h)."""
        pending = getattr(self, "_mob_at", None)
        if pending is not None:          # resumed: first the mobility the checkpoint used
            self._mob_at = None
            self._compute_coupling(pending, dt)
        if self.X_mob is None or np.max(np.abs(X - self.X_mob)) > self.mobility_refresh * self.h:
            self._compute_coupling(X, dt)
        return self.G, self.K_imp

    def ties_matrix(self, mob: np.ndarray, dt: float) -> np.ndarray:
        """``A = 1/k + dt/2 (Mob + eps I)``, ``eps = mobility_floor * max eig(Mob)``: the matrix
        whose inverse is G (module docstring), a new array (no full-size temporaries)."""
        self._mob_lmax = largest_eigenvalue(mob)
        eps = self.mobility_floor * self._mob_lmax
        A = mob * (0.5 * dt)
        A.flat[:: len(A) + 1] += 1.0 / self.k + 0.5 * dt * eps
        return A

    def _compute_coupling(self, X, dt):
        mob = self.mob = self.mobility(X, dt)
        A = self.ties_matrix(mob, dt)
        # a held body's markers never move, so its G is set up once and applied every step: the
        # explicit inverse; a moving structure's is refreshed every few steps: the factor (SPDSolve)
        self.G = spd_inverse(A, overwrite=True) if self.held else SPDSolve(A)   # in A's own storage
        DP = sp.diags(self.depth) @ self.P if self.P is not None else None
        self.K_imp = None if self.held or self.P is None else sp.csr_matrix(DP.T @ (self.G @ self.P.toarray()))
        self.X_mob = X.copy()
        self._mob_dt = dt
        self.mobility_updates += 1

    def _free_velocity(self, state, dt):
        """u_free: the fluid step from this state with no force (on a copy of the state)."""
        st = self._scratch_state
        if st is None:
            st = self._scratch_state = self.fluid.new_state()
        st.u[...] = state.u
        st.n_old[...] = state.n_old
        st.has_n_old = state.has_n_old
        self.fluid.step(st, dt, self.f_drive, False)
        return st.u

    def body_velocity(self, t: float) -> np.ndarray:
        """A moving held body's velocity at time t: ``V_final`` ramped up from rest over
        ``velocity_ramp`` seconds by a half cosine (module docstring)."""
        T = self.velocity_ramp
        if T <= 0.0 or t >= T:
            return self.V_final.copy()
        return self.V_final * 0.5 * (1.0 - math.cos(math.pi * t / T))

    def _frame_velocity(self, t: float) -> None:
        self.V = self.body_velocity(t)

    def _step_implicit(self, state, dt, want_pressure):
        ga, tr = self.ga, self.transfer
        U0 = tr.interpolate(state.u, self.X)
        X_half = self.X + 0.5 * dt * (U0 - self.V)          # V: a moving held body's frame
        u_free = self._free_velocity(state, dt)
        self.u_mid[...] = state.u
        self.u_mid += u_free
        self.u_mid *= 0.5
        X_tilde = self.X + dt * (tr.interpolate(self.u_mid, X_half) - self.V)
        G, K_imp = self._coupling_matrix(X_half, dt)
        if self.held:
            self.F = (G @ (self.y0 - X_tilde.ravel())).reshape(-1, self.dim)
            c = 0.0
        else:
            c = self._solve_ties(X_tilde.ravel(), X_half, dt)
        X_fluid = self._fluid_step(state, dt, want_pressure, X_half)
        # the markers end where the solve put them, ``X~ + dt/2 Mob F + c`` (the stale mobility's
        # prediction corrected by the fluid's own response, _solve_ties), so Y - X = F / k + dt/2
        # eps F exactly; the slip is how far the fluid itself carried them elsewhere (what is left
        # of the correction's iteration)
        X_new = X_tilde + (0.5 * dt * (self.mob @ self.F.ravel()) + c).reshape(-1, self.dim)
        self.slip = float(np.max(np.linalg.norm(X_new - X_fluid, axis=1))) / self.h
        self._end_step(X_new)

    def _solve_ties(self, X_tilde, X_half, dt) -> np.ndarray:
        """The structure's step with its ties, ``F = G (Y(q^{n+1}) - X~ - c)``, and ``c``, the
        part of the fluid's response to F that the (possibly stale) mobility misses:

            c = dt/2 (Mob_now - Mob) F,    Mob_now F = J B (S F - <S F>) at X^{n+1/2},

        found by fixed-point iteration: c_0 = 0 (the bare scheme of the module docstring), then
        the structure re-solved from the step's start with ``X~ + c_m``, ``c_{m+1}`` from one
        Stokes solve of its force (:meth:`fluid_response`), until ``|c_{m+1} - c_m| <=
        mobility_tolerance * dt/2 eps |F|`` (2-norms over all markers; default 0.5: what is
        left of the mismatch is half the floor's own share of the markers' motion).  The solve
        is then the monolithic one with the current mobility, ``(1/k + dt/2 (Mob_now + eps)) F
        = Y - X~`` (the projection system of Taira & Colonius 2007, regularised by the penalty
        and the floor), whatever the age of Mob: a Richardson iteration preconditioned by the
        old ``G`` (Saad 2003, *Iterative Methods for Sparse Linear Systems*, sec. 4.1), which
        contracts by ``||G dt/2 (Mob_now - Mob)||``, a few per cent along the top of the
        spectrum at the default refresh (the fish below: 0-3 corrections a step, mostly 1-2).  Where it
        does not contract (``|c_{m+1} - c_m| >= |c_m - c_{m-1}|``: a mobility so old that in
        some direction its error exceeds ``Mob + eps`` itself), or has not converged after
        ``mobility_max_iter`` corrections, the mobility is recomputed at ``X^{n+1/2}`` and the
        step solved with it (c = 0); ``tie_iterations`` is then -1.  A step whose mobility was
        just computed at ``X^{n+1/2}`` (a refresh) skips the check: there ``Mob_now = Mob`` and
        c = 0 by construction, so the result is the same and one Stokes solve is saved.

        Why: the ties hold the markers' positions at the step's end, which the fluid (Crank-
        Nicolson, undamped at high frequency) reaches with the trapezoidal rule.  A marker whose
        velocity w differs from its structure's by e is answered by the force that moves it by
        -dt e more than the free flow, and the fluid answers that force with Mob_now where the
        ties assumed Mob + eps: for a structure much heavier than the fluid it drags (which then
        moves smoothly), ``e^{n+1} = (1 - 2 Mob_now / (Mob + eps)) e^n``, a period-2 dt mode that
        is damped (|.| < 1) only while ``Mob_now < Mob + eps``.  Without the correction that
        fails wherever the markers' mobility grows as they move from where it was computed: with
        a light structure the generalised-alpha damping of the structure still absorbs it (the
        rod across the fluid, a core's translation), but a sphere's rigid rotation is the
        mobility's top eigenvector (tangential shell flow: the fluid's least resistance, where
        the floor is 0.1 % of it) and a core turning in pitch outweighs the fluid it drags: the
        tethered fish's spherical head (a = 8.16 mm, I - I_fluid = 5.8e-7 kg m^2 against the
        4.0e-7 its ties' fluid carries, ``dt (j.j)^2 / j.Mob j``) diverged at 3 Hz drive, dt =
        10 ms, its fluid and rod moments alternating step by step and growing 1-3 % a step,
        with the measured ``F.(Mob_now - Mob) F / F.Mob F`` between -2 % and +10 % between
        refreshes, above the floor's 0.1 % in half the steps (the Green's tensor itself
        matched the fluid step to 1e-13); with the mobility recomputed
        every step, or with c, the alternation decays.  Each iteration is one structure solve
        and one FFT pair."""
        from ..structure.integrator import NewtonDiverged

        snap = self._structure_snapshot()

        def solve(c, restore):
            if restore:                              # back to the step's start
                self._structure_restore(snap)
            return self._structure_solve(X_tilde + c, dt)

        c = np.zeros_like(X_tilde)
        self.tie_iterations = 0
        F = solve(c, False)
        if self.mobility_tolerance <= 0.0:          # the bare scheme (the mobility as it is)
            return c
        if self.X_mob is not None and self._mob_dt == dt and np.array_equal(self.X_mob, X_half):
            return c                                 # Mob computed at X^{n+1/2} this step: c = 0
        eps = self.mobility_floor * self._mob_lmax
        last = math.inf
        for m in range(1, self.mobility_max_iter + 1):
            c_new = 0.5 * dt * (self.fluid_response(self.F, X_half, dt).ravel() - self.mob @ F)
            change = float(np.linalg.norm(c_new - c))
            if change <= self.mobility_tolerance * 0.5 * dt * eps * float(np.linalg.norm(F)):
                return c
            if not change < last or m == self.mobility_max_iter:
                break                                # not contracting: Mob too old to precondition
            last, c = change, c_new
            try:
                F = solve(c, True)
            except NewtonDiverged:                   # a correction too large for the structure
                break
            if not np.all(np.isfinite(F)):
                break
            self.tie_iterations = m
        # the current mobility (then c = 0 to round-off): the refresh the iteration stood in for
        self._compute_coupling(X_half, dt)
        solve(np.zeros_like(X_tilde), True)
        self.tie_iterations = -1
        return np.zeros_like(X_tilde)

    # the structure's side of the tie solve (a subclass with another structure overrides these)
    def _structure_snapshot(self):
        ga = self.ga
        return (ga.q.copy(), ga.v.copy(), ga.a.copy(), ga.f_int.copy(), ga.t)

    def _structure_restore(self, snap) -> None:
        ga = self.ga
        ga.q, ga.v, ga.a, ga.f_int = (x.copy() for x in snap[:4])
        ga.t = snap[4]

    def _structure_solve(self, Xt, dt) -> np.ndarray:
        """One structure step with the ties ``F = G (Y(q^{n+1}) - Xt)`` at its end; sets and
        returns F (flat)."""
        ga = self.ga
        if self.core is not None and self.core_turns:
            ga.set_load(self._core_load(Xt))
            ga.step(dt)
            F = self.G @ (self._Y(ga.q) - Xt)
        else:
            r = self.P.T @ (self.depth * (self.G @ (Xt - self.y0)))
            ga.set_penalty(self.K_imp, sp.csr_matrix(self.K_imp.shape), r, at_end=True)
            ga.step(dt)
            F = self.G @ (self.P @ ga.q + self.y0 - Xt)
        self.F = F.reshape(-1, self.dim)
        return F

    def fluid_response(self, F, X, dt) -> np.ndarray:
        """``Mob_now F``: the markers' velocity (at X) from the linear Stokes step of the force F
        spread at X (its box mean removed as the coupling removes it), one FFT pair: the product
        with the current mobility, as :meth:`mobility_columns` forms its columns."""
        fl = self.fluid
        fs = fl.fourier
        f = self._spread(np.asarray(F, float).reshape(-1, self.dim), X)
        if hasattr(fl, "linear_response"):          # axisymmetric: with the held flux, if any
            u = fl.linear_response(f, fl.rho / dt)
        else:
            sh, _ = fs.stokes_solve(fs.forward(f), fl.rho / dt, fl.mu)
            u = fs.inverse(sh)
        return self.transfer.interpolate(np.ascontiguousarray(u, dtype=self.f.dtype), X)

    def _fluid_step(self, state, dt, want_pressure, X_half) -> np.ndarray:
        """Spread the ties' force ``self.F`` at X_half, step the fluid with it, and return where
        the fluid carries the markers: ``X^n + dt J(X_half) (u^n + u^{n+1}) / 2``."""
        self._spread(self.F, X_half, drive=True)
        self.u_mid[...] = state.u
        self.fluid.step(state, dt, self.f, want_pressure)
        self.u_mid += state.u
        self.u_mid *= 0.5
        return self.X + dt * (self.transfer.interpolate(self.u_mid, X_half) - self.V)

    def _end_step(self, X_new) -> None:
        self.X = X_new
        ga = self.ga
        self.gap = float(np.max(np.linalg.norm(self.targets(getattr(ga, "q", None)) - self.X, axis=1))) / self.h

    # ------------------------------------------------------------------ the step
    def step(self, state, t: float, dt: float, want_pressure: bool = False):
        if abs(dt - self.dt_built) > 1e-12 * dt:
            raise ValueError("the penalty coupling was built for another time step")
        if self.scheme == "implicit":
            self._frame_velocity(t + 0.5 * dt)
            return self._step_implicit(state, dt, want_pressure)
        ga, tr = self.ga, self.transfer
        U0 = tr.interpolate(state.u, self.X)
        X_half = self.X + 0.5 * dt * U0
        r = self.P.T @ (self.depth * (self.k * (X_half.ravel() - self.y0) + self.e * U0.ravel()))
        q0, v0 = ga.q.copy(), ga.v.copy()
        ga.set_penalty(self.K_p, self.C_p, r)
        ga.step(dt)
        af = ga.af
        self.F = (1 - af) * self._tie_force(ga.q, ga.v, X_half, U0) + af * self._tie_force(q0, v0, X_half, U0)
        self._end_step(self._fluid_step(state, dt, want_pressure, X_half))

    # ------------------------------------------------------------------ outputs
    def box_positions(self) -> np.ndarray:
        """The rod's nodes in the box (with arms: every arm's, arm after arm)."""
        if self.held:
            return self.X.copy()
        return np.concatenate([self._arm_box(k)[0] for k in range(self._n_arms())])

    def _n_arms(self) -> int:
        return getattr(self.st, "n_arms", 1)

    def _arm_box(self, k: int):
        """Arm k's nodes and their velocities in the box."""
        st, n = self.st, self.st.rod.ndof
        root, axis, normal, _ = st.frames()[k] if hasattr(st, "frames") else (st.root, st.axis, st.normal, None)
        q, vr = self.ga.q[k * n:(k + 1) * n], self.ga.v[k * n:(k + 1) * n]
        x = root + q[0::3, None] * axis + q[1::3, None] * normal
        v = vr[0::3, None] * axis + vr[1::3, None] * normal
        return x, v

    def to_meshio(self):
        """The rod's centreline in the box (VTU line cells; with arms, each arm's), with its
        velocity and the clamp marked (ParaView)."""
        import meshio

        if self.held:   # the surface points (vertices) with their tie forces
            pts = np.zeros((len(self.X), 3))
            pts[:, :self.dim] = self.X
            F = np.zeros((len(self.X), 3))
            F[:, :self.dim] = self.F
            return meshio.Mesh(pts, [("vertex", np.arange(len(pts))[:, None])], point_data={"force": F})
        if self._n_arms() == 1:
            x = self.box_positions()
            vr = self.ga.v[: self.st.rod.ndof]
            V2 = np.stack([vr[0::3], vr[1::3]], axis=1)
            v = V2[:, :1] * self.st.axis + V2[:, 1:2] * self.st.normal
            elements, segment = self.st.rod.elements, self.st.element_segment
        else:
            xv = [self._arm_box(k) for k in range(self._n_arms())]
            x = np.concatenate([a for a, _ in xv])
            v = np.concatenate([b for _, b in xv])
            nn = self.st.rod.n
            elements = np.concatenate([self.st.rod.elements + k * nn for k in range(self._n_arms())])
            segment = np.tile(self.st.element_segment, self._n_arms())
        pts = np.zeros((len(x), 3))
        pts[:, :self.dim] = x
        vel = np.zeros((len(x), 3))
        vel[:, :self.dim] = v
        return meshio.Mesh(pts, [("line", elements)], point_data={"velocity": vel},
                           cell_data={"segment": [segment.astype(np.int32)]})

    # ------------------------------------------------------------------ state
    def state_arrays(self) -> dict:
        ga = self.ga
        if self.held:
            mob = self.X_mob.copy() if self.X_mob is not None else np.full_like(self.X, np.nan)
            return {"markers": self.X.copy(), "markers_mobility": mob, "F": self.F.copy()}
        out = {"q": ga.q.copy(), "v": ga.v.copy(), "a": ga.a.copy(), "f_int": ga.f_int.copy(),
               "markers": self.X.copy(), "t": np.array(ga.t)}
        # where the mobility was last computed (NaN: not yet), for a bitwise resume
        out["markers_mobility"] = self.X_mob.copy() if self.X_mob is not None else np.full_like(self.X, np.nan)
        return out

    def load_state_arrays(self, arrays: dict):
        ga = self.ga
        if self.held:
            self.X = np.array(arrays["markers"], float)
            self.F = np.array(arrays["F"], float)
            xm = np.array(arrays["markers_mobility"], float)
            self.X_mob, self._mob_at = None, (None if np.isnan(xm).all() else xm)
            return
        ga.q, ga.v, ga.a, ga.f_int = (np.array(arrays[k], float) for k in ("q", "v", "a", "f_int"))
        ga.t = float(arrays["t"])
        self.X = np.array(arrays["markers"], float)
        self.X_mob = None
        xm = np.array(arrays["markers_mobility"], float)
        self._mob_at = None if np.isnan(xm).all() else xm
