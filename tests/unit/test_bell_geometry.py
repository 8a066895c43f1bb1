"""Validation report: bell, bell-section and ring geometry generators.

What is checked, against what, and how tight:

* Wall volume of the 3D bell (defaults: R = 2 cm, H = 0.6 R, t_apex = 0.25 R,
  t_margin = 0.10 R, muscle_fraction = 0.25) against ``shell_volume_analytic``
  — Pappus/Green, ``V = pi oint rho^2 dz`` over the meridional region, with the
  elliptic-integral arc length and adaptive quadrature, an independent route
  from the mesh — within 2 % at h = R/8 and R/16 (measured: -0.80 %, -0.17 %:
  second order), the muscle-band volume likewise.  The analytic routine itself
  is checked against the closed form for a spherical shell of constant
  thickness (1e-10).
* 2D bell-section area against twice the analytic meridional area, within 2 %
  at two h (measured -0.09 %, -0.03 %); ring area against pi (r_o^2 - r_i^2)
  (polygon error, < 0.1 %).
* Every element positively oriented; the 3D mesh conforming (its boundary a
  closed 2-manifold of Euler characteristic 2: the wall is a thick disc).
* Fibres unit; 3D and ring: ``f0 . e_r = f0 . e_z = 0`` to round-off; section:
  parallel to the element's arc-wise edge (a chord of the layer curve) within
  ``h kappa_max / 2`` (5.0 deg at h = R/16, 2.5 deg at R/32; measured 3.0, 1.6).
* Muscle: subumbrellar half (xi >= 1/2) and sigma >= 1 - f, nowhere else;
  inside the bell and away from the exumbrellar surface; below the band top.
* Max edge <= 1.5 h (3D measured 1.44 h / 1.46 h; section 1.40 h; ring 1.27 h).
* The section is mirror-symmetric under x -> -x: points onto points, cells
  onto cells, muscle, fibres (up to sign), theta 0 <-> pi, arc u <-> 1 - u.
* Mesh sizes (reported): h = R/8: 1395 nodes, 5208 tets; h = R/16: 10125
  nodes, 47088 tets.
"""

from functools import lru_cache

import numpy as np
import pytest
from scipy.spatial import cKDTree

from ibfsi.bodies.bell import (BellProfile, bell_3d, meridional_area_analytic,
                               shell_volume_analytic)
from ibfsi.bodies.geometry import split_prisms
from ibfsi.bodies.section import bell_section, ring
from ibfsi.solid.mesh import orient_positive, simplex_volumes

R = 0.02
H = 0.6 * R
T_A = 0.25 * R
T_M = 0.10 * R
F = 0.25


@lru_cache(maxsize=None)
def _bell(n):
    return bell_3d(h=R / n)


@pytest.fixture(scope="module", params=[8, 16], ids=["h=R/8", "h=R/16"])
def bell(request):
    return _bell(request.param), R / request.param


@pytest.fixture(scope="module", params=[16, 32], ids=["h=R/16", "h=R/32"])
def section(request):
    h = R / request.param
    return bell_section(h=h), h


@pytest.fixture(scope="module")
def annulus():
    return ring(radius=R, thickness=T_M, h=R / 32)


# ---------------------------------------------------------------- analytic reference

def test_analytic_volume_sphere_shell_closed_form():
    t = 0.2 * R   # constant thickness on a hemisphere: V = 2/3 pi (R^3 - (R - t)^3)
    V = shell_volume_analytic(R, R, t, t)
    assert V == pytest.approx(2 / 3 * np.pi * (R**3 - (R - t) ** 3), rel=1e-10)
    A = meridional_area_analytic(R, R, t, t)
    assert A == pytest.approx(np.pi / 4 * (R**2 - (R - t) ** 2), rel=1e-10)


def test_profile_rejects_folding_wall():
    with pytest.raises(ValueError):
        BellProfile(R, 0.3 * R, 0.25 * R, 0.2 * R)   # margin curvature radius H^2/R < t_m


