"""Time stepping of the spatial rod (:mod:`ibfsi.structure.spatial_rod`) in vacuum: generalised-
alpha on the Lie group (step 2 towards ``core_freedom = "free"``; docs/structures/free_core.md).

**Inertia.** Translations: the consistent linear mass of each element, ``rho A l0 / 6 [[2, 1],
[1, 2]]`` per direction (constant).  Rotations: each element's rotary inertia per length in its
material frame, ``rho J = diag(rho I_1, rho I_2, rho I_3)`` (torsion, about d2, about d3; for a
strip ``rho (b t^3 + t b^3) / 12``, ``rho t b^3 / 12``, ``rho b t^3 / 12``), lumped half on each
end node, so node i's inertia ``J_i`` is constant in its own frame and its equation is Euler's,

    J_i Omega_i' + Omega_i x J_i Omega_i + R_i^T dU/dtheta_i = R_i^T m_i,

with ``Omega_i`` the body angular velocity (``R_i' = R_i [Omega_i]_x``); the positions obey
``M x'' + dU/dx = f``.  With this mass the rod's linear momentum ``sum M v`` and angular momentum
``sum x_i x (M v)_i + R_i J_i Omega_i`` are invariants of the exact motion in vacuum.

**Scheme** (Arnold & Bruls 2007, Multibody Syst. Dyn. 18:185; Bruls, Cardona & Arnold 2012,
Mech. Mach. Theory 48:121): with v = (x', Omega), its derivative v' and the pseudo-acceleration a,

    q_{n+1} = q_n o exp(h v_n + h^2 (1/2 - beta) a_n + h^2 beta a_{n+1})
    v_{n+1} = v_n + h (1 - gamma) a_n + h gamma a_{n+1}
    (1 - alpha_m) a_{n+1} + alpha_m a_n = (1 - alpha_f) v'_{n+1} + alpha_f v'_n

and the equations of motion at t_{n+1} exactly; ``q o exp(w)`` adds the position part and
composes the triads on the right, ``R exp([w]_x)``.  ``alpha_m = (2 rho_inf - 1) / (rho_inf +
1)``, ``alpha_f = rho_inf / (rho_inf + 1)``, ``gamma = 1/2 + alpha_f - alpha_m``, ``beta =
(gamma + 1/2)^2 / 4``: second order, ``rho_inf`` the spectral radius at infinite frequency
(1: no numerical dissipation).  Newton on ``v'_{n+1}`` with the matrix
``M + gamma' C + beta' K T(h Delta q)``, ``c = (1 - alpha_f) / (1 - alpha_m)``, ``gamma' = h gamma
c``, ``beta' = h^2 beta c``, C the gyroscopic term's derivative ``[Omega]_x J - [J Omega]_x``, K
the body-frame tangent and T the right Jacobian of the rotation increment.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .spatial_rod import SpatialRod, exp_so3, hat, left_jacobian


class SpatialRodDynamics:
    """A :class:`SpatialRod` with mass, stepped in vacuum.  ``rhoA`` (per element or scalar),
    ``rhoJ`` (per element, (ne, 3), or (3,)): mass and rotary inertia per length in the material
    frame; ``fixed_nodes``: nodes held (position and triad; a clamp); ``rho_inf`` as above."""

    def __init__(self, rod: SpatialRod, rhoA, rhoJ, fixed_nodes=(0,), rho_inf: float = 0.8,
                 tol: float = 1e-10, max_iter: int = 25):
        if not 0.0 <= rho_inf <= 1.0:
            raise ValueError(f"rho_inf must be in [0, 1], got {rho_inf}")
        self.rod, n, ne = rod, rod.n, rod.n - 1
        rhoA = np.broadcast_to(np.asarray(rhoA, float), (ne,))
        rhoJ = np.broadcast_to(np.asarray(rhoJ, float), (ne, 3))
        m = rhoA * rod.l0 / 6.0
        rows, cols, vals = [], [], []
        for e in range(ne):
            for a, b, w in ((e, e, 2), (e + 1, e + 1, 2), (e, e + 1, 1), (e + 1, e, 1)):
                rows.append(a)
                cols.append(b)
                vals.append(w * m[e])
        Mn = sp.coo_matrix((vals, (rows, cols)), shape=(n, n)).tocsr()
        self.M_nodes = Mn                                           # per direction
        self.J = np.zeros((n, 3))                                   # nodal body inertia (diagonal)
        self.J[:-1] += 0.5 * rhoJ * rod.l0[:, None]
        self.J[1:] += 0.5 * rhoJ * rod.l0[:, None]
        Mx = sp.kron(Mn, sp.eye(3))
        # the 6 n x 6 n mass in node-major order (x_i, Theta_i)
        P = self._permutation(n)
        self.M = (P.T @ sp.block_diag([Mx, sp.diags(self.J.ravel())]) @ P).tocsr()
        self.fixed = np.concatenate([6 * k + np.arange(6) for k in fixed_nodes]).astype(int) \
            if len(fixed_nodes) else np.zeros(0, int)
        self.free = np.setdiff1d(np.arange(6 * n), self.fixed)
        am = (2 * rho_inf - 1) / (rho_inf + 1)
        af = rho_inf / (rho_inf + 1)
        self.alpha_m, self.alpha_f = am, af
        self.gamma = 0.5 + af - am
        self.beta = 0.25 * (self.gamma + 0.5) ** 2
        self.tol, self.max_iter = tol, max_iter
        self.v = np.zeros(6 * n)
        self.vd = np.zeros(6 * n)
        self.a = np.zeros(6 * n)
        self.t = 0.0
        self.newton_iterations = 0

    @staticmethod
    def _permutation(n: int) -> sp.csr_matrix:
        """From node-major (x_i, Theta_i) to (all x, all Theta): ``P q``."""
        idx = np.concatenate([6 * np.arange(n)[:, None] + np.arange(3),
                              6 * np.arange(n)[:, None] + 3 + np.arange(3)]).ravel()
        return sp.coo_matrix((np.ones(6 * n), (np.arange(6 * n), idx)), shape=(6 * n, 6 * n)).tocsr()

    # ------------------------------------------------------------------ the equations
    def _omega(self, v):
        return v.reshape(-1, 6)[:, 3:]

    def residual(self, vd, v, f_ext=None) -> np.ndarray:
        """``M v' + gyro(v) + dU/dq - f`` (body-frame rotations) at the rod's state."""
        r = self.M @ vd + self.rod.internal_force(body=True)
        W = self._omega(v)
        r.reshape(-1, 6)[:, 3:] += np.cross(W, self.J * W)
        if f_ext is not None:
            r -= self._body_load(f_ext)
        return r

    def _body_load(self, f):
        """External forces (spatial) and moments (spatial, turned into each node's frame)."""
        f = np.asarray(f, float).reshape(-1, 6).copy()
        f[:, 3:] = np.einsum("nki,nk->ni", self.rod.R, f[:, 3:])
        return f.ravel()

    def _gyro_jacobian(self, v) -> sp.csr_matrix:
        W = self._omega(v)
        blocks = hat(W) * self.J[:, None, :] - hat(self.J * W)     # [W] J - [J W]
        n = self.rod.n
        base = 6 * np.arange(n)[:, None, None] + 3
        rows = np.broadcast_to(base + np.arange(3)[None, :, None], (n, 3, 3))
        cols = np.broadcast_to(base + np.arange(3)[None, None, :], (n, 3, 3))
        return sp.coo_matrix((blocks.ravel(), (rows.ravel(), cols.ravel())), shape=(6 * n, 6 * n)).tocsr()

    def _round_off_floor(self) -> float:
        """The internal forces' round-off, ``10 eps EA`` (a rod near the origin)."""
        return 10 * np.finfo(float).eps * float(np.max(self.rod.Cg))

    # ------------------------------------------------------------------ stepping
    def start(self, f_ext=None) -> None:
        """The consistent initial v' (the equations of motion at t = 0) and a_0 = v'_0."""
        r = self.residual(np.zeros_like(self.vd), self.v, f_ext)
        Mf = self.M[self.free][:, self.free]
        self.vd = np.zeros_like(self.vd)
        self.vd[self.free] = -spla.spsolve(Mf.tocsc(), r[self.free])
        self.a = self.vd.copy()

    def step(self, h: float, f_ext=None) -> None:
        rod = self.rod
        x0, R0 = rod.x.copy(), rod.R.copy()
        am, af, g, b = self.alpha_m, self.alpha_f, self.gamma, self.beta
        c = (1 - af) / (1 - am)
        vd = np.zeros_like(self.vd)
        a = (af * self.vd - am * self.a) / (1 - am)
        length = float(np.sum(rod.l0))
        for it in range(self.max_iter + 1):
            a_new = a + c * vd
            v_new = self.v + h * (1 - g) * self.a + h * g * a_new
            dq = h * self.v + h * h * ((0.5 - b) * self.a + b * a_new)
            rod.x, rod.R = x0, R0
            rod.update(dq, body=True)
            r = self.residual(vd, v_new, f_ext)
            rf = r[self.free]
            scale = max(float(np.max(np.abs(rod.internal_force(body=True)[self.free]))),
                        float(np.max(np.abs((self.M @ vd)[self.free]))), 1e-300)
            floor = self._round_off_floor()
            if np.max(np.abs(rf)) <= self.tol * scale + floor:
                break
            if it == self.max_iter:
                rod.x, rod.R = x0, R0          # the state as it was before the step
                raise RuntimeError(f"spatial rod dynamics: Newton did not converge at t = {self.t + h:g} "
                                   f"(residual {np.max(np.abs(rf)):.3e} of {scale:.3e})")
            K = rod.tangent(body=True)
            T = np.tile(np.eye(6), (rod.n, 1, 1))
            T[:, 3:, 3:] = left_jacobian(-dq.reshape(-1, 6)[:, 3:])   # the right Jacobian
            Tm = sp.block_diag(list(T), format="csr")
            S = self.M + h * g * c * self._gyro_jacobian(v_new) + h * h * b * c * (K @ Tm)
            d = spla.spsolve(S[self.free][:, self.free].tocsc(), -rf)
            vd[self.free] += d
            self.newton_iterations += 1
            step_size = h * h * b * c * np.abs(d).reshape(-1) if d.size else np.zeros(1)
            if float(np.max(step_size)) <= 1e-14 * max(1.0, length):
                a_new = a + c * vd
                v_new = self.v + h * (1 - g) * self.a + h * g * a_new
                dq = h * self.v + h * h * ((0.5 - b) * self.a + b * a_new)
                rod.x, rod.R = x0, R0
                rod.update(dq, body=True)
                break
        self.vd, self.a, self.v = vd, a_new, v_new
        self.t += h

    # ------------------------------------------------------------------ invariants
    def kinetic_energy(self) -> float:
        v = self.v.reshape(-1, 6)
        vx = v[:, :3]
        return 0.5 * float(np.sum(vx * (self.M_nodes @ vx))) + 0.5 * float(np.sum(self.J * v[:, 3:] ** 2))

    def energy(self) -> float:
        return self.kinetic_energy() + self.rod.strain_energy()

    def linear_momentum(self) -> np.ndarray:
        vx = self.v.reshape(-1, 6)[:, :3]
        return (self.M_nodes @ vx).sum(axis=0)

    def angular_momentum(self) -> np.ndarray:
        """``sum_i x_i x (M v)_i + R_i J_i Omega_i`` about the origin."""
        v = self.v.reshape(-1, 6)
        p = self.M_nodes @ v[:, :3]
        spin = np.einsum("nij,nj->ni", self.rod.R, self.J * v[:, 3:])
        return np.cross(self.rod.x, p).sum(axis=0) + spin.sum(axis=0)


class CoredSpatialRodDynamics(SpatialRodDynamics):
    """A rigid core with six dofs carrying the rod, its node 0 clamped to the core (step 3
    towards ``core_freedom = "free"``), in vacuum.

    The core: mass ``m``, inertia ``J_c`` (3 x 3, its own frame), position ``X`` and triad
    ``R_c``; its equations ``m X'' = F + f_0`` and Euler's ``J_c Omega_c' + Omega_c x J_c Omega_c
    = M + m_0`` with the rod's root loads.  The clamp: ``x_0 = X + R_c o`` and ``R_0 = R_c D``
    (the root's offset ``o`` and relative triad ``D`` in the core's frame, fixed), so
    ``v_0 = L_0 (X', Omega_c)``, ``L_0 = [[I, -R_c [o]_x], [0, D^T]]``, and ``v_0' = L_0 (X'',
    Omega_c') + (R_c Omega_c x (Omega_c x o), 0)``.  The unknowns are the core's six and the rod's
    other nodes; the residual is ``L^T`` of the rod's plus the core's own (the slave eliminated:
    the constraint's multiplier never appears), the iteration matrix ``L^T S L`` plus the core's.
    The scheme is the parent's on the reduced unknowns; the root's state is set from the core's
    after every update (exact for any rotation)."""

    def __init__(self, rod: SpatialRod, rhoA, rhoJ, core_mass: float, core_inertia, core_center,
                 rho_inf: float = 0.8, tol: float = 1e-10, max_iter: int = 25):
        super().__init__(rod, rhoA, rhoJ, fixed_nodes=(), rho_inf=rho_inf, tol=tol, max_iter=max_iter)
        n = rod.n
        self.m = float(core_mass)
        self.Jc = np.array(core_inertia, float).reshape(3, 3)
        self.X = np.array(core_center, float)
        self.Rc = np.eye(3)
        self.o = rod.x[0] - self.X                  # the root's offset in the core's frame (R_c = I)
        self.D = rod.R[0].copy()                    # the root's triad relative to the core's
        self.nz = 6 * n                             # core (6) + nodes 1..n-1 (6 each)
        self.free = np.arange(self.nz)
        self.vz = np.zeros(self.nz)
        self.vdz = np.zeros(self.nz)
        self.az = np.zeros(self.nz)
        self.core_force = np.zeros(3)   # a constant force on the core's centre (box frame), N
        self.load = None           # set_load: the ties' load on the bodies at the step's end
        self.actuation = None      # a RodActuation: the rod's active resultants at time t

    def _round_off_floor(self) -> float:
        """The internal forces' round-off where the rod sits in a box: ``10 eps EA`` times the
        relative round-off of an element's chord, ``1 + |x|_max / l0_min`` (positions stored in
        the box's coordinates lose digits in their differences: 2.5e-9 N on a 30 mm brass strip
        at 5 cm from the origin, where the vacuum tests near it saw 1e-10)."""
        rod = self.rod
        chord = 1.0 + float(np.max(np.abs(rod.x))) / float(np.min(rod.l0))
        return 10 * np.finfo(float).eps * float(np.max(rod.Cg)) * chord

    # the map from the reduced unknowns to the rod's nodes
    def _L(self) -> sp.csr_matrix:
        n = self.rod.n
        L0 = np.zeros((6, 6))
        L0[:3, :3] = np.eye(3)
        L0[:3, 3:] = -self.Rc @ hat(self.o)
        L0[3:, 3:] = self.D.T
        return sp.block_diag([L0, sp.eye(6 * (n - 1))], format="csr")

    def _full(self, z, accel: bool = False):
        f = self._L() @ z
        if accel:
            W = self.vz[3:6]
            f[:3] += self.Rc @ np.cross(W, np.cross(W, self.o))
        return f

    def _set_root(self):
        self.rod.x = self.rod.x.copy()
        self.rod.R = self.rod.R.copy()
        self.rod.x[0] = self.X + self.Rc @ self.o
        self.rod.R[0] = self.Rc @ self.D

    def _residual_z(self, vdz, vz, load=None):
        """The reduced residual: ``L^T`` of the rod's, the core's own, and a load on the bodies
        (nodes 0 .. n-1, then the core; body-frame moments) mapped the same way."""
        self.vz = vz                                 # (the accel map reads the core's Omega)
        r_full = self.residual(self._full(vdz, accel=True), self._full(vz))
        if load is not None:
            r_full = r_full + load[:-1].ravel()
        r = self._L().T @ r_full
        W = vz[3:6]
        r[:3] += self.m * vdz[:3] - self.core_force
        r[3:6] += self.Jc @ vdz[3:6] + np.cross(W, self.Jc @ W)
        if load is not None:
            r[:6] += load[-1]
        return r

    def _L_ext(self) -> sp.csr_matrix:
        """From the reduced unknowns to every body's (the rod's nodes, then the core's six)."""
        core = sp.hstack([sp.eye(6), sp.csr_matrix((6, self.nz - 6))])
        return sp.vstack([self._L(), core], format="csr")

    # ------------------------------------------------------------------ loads and drive
    def set_load(self, load) -> None:
        """``load(self) -> (f, K)``: a configuration-dependent load on the bodies at the step's
        end, added to the residual as a restoring force (the penalty ties' ``J^T D G (Y - X~)``,
        ibfsi.structure.frame_markers), ``f`` (n + 1, 6) with body-frame moments and ``K()``,
        called only where a Newton matrix is built (not on the converged iterate), its derivative
        along the body-frame update (6 (n + 1) square); None: none.  The iteration
        matrix is Newton's up to the slave root's second-order terms (its position row takes
        ``-R_c [o]_x`` without the core's right Jacobian; the derivatives of ``L(R_c)`` and of
        the centripetal term are left out): 3e-5 of it, measured against differences with the
        core spinning at 40 rad/s, dt = 1 ms; the converged step is the exact equations'."""
        self.load = load

    def bodies(self):
        """Every body's position and triad: the rod's nodes, then the core: ((n+1, 3), (n+1, 3, 3))."""
        return (np.concatenate([self.rod.x, self.X[None]]),
                np.concatenate([self.rod.R, self.Rc[None]]))

    def state(self) -> dict:
        """The dynamic state (copies), for :meth:`set_state` (a step retried, a checkpoint)."""
        return {"x": self.rod.x.copy(), "R": self.rod.R.copy(), "X": self.X.copy(), "Rc": self.Rc.copy(),
                "vz": self.vz.copy(), "vdz": self.vdz.copy(), "az": self.az.copy(), "t": np.array(self.t)}

    def set_state(self, st: dict) -> None:
        self.rod.x, self.rod.R = np.array(st["x"], float), np.array(st["R"], float)
        self.X, self.Rc = np.array(st["X"], float), np.array(st["Rc"], float)
        self.vz, self.vdz, self.az = (np.array(st[k], float) for k in ("vz", "vdz", "az"))
        self.t = float(st["t"])
        self.v = self._full(self.vz)

    def _actuate(self, t: float) -> None:
        if getattr(self, "actuation", None) is not None:
            self.actuation.apply(self.rod, t)

    def start(self, f_ext=None, in_fluid: bool = False) -> None:
        """The consistent initial accelerations (in vacuum); ``in_fluid``: zero, as the planar
        rod's in the implicit coupling (the vacuum ones lack the fluid's added mass)."""
        if f_ext is not None:
            raise NotImplementedError("external loads on a cored spatial rod: use set_load")
        self._actuate(self.t)
        if in_fluid:
            self.vdz = np.zeros(self.nz)
            self.az = np.zeros(self.nz)
            return
        load = self.load(self)[0] if getattr(self, "load", None) is not None else None
        r0 = self._residual_z(np.zeros(self.nz), self.vz, load)
        S = self._matrix(self.vz, 0.0, np.zeros(self.nz))
        self.vdz = -spla.spsolve(S.tocsc(), r0)
        self.az = self.vdz.copy()

    def _right_jacobians(self, dq):
        """The right Jacobians of every body's rotation increment (block diagonal, 6 (n+1))."""
        n = self.rod.n
        T = np.tile(np.eye(6), (n + 1, 1, 1))
        T[:n, 3:, 3:] = left_jacobian(-self._full(dq).reshape(-1, 6)[:, 3:])
        T[n, 3:, 3:] = left_jacobian(-dq[3:6])
        return sp.block_diag(list(T), format="csr")

    def _matrix(self, vz, h, dq, K_load=None):
        rod, g, b = self.rod, self.gamma, self.beta
        c = (1 - self.alpha_f) / (1 - self.alpha_m)
        L = self._L()
        S = self.M.copy()
        if h > 0:
            T = self._right_jacobians(dq)
            S = S + h * g * c * self._gyro_jacobian(self._full(vz)) + \
                h * h * b * c * (rod.tangent(body=True) @ T[:-6, :-6])
        Sz = (L.T @ S @ L).tolil()
        W = vz[3:6]
        Sz[:3, :3] += self.m * np.eye(3)
        Sz[3:6, 3:6] += self.Jc + (h * g * c * (hat(W) @ self.Jc - hat(self.Jc @ W)) if h > 0 else 0.0)
        Sz = Sz.tocsr()
        if K_load is not None and h > 0:
            Le = self._L_ext()
            Sz = Sz + h * h * b * c * (Le.T @ (K_load @ (self._right_jacobians(dq) @ Le)))
        return Sz.tocsr()

    def step(self, h: float, f_ext=None) -> None:
        if f_ext is not None:
            raise NotImplementedError("external loads on a cored spatial rod: use set_load")
        rod = self.rod
        saved = self.state()
        x0, R0, X0, Rc0 = rod.x.copy(), rod.R.copy(), self.X.copy(), self.Rc.copy()
        am, af, g, b = self.alpha_m, self.alpha_f, self.gamma, self.beta
        c = (1 - af) / (1 - am)
        self._actuate(self.t + h)
        a = (af * self.vdz - am * self.az) / (1 - am)
        # the predictor q_n o exp(h v_n) (the last accelerations dropped, as the planar
        # integrator's: a large a_n of a stiff mode, the ties', would spoil the Newmark one)
        vdz = (-(0.5 - b) / b * self.az - a) / c
        v_old = self.vz.copy()
        has_load = getattr(self, "load", None) is not None
        for it in range(self.max_iter + 1):
            a_new = a + c * vdz
            v_new = v_old + h * (1 - g) * self.az + h * g * a_new
            dq = h * v_old + h * h * ((0.5 - b) * self.az + b * a_new)
            self.X, self.Rc = X0 + dq[:3], Rc0 @ exp_so3(dq[3:6])
            rod.x, rod.R = x0, R0
            rod.update(np.concatenate([np.zeros(6), dq[6:]]), body=True)
            self._set_root()
            f_load, K_load = self.load(self) if has_load else (None, None)
            r = self._residual_z(vdz, v_new, f_load)
            scale = max(float(np.max(np.abs(rod.internal_force(body=True)))),
                        float(np.max(np.abs(f_load))) if has_load else 0.0, 1e-300)
            floor = self._round_off_floor()
            if np.max(np.abs(r)) <= self.tol * scale + floor:
                break
            if it == self.max_iter:
                self.set_state(saved)
                from .integrator import NewtonDiverged

                raise NewtonDiverged(f"cored spatial rod: Newton did not converge at t = {self.t + h:g} "
                                     f"(residual {np.max(np.abs(r)):.3e} of {scale:.3e})")
            S = self._matrix(v_new, h, dq, K_load() if has_load else None)
            vdz = vdz + spla.spsolve(S.tocsc(), -r)
            self.newton_iterations += 1
        self.vdz, self.az, self.vz = vdz, a_new, v_new
        self.v = self._full(v_new)
        self.t += h

    # invariants of the rod and the core together
    def linear_momentum(self) -> np.ndarray:
        return super().linear_momentum() + self.m * self.vz[:3]

    def angular_momentum(self) -> np.ndarray:
        return super().angular_momentum() + self.m * np.cross(self.X, self.vz[:3]) + \
            self.Rc @ (self.Jc @ self.vz[3:6])

    def kinetic_energy(self) -> float:
        return super().kinetic_energy() + 0.5 * self.m * float(self.vz[:3] @ self.vz[:3]) + \
            0.5 * float(self.vz[3:6] @ (self.Jc @ self.vz[3:6]))
