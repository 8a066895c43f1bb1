"""Convective term on the MAC grid: conservative form with QUICK upwind-biased fluxes.

For component ``a`` on its control volume (centred on the face ``I``)

    N_a(I) = sum_b [ F_b(I + e_b/2) - F_b(I - e_b/2) ] / h_b,    F_b = ub * u_a|_face,

i.e. ``N = div(u u_a)`` (equal to ``u . grad u_a`` for a divergence-free field).
The advecting velocity ``ub`` on each control-volume face is the centred
average of the two neighbouring ``u_b`` values (second order); the advected
value ``u_a|_face`` is the QUICK upwind-biased quadratic interpolant
(B. P. Leonard 1979, "A stable and accurate convective modelling procedure based on
quadratic upstream interpolation", Comput. Methods Appl. Mech. Engrg. 19:59-98):

    u_face = 6/8 u_C + 3/8 u_D - 1/8 u_U    (C upwind of the face, D downwind, U upwind of C).

Why QUICK: the centred skew-symmetric form conserves kinetic energy but gives
no damping of grid-scale noise and, with Adams-Bashforth-2, is weakly unstable
for pure advection; QUICK's leading error is a fourth-derivative dissipation
(~ |u| h^3 d^4/dx^4) that keeps coarse-grid runs at Reynolds numbers of
hundreds stable while the scheme stays second order overall (advecting
velocity interpolation) and conservative.  The net dissipation rate beats
AB2's O((k u dt)^4) amplification for advective CFL below ~0.5.

One implementation, ``momentum_terms_at`` (convection and Laplacian together), evaluated
on the ghost-padded copy of the velocity (``padded.py``); the independent reference it is
tested against is the vectorised NumPy step of ``benchmarks/numpy_reference.py``.
"""


from ..kernel_lib import ti


@ti.func
def quick(uU, uC, uD):
    """QUICK face value ``6/8 u_C + 3/8 u_D - 1/8 u_U`` (Leonard 1979)."""
    return 0.75 * uC + 0.375 * uD - 0.125 * uU


@ti.func
def _shift(I, b: ti.template(), k: ti.template()):
    """I + k e_b (the caller's array has ghost layers, so no periodic wrap)."""
    J = I
    J[b] = I[b] + k
    return J


@ti.func
def momentum_terms_at(u: ti.template(), a: ti.template(), I, inv_h, inv_h2, d: ti.template()):
    """(N_a, L u_a) at face I of component a, on a ghost-padded field ``u`` (padded.py):

        N_a   = sum_b [ ub_hi QUICK(u_a)|_{I + e_b/2} - ub_lo QUICK(u_a)|_{I - e_b/2} ] / h_b,
        L u_a = sum_b (u_a[I + e_b] - 2 u_a[I] + u_a[I - e_b]) / h_b^2,

    the conservative QUICK convection of the module docstring and the standard (2d+1)-point
    Laplacian (symbol ``-sum_b 4/h_b^2 sin^2(k_b h_b/2)``, Harlow & Welch 1965).  The five
    values of u_a along each axis are loaded once and shared by the two fluxes and the
    Laplacian (the hot loop of the fluid step).  ``I`` indexes the padded array: it needs
    two ghost layers per side (QUICK reaches two cells upwind)."""
    acc = 0.0
    lap = 0.0
    u0 = u[a, I]
    for b in ti.static(range(d)):
        Jm2 = _shift(I, b, -2)
        Jm1 = _shift(I, b, -1)
        Jp1 = _shift(I, b, 1)
        Jp2 = _shift(I, b, 2)
        um2, um1, up1, up2 = u[a, Jm2], u[a, Jm1], u[a, Jp1], u[a, Jp2]
        lap += (up1 - 2.0 * u0 + um1) * inv_h2[b]
        ub_hi = 0.0
        ub_lo = 0.0
        if ti.static(a == b):
            ub_hi = 0.5 * (u0 + up1)
            ub_lo = 0.5 * (um1 + u0)
        else:
            Ka = _shift(I, a, -1)
            Kab = _shift(Jp1, a, -1)
            ub_hi = 0.5 * (u[b, Jp1] + u[b, Kab])
            ub_lo = 0.5 * (u[b, I] + u[b, Ka])
        f_hi = ti.select(ub_hi >= 0, quick(um1, u0, up1), quick(up2, up1, u0))
        f_lo = ti.select(ub_lo >= 0, quick(um2, um1, u0), quick(up1, u0, um1))
        acc += (ub_hi * f_hi - ub_lo * f_lo) * inv_h[b]
    return acc, lap
