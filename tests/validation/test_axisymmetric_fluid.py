"""Validation of the axisymmetric (r, z) Navier-Stokes solver (``grid.geometry = "axisymmetric"``).

* **Exact discrete Stokes solve.** The banded per-wavenumber solve satisfies the discrete
  system ``(rho/dt - mu/2 L) u + G p = s, D u = 0`` at round-off, with ``L`` applied by the
  real-space Taichi stencil (the one the explicit half of Crank-Nicolson uses), for both wall
  conditions: the two halves of the scheme are the same operator.
* **Projection.** ``P`` leaves ``D P u`` at round-off, is idempotent, and is orthogonal in the
  r-weighted inner product ``sum u v 2 pi r h_r h_z`` (so G is minus the adjoint of D there).
* **Bessel-Fourier mode** (free-slip wall): ``u_r = A J1(a r) sin kz``, ``u_z = (a A / k) J0(a r)
  cos kz``, ``J1(a R) = 0``, decays as ``exp(-nu (a^2 + k^2) t)`` (an exact Stokes eigenmode;
  amplitude 1e-7, so convection is ~1e-7 of viscosity).  Error at three grids (dt ~ h), order 2,
  divergence at round-off.
* **Poiseuille flow** (no-slip wall): a uniform axial force density G drives
  ``u_z = G (R^2 - r^2) / (4 mu)``; the steady discrete flow converges at second order.
* **Vortex ring** (Saffman 1970): a thin Gaussian-cored ring (core sigma = R_ring / 10,
  Gamma / nu = 1000) translates at ``U = Gamma / (4 pi R) [ln(8 R / sigma) - 0.558]``,
  ``sigma^2 = sigma_0^2 + 4 nu t`` (the viscous core of Saffman's formula).  Within 3 %.
"""

import numpy as np
import pytest
from scipy.special import j0, j1, jn_zeros

from ibfsi.fluid.axisymmetric import AxisymmetricNavierStokes
from ibfsi.fluid.navier_stokes import FORWARD_EULER
from ibfsi.grid import Grid


def _grid(nr, nz, R=1.0, Lz=2.0, wall="free_slip"):
    return Grid((nr, nz), (R, Lz), geometry="axisymmetric", wall=wall)


def _random_field(g, seed=0):
    u = np.random.default_rng(seed).standard_normal(g.vector_shape)
    u[0, 0] = 0.0
    return u


def _laplacian(ns, u):
    """L u by the real-space stencil: s = rho_over_dt u + mu/2 L u - rho N + f with
    rho = 0, rho_over_dt = 0, mu = 2, f = 0."""
    s = np.zeros_like(u)
    n_old = np.zeros_like(u)
    ns._stencil.fill_rhs(u, n_old, np.zeros_like(u), s, ns.inv_h, 0.0, 0.0, 2.0, *FORWARD_EULER)
    return s


@pytest.mark.parametrize("wall", ["free_slip", "no_slip"])
def test_banded_solve_is_the_discrete_stokes_system(wall):
    g = _grid(12, 16, wall=wall)
    ns = AxisymmetricNavierStokes(g, 1.0, 0.3)
    s = _random_field(g)
    a = 7.0                                               # rho / dt
    sol = ns.fourier
    uh, ph = sol.stokes_solve(sol.forward(s.copy()), a, ns.mu, want_pressure=True)
    u = sol.inverse(uh)
    p = sol.inverse(ph[None])[0]
    Gp = np.zeros_like(u)
    Gp[0, 1:] = (p[1:] - p[:-1]) / g.h[0]
    Gp[1] = (p - np.roll(p, 1, axis=1)) / g.h[1]
    res = a * u - 0.5 * ns.mu * _laplacian(ns, u) + Gp - s
    res[0, 0] = 0.0
    assert np.abs(res).max() < 1e-12 * np.abs(s).max() * (1 + a)
    assert np.abs(ns.divergence(u)).max() < 1e-12 * np.abs(u).max() / g.h[0]
    assert np.all(u[0, 0] == 0)


