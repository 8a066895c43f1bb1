"""Convective term on the MAC grid: conservative form with QUICK upwind-biased fluxes.

For component ``a`` on its control volume (centred on the face ``I``)

    N_a(I) = sum_b [ F_b(I + e_b/2) - F_b(I - e_b/2) ] / h_b,    F_b = ub * u_a|_face,

i.e. ``N = div(u u_a)`` (equal to ``u . grad u_a`` for a divergence-free field).
The advecting velocity ``ub`` on each control-volume face is the centred
average of the two neighbouring ``u_b`` values (second order); the advected
value ``u_a|_face`` is the QUICK upwind-biased quadratic interpolant
(Leonard 1979):

    u_face = 6/8 u_C + 3/8 u_D - 1/8 u_U    (C upwind of the face, D downwind, U upwind of C).

Why QUICK: the centred skew-symmetric form conserves kinetic energy but gives
no damping of grid-scale noise and, with Adams-Bashforth-2, is weakly unstable
for pure advection; QUICK's leading error is a fourth-derivative dissipation
(~ |u| h^3 d^4/dx^4) that keeps coarse-grid runs at Reynolds numbers of
hundreds stable while the scheme stays second order overall (advecting
velocity interpolation) and conservative.  The net dissipation rate beats
AB2's O((k u dt)^4) amplification for advective CFL below ~0.5.
"""


import taichi as ti


@ti.func
def _wrap(I, n):
    """Periodic wrap of an index vector into [0, n) for |offset| < n (selects, no integer division)."""
    J = ti.select(I >= n, I - n, I)
    return ti.select(J < 0, J + n, J)


@ti.func
def quick(uU, uC, uD):
    return 0.75 * uC + 0.375 * uD - 0.125 * uU


@ti.func
def flux_hi(u: ti.template(), a: ti.template(), b: ti.template(), I, n, d: ti.template()):
    """Flux F_b = ub * u_a through the upper b-face of the control volume of u_a[I]."""
    eb = ti.Vector.unit(d, b, ti.i32)
    ub = 0.0
    if ti.static(a == b):
        ub = 0.5 * (u[a, _wrap(I, n)] + u[a, _wrap(I + eb, n)])
    else:
        ea = ti.Vector.unit(d, a, ti.i32)
        ub = 0.5 * (u[b, _wrap(I + eb, n)] + u[b, _wrap(I + eb - ea, n)])
    face = 0.0
    if ub >= 0:
        face = quick(u[a, _wrap(I - eb, n)], u[a, _wrap(I, n)], u[a, _wrap(I + eb, n)])
    else:
        face = quick(u[a, _wrap(I + 2 * eb, n)], u[a, _wrap(I + eb, n)], u[a, _wrap(I, n)])
    return ub * face


@ti.func
def convection_at(u: ti.template(), a: ti.template(), I, n, inv_h, d: ti.template()):
    """N_a(I) = div(u u_a) at face I of component a."""
    acc = 0.0
    for b in ti.static(range(d)):
        eb = ti.Vector.unit(d, b, ti.i32)
        acc += (flux_hi(u, a, b, I, n, d) - flux_hi(u, a, b, I - eb, n, d)) * inv_h[b]
    return acc


@ti.func
def laplacian_at(u: ti.template(), a: ti.template(), I, n, inv_h2, d: ti.template()):
    """Standard (2d+1)-point Laplacian of u_a at face I (symbol -sum 4/h^2 sin^2(k h/2))."""
    c = u[a, I]
    acc = 0.0
    for b in ti.static(range(d)):
        eb = ti.Vector.unit(d, b, ti.i32)
        acc += (u[a, _wrap(I + eb, n)] - 2.0 * c + u[a, _wrap(I - eb, n)]) * inv_h2[b]
    return acc


@ti.func
def _w1(i, n):
    """Wrap one index into [0, n) for offsets |i - [0, n)| < n."""
    j = ti.select(i >= n, i - n, i)
    return ti.select(j < 0, j + n, j)


@ti.func
def _shift(I, b: ti.template(), k: ti.template(), n, wrap: ti.template()):
    """I + k e_b, wrapped into [0, n_b) if ``wrap`` (else the caller has ghost layers)."""
    J = I
    if ti.static(wrap):
        J[b] = _w1(I[b] + k, n[b])
    else:
        J[b] = I[b] + k
    return J


@ti.func
def momentum_terms_at(u: ti.template(), a: ti.template(), I, n, inv_h, inv_h2,
                      d: ti.template(), wrap: ti.template()):
    """(N_a, L u_a) at face I: the same QUICK fluxes and Laplacian as ``convection_at`` and
    ``laplacian_at``, with the five values of u_a along each axis loaded once and shared
    by the two fluxes and the Laplacian (the hot loop of the fluid step).  ``wrap``: index
    periodically into the (d, N...) array; without, ``u`` is ghost-padded (padded.py)."""
    acc = 0.0
    lap = 0.0
    u0 = u[a, I]
    for b in ti.static(range(d)):
        Jm2 = _shift(I, b, -2, n, wrap)
        Jm1 = _shift(I, b, -1, n, wrap)
        Jp1 = _shift(I, b, 1, n, wrap)
        Jp2 = _shift(I, b, 2, n, wrap)
        um2, um1, up1, up2 = u[a, Jm2], u[a, Jm1], u[a, Jp1], u[a, Jp2]
        lap += (up1 - 2.0 * u0 + um1) * inv_h2[b]
        ub_hi = 0.0
        ub_lo = 0.0
        if ti.static(a == b):
            ub_hi = 0.5 * (u0 + up1)
            ub_lo = 0.5 * (um1 + u0)
        else:
            Ka = _shift(I, a, -1, n, wrap)
            Kab = _shift(Jp1, a, -1, n, wrap)
            ub_hi = 0.5 * (u[b, Jp1] + u[b, Kab])
            ub_lo = 0.5 * (u[b, I] + u[b, Ka])
        f_hi = ti.select(ub_hi >= 0, quick(um1, u0, up1), quick(up2, up1, u0))
        f_lo = ti.select(ub_lo >= 0, quick(um2, um1, u0), quick(up1, u0, um1))
        acc += (ub_hi * f_hi - ub_lo * f_lo) * inv_h[b]
    return acc, lap
