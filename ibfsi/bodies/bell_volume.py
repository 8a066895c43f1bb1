"""Exact volumes and areas of the bell wall by a route independent of the mesh generator
(:mod:`ibfsi.bodies.bell`): Green's theorem on the meridional region, parametrised by the
elliptic angle phi (sigma(phi) from the incomplete elliptic integral of the second kind), with
adaptive quadrature.  The tests measure the meshes against these.  ``margin_cut = c``: the
outer surface ``(R sin(phi), H (cos(phi) + c))`` runs to ``phi_m = pi/2 + asin(c)``, the margin
plane ``c H`` below the ellipse's centre (:mod:`ibfsi.bodies.bell`)."""

from __future__ import annotations

from math import asin, pi

import numpy as np
from scipy import integrate, optimize, special

from .bell_defaults import (APEX_THICKNESS_RATIO, DEFAULT_RADIUS, HEIGHT_RATIO,
                            MARGIN_THICKNESS_RATIO, RIMS, ROUND_RIM_C)


def _phi_margin(c):
    """The margin's elliptic angle phi_m = pi/2 + asin(c)."""
    return pi / 2 + asin(c)


def _arc_length(R, H, c=0.0):
    """The outer apex-to-margin arc S = R E(phi_m | 1 - (H/R)^2) (the complete elliptic integral
    for c = 0)."""
    return R * special.ellipeinc(_phi_margin(c), 1.0 - (H / R) ** 2)


def _wall_phi(R, H, ta, tm, phi, xi, c=0.0):
    """(rho, z, drho/dphi, dz/dphi) of the wall curve at depth xi, as functions of phi."""
    m_ell = 1.0 - (H / R) ** 2
    S = _arc_length(R, H, c)
    sigma = R * special.ellipeinc(phi, m_ell) / S
    dsigma = np.sqrt((R * np.cos(phi)) ** 2 + (H * np.sin(phi)) ** 2) / S
    t = tm + (ta - tm) * np.cos(0.5 * pi * sigma)
    dt = -(ta - tm) * 0.5 * pi * np.sin(0.5 * pi * sigma) * dsigma
    a, b = H * np.sin(phi), R * np.cos(phi)
    da, db = H * np.cos(phi), -R * np.sin(phi)
    m = np.hypot(a, b)
    dm = (a * da + b * db) / m
    nr, nz = a / m, b / m
    dnr, dnz = (da * m - a * dm) / m**2, (db * m - b * dm) / m**2
    rho = R * np.sin(phi) - xi * t * nr
    z = H * (np.cos(phi) + c) - xi * t * nz
    drho = R * np.cos(phi) - xi * (dt * nr + t * dnr)
    dz = -H * np.sin(phi) - xi * (dt * nz + t * dnz)
    return rho, z, drho, dz


def _phi_of_sigma_exact(R, H, sigma, c=0.0):
    m_ell = 1.0 - (H / R) ** 2
    S = _arc_length(R, H, c)
    pm = _phi_margin(c)
    if sigma <= 0.0:
        return 0.0
    if sigma >= 1.0:
        return pm
    return optimize.brentq(lambda p: R * special.ellipeinc(p, m_ell) / S - sigma, 0.0, pm, xtol=1e-15)


def _round_rim(R, H, tm, rim, c=0.0):
    """(sigma_r, g, dg/dxi) of the rim: the rounded rim's stretch starts at the outer arc
    fraction sigma_r = 1 - (t_m / 2) / S, where layer xi keeps the fraction
    g(xi) = (1 - c (1 - 2 xi)^2)^(1/2) of the remaining arc (sigma_r = 1 for the flat rim)."""
    if rim not in RIMS:
        raise ValueError(f"bell: rim must be one of {', '.join(map(repr, RIMS))}, not {rim!r}")
    if rim == "flat":
        return 1.0, (lambda xi: 1.0), (lambda xi: 0.0)
    S = _arc_length(R, H, c)
    g = lambda xi: np.sqrt(1.0 - ROUND_RIM_C * (1.0 - 2.0 * xi) ** 2)
    return 1.0 - 0.5 * tm / S, g, (lambda xi: 2.0 * ROUND_RIM_C * (1.0 - 2.0 * xi) / g(xi))


