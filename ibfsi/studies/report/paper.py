"""The paper's numbers that reports compare against (Hoover et al., PNAS 2021)."""

from __future__ import annotations

import math

PAPER = "Hoover et al. 2021"

# recorded transverse wave speed c_r (m/s) per shear modulus (Pa)
PAPER_WAVE_SPEED = {25.0: 0.15906, 100.0: 0.32221, 400.0: 0.66139}

# the paper's recorded c_r stayed within this fraction of the theoretical c_t
PAPER_WAVE_SPEED_DEVIATION = 0.05

# the reference shear modulus (Pa) of the turning study
REFERENCE_MODULUS = 100.0

# b in c_a,peak ∝ mu^b when the peak moves with the material wave speed sqrt(mu / rho),
# as the paper found in 3D
PEAK_EXPONENT = 0.5


def paper_wave_speed(mu) -> float | None:
    """The paper's recorded c_r at shear modulus ``mu`` (Pa), or None for another modulus."""
    for m, c in PAPER_WAVE_SPEED.items():
        if mu is not None and math.isclose(mu, m, rel_tol=1e-6):
            return c
    return None
