"""Sader's (1998) hydrodynamic function of a thin rectangular beam oscillating in a viscous
fluid (J. E. Sader, J. Appl. Phys. 84:64, eqs. 18-22), and the frequencies it predicts.

A beam of width ``b`` vibrating transversely at angular frequency ``omega`` in a fluid of
density ``rho`` and viscosity ``mu`` feels, per unit length, the force
``F = (pi/4) rho omega^2 b^2 Gamma(omega) W``, with the Reynolds number ``Re = rho omega b^2
/ (4 mu)``:

    Gamma_circ(omega) = 1 + 4 i K_1(-i sqrt(i Re)) / (sqrt(i Re) K_0(-i sqrt(i Re)))   (eq. 18)
    Gamma_rect(omega) = Omega(omega) Gamma_circ(omega)                                    (eq. 20)

with ``Omega = Omega_r + i Omega_i`` Sader's rational fits in ``tau = log10 Re`` (eq. 21, valid
for 1e-6 <= Re <= 1e4; both tend to the inviscid thin plate, Gamma -> 1, for large Re).  Its
real part is the added mass ``(pi/4) rho b^2 Re Gamma`` per unit length; its imaginary part the
viscous damping.  A mode of vacuum frequency ``f_vac`` drops, for a uniform beam of mass per
length ``rho_s A``, to (eq. 22, the lightly damped limit)

    f_fluid = f_vac (1 + pi rho b^2 Re Gamma(omega_fluid) / (4 rho_s A))^(-1/2).
"""

from __future__ import annotations

import numpy as np
from scipy.special import kve

_OMEGA_R_NUM = (0.91324, -0.48274, 0.46842, -0.12886, 0.044055, -0.0035117, 0.00069085)
_OMEGA_R_DEN = (1.0, -0.56964, 0.48690, -0.13444, 0.045155, -0.0035862, 0.00069085)
_OMEGA_I_NUM = (-0.024134, -0.029256, 0.016294, -0.00010961, 0.000064577, -0.000044510)
_OMEGA_I_DEN = (1.0, -0.59702, 0.55182, -0.18357, 0.079156, -0.014369, 0.0028361)


def reynolds(omega, width, density, viscosity):
    return density * omega * width ** 2 / (4.0 * viscosity)


def gamma_circular(Re):
    s = np.sqrt(1j * np.asarray(Re, complex))
    return 1.0 + 4j * kve(1, -1j * s) / (s * kve(0, -1j * s))   # kve: K e^z, the same ratio, no overflow


def omega_correction(Re):
    tau = np.log10(np.asarray(Re, float))
    poly = lambda c: sum(ci * tau ** k for k, ci in enumerate(c))  # noqa: E731
    return poly(_OMEGA_R_NUM) / poly(_OMEGA_R_DEN) + 1j * poly(_OMEGA_I_NUM) / poly(_OMEGA_I_DEN)


def gamma_rectangular(Re):
    """Sader's Gamma_rect(Re).  Below Re = 1e-6 it is refused (outside the fit).  Above 1e4,
    where the fit ends, Omega's departure from its inviscid value 1 is continued as the
    boundary layer's Re^(-1/2), ``Omega = 1 + (Omega(1e4) - 1) (1e4 / Re)^(1/2)`` (our
    continuation; it changes Gamma by under 1 % there)."""
    Re = np.asarray(Re, float)
    if np.any(Re < 1e-6):
        raise ValueError(f"Sader's fit covers Re >= 1e-6, got Re = {Re}")
    om = np.where(Re <= 1e4, omega_correction(np.minimum(Re, 1e4)),
                  1.0 + (omega_correction(1e4) - 1.0) * np.sqrt(1e4 / np.maximum(Re, 1e4)))
    return om * gamma_circular(Re)


def added_mass_per_length(omega, width, density, viscosity):
    """``(pi/4) rho b^2 Re Gamma_rect``: the in-phase (inertial) part of the fluid load."""
    return np.pi / 4 * density * width ** 2 * gamma_rectangular(reynolds(omega, width, density, viscosity)).real


def wet_frequency_uniform(f_vac, width, mass_per_length, density, viscosity, iterations=50):
    """Eq. 22 for a uniform beam, solved for f_fluid by fixed-point iteration (Gamma depends on
    the frequency at which the beam vibrates in the fluid)."""
    f = f_vac
    for _ in range(iterations):
        ma = added_mass_per_length(2 * np.pi * f, width, density, viscosity)
        f_new = f_vac / np.sqrt(1.0 + ma / mass_per_length)
        if abs(f_new - f) <= 1e-12 * f_vac:
            return f_new
        f = f_new
    return f
