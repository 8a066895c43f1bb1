"""Exact volumes and areas of the bell wall by a route independent of the mesh generator
(:mod:`ibfsi.bodies.bell`): Green's theorem on the meridional region, parametrised by the
elliptic angle phi (sigma(phi) from the incomplete elliptic integral of the second kind), with
adaptive quadrature.  The tests measure the meshes against these."""

from __future__ import annotations

from math import pi

import numpy as np
from scipy import integrate, optimize, special

from .bell_defaults import APEX_THICKNESS_RATIO, DEFAULT_RADIUS, HEIGHT_RATIO, MARGIN_THICKNESS_RATIO


def _wall_phi(R, H, ta, tm, phi, xi):
    """(rho, z, drho/dphi, dz/dphi) of the wall curve at depth xi, as functions of phi."""
    m_ell = 1.0 - (H / R) ** 2
    S = R * special.ellipeinc(pi / 2, m_ell)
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
    z = H * np.cos(phi) - xi * t * nz
    drho = R * np.cos(phi) - xi * (dt * nr + t * dnr)
    dz = -H * np.sin(phi) - xi * (dt * nz + t * dnz)
    return rho, z, drho, dz


def _phi_of_sigma_exact(R, H, sigma):
    m_ell = 1.0 - (H / R) ** 2
    S = R * special.ellipeinc(pi / 2, m_ell)
    if sigma <= 0.0:
        return 0.0
    if sigma >= 1.0:
        return pi / 2
    return optimize.brentq(lambda p: R * special.ellipeinc(p, m_ell) / S - sigma, 0.0, pi / 2, xtol=1e-15)


def _meridional_integral(power: int, radius, height, apex_thickness, margin_thickness,
                         sigma0, sigma1, xi0, xi1) -> float:
    """``oint rho^power / power dz`` around the region sigma0..sigma1, xi0..xi1
    of the meridional half-plane (positive: counter-clockwise), i.e. the
    area (power 1) or ``int rho dA`` (power 2) of the region."""
    R, H, ta, tm = radius, height, apex_thickness, margin_thickness
    p0, p1 = _phi_of_sigma_exact(R, H, sigma0), _phi_of_sigma_exact(R, H, sigma1)

    def along(xi):  # int over the curve xi = const from phi0 to phi1
        def f(p):
            r, _, _, dz = _wall_phi(R, H, ta, tm, p, xi)
            return r**power / power * dz
        return integrate.quad(f, p0, p1, epsabs=0.0, epsrel=1e-13, limit=200)[0]

    def across(phi):  # int over the straight normal segment at phi, xi0 -> xi1 (rho, z linear in xi)
        r1, z1, _, _ = _wall_phi(R, H, ta, tm, phi, 1.0)
        r0, z0, _, _ = _wall_phi(R, H, ta, tm, phi, 0.0)
        g = lambda xi: (r0 + xi * (r1 - r0)) ** power / power * (z1 - z0)
        return integrate.quad(g, xi0, xi1, epsabs=0.0, epsrel=1e-13)[0]

    # boundary loop: xi0 (phi0->phi1), normal at phi1 (xi0->xi1), xi1 (phi1->phi0), normal at phi0 (xi1->xi0)
    total = along(xi0) + across(p1) - along(xi1) - across(p0)
    return abs(total)


def shell_volume_analytic(radius: float = DEFAULT_RADIUS, height: float | None = None,
                          apex_thickness: float | None = None, margin_thickness: float | None = None,
                          sigma_range=(0.0, 1.0), xi_range=(0.0, 1.0)) -> float:
    """Exact volume of the bell wall (or of a band of it) by Pappus / Green.

    ``V = 2 pi int rho dA = pi oint rho^2 dz`` around the meridional region
    ``sigma_range x xi_range`` (whole wall by default; the muscle band is
    ``sigma_range=(1 - f, 1), xi_range=(0.5, 1)``).  The curves are
    parametrised by the elliptic angle with ``sigma(phi)`` from
    ``scipy.special.ellipeinc`` and integrated by ``scipy.integrate.quad`` —
    independent of the mesh generator's tables and nodes.
    """
    R = float(radius)
    H = HEIGHT_RATIO * R if height is None else float(height)
    ta = APEX_THICKNESS_RATIO * R if apex_thickness is None else float(apex_thickness)
    tm = MARGIN_THICKNESS_RATIO * R if margin_thickness is None else float(margin_thickness)
    return 2 * pi * _meridional_integral(2, R, H, ta, tm, *sigma_range, *xi_range)


def meridional_area_analytic(radius: float = DEFAULT_RADIUS, height: float | None = None,
                             apex_thickness: float | None = None, margin_thickness: float | None = None,
                             sigma_range=(0.0, 1.0), xi_range=(0.0, 1.0)) -> float:
    """Exact area of one meridional half of the wall, ``oint rho dz`` (see
    :func:`shell_volume_analytic`); the 2D bell section has twice this area."""
    R = float(radius)
    H = HEIGHT_RATIO * R if height is None else float(height)
    ta = APEX_THICKNESS_RATIO * R if apex_thickness is None else float(apex_thickness)
    tm = MARGIN_THICKNESS_RATIO * R if margin_thickness is None else float(margin_thickness)
    return _meridional_integral(1, R, H, ta, tm, *sigma_range, *xi_range)