# ---------------------------------------------------------------- 3D bell

def test_bell_volume_matches_analytic(bell):
    g, h = bell
    V = shell_volume_analytic(R)
    assert g.volume() == pytest.approx(V, rel=0.02)
    Vm = shell_volume_analytic(R, sigma_range=(1 - F, 1.0), xi_range=(0.5, 1.0))
    assert g.volumes[g.body_data.muscle].sum() == pytest.approx(Vm, rel=0.02)


def test_bell_volume_converges():
    V = shell_volume_analytic(R)
    e8 = abs(_bell(8).volume() / V - 1)
    e16 = abs(_bell(16).volume() / V - 1)
    assert e16 < e8 / 3     # ~ second order


def test_bell_elements_positive_and_conforming(bell):
    g, _ = bell
    assert np.all(g.volumes > 0)
    faces = np.concatenate([g.cells[:, [0, 1, 2]], g.cells[:, [0, 1, 3]],
                            g.cells[:, [0, 2, 3]], g.cells[:, [1, 2, 3]]])
    faces.sort(axis=1)
    uf, cnt = np.unique(faces, axis=0, return_counts=True)
    assert cnt.max() == 2
    bnd = uf[cnt == 1]
    edges = np.concatenate([bnd[:, [0, 1]], bnd[:, [0, 2]], bnd[:, [1, 2]]])
    ue, ecnt = np.unique(edges, axis=0, return_counts=True)
    assert np.all(ecnt == 2)                        # closed boundary surface
    nv = np.unique(bnd).size
    assert nv - ue.shape[0] + bnd.shape[0] == 2     # Euler characteristic of a sphere


def test_bell_fibres_circumferential(bell):
    g, _ = bell
    f = g.body_data.fibres
    assert np.allclose(np.linalg.norm(f, axis=1), 1.0, atol=1e-12)
    c = g.centroids()
    e_r = c[:, :2] / np.linalg.norm(c[:, :2], axis=1, keepdims=True)
    assert np.abs(np.einsum("nd,nd->n", f[:, :2], e_r)).max() < 1e-12
    assert np.abs(f[:, 2]).max() < 1e-15
    assert np.allclose(g.body_data.theta, np.arctan2(c[:, 1], c[:, 0]))


def test_bell_muscle_band(bell):
    g, _ = bell
    b = g.body_data
    sig, xi = b.element_data["sigma"], b.element_data["xi"]
    expected = (sig >= 1 - F - 1e-9) & (xi >= 0.5 - 1e-9)
    # the band edges are mesh lines, so vertex means decide membership exactly
    assert np.array_equal(b.muscle, expected)
    c = g.centroids()[b.muscle]
    rho, z = np.hypot(c[:, 0], c[:, 1]), c[:, 2]
    assert z.min() > 0 and rho.max() < R                         # inside the bell's hull
    rho_out = R * np.sqrt(1 - (z / H) ** 2)                      # exumbrella at that height
    assert np.all(rho_out - rho > 0.3 * T_M)                     # subumbrellar side
    top = BellProfile().point(1 - F, 0.0)[0, 1]
    assert z.max() < top                                         # near the margin


def test_bell_edge_lengths_and_margin(bell):
    g, h = bell
    b = g.body_data
    L = g.edge_lengths()
    assert L.max() <= 1.5 * h * (1 + 1e-12)
    assert b.n_layers % 2 == 0 and T_A / b.n_layers <= h
    m = b.margin_nodes
    p = g.points[m["index"]]
    assert np.allclose(p[:, 2], 0.0, atol=1e-15)
    assert np.allclose(np.hypot(p[:, 0], p[:, 1]), R - T_M / 2)
    assert np.allclose(np.cos(np.arctan2(p[:, 1], p[:, 0]) - m["angle"]), 1.0)
    assert np.allclose(g.points[m["theta0"]], [R - T_M / 2, 0, 0])
    assert np.allclose(g.points[m["thetapi"]], [-(R - T_M / 2), 0, 0], atol=1e-15)
    assert np.allclose(g.points[b.apex], [0, 0, H])
    assert np.allclose(b.axis, [0, 0, 1])