def _meridional_integral(power: int, radius, height, apex_thickness, margin_thickness,
                         sigma0, sigma1, xi0, xi1, rim: str = "flat", margin_cut: float = 0.0) -> float:
    """``oint rho^power / power dz`` around the region sigma0..sigma1, xi0..xi1
    of the meridional half-plane (positive: counter-clockwise), i.e. the
    area (power 1) or ``int rho dA`` (power 2) of the region.  With the rounded rim the
    parameter sigma > sigma_r of layer xi is the flat wall's sigma_r + (sigma - sigma_r) g(xi)."""
    R, H, ta, tm, c = radius, height, apex_thickness, margin_thickness, float(margin_cut)
    if not 0.0 <= c < 1.0:
        raise ValueError(f"bell: margin_cut must be in [0, 1), not {margin_cut!r}")
    sr, g, dg = _round_rim(R, H, tm, rim, c)
    S = _arc_length(R, H, c)
    wall = lambda sigma, xi: sigma if sigma <= sr else sr + (sigma - sr) * g(xi)

    def along(xi, sa, sb):  # int over the curve xi = const from sigma sa to sb
        def f(p):
            r, _, _, dz = _wall_phi(R, H, ta, tm, p, xi, c)
            return r**power / power * dz
        pa = _phi_of_sigma_exact(R, H, wall(sa, xi), c)
        pb = _phi_of_sigma_exact(R, H, wall(sb, xi), c)
        return integrate.quad(f, pa, pb, epsabs=0.0, epsrel=1e-13, limit=200)[0]

    def across(sigma):  # int over the curve sigma = const, xi0 -> xi1
        if sigma <= sr:  # the straight normal segment (rho, z linear in xi)
            phi = _phi_of_sigma_exact(R, H, sigma, c)
            r1, z1, _, _ = _wall_phi(R, H, ta, tm, phi, 1.0, c)
            r0, z0, _, _ = _wall_phi(R, H, ta, tm, phi, 0.0, c)
            f = lambda xi: (r0 + xi * (r1 - r0)) ** power / power * (z1 - z0)
            return integrate.quad(f, xi0, xi1, epsabs=0.0, epsrel=1e-13)[0]

        def f(xi):  # the rounded end: phi moves with xi as well
            phi = _phi_of_sigma_exact(R, H, wall(sigma, xi), c)
            r, z, _, dz_dphi = _wall_phi(R, H, ta, tm, phi, xi, c)
            _, z_0, _, _ = _wall_phi(R, H, ta, tm, phi, 0.0, c)
            _, z_1, _, _ = _wall_phi(R, H, ta, tm, phi, 1.0, c)
            dphi = S / np.hypot(R * np.cos(phi), H * np.sin(phi)) * (sigma - sr) * dg(xi)
            return r**power / power * (dz_dphi * dphi + (z_1 - z_0))
        return integrate.quad(f, xi0, xi1, epsabs=0.0, epsrel=1e-12, limit=200)[0]

    # boundary loop: xi0 (sigma0->sigma1), sigma1 (xi0->xi1), xi1 (sigma1->sigma0), sigma0 (xi1->xi0)
    total = along(xi0, sigma0, sigma1) + across(sigma1) - along(xi1, sigma0, sigma1) - across(sigma0)
    return abs(total)


def shell_volume_analytic(radius: float = DEFAULT_RADIUS, height: float | None = None,
                          apex_thickness: float | None = None, margin_thickness: float | None = None,
                          sigma_range=(0.0, 1.0), xi_range=(0.0, 1.0), rim: str = "flat",
                          margin_cut: float = 0.0) -> float:
    """Exact volume of the bell wall (or of a band of it) by Pappus / Green.

    ``V = 2 pi int rho dA = pi oint rho^2 dz`` around the meridional region
    ``sigma_range x xi_range`` (whole wall by default; the muscle band is
    ``sigma_range=(1 - f, 1), xi_range=(0.5, 1)``).  The curves are
    parametrised by the elliptic angle with ``sigma(phi)`` from
    ``scipy.special.ellipeinc`` and integrated by ``scipy.integrate.quad`` —
    independent of the mesh generator's tables and nodes.  ``rim = "round"``: the rounded
    rim of :mod:`ibfsi.bodies.bell` (its end curve integrated with phi moving along it).
    ``margin_cut``: the deeper bell, cut ``margin_cut * height`` below the ellipse's centre.
    """
    R = float(radius)
    H = HEIGHT_RATIO * R if height is None else float(height)
    ta = APEX_THICKNESS_RATIO * R if apex_thickness is None else float(apex_thickness)
    tm = MARGIN_THICKNESS_RATIO * R if margin_thickness is None else float(margin_thickness)
    return 2 * pi * _meridional_integral(2, R, H, ta, tm, *sigma_range, *xi_range, rim=rim,
                                         margin_cut=margin_cut)


def meridional_area_analytic(radius: float = DEFAULT_RADIUS, height: float | None = None,
                             apex_thickness: float | None = None, margin_thickness: float | None = None,
                             sigma_range=(0.0, 1.0), xi_range=(0.0, 1.0), rim: str = "flat",
                             margin_cut: float = 0.0) -> float:
    """Exact area of one meridional half of the wall, ``oint rho dz`` (see
    :func:`shell_volume_analytic`); the 2D bell section has twice this area."""
    R = float(radius)
    H = HEIGHT_RATIO * R if height is None else float(height)
    ta = APEX_THICKNESS_RATIO * R if apex_thickness is None else float(apex_thickness)
    tm = MARGIN_THICKNESS_RATIO * R if margin_thickness is None else float(margin_thickness)
    return _meridional_integral(1, R, H, ta, tm, *sigma_range, *xi_range, rim=rim, margin_cut=margin_cut)
