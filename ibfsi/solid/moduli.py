"""Elastic moduli of the solid's material law (pure Python, no Taichi).

The neo-Hookean law (:mod:`ibfsi.solid.materials`) takes the shear modulus mu_s
and the volumetric Lame parameter lambda; unless ``material.bulk_modulus`` gives
it, lambda = 2 mu_s, a mild volumetric stabilisation (the solid is nearly, not
exactly, incompressible; the fluid's incompressibility does the rest, as in
Vadala-Roth et al. 2020).  Elastic (P) waves then travel at
c = sqrt((mu_s + lambda) / rho) for a neutrally buoyant solid.
"""

from __future__ import annotations

DEFAULT_BULK_RATIO = 2.0   # lambda / mu_s unless given


def lame_lambda(shear_modulus: float, bulk_modulus: float | None) -> float:
    """lambda = ``bulk_modulus`` if given, else DEFAULT_BULK_RATIO * mu_s."""
    return DEFAULT_BULK_RATIO * shear_modulus if bulk_modulus is None else bulk_modulus