def test_bell_sizes_manageable(bell):
    g, h = bell
    print(f"bell_3d h=R/{R / h:.0f}: {g.n_nodes} nodes, {g.n_elements} tets, "
          f"{g.body_data.n_layers} layers, max edge {g.edge_lengths().max() / h:.3f} h")
    assert g.n_elements < (10_000 if h > R / 10 else 60_000)


def test_bell_center_shift():
    g0 = _bell(8)
    g1 = bell_3d(h=R / 8, center=(0.1, 0.2, 0.3))
    assert np.allclose(g1.points - g0.points, [0.1, 0.2, 0.3])
    assert np.allclose(g1.body_data.theta, g0.body_data.theta)
    assert np.array_equal(g1.body_data.muscle, g0.body_data.muscle)


def test_split_prisms_conforming_on_shared_face():
    """Two prisms sharing a quad face, under many random global numberings: the
    two halves of the shared face must be the same triangles (6 doubled faces:
    2 inside each prism + 2 on the shared quad) and the volume exact."""
    pts0 = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [0, 1, 1],
                     [1, 1, 0], [1, 1, 1]], float)
    prisms0 = np.array([[0, 1, 2, 3, 4, 5], [6, 2, 1, 7, 5, 4]])
    rng = np.random.default_rng(0)
    for _ in range(50):
        perm = rng.permutation(8)                 # node k is renumbered perm[k]
        pts = np.empty_like(pts0)
        pts[perm] = pts0
        tets, owner = split_prisms(perm[prisms0])
        tets = orient_positive(pts, tets)
        vol = simplex_volumes(pts, tets)
        assert np.all(vol > 0) and vol.sum() == pytest.approx(1.0)
        faces = np.sort(np.concatenate([tets[:, [0, 1, 2]], tets[:, [0, 1, 3]],
                                        tets[:, [0, 2, 3]], tets[:, [1, 2, 3]]]), axis=1)
        _, cnt = np.unique(faces, axis=0, return_counts=True)
        assert cnt.max() == 2 and (cnt == 2).sum() == 6
        assert np.array_equal(owner, [0, 0, 0, 1, 1, 1])


# ---------------------------------------------------------------- 2D bell section

def test_section_area_matches_analytic(section):
    g, h = section
    A = 2 * meridional_area_analytic(R)
    assert g.volume() == pytest.approx(A, rel=0.02)
    Am = 2 * meridional_area_analytic(R, sigma_range=(1 - F, 1.0), xi_range=(0.5, 1.0))
    assert g.volumes[g.body_data.muscle].sum() == pytest.approx(Am, rel=0.02)


def test_section_positive_edges_fibres(section):
    g, h = section
    assert np.all(g.volumes > 0)
    assert g.edge_lengths().max() <= 1.5 * h
    f = g.body_data.fibres
    assert np.allclose(np.linalg.norm(f, axis=1), 1.0)
    x = g.points[g.cells]
    E = np.stack([x[:, 1] - x[:, 0], x[:, 2] - x[:, 1], x[:, 0] - x[:, 2]], axis=1)
    E /= np.linalg.norm(E, axis=2, keepdims=True)
    best = np.abs(np.einsum("nkd,nd->nk", E, f)).max(axis=1)   # the arc-wise edge
    # a chord of length ~h turns by ~h kappa; kappa_max = R / H^2 at the margin
    assert np.arccos(best.min()) < 0.5 * h * R / H**2


