"""Taichi divergence on the periodic MAC grid (dimension generic), and a kernel-constant helper.

The momentum stencil (QUICK convection + Laplacian) is ``convection.momentum_terms_at``,
evaluated on a ghost-padded copy of the velocity by ``padded.PaddedStencil``.
"""


from ..kernel_lib import ti


@ti.func
def _wrap(I, n):
    """Periodic wrap of an index vector into [0, n) for |offset| < n (selects, no integer division)."""
    J = ti.select(I >= n, I - n, I)
    return ti.select(J < 0, J + n, J)


@ti.kernel
def divergence(u: ti.types.ndarray(), out: ti.types.ndarray(), shape: ti.template(),
               d: ti.template(), inv_h: ti.template()):
    """(div u)(I) = sum_a (u_a[I + e_a] - u_a[I]) / h_a at cell centres (Harlow & Welch 1965)."""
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