@pytest.mark.parametrize("wall", ["free_slip", "no_slip"])
def test_taichi_banded_solve_is_lapacks(wall):
    """The Taichi kernel (dgbtrs' algorithm, parallel over the wavenumbers) against LAPACK's
    dgbtrs per wavenumber: the same operations, so the same numbers to round-off."""
    g = _grid(24, 32, wall=wall)
    sol = AxisymmetricNavierStokes(g, 1.0, 0.3).fourier
    sh = sol.forward(_random_field(g, 2))
    a, pa = sol.stokes_solve(sh.copy(), 5.0, 0.3, want_pressure=True)
    b, pb = sol.stokes_solve_lapack(sh.copy(), 5.0, 0.3, want_pressure=True)
    assert np.abs(a - b).max() <= 1e-13 * np.abs(b).max()
    assert np.abs(pa - pb).max() <= 1e-13 * np.abs(pb).max()


def test_projection_exact_idempotent_and_orthogonal():
    g = _grid(16, 24)
    ns = AxisymmetricNavierStokes(g, 1.0, 0.1)
    u = _random_field(g, 1)
    Pu = ns.fourier.project(u)
    scale = np.abs(u).max() / g.h[0]
    assert np.abs(ns.divergence(Pu)).max() < 1e-12 * scale
    assert np.abs(ns.fourier.project(Pu) - Pu).max() < 1e-12 * np.abs(u).max()
    w0, w1 = ns.fourier.measure(0), ns.fourier.measure(1)
    inner = lambda a, b: float(np.sum(a[0] * b[0] * w0) + np.sum(a[1] * b[1] * w1))  # noqa: E731
    assert abs(inner(u - Pu, Pu)) < 1e-12 * inner(u, u)


def _bessel_mode(g, t, A, a, k, rate):
    (rr, zr), (rz, zz) = g.coordinates(0), g.coordinates(1)
    decay = np.exp(-rate * t)
    ur = A * j1(a * rr) * np.sin(k * zr) * decay
    uz = (a * A / k) * j0(a * rz) * np.cos(k * zz) * decay
    return np.stack([ur * np.ones_like(zr), uz])


def test_bessel_fourier_mode_decays_at_second_order():
    R, Lz, nu = 1.0, 2.0, 0.1
    a, k = jn_zeros(1, 1)[0] / R, 2 * np.pi / Lz
    rate = nu * (a * a + k * k)
    T = 0.5 / rate                                        # the mode decays to e^-0.5
    errors, divs = [], []
    for n in (16, 32, 64):
        g = _grid(n, 2 * n, R, Lz)
        ns = AxisymmetricNavierStokes(g, 1.0, nu)
        st = ns.new_state()
        ns.set_velocity(st, _bessel_mode(g, 0.0, 1e-7, a, k, rate))
        steps = 4 * n
        for _ in range(steps):
            ns.step(st, T / steps)
            divs.append(ns.max_divergence(st) * g.h[0] / 1e-7)
        exact = _bessel_mode(g, T, 1e-7, a, k, rate)
        errors.append(np.linalg.norm(st.u - exact) / np.linalg.norm(exact))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    print(f"Bessel-Fourier mode, nu (a^2 + k^2) T = 0.5, h = R/16, R/32, R/64, dt = T/(4 n): "
          f"relative L2 errors {['%.3e' % e for e in errors]}, orders {np.round(orders, 3)}, "
          f"max |div u| h / A = {max(divs):.1e}")
    assert errors[0] < 3e-3
    assert np.all(orders > 1.9)
    assert max(divs) < 1e-12


def test_poiseuille_no_slip_second_order():
    R, G, mu = 1.0, 4.0, 1.0
    errors = []
    for n in (8, 16, 32):
        g = _grid(n, 4, R, 0.5, wall="no_slip")
        ns = AxisymmetricNavierStokes(g, 1.0, mu)
        st = ns.new_state()
        f = np.zeros(g.vector_shape)
        f[1] = G
        dt = 0.02
        for _ in range(int(round(4.0 / dt))):            # 4 viscous times R^2 / nu: steady
            ns.step(st, dt, f)
        rc = (np.arange(n) + 0.5) * g.h[0]
        exact = G * (R**2 - rc**2) / (4 * mu)
        assert np.abs(st.u[0]).max() < 1e-12
        assert np.ptp(st.u[1], axis=1).max() < 1e-12    # z-independent
        errors.append(np.abs(st.u[1, :, 0] - exact).max() / exact.max())
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    print(f"Poiseuille, no slip, h = R/8, R/16, R/32: max errors {['%.2e' % e for e in errors]}, "
          f"orders {np.round(orders, 3)}")
    assert np.all(orders > 1.9)