def test_section_muscle_theta_arc(section):
    g, _ = section
    b = g.body_data
    c = g.centroids()
    assert np.all(b.theta[c[:, 0] > 0] == 0.0) and np.all(b.theta[c[:, 0] < 0] == np.pi)
    u = b.arc_fraction
    assert u.min() > 0 and u.max() < 1
    assert np.all((u < 0.5) == (c[:, 0] > 0))
    # muscle: within F of the margin-to-apex arc from either margin (u <= F/2 or u >= 1 - F/2)
    assert np.all((u[b.muscle] <= F / 2 + 1e-9) | (u[b.muscle] >= 1 - F / 2 - 1e-9))
    assert np.all(b.element_data["xi"][b.muscle] >= 0.5)
    assert b.muscle[c[:, 0] > 0].sum() == b.muscle[c[:, 0] < 0].sum() > 0
    m = b.margin_nodes
    assert np.allclose(g.points[m["theta0"]], [R - T_M / 2, 0])
    assert np.allclose(g.points[m["thetapi"]], [-(R - T_M / 2), 0])
    assert np.allclose(g.points[b.apex], [0, H])


def test_section_mirror_symmetric(section):
    g, _ = section
    b = g.body_data
    mirrored = g.points * [-1.0, 1.0]
    dist, perm = cKDTree(g.points).query(mirrored)
    assert dist.max() < 1e-12 * R
    assert np.unique(perm).size == g.n_nodes
    key = lambda cells: {tuple(sorted(c)): i for i, c in enumerate(cells)}
    orig = key(g.cells)
    img = [orig.get(tuple(sorted(perm[c]))) for c in g.cells]
    assert None not in img
    img = np.array(img)
    assert np.array_equal(b.muscle, b.muscle[img])
    assert np.allclose(np.abs(np.einsum("nd,nd->n", b.fibres * [-1.0, 1.0], b.fibres[img])), 1.0)
    assert np.allclose(b.theta + b.theta[img], np.pi)
    assert np.allclose(b.arc_fraction + b.arc_fraction[img], 1.0)


# ---------------------------------------------------------------- ring

def test_ring(annulus):
    g = annulus
    b = g.body_data
    h = R / 32
    assert np.all(g.volumes > 0)
    ro, ri = R + T_M / 2, R - T_M / 2
    assert g.volume() == pytest.approx(np.pi * (ro**2 - ri**2), rel=1e-3)
    assert g.edge_lengths().max() <= 1.5 * h
    c = g.centroids()
    e_r = c / np.linalg.norm(c, axis=1, keepdims=True)
    assert np.allclose(np.linalg.norm(b.fibres, axis=1), 1.0)
    assert np.abs(np.einsum("nd,nd->n", b.fibres, e_r)).max() < 1e-12
    assert np.allclose(b.theta, np.arctan2(c[:, 1], c[:, 0]))
    assert b.muscle.all()
    m = b.margin_nodes
    p = g.points[m["index"]]
    assert np.allclose(np.linalg.norm(p, axis=1), R)
    assert np.allclose(np.cos(np.arctan2(p[:, 1], p[:, 0]) - m["angle"]), 1.0)
    assert np.allclose(g.points[m["thetapi"]], [-R, 0], atol=1e-15)
    # symmetric under x -> -x and y -> -y
    for s in ([-1.0, 1.0], [1.0, -1.0]):
        dist, perm = cKDTree(g.points).query(g.points * s)
        assert dist.max() < 1e-12 * R
        cells = {tuple(sorted(c)) for c in g.cells}
        assert {tuple(sorted(perm[c])) for c in g.cells} == cells


def test_ring_muscle_fraction():
    g = ring(radius=R, thickness=T_M, h=R / 64, muscle_fraction=0.5)
    r = np.linalg.norm(g.centroids(), axis=1)
    assert np.all(r[g.body_data.muscle] < R) and np.all(r[~g.body_data.muscle] > R)


