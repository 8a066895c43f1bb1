"""The DE jellyfish's lumped diaphragm (ibfsi/structure/diaphragm.py) against closed forms and
the DE jellyfish document's printed numbers (sec. 3.2, Tables 1-2).

The document prints no diaphragm force or stretch at its operating point (its ~2 N is the swing of
the buoyancy force measured by the load cell, eq. 27, not the diaphragm's); the checks against it
are therefore on what it does print: the prestretch r0 -> r_p, and the linkage's Table 1, whose
slider must sit on the middle plate of sec. 3.2 (radius a).  Tolerances on those follow from the
printed digits (lengths to 1 mm, angles to 0.1 deg: half a unit in the last digit).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ibfsi.structure import diaphragm as dp

D, O = dp.DOCUMENT, dp.OURS
GEOM = dict(z0=O["z0"], r0=D["r0"], rp=D["rp"], a=D["a"], b=O["b"])
MEM = dict(mu=D["mu"], eps=D["eps"], **GEOM)
H = np.linspace(-0.05, 0.05, 21)


def _eq10_elastic(h):
    """The elastic part of the document's eq. 10, transcribed term by term (independently of the
    module): 4 pi r (b-a)/sqrt((b-a)^2+h^2) (r0/rp)^2 z0 * h/sqrt(h^2+(b-a)^2) * u [L^2 - L^-2 (rp/r0)^-2],
    L = (rp/r0) sqrt((b-a)^2+h^2)/(b-a), r = a."""
    a, b, r0, rp, z0, u = D["a"], O["b"], D["r0"], D["rp"], O["z0"], D["mu"]
    root = np.sqrt((b - a) ** 2 + h ** 2)
    L = rp / r0 * root / (b - a)
    z = (b - a) / root * (r0 / rp) ** 2 * z0
    return 4 * math.pi * a * z * h / root * u * (L ** 2 - L ** -2 * (rp / r0) ** -2)


def test_zero_voltage_is_the_purely_elastic_force_of_eq10():
    F = dp.diaphragm_force(H, 0.0, **MEM)
    np.testing.assert_allclose(F, _eq10_elastic(H), rtol=1e-12, atol=1e-15)


def test_flat_membrane_pulls_nothing_and_the_force_is_odd_in_h():
    for V in (0.0, 2500.0, 5000.0):
        assert dp.diaphragm_force(0.0, V, **MEM) == 0.0
        np.testing.assert_allclose(dp.diaphragm_force(-H, V, **MEM), -dp.diaphragm_force(H, V, **MEM),
                                   rtol=1e-12, atol=1e-15)


def test_maxwell_term_scales_as_v_squared_and_matches_its_closed_form():
    h = 0.02
    F0 = dp.diaphragm_force(h, 0.0, **MEM)
    drops = [(F0 - dp.diaphragm_force(h, V, **MEM)) / V ** 2 for V in (1000.0, 2500.0, 5000.0)]
    np.testing.assert_allclose(drops, drops[0], rtol=1e-10)
    closed = dp.maxwell_force(h, 5000.0, eps=D["eps"], **GEOM)
    np.testing.assert_allclose(F0 - dp.diaphragm_force(h, 5000.0, **MEM), closed, rtol=1e-10)
    # closed form by hand: 4 pi a eps V^2 h / ((b - a) z_p), z_p = z0 (r0/rp)^2
    zp = O["z0"] * (D["r0"] / D["rp"]) ** 2
    by_hand = 4 * math.pi * D["a"] * D["eps"] * 5000.0 ** 2 * h / ((O["b"] - D["a"]) * zp)
    assert closed == pytest.approx(by_hand, rel=1e-12)


def test_maxwell_share_is_linear_in_h_and_inverse_in_the_cast_thickness():
    g2 = dict(GEOM, z0=2 * O["z0"])
    f1 = dp.maxwell_force(H, 5000.0, eps=D["eps"], **GEOM)
    np.testing.assert_allclose(f1, f1[-1] * H / H[-1], rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(dp.maxwell_force(H, 5000.0, eps=D["eps"], **g2), f1 / 2, rtol=1e-12)
    # while the elastic share grows with the film's cross-section
    np.testing.assert_allclose(dp.diaphragm_force(H, 0.0, mu=D["mu"], eps=D["eps"], **g2),
                               2 * dp.diaphragm_force(H, 0.0, **MEM), rtol=1e-12, atol=1e-15)


def test_one_layer_is_half_of_two():
    np.testing.assert_allclose(dp.diaphragm_force(H, 5000.0, layers=1, **MEM),
                               dp.diaphragm_force(H, 5000.0, **MEM) / 2, rtol=1e-12, atol=1e-15)


def test_stretches_obey_incompressibility_and_the_documents_prestretch():
    s = dp.stretches(H, D["r0"], D["rp"], D["a"], O["b"])
    np.testing.assert_allclose(s["tot1"] * s["tot2"] * s["tot3"], 1.0, rtol=1e-12)
    # printed r0 = 25 mm, r_p = 63 mm: lambda_pre = 2.52, to within the printed digits (+-0.5 mm each)
    tol = 2.52 * (0.5 / 25 + 0.5 / 63)
    assert s["pre"] == pytest.approx(2.52, abs=tol)
    assert s["pre"] == pytest.approx(63 / 25, rel=1e-12)
    # flat (h = 0): only the prestretch, thickness z0 / 2.52^2
    flat = dp.stretches(0.0, D["r0"], D["rp"], D["a"], O["b"])
    assert flat["act1"] == 1.0
    assert dp.thickness(0.0, **GEOM) == pytest.approx(O["z0"] / 2.52 ** 2, rel=1e-12)


def test_neo_hookean_stress_at_zero_voltage_by_hand():
    lam = 2.52                                  # flat membrane: equibiaxial prestretch only
    expect = D["mu"] * (lam ** 2 - lam ** -4)
    assert dp.radial_stress(0.0, 0.0, **MEM) == pytest.approx(expect, rel=1e-12)
    E = 5000.0 / (O["z0"] / lam ** 2)           # eq. 9 at h = 0
    assert dp.radial_stress(0.0, 5000.0, **MEM) == pytest.approx(expect - D["eps"] * E ** 2, rel=1e-12)


def test_plate_equilibrium_of_eq3():
    k, Hc, h = 200.0, D["H"], 0.02
    acc = dp.plate_acceleration(h, 0.0, 5000.0, k=k, H=Hc, m=D["m"], c=D["c"], **MEM)
    F = dp.diaphragm_force(h, 5000.0, **MEM)
    assert acc == pytest.approx((k * (Hc - h) - F - D["m"] * 9.81) / D["m"], rel=1e-12)


# --------------------------------------------------------------------------- the linkage (Table 1)
T1, T2 = math.radians(D["theta1_deg"]), math.radians(D["theta2_deg"])
S_TABLE = D["l_OA"] * math.sin(T1) + D["l_AB"] * math.sin(T2)       # eq. 11, imaginary part


def _digits_spread(fn):
    """Max |fn(perturbed) - fn(printed)| over the corners of Table 1's digit box (lengths +-0.5 mm,
    angles +-0.05 deg)."""
    base = fn(D["l_OA"], D["l_AB"], T1, T2)
    dl, dt = 0.5e-3, math.radians(0.05)
    return max(abs(fn(D["l_OA"] + i * dl, D["l_AB"] + j * dl, T1 + k * dt, T2 + m * dt) - base)
               for i in (-1, 1) for j in (-1, 1) for k in (-1, 1) for m in (-1, 1))


def test_slider_crank_recovers_table1():
    th2, Dd = dp.slider_crank(T1, D["l_OA"], D["l_AB"], S_TABLE)
    assert math.degrees(th2) % 360 == pytest.approx(D["theta2_deg"], abs=1e-9)
    assert Dd == pytest.approx(D["l_OA"] * math.cos(T1) + D["l_AB"] * math.cos(T2), rel=1e-12)


def test_slider_sits_on_the_middle_plate():
    """Table 1's linkage puts the slider B at l_OG/2 + S from the axis: it must be on the tube,
    inside the middle plate's radius a = 15 mm (sec. 3.2), within the printed digits."""
    radius = D["l_OG"] / 2 + S_TABLE
    spread = _digits_spread(lambda la, lb, t1, t2: la * math.sin(t1) + lb * math.sin(t2)) + 0.5e-3
    # a regression pin: docs/structures/de_jelly_model.md derives 60 - 49.7 = 10.3 mm (the
    # document prints no radius)
    assert radius == pytest.approx(0.0103, abs=0.5e-4)
    assert 0.0 < radius - spread and radius + spread < D["a"]


def test_transmission_matches_finite_differences_and_eq15():
    G = dp.transmission(T1, T2, D["l_OA"])
    dth = 1e-6
    _, Dp = dp.slider_crank(T1 + dth, D["l_OA"], D["l_AB"], S_TABLE)
    _, Dm = dp.slider_crank(T1 - dth, D["l_OA"], D["l_AB"], S_TABLE)
    assert (Dp - Dm) / (2 * dth) == pytest.approx(G, rel=1e-6)
    # eq. 15 then eq. 14 (omega_1 = 1)
    w2 = -D["l_OA"] * math.cos(T1) / (D["l_AB"] * math.cos(T2))
    assert -D["l_OA"] * math.sin(T1) - D["l_AB"] * w2 * math.sin(T2) == pytest.approx(G, rel=1e-12)
    spread = _digits_spread(lambda la, lb, t1, t2: float(dp.transmission(t1, t2, la)))
    # a regression pin of de_jelly_model.md's derived 38.7 mm/rad (the document prints no G)
    assert abs(G) == pytest.approx(0.0387, abs=spread)
