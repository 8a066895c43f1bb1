"""A geometrically exact spatial rod: nodes with a position and a rotation, torsion and bending in
both planes (the first step towards a core free in all six dofs; docs/structures/free_core.md).

Not yet coupled to anything: the fluid, the core and the time integrator still use the planar
rod (:mod:`ibfsi.structure.rod`).  This module is the statics of the rod on its own, checked in
vacuum (tests/validation/test_spatial_rod.py).

**Unknowns.** Node ``i`` carries its centre-line position ``x_i`` and its material triad
``R_i = [d1 d2 d3]`` in SO(3): ``d1`` along the rod, ``d2`` its normal in the bending plane of a
strip (flapping moves the rod along ``d2``) and ``d3`` across its width.  A variation of the
triad is a spatial spin, ``delta R_i = [delta theta_i]_x R_i``, and an update is
``R_i <- exp([Delta theta_i]_x) R_i`` (Rodrigues), so the rotations may be of any size.

**Energy** (Simo 1985, Comput. Methods Appl. Mech. Eng. 49:55; Simo & Vu-Quoc 1986, ibid.
58:79: the Reissner-Simo rod, one point per element).  Element ``e = (i, j)`` of reference
length ``l0``:

    psi = log(R_i^T R_j),                  kappa = psi / l0       (twist and curvatures)
    R_m = R_i exp(psi / 2),                gamma = R_m^T (x_j - x_i) / l0   (stretch and shears)
    U_e = l0 / 2 [(gamma - gamma0) . C_g (gamma - gamma0) + (kappa - kappa0) . C_k (kappa - kappa0)]

in the material frame, ``C_g = diag(EA, GA_2, GA_3)``, ``C_k = diag(GJ, EI_2, EI_3)``; ``gamma0``,
``kappa0`` those of the reference, so the reference is stress free.  Both strains are
invariant under a rigid motion (``R -> Q R``, ``x -> Q x + c``) and ``psi`` is the relative
rotation of the element's end triads, so the interpolation is objective (Crisfield & Jelenic
1999, Proc. R. Soc. A 455:1125).  The shears take the midpoint's value only (reduced
integration): a thin rod does not lock.

**Gradient** (exact).  With the left Jacobian of SO(3), ``J_l(a) = I + (1 - cos a)/a^2 [a]_x +
(a - sin a)/a^3 [a]_x^2`` (``a = |a|``), ``delta psi = J_l(psi)^-1 R_i^T (delta theta_j -
delta theta_i)`` and the midpoint's spin ``delta theta_m = delta theta_i + B (delta theta_j -
delta theta_i)``, ``B = 1/2 R_i J_l(psi/2) J_l(psi)^-1 R_i^T``.  With the spatial force
``N = R_m C_g (gamma - gamma0)``, its moment arm ``t = N x (x_j - x_i)`` and the spatial moment
``M = R_i J_l(psi)^-T C_k (kappa - kappa0)``:

    dU/dx_i = -N,   dU/dx_j = N,   dU/dtheta_i = (I - B)^T t - M,   dU/dtheta_j = B^T t + M.

**Tangent.** The directional derivative of that gradient along the update (positions added,
rotations composed), element by element by central differences of the exact gradient (12
perturbations; error ~1e-10 relative): Newton then converges to the exact gradient's root.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


# ---------------------------------------------------------------------------- SO(3)
def hat(a: np.ndarray) -> np.ndarray:
    """``[a]_x`` for a (..., 3) array: ``[a]_x b = a x b``."""
    a = np.asarray(a, float)
    z = np.zeros(a.shape[:-1])
    return np.stack([np.stack([z, -a[..., 2], a[..., 1]], -1),
                     np.stack([a[..., 2], z, -a[..., 0]], -1),
                     np.stack([-a[..., 1], a[..., 0], z], -1)], -2)


def _coefficients(a: np.ndarray):
    """(phi, (1 - cos phi)/phi^2, (phi - sin phi)/phi^3, 1/phi^2 - (1 + cos phi)/(2 phi sin phi))
    for each rotation vector, by their series below phi = 1e-2 (where the closed forms cancel;
    the series' next terms are below 1e-16 there)."""
    phi = np.linalg.norm(a, axis=-1)
    small = phi < 1e-2
    p = np.where(small, 1.0, phi)
    p2 = phi * phi
    c1 = np.where(small, 0.5 - p2 / 24.0 + p2 * p2 / 720.0, (1.0 - np.cos(p)) / (p * p))
    c2 = np.where(small, 1.0 / 6.0 - p2 / 120.0 + p2 * p2 / 5040.0, (p - np.sin(p)) / p ** 3)
    c3 = np.where(small, 1.0 / 12.0 + p2 / 720.0 + p2 * p2 / 30240.0,
                  1.0 / (p * p) - (1.0 + np.cos(p)) / (2.0 * p * np.sin(p)))
    return phi, c1, c2, c3


def exp_so3(a: np.ndarray) -> np.ndarray:
    """Rodrigues: ``exp([a]_x) = I + sin(phi)/phi [a]_x + (1 - cos phi)/phi^2 [a]_x^2``."""
    a = np.asarray(a, float)
    phi, c1, _, _ = _coefficients(a)
    small = phi < 1e-2
    p = np.where(small, 1.0, phi)
    p2 = phi * phi
    s = np.where(small, 1.0 - p2 / 6.0 + p2 * p2 / 120.0, np.sin(p) / p)
    A = hat(a)
    return np.eye(3) + s[..., None, None] * A + c1[..., None, None] * (A @ A)


def log_so3(Q: np.ndarray) -> np.ndarray:
    """The rotation vector of each rotation matrix (angle below pi - 1e-6)."""
    Q = np.asarray(Q, float)
    w = 0.5 * np.stack([Q[..., 2, 1] - Q[..., 1, 2], Q[..., 0, 2] - Q[..., 2, 0],
                        Q[..., 1, 0] - Q[..., 0, 1]], -1)
    s = np.linalg.norm(w, axis=-1)
    c = 0.5 * (np.trace(Q, axis1=-2, axis2=-1) - 1.0)
    phi = np.arctan2(s, c)
    if np.any(phi > np.pi - 1e-6):
        raise ValueError("a relative rotation of an element reached pi: refine the rod")
    small = s < 1e-8
    f = np.where(small, 1.0 + phi * phi / 6.0, phi / np.where(small, 1.0, s))
    return f[..., None] * w


def left_jacobian(a: np.ndarray) -> np.ndarray:
    _, c1, c2, _ = _coefficients(a)
    A = hat(a)
    return np.eye(3) + c1[..., None, None] * A + c2[..., None, None] * (A @ A)


def left_jacobian_inverse(a: np.ndarray) -> np.ndarray:
    _, _, _, c3 = _coefficients(a)
    A = hat(a)
    return np.eye(3) - 0.5 * A + c3[..., None, None] * (A @ A)


# ---------------------------------------------------------------------------- the rod
class SpatialRod:
    """A chain of Reissner-Simo elements (module docstring) through the nodes ``X0`` (n, 3) with
    the reference triads ``R0`` (n, 3, 3; default: the straight rod's, ``d1`` along its chord,
    ``d2 = normal``).  ``EA, GA2, GA3, GJ, EI2, EI3`` per element (arrays of n - 1 or scalars):
    ``EI3`` is the flapping stiffness (bending about ``d3``, moving the rod along ``d2``: the
    planar rod's ``EI``), ``EI2`` the edgewise one."""

    def __init__(self, X0, EA, GA2, GA3, GJ, EI2, EI3, R0=None, normal=(0.0, 0.0, 1.0)):
        X0 = np.asarray(X0, float)
        if X0.ndim != 2 or X0.shape[1] != 3 or len(X0) < 2:
            raise ValueError("a spatial rod needs at least two nodes of three coordinates")
        self.X0, self.n = X0, len(X0)
        self.ndof = 6 * self.n
        ne = self.n - 1
        d0 = X0[1:] - X0[:-1]
        self.l0 = np.linalg.norm(d0, axis=1)
        if np.any(self.l0 <= 0):
            raise ValueError("a rod's consecutive nodes must be distinct")
        if R0 is None:
            d1 = d0[0] / self.l0[0]
            if not np.allclose(d0 / self.l0[:, None], d1, atol=1e-12):
                raise ValueError("a curved reference needs its triads R0")
            n2 = np.asarray(normal, float) - (np.asarray(normal, float) @ d1) * d1
            if np.linalg.norm(n2) < 1e-12:
                raise ValueError("the normal is along the rod's axis")
            n2 /= np.linalg.norm(n2)
            R0 = np.broadcast_to(np.stack([d1, n2, np.cross(d1, n2)], axis=1), (self.n, 3, 3))
        self.R0 = np.array(R0, float)
        self.Cg = np.stack([np.broadcast_to(np.asarray(a, float), (ne,)) for a in (EA, GA2, GA3)], 1)
        self.Ck = np.stack([np.broadcast_to(np.asarray(a, float), (ne,)) for a in (GJ, EI2, EI3)], 1)
        self.gamma0, self.kappa0 = self._strains(self.X0, self.R0)
        self.x, self.R = self.X0.copy(), self.R0.copy()
        self.n_active = np.zeros((ne, 3))
        self.m_active = np.zeros((ne, 3))

    def set_active(self, N_active, M_active) -> None:
        """The actuators' resultants per element (arrays of n - 1 or scalars), as the planar
        rod's (:meth:`ibfsi.structure.rod.PlanarRod.set_active`): an axial force ``N_a`` along
        d1 and a flapping moment ``M_a`` about d3, added in the material frame to the elastic
        ones, ``n = C_g (gamma - gamma0) + N_a e1``, ``m = C_k (kappa - kappa0) + M_a e3``: a
        free element stretches by ``-N_a / EA`` and bends with ``kappa_3 = -M_a / EI_3``.  They
        turn with the element (follower resultants); :meth:`tangent` carries their turning."""
        ne = self.n - 1
        self.n_active = np.zeros((ne, 3))
        self.m_active = np.zeros((ne, 3))
        self.n_active[:, 0] = np.broadcast_to(np.asarray(N_active, float), (ne,))
        self.m_active[:, 2] = np.broadcast_to(np.asarray(M_active, float), (ne,))

    @classmethod
    def strip(cls, X0, width, thickness, youngs_modulus, poisson_ratio=0.3, normal=(0.0, 0.0, 1.0),
              shear_coefficient=5.0 / 6.0):
        """A straight thin strip (width b >> thickness t): ``EA = E b t``, ``GA = k G b t``,
        ``EI3 = E b t^3 / 12`` (flapping), ``EI2 = E t b^3 / 12`` (edgewise) and the thin
        rectangle's torsion constant ``GJ = G b t^3 / 3 (1 - 0.63 (t / b) (1 - (t / b)^4 / 12))`` (Roark's Formulas,
        table 10.7)."""
        E, b, t = float(youngs_modulus), float(width), float(thickness)
        G = E / (2.0 * (1.0 + poisson_ratio))
        J = b * t ** 3 / 3.0 * (1.0 - 0.63 * t / b * (1.0 - (t / b) ** 4 / 12.0))
        return cls(X0, E * b * t, shear_coefficient * G * b * t, shear_coefficient * G * b * t,
                   G * J, E * t * b ** 3 / 12.0, E * b * t ** 3 / 12.0, normal=normal)

    # ------------------------------------------------------------------ kinematics
    def _strains(self, x, R):
        """(gamma, kappa) of each element, (ne, 3) each, in its material frame."""
        i, j = np.arange(self.n - 1), np.arange(1, self.n)
        psi = log_so3(np.einsum("eki,ekj->eij", R[i], R[j]))
        Rm = R[i] @ exp_so3(0.5 * psi)
        gamma = np.einsum("eki,ek->ei", Rm, x[j] - x[i]) / self.l0[:, None]
        return gamma, psi / self.l0[:, None]

    def strain_energy(self, x=None, R=None) -> float:
        """The elastic energy (without the actuators' work)."""
        x, R = (self.x, self.R) if x is None else (x, R)
        gamma, kappa = self._strains(x, R)
        eg, ek = gamma - self.gamma0, kappa - self.kappa0
        return float(0.5 * np.sum(self.l0[:, None] * (self.Cg * eg * eg + self.Ck * ek * ek)))

    def _element_gradients(self, xi, xj, Ri, Rj, l0, Cg, Ck, g0, k0, na=0.0, ma=0.0):
        """(ne, 12): dU_e / (x_i, theta_i, x_j, theta_j) for each element (module docstring),
        with the active resultants ``na``, ``ma`` (material frame) added to the elastic ones."""
        psi = log_so3(np.einsum("eki,ekj->eij", Ri, Rj))
        Rm = Ri @ exp_so3(0.5 * psi)
        d = xj - xi
        gamma = np.einsum("eki,ek->ei", Rm, d) / l0[:, None]
        nmat = Cg * (gamma - g0) + na
        mmat = Ck * (psi / l0[:, None] - k0) + ma
        N = np.einsum("eij,ej->ei", Rm, nmat)
        Jinv = left_jacobian_inverse(psi)
        B = 0.5 * Ri @ left_jacobian(0.5 * psi) @ Jinv @ np.transpose(Ri, (0, 2, 1))
        t = np.cross(N, d)
        M = np.einsum("eij,ekj,ek->ei", Ri, Jinv, mmat)       # R_i J^-T m
        Bt = np.einsum("eji,ej->ei", B, t)                     # B^T t
        return np.concatenate([-N, t - Bt - M, N, Bt + M], axis=1)

    def _elements(self, x, R):
        i, j = np.arange(self.n - 1), np.arange(1, self.n)
        return (x[i], x[j], R[i], R[j], self.l0, self.Cg, self.Ck, self.gamma0, self.kappa0,
                self.n_active, self.m_active)

    def _framed_gradients(self, args, body: bool):
        ge = self._element_gradients(*args)
        if body:        # the spin's gradient in the node's own frame: R^T dU/dtheta
            ge[:, 3:6] = np.einsum("eki,ek->ei", args[2], ge[:, 3:6])
            ge[:, 9:12] = np.einsum("eki,ek->ei", args[3], ge[:, 9:12])
        return ge

    def internal_force(self, x=None, R=None, body: bool = False) -> np.ndarray:
        """dU/d(x_0, theta_0, x_1, ...): (6 n,), node-major (position, then spin); ``body``:
        the spins in each node's material frame (``R <- R exp([dTheta]_x)``, ``dtheta = R dTheta``),
        the moments then ``R^T dU/dtheta``."""
        x, R = (self.x, self.R) if x is None else (x, R)
        ge = self._framed_gradients(self._elements(x, R), body)
        g = np.zeros((self.n, 6))
        g[:-1] += ge[:, :6]
        g[1:] += ge[:, 6:]
        return g.ravel()

    def tangent(self, x=None, R=None, body: bool = False) -> sp.csr_matrix:
        """d(internal_force)/d(update), element by element by central differences of the exact
        gradient along each of the element's 12 update directions (``body``: the material-frame
        spins and moments of :meth:`internal_force`, the triads perturbed on the right)."""
        x, R = (self.x, self.R) if x is None else (x, R)
        args = list(self._elements(x, R))
        ne = self.n - 1
        Ke = np.zeros((ne, 12, 12))
        for k in range(12):
            node, comp = divmod(k, 6)
            h = 1e-6 * (self.l0 if comp < 3 else np.ones(ne))
            cols = []
            for sgn in (1.0, -1.0):
                a = list(args)
                if comp < 3:
                    xs = a[node].copy()
                    xs[:, comp] += sgn * h
                    a[node] = xs
                else:
                    w = np.zeros((ne, 3))
                    w[:, comp - 3] = sgn * h
                    a[2 + node] = a[2 + node] @ exp_so3(w) if body else exp_so3(w) @ a[2 + node]
                cols.append(self._framed_gradients(a, body))
            Ke[:, :, k] = (cols[0] - cols[1]) / (2.0 * h[:, None])
        dofs = np.concatenate([6 * np.arange(ne)[:, None] + np.arange(6),
                               6 * np.arange(1, self.n)[:, None] + np.arange(6)], axis=1)
        rows = np.repeat(dofs, 12, axis=1).ravel()
        cols_ = np.tile(dofs, (1, 12)).ravel()
        return sp.coo_matrix((Ke.ravel(), (rows, cols_)), shape=(self.ndof, self.ndof)).tocsr()

    def arc_length(self) -> np.ndarray:
        """Each node's arc length from node 0 along the reference (as the planar rod's)."""
        return np.concatenate([[0.0], np.cumsum(self.l0)])

    def active_force(self, body: bool = False) -> np.ndarray:
        """The actuators' share of :meth:`internal_force` (its value less that with no active
        resultants), (6 n,): ``-active_force . v`` is their power on the rod (``body``: paired
        with the body-frame angular velocities)."""
        saved = self.n_active, self.m_active
        try:
            full = self.internal_force(body=body)
            self.n_active, self.m_active = np.zeros_like(saved[0]), np.zeros_like(saved[1])
            return full - self.internal_force(body=body)
        finally:
            self.n_active, self.m_active = saved

    def update(self, delta: np.ndarray, body: bool = False) -> None:
        """Positions added, rotations composed: ``x += dx``, ``R <- exp([dtheta]_x) R``
        (``body``: ``R <- R exp([dTheta]_x)``)."""
        d = np.asarray(delta, float).reshape(self.n, 6)
        self.x = self.x + d[:, :3]
        self.R = self.R @ exp_so3(d[:, 3:]) if body else exp_so3(d[:, 3:]) @ self.R

    # ------------------------------------------------------------------ statics
    def solve_static(self, load: np.ndarray, fixed, load_steps: int = 1, tol: float = 1e-10,
                     max_iter: int = 30) -> int:
        """Newton for ``internal_force = load`` (dead loads: forces, and moments about fixed
        spatial axes, (6 n,)) with the dofs ``fixed`` held, the load applied in ``load_steps``
        equal increments; converged when the free residual is below ``tol`` of the load's largest
        entry, or when a Newton update is below 1e-13 (positions over the rod's length, rotations
        in radians: the residual is then at its round-off, ~eps EA).  Returns the Newton
        iterations taken in all.  A stiff rod turning through a large angle overshoots its
        stretch in the first iterations of a step (the positions are updated linearly, the
        triads by rotation): give large rotations several load steps."""
        load = np.asarray(load, float)
        fixed = np.asarray(fixed, int)
        free = np.setdiff1d(np.arange(self.ndof), fixed)
        scale = max(float(np.max(np.abs(load))), 1e-300)
        length = float(np.sum(self.l0))
        iters = 0
        for step in range(1, load_steps + 1):
            f = load * step / load_steps
            for _ in range(max_iter):
                r = (self.internal_force() - f)[free]
                if np.max(np.abs(r)) <= tol * scale:
                    break
                K = self.tangent()[free][:, free]
                delta = np.zeros(self.ndof)
                delta[free] = -spla.spsolve(K.tocsc(), r)
                self.update(delta)
                iters += 1
                d = delta.reshape(self.n, 6)
                if max(np.max(np.abs(d[:, :3])) / length, np.max(np.abs(d[:, 3:]))) < 1e-13:
                    break
            else:
                raise RuntimeError(f"spatial rod: Newton did not converge in load step {step} "
                                   f"(residual {np.max(np.abs(r)):.3e} of {scale:.3e})")
        return iters