# --- the rounded rim (body.rim = "round"; a factor of the forward-swimming study) -----------
# Checked: the 3D wall volume and the muscle band's volume, and the 2D section's area, against
# the Green route with the rim's end curve integrated as phi moves along it (an independent
# route from the mesh generator's tables), converging as h falls; the envelope unchanged
# (radius, margin plane, the mid-layer margin node); the two corners cut back by a (1 - g(0)) =
# 0.68 a along the arc; every element positive; a bad rim value named.

@lru_cache(maxsize=None)
def _round_bell(n):
    return bell_3d(h=R / n, rim="round")


def test_round_rim_volume_matches_analytic_and_converges():
    V = shell_volume_analytic(R, rim="round")
    # the corners removed: for a straight wall, 2 a^2 - a^2 ((1 - c)^1/2 + asin(c^1/2) / c^1/2)
    # = 0.367 a^2 of the meridional section at radius ~R - a; the wall's curvature (radius
    # H^2 / R = 3.6 t_m at the margin) shortens the inner layers' arc, so somewhat less
    corners = 0.367 * (T_M / 2) ** 2 * 2 * np.pi * (R - T_M / 2)
    assert 0.8 * corners < shell_volume_analytic(R) - V < corners
    errs = [abs(_round_bell(n).volume() / V - 1) for n in (8, 16)]
    assert errs[1] < 0.005 and errs[1] < errs[0] / 2
    g = _round_bell(16)
    Vm = shell_volume_analytic(R, sigma_range=(1 - F, 1.0), xi_range=(0.5, 1.0), rim="round")
    assert g.volumes[g.body_data.muscle].sum() == pytest.approx(Vm, rel=0.01)
    assert np.all(g.volumes > 0)


def test_round_rim_section_area_matches_analytic():
    A = 2 * meridional_area_analytic(R, rim="round")
    errs = [abs(bell_section(h=R / n, rim="round").volume() / A - 1) for n in (16, 32)]
    assert errs[1] < 0.002 and errs[1] < errs[0]


def test_round_rim_keeps_the_envelope_and_rounds_the_corners():
    flat, rnd = BellProfile(), BellProfile(rim="round")
    a = T_M / 2
    assert rnd.sigma_round == pytest.approx(1 - a / flat.arc_length)
    # the mid-layer end point does not move; the surfaces' ends are lifted off the margin plane
    assert np.allclose(rnd.point(1.0, 0.5), flat.point(1.0, 0.5), atol=1e-15)
    outer_end = rnd.point(1.0, 0.0)[0]
    cut = (1 - rnd.rim_factor(0.0)) * a                   # 0.68 a of arc, near-vertical wall
    assert outer_end[1] == pytest.approx(cut, rel=0.05)
    assert outer_end[0] <= R
    g = _round_bell(16)
    assert g.points[:, 2].min() == pytest.approx(0.0, abs=1e-15)
    assert np.hypot(g.points[:, 0], g.points[:, 1]).max() <= R * (1 + 1e-12)
    m = g.body_data.margin_nodes["index"]
    assert np.allclose(np.hypot(g.points[m, 0], g.points[m, 1]), R - a, atol=1e-12)
    with pytest.raises(ValueError, match="rim must be one of 'flat', 'round'"):
        BellProfile(rim="square")


# --- a second, sourced shape: the Hoover & Miller (2015) ellipse bell (body.margin_cut) -------
# The ellipse x = a cos(theta), y = b sin(theta), b / a = 1.5, cut at y = -b / 3 (IB2d,
# Hoover_Jellyfish/Make_Jelly_Geometry.m), a uniform 3 mm wall (docs/axisymmetric/
# hoover_miller_shape.md), muscles on the margin-side quarter of the arc.  Checked: margin_cut = 0
# is the old profile to the bit (its formula restated here, and the HEAD mesh's counts and
# volume); the margin radius a (1 - c^2)^(1/2) and apex height b (1 + c); the wall volume
# against a dense polygon of the thick arc (the outer ellipse and its inward parallel curve,
# parametrised by the ellipse angle only: no arc-length table) and the analytic routine against a
# spherical shell segment's closed form; the muscle band = the margin-side quarter of the arc
# (by quadrature of the arc length); the axisymmetric meridian on R >= 0, apex on the axis, its
# revolved volume 2 pi sum A_e R_c against the 3D mesh's.

