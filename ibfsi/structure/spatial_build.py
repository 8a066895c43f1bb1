"""A case's rod on a ``core_freedom = "free"`` core becomes a spatial strip on a six-dof core
(ibfsi.coupling.spatial_penalty): the planar build's geometry, sections and core, turned into the
spatial rod's resultants.

Per element, from the segment's layers (bottom to top, thickness ``h_l``, ``E_l``, ``rho_l``,
Poisson's ratio ``nu_l``, default 0.3 where a layer gives none, ``G_l = E_l / (2 (1 + nu_l))``),
width ``b``:

    EA, EI_3 (flapping), rho A, rho I_3     the planar rod's (ibfsi.structure.section)
    EI_2 = EA b^2 / 12                      (edgewise: every layer spans the width)
    GA_2 = GA_3 = k sum_l G_l b h_l,        k = 5/6
    GJ = 4 b / 3 sum_l G_l ((z_l+ - z_s)^3 - (z_l- - z_s)^3) (1 - 0.63 (t / b) (1 - (t / b)^4 / 12))

the last St Venant's thin-strip torsion (shear stress linear through the thickness about the
shear-weighted mid-plane ``z_s = sum G_l h_l z_l / sum G_l h_l``; one layer: ``G b t^3 / 3``)
with the rectangle's end correction (Roark's Formulas, table 10.7, for b >= t: a free core's
strip must be at least as wide as it is thick, ibfsi.structure.keys); and the rotary inertia
per length ``rho J = (rho I_3 + rho A b^2 / 12, rho A b^2 / 12, rho I_3)`` (about d1, d2, d3).
The core keeps its mass and inertia in excess of the fluid inside: ``m_s = m - rho V``; a
sphere's isotropic ``J_s = (I - I_fluid) 1`` (``structure.core_inertia``, if given, about all
three axes), a plate's a uniform cuboid's tensor (:func:`excess_inertia`); as the planar core's, both are negative for a core lighter than the fluid.  Its
constant load ``core_force + (m - rho V) g`` (box components) acts on its centre; the fluid's
share of a weight, ``structure.gravity_balance``, is ibfsi.build.weight_balance's, along all three
directions (nothing holds a free core).
"""

from __future__ import annotations

import numpy as np

NU_DEFAULT = 0.3            # a layer's Poisson's ratio where the case gives none (shear, torsion only)
SHEAR_COEFFICIENT = 5.0 / 6.0


def strip_resultants(seg: dict) -> dict:
    """The spatial strip's extra resultants of one segment (module docstring): EI2, GA, GJ."""
    b = float(seg["width"])
    layers = seg["layer"]
    h = [ly["thickness"] for ly in layers]
    zc = list(np.cumsum(h) - 0.5 * np.asarray(h))      # each layer's centre above the bottom face
    t = float(sum(h))
    G = [ly["youngs_modulus"] / (2.0 * (1.0 + (ly.get("poisson_ratio") if ly.get("poisson_ratio") is not None
                                               else NU_DEFAULT))) for ly in layers]
    Gh = sum(g * hl for g, hl in zip(G, h))
    zs = sum(g * hl * z for g, hl, z in zip(G, h, zc)) / Gh
    GJ = 4.0 * b / 3.0 * sum(g * ((z + hl / 2 - zs) ** 3 - (z - hl / 2 - zs) ** 3) for g, hl, z in zip(G, h, zc))
    EA = b * sum(ly["youngs_modulus"] * ly["thickness"] for ly in layers)
    r = t / b
    return {"EI2": EA * b * b / 12.0, "GA": SHEAR_COEFFICIENT * b * Gh,
            "GJ": GJ * (1.0 - 0.63 * r * (1.0 - r ** 4 / 12.0))}


def excess_inertia(s: dict, core, st) -> np.ndarray:
    """The core's inertia tensor in excess of the fluid inside, in its frame (the box's at the
    reference): a sphere's isotropic ``(I - I_fluid) 1``; a plate (length l along the rod's
    axis, height b across its width, thickness t along its normal) a uniform cuboid's,
    ``(m - rho V) / 12 diag(b^2 + t^2, l^2 + b^2, l^2 + t^2)`` about (axis, normal, width)."""
    if s.get("core_shape") != "plate":
        return (core.inertia - core.fluid_inertia) * np.eye(3)
    l, b, t = (float(x) for x in s["core_size"])
    width = np.cross(st.axis, st.normal)
    m_s = core.mass - core.fluid_mass
    J = np.zeros((3, 3))
    for e, k in ((st.axis, b * b + t * t), (st.normal, l * l + b * b), (width, l * l + t * t)):
        J += m_s * k / 12.0 * np.outer(e, e)
    return J


def build_free_core(case, st, rho_inf: float):
    """(FreeCoredStrip, CoredSpatialRodDynamics) of a built planar structure ``st`` whose core is
    free (ibfsi.structure.build.build_structure)."""
    from ..coupling.spatial_penalty import FreeCoredStrip
    from .spatial_dynamics import CoredSpatialRodDynamics
    from .spatial_rod import SpatialRod

    s = case.data["structure"]
    rod, core = st.rod, st.core
    extra = [strip_resultants(seg) for seg in s["segment"]]
    per = {k: np.array([extra[i][k] for i in st.element_segment]) for k in ("EI2", "GA", "GJ")}
    X0 = st.root + np.outer(rod.X0[:, 0], st.axis) + np.outer(rod.X0[:, 1], st.normal)
    srod = SpatialRod(X0, rod.EA, per["GA"], per["GA"], per["GJ"], per["EI2"], rod.EI, normal=st.normal)
    edge = rod.rhoA * st.widths ** 2 / 12.0
    rhoJ = np.stack([rod.rhoI + edge, edge, rod.rhoI], axis=1)
    m_s = core.mass - core.fluid_mass
    J_s = excess_inertia(s, core, st)
    dyn = CoredSpatialRodDynamics(srod, rod.rhoA, rhoJ, m_s, J_s, core.center, rho_inf=rho_inf)
    if s["core_force"] is not None:               # a constant force (box components), e.g. a tow
        dyn.core_force = dyn.core_force + np.asarray(s["core_force"], float)
    if s["gravity"] is not None:                  # its weight less its buoyancy, (m - rho V) g
        dyn.core_force = dyn.core_force + m_s * np.asarray(s["gravity"], float)
    body = FreeCoredStrip(srod, st.widths.copy(), np.asarray(core.center, float), core.offsets.copy(),
                          core.areas.copy(), float(core.radius))
    return body, dyn