def _ring_stats(u, g):
    """Circulation, impulse centroid Z (Saffman's ring position, the r^2 omega-weighted
    mean of z, periodic) and the ring radius sqrt(<r^2>_omega) from the edge vorticity
    omega = d u_r/dz - d u_z/dr at (r_i, z_j)."""
    hr, hz = g.h
    nr, nz = g.cells
    om = (u[0] - np.roll(u[0], 1, axis=1)) / hz
    om[1:] -= (u[1, 1:] - u[1, :-1]) / hr
    om[0] = 0.0
    r = (np.arange(nr) * hr)[:, None]
    z = np.arange(nz) * hz
    gamma = om.sum() * hr * hz
    phase = np.sum(om * r**2 * np.exp(2j * np.pi * z / g.length[1]))
    Z = (np.angle(phase) % (2 * np.pi)) * g.length[1] / (2 * np.pi)
    return gamma, Z, float(np.sqrt(np.sum(om * r**2) / om.sum()))


def test_vortex_ring_translates_at_saffman_speed():
    R_ring, sigma0, gamma, nu = 1.0, 0.1, 1.0, 1e-3
    h = sigma0 / 4
    g = _grid(int(round(6 / h)), int(round(12 / h)), 6.0, 12.0)
    nr, nz = g.cells
    ns = AxisymmetricNavierStokes(g, 1.0, nu)
    st = ns.new_state()
    # a velocity whose curl is the Gaussian ring, u_z = -int_0^r omega dr' (u_r = 0), projected
    # (the projection keeps the discrete curl); then the mean axial flux removed (no net flow)
    z = np.arange(nz) * h
    sub = 8
    rs = (np.arange(nr * sub) + 0.5) * h / sub
    om = gamma / (np.pi * sigma0**2) * np.exp(-((rs[:, None] - R_ring) ** 2 + (z - 3.0) ** 2) / sigma0**2)
    cum = np.cumsum(om * h / sub, axis=0)[np.arange(nr) * sub + sub // 2 - 1]
    u = np.zeros(g.vector_shape)
    u[1] = -cum
    ns.set_velocity(st, u)
    rc = (np.arange(nr) + 0.5) * h
    st.u[1] -= np.sum(st.u[1] * rc[:, None]) / (np.sum(rc) * nz)
    dt = 0.4 * h / (0.7 * gamma / (2 * np.pi * sigma0))   # advective CFL 0.4 at the core's peak
    T = 1.5
    steps = int(np.ceil(T / dt))
    dt = T / steps
    rows = []
    for n in range(1, steps + 1):
        ns.step(st, dt)
        if n % (steps // 6) == 0 or n == steps:
            rows.append((n * dt, *_ring_stats(st.u, g)))
    t, G, Z, R = map(np.array, zip(*rows))
    U = np.diff(Z) / np.diff(t)
    tm, Gm, Rm = 0.5 * (t[1:] + t[:-1]), 0.5 * (G[1:] + G[:-1]), 0.5 * (R[1:] + R[:-1])
    sigma = np.sqrt(sigma0**2 + 4 * nu * tm)
    saffman = Gm / (4 * np.pi * Rm) * (np.log(8 * Rm / sigma) - 0.558)
    ratio = U / saffman
    print(f"vortex ring, sigma0 = R/10 = 4 h, Gamma/nu = 1000, box R x L_z = 6 x 12 R_ring, "
          f"dt = {dt:.3g}: U / U_Saffman = {np.round(ratio, 4)}, circulation {G[-1]:.5f}")
    assert np.all(np.abs(ratio - 1) < 0.03)
    assert abs(G[-1] - gamma) < 0.01