HM_H, HM_C, HM_T = 1.5 * R, 1.0 / 3.0, 0.15 * R
HM_CASE = "cases/bell_hoover_miller_axisymmetric.toml"


@lru_cache(maxsize=None)
def _hm_bell(n):
    return bell_3d(R, HM_H, HM_T, HM_T, h=R / n, margin_cut=HM_C)


def _hm_profile():
    return BellProfile(R, HM_H, HM_T, HM_T, margin_cut=HM_C)


def _thick_arc_volume(R_, H_, t, c, n=40001):
    """pi oint rho^2 dz around the uniform wall's meridional region as a dense polygon: the outer
    ellipse (R sin(phi), H (cos(phi) + c)), phi in [0, pi/2 + asin(c)], and its parallel curve
    at depth t along the inward normal (exact for each straight segment)."""
    phi = np.linspace(0.0, np.pi / 2 + np.arcsin(c), n)
    outer = np.stack([R_ * np.sin(phi), H_ * (np.cos(phi) + c)], axis=1)
    nrm = np.stack([H_ * np.sin(phi), R_ * np.cos(phi)], axis=1)
    inner = outer - t * nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
    loop = np.concatenate([outer, inner[::-1], outer[:1]])          # closed: the axis segment last
    loop[[0, -2, -1], 0] = 0.0                                      # apices exactly on the axis
    r0, z0, r1, z1 = loop[:-1, 0], loop[:-1, 1], loop[1:, 0], loop[1:, 1]
    return abs(np.pi * np.sum((z1 - z0) * (r0 * r0 + r0 * r1 + r1 * r1) / 3.0))


def test_margin_cut_zero_is_the_old_profile_exactly():
    prof = BellProfile()
    assert prof == BellProfile(margin_cut=0.0) and prof.phi_margin == np.pi / 2
    assert np.array_equal(prof._phi_table, np.linspace(0.0, np.pi / 2, 8193))
    sig = np.linspace(0.0, 1.0, 257)
    phi = prof.phi_of_sigma(sig)
    for xi in (0.0, 0.3, 0.5, 1.0):
        # the hemi-ellipsoid's wall point before margin_cut existed, restated
        old = np.stack([R * np.sin(phi), H * np.cos(phi)], axis=1)
        old = old - (xi * prof.thickness(sig))[:, None] * prof.normal(sig)
        old[sig <= 0.0, 0] = 0.0
        old[sig >= 1.0, 1] = 0.0
        assert np.array_equal(prof.point(sig, xi), old)
    g = _bell(8)                                  # the HEAD generator's mesh, before margin_cut
    assert (g.n_nodes, g.n_elements) == (1395, 5208)
    assert g.volume() == pytest.approx(5.327193573694573e-06, rel=1e-13, abs=0)
    assert shell_volume_analytic(R) == pytest.approx(5.37006320459343e-06, rel=1e-13, abs=0)
    assert shell_volume_analytic(R, margin_cut=0.0) == shell_volume_analytic(R)
    assert meridional_area_analytic(R) == pytest.approx(9.001175852072825e-05, rel=1e-13, abs=0)


def test_margin_cut_rejected_outside_0_1():
    for c in (-0.1, 1.0):
        with pytest.raises(ValueError, match="margin_cut"):
            BellProfile(margin_cut=c)
        with pytest.raises(ValueError, match="margin_cut"):
            shell_volume_analytic(R, margin_cut=c)


