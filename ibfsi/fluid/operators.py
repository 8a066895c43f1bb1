"""Taichi stencil kernels on the periodic MAC grid (dimension generic)."""


import taichi as ti

from .convection import convection_at, laplacian_at, momentum_terms_at, _wrap


@ti.kernel
def explicit_rhs(u: ti.types.ndarray(), uc: ti.types.ndarray(), n_old: ti.types.ndarray(),
                 f: ti.types.ndarray(), s: ti.types.ndarray(), shape: ti.template(),
                 d: ti.template(), inv_h: ti.template(), rho: float, rho_over_dt: float,
                 mu: float, c_new: float, c_old: float, store: ti.template()):
    """s_a = (rho/dt) u_a + mu/2 L u_a - rho (c_new N_a(uc) - c_old N_a^{n-1}) + f_a;
    then, if ``store``, N^{n-1} <- N(uc).  (AB2: uc = u, c_new = 3/2, c_old = 1/2.)"""
    n = ti.Vector(shape, ti.i32)
    ih = ti.Vector([inv_h[b] for b in ti.static(range(d))], dt=float)
    ih2 = ih * ih
    for I in ti.grouped(ti.ndrange(*shape)):  # all components of a cell in one iteration (cache reuse)
        for a in ti.static(range(d)):
            N = 0.0
            lap = 0.0
            if ti.static(store):  # uc is u: the fused, load-sharing stencil
                N, lap = momentum_terms_at(u, a, I, n, ih, ih2, d, True)
            else:
                N = convection_at(uc, a, I, n, ih, d)
                lap = laplacian_at(u, a, I, n, ih2, d)
            s[a, I] = (rho_over_dt * u[a, I] + 0.5 * mu * lap
                       - rho * (c_new * N - c_old * n_old[a, I]) + f[a, I])
            if ti.static(store):
                n_old[a, I] = N


@ti.kernel
def divergence(u: ti.types.ndarray(), out: ti.types.ndarray(), shape: ti.template(),
               d: ti.template(), inv_h: ti.template()):
    """(div u)(I) = sum_a (u_a[I + e_a] - u_a[I]) / h_a at cell centres."""
    n = ti.Vector(shape, ti.i32)
    for I in ti.grouped(ti.ndrange(*shape)):
        acc = 0.0
        for a in ti.static(range(d)):
            ea = ti.Vector.unit(d, a, ti.i32)
            acc += (u[a, _wrap(I + ea, n)] - u[a, I]) * inv_h[a]
        out[I] = acc


def pad3(v) -> tuple:
    """Per-axis constants as a hashable tuple (a compile-time kernel constant)."""
    return tuple(float(x) for x in v) + (1.0,) * (3 - len(v))