def test_hoover_miller_margin_radius_and_apex_height():
    prof = _hm_profile()
    assert prof.margin_radius == pytest.approx(R * np.sqrt(1 - HM_C**2), rel=1e-15)
    assert prof.apex_height == pytest.approx(HM_H * (1 + HM_C), rel=1e-15)
    p = prof.point([0.0, 1.0], 0.0)
    assert np.allclose(p[0], [0.0, HM_H * (1 + HM_C)], rtol=0, atol=1e-15)
    assert np.allclose(p[1], [R * np.sqrt(1 - HM_C**2), 0.0], rtol=0, atol=1e-15)
    # the widest radius a lies above the margin, at the equator z = c H
    outer = prof.point(np.linspace(0, 1, 20001), 0.0)
    k = outer[:, 0].argmax()
    assert outer[k, 0] == pytest.approx(R, rel=1e-7) and outer[k, 1] == pytest.approx(HM_C * HM_H, rel=1e-3)
    # the end face: the normal segment, tilted atan(R c / (H (1 - c^2)^1/2)) = 13.3 deg
    d = prof.point(1.0, 1.0)[0] - p[1]
    assert np.hypot(*d) == pytest.approx(HM_T, rel=1e-12)
    assert np.degrees(np.arctan2(d[1], -d[0])) == pytest.approx(
        np.degrees(np.arctan(R * HM_C / (HM_H * np.sqrt(1 - HM_C**2)))), abs=1e-9)
    g = _hm_bell(8)
    z, rho = g.points[:, 2], np.hypot(g.points[:, 0], g.points[:, 1])
    assert z.min() == 0.0 and z.max() == pytest.approx(HM_H * (1 + HM_C), rel=1e-14)
    assert rho.max() <= R * (1 + 1e-12)
    assert np.allclose(g.points[g.body_data.apex], [0, 0, HM_H * (1 + HM_C)], rtol=0, atol=1e-15)
    mid = prof.point(1.0, 0.5)[0]
    m = g.body_data.margin_nodes["index"]
    assert np.allclose(np.hypot(g.points[m, 0], g.points[m, 1]), mid[0], rtol=0, atol=1e-15)
    assert np.allclose(g.points[m, 2], mid[1], rtol=0, atol=1e-15) and mid[1] > 0


def test_hoover_miller_wall_volume():
    V_poly = _thick_arc_volume(R, HM_H, HM_T, HM_C)
    V = shell_volume_analytic(R, HM_H, HM_T, HM_T, margin_cut=HM_C)
    assert V == pytest.approx(V_poly, rel=1e-6)
    for n in (8, 16):
        assert _hm_bell(n).volume() == pytest.approx(V_poly, rel=0.02)
        assert np.all(_hm_bell(n).volumes > 0)
    assert abs(_hm_bell(16).volume() / V - 1) < abs(_hm_bell(8).volume() / V - 1) / 3
    # the analytic route's cut, on a sphere: the shell segment (2 pi / 3)(R^3 - (R - t)^3)(1 + c)
    t = 0.2 * R
    assert shell_volume_analytic(R, R, t, t, margin_cut=0.5) == pytest.approx(
        2 / 3 * np.pi * (R**3 - (R - t) ** 3) * 1.5, rel=1e-10)
    assert _thick_arc_volume(R, R, t, 0.5) == pytest.approx(
        2 / 3 * np.pi * (R**3 - (R - t) ** 3) * 1.5, rel=1e-6)
    A = 2 * meridional_area_analytic(R, HM_H, HM_T, HM_T, margin_cut=HM_C)
    assert bell_section(R, HM_H, HM_T, HM_T, h=R / 32, margin_cut=HM_C).volume() == pytest.approx(A, rel=0.02)


def test_hoover_miller_muscle_is_the_margin_side_quarter_of_the_arc():
    from scipy.integrate import quad

    prof = _hm_profile()
    speed = lambda p: np.hypot(R * np.cos(p), HM_H * np.sin(p))
    phi_m = np.pi / 2 + np.arcsin(HM_C)
    S = quad(speed, 0.0, phi_m, epsabs=0, epsrel=1e-13)[0]
    assert prof.arc_length == pytest.approx(S, rel=1e-7)
    phi_top = float(prof.phi_of_sigma(1 - F))               # the band's top edge
    assert quad(speed, phi_top, phi_m, epsabs=0, epsrel=1e-13)[0] == pytest.approx(S / 4, rel=1e-6)
    g = _hm_bell(16)
    b = g.body_data
    sig, xi = b.element_data["sigma"], b.element_data["xi"]
    assert np.array_equal(b.muscle, (sig >= 1 - F - 1e-9) & (xi >= 0.5 - 1e-9))
    Vm = shell_volume_analytic(R, HM_H, HM_T, HM_T, sigma_range=(1 - F, 1.0), xi_range=(0.5, 1.0),
                               margin_cut=HM_C)
    assert g.volumes[b.muscle].sum() == pytest.approx(Vm, rel=0.02)
    c = g.centroids()[b.muscle]
    z_top = prof.point(1 - F, 0.0)[0, 1]
    assert c[:, 2].max() < z_top and c[:, 2].min() > 0
    s = bell_section(R, HM_H, HM_T, HM_T, h=R / 32, margin_cut=HM_C)
    u = s.body_data.arc_fraction[s.body_data.muscle]
    assert np.all((u <= F / 2 + 1e-9) | (u >= 1 - F / 2 - 1e-9))
    assert s.body_data.muscle[s.centroids()[:, 0] > 0].sum() == s.body_data.muscle[s.centroids()[:, 0] < 0].sum() > 0


@pytest.fixture(scope="module")
def hm_meridian():
    """The case file's bell (radius 0.02, height 0.03, margin_cut 1/3, 3 mm wall) as
    grid.geometry = "axisymmetric" builds it (bell_meridian), at h = R/32, margin plane at z = 0."""
    from pathlib import Path

    from ibfsi.bodies.bell_shapes import bell_meridian
    from ibfsi.io.case import load_case

    case = load_case(Path(__file__).resolve().parents[2] / HM_CASE)
    b = case.body
    assert (b.radius, b.height, b.margin_cut, b.apex_thickness, b.margin_thickness, b.muscle_fraction) \
        == pytest.approx((R, HM_H, HM_C, HM_T, HM_T, F), rel=1e-15)
    return bell_meridian(b, (0.0, 0.0), R / 32)


def test_hoover_miller_meridian_on_the_half_plane(hm_meridian):
    m = hm_meridian
    assert m.points[:, 0].min() == 0.0 and np.all(m.points[:, 0] >= 0.0)
    apex = m.points[m.body_data.apex]
    assert apex[0] == 0.0 and apex[1] == pytest.approx(HM_H * (1 + HM_C), rel=1e-14)
    assert m.points[:, 1].min() == pytest.approx(0.0, abs=1e-15)
    assert m.points[:, 0].max() <= R * (1 + 1e-12)
    assert np.all(m.volumes > 0) and m.body_data.muscle.any()


def test_hoover_miller_meridian_revolved_volume_matches_3d(hm_meridian):
    m = hm_meridian
    Rc = m.points[m.cells, 0].mean(axis=1)
    V_rev = 2 * np.pi * np.sum(m.volumes * Rc)
    assert V_rev == pytest.approx(_hm_bell(16).volume(), rel=0.02)
    assert V_rev == pytest.approx(shell_volume_analytic(R, HM_H, HM_T, HM_T, margin_cut=HM_C), rel=0.005)
    # the muscle band likewise
    Vm = 2 * np.pi * np.sum((m.volumes * Rc)[m.body_data.muscle])
    g = _hm_bell(16)
    assert Vm == pytest.approx(g.volumes[g.body_data.muscle].sum(), rel=0.02)
