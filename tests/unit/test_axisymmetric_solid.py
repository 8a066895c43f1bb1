"""The solid of the axisymmetric (r, z) mode (:mod:`ibfsi.solid.axisymmetric`): P1 triangles of
the meridional section with the hoop stretch ``F_tt = r_c / R_c``, forces per radian.

What is checked, and against what:
  * the kernel's forces are minus the gradient of the discrete energy
    ``E = sum_e A_e R_c [W(F_e) + W_a]`` (central finite differences of the NumPy energy) on a
    deformed bell meridian whose apex elements touch the axis, with hoop, in-plane and oblique
    fibres, for each registered material law; they equal the NumPy reference forces, and the
    kernel's J equals ``det F`` (hoop included);
  * symmetries: the identity and a rigid translation along z give zero force (round-off); a
    translation in r does not (it stretches the hoops): its forces point toward the axis, and for
    any configuration the forces sum to ``(- sum_e A_e P_tt, 0)`` (the hoop-stress resultant);
  * closed forms: a thick-walled cylinder under ``r = lambda R, z = Z`` (plane strain in z) is a
    patch test -- interior forces zero, boundary forces summing to ``-/+ R_o,i H P_rR`` with the
    neo-Hookean ``P(diag(lambda, 1, lambda))``, energy ``W(diag(lambda, 1, lambda)) H (R_o^2 -
    R_i^2) / 2`` -- exact to round-off, since the P1 fields and the centroid rule are exact there;
    the non-uniform isochoric inflation ``r^2 = R^2 + c`` of the same tube converges to its exact
    energy (1D quadrature) at second order; a ball's section (half disc) under ``x = lambda X``
    has energy ``W(lambda I) sum_e A_e R_c``, converging to ``W(lambda I) 2 R^3 / 3`` at second
    order (the polygon's error only);
  * consistency with 3D: the bell meridian revolved into tetrahedra (:func:`revolve`, checked
    conforming), under an axisymmetric deformation with hoop muscle tension: the 3D energy
    (:class:`ibfsi.solid.fem.ElasticForces`) converges to 2 pi x the axisymmetric one, and the 3D
    nodal forces summed round each ring to 2 pi x the force per radian, as section and azimuth
    are refined together;
  * the hoop muscle of the bell (the body keys of ``cases/bell_swim_3d.toml``): tension on the
    muscle elements pulls every muscle node, the margin included, toward the axis; the total z
    force vanishes and the total r force is minus the tension times the muscle's section area.
"""

import math
import tomllib

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.spatial import Delaunay

from ibfsi.bodies.section import bell_section
from ibfsi.solid.axisymmetric import (AxisymmetricForces, axis_nodes, centroid_radii, fibres_3,
                                      hoop_fibres, meridional_half, revolve)
from ibfsi.solid.fem import ElasticForces
from ibfsi.solid.materials import NeoHookean, SaintVenantKirchhoff
from ibfsi.solid.mesh import SolidMesh
from tests.helpers import CASES

MU, LAM = 100.0, 200.0
NEO = NeoHookean(MU, LAM)
LAWS = {"neo_hookean": NEO, "saint_venant_kirchhoff": SaintVenantKirchhoff(MU, LAM)}

with open(CASES / "bell_swim_3d.toml", "rb") as fh:
    _CASE = tomllib.load(fh)
BELL_KEYS = {k: _CASE["body"][k] for k in ("radius", "height", "apex_thickness", "margin_thickness",
                                           "muscle_fraction")}
R_BELL = BELL_KEYS["radius"]
CASE_H = _CASE["grid"]["length"][0] / _CASE["grid"]["cells"][0] / _CASE["body"]["point_density"]
TENSION = _CASE["activation"]["tension_ratio"] * _CASE["material"]["shear_modulus"]


def bell_meridian(h):
    return meridional_half(bell_section(h=h, **BELL_KEYS))


def rectangle(r0, r1, z0, z1, nr, nz):
    """Structured triangles of ``[r0, r1] x [z0, z1]``, diagonals alternating (no bias)."""
    R, Z = np.meshgrid(np.linspace(r0, r1, nr + 1), np.linspace(z0, z1, nz + 1), indexing="ij")
    points = np.stack([R.ravel(), Z.ravel()], axis=1)
    i, k = np.meshgrid(np.arange(nr), np.arange(nz), indexing="ij")
    i, k = i.ravel(), k.ravel()
    n = lambda i, k: i * (nz + 1) + k
    a, b, c, d = n(i, k), n(i + 1, k), n(i + 1, k + 1), n(i, k + 1)
    rising = (i + k) % 2 == 0
    t1 = np.where(rising[:, None], np.stack([a, b, c], 1), np.stack([a, b, d], 1))
    t2 = np.where(rising[:, None], np.stack([a, c, d], 1), np.stack([b, c, d], 1))
    return SolidMesh(points, np.concatenate([t1, t2]))


def half_disc(radius, n):
    """The meridional section of a ball: rings of radius ``k/n``, nodes one ``radius/n`` apart
    along each half circle (ends on the axis), Delaunay triangulated."""
    pts = [np.zeros((1, 2))]
    for k in range(1, n + 1):
        a = np.linspace(-math.pi / 2, math.pi / 2, max(2, math.ceil(math.pi * k)) + 1)
        pts.append(radius * k / n * np.stack([np.cos(a), np.sin(a)], axis=1))
    p = np.concatenate(pts)
    p[np.abs(p[:, 0]) < 1e-14 * radius, 0] = 0.0
    return SolidMesh(p, Delaunay(p).simplices)


def neo_P(F):
    return NEO.pk1(np.asarray(F, dtype=float)[None])[0]


def smooth_map(points, a=0.08, b=0.06):
    """An axisymmetric, non-affine deformation that keeps the axis: r = R g(R, Z), z = Z + ..."""
    R, Z = points[:, 0] / R_BELL, points[:, 1] / R_BELL
    r = points[:, 0] * (1.0 + a * np.cos(2.0 * Z) - b * R**2)
    z = points[:, 1] + R_BELL * (b * R**2 + 0.5 * a * R * Z)
    return np.stack([r, z], axis=1)


# -- forces = -grad E ------------------------------------------------------------------------
@pytest.mark.parametrize("law", sorted(LAWS))
def test_forces_are_minus_energy_gradient_with_axis_elements(law):
    mesh = bell_meridian(R_BELL / 4)
    on_axis = axis_nodes(mesh)
    Rc = centroid_radii(mesh)
    touching = np.isin(mesh.cells, on_axis).any(axis=1)
    assert on_axis.size >= 2 and touching.sum() >= 2     # elements with nodes on the axis
    rng = np.random.default_rng(3)
    h = R_BELL / 4
    x = smooth_map(mesh.points) + 0.03 * h * rng.standard_normal(mesh.points.shape)
    # fibres: hoop, in-plane (the section's layer tangent), oblique, none
    f0 = hoop_fibres(mesh.n_elements)
    kind = np.arange(mesh.n_elements) % 4
    f0[kind == 1] = fibres_3(mesh.body_data.fibres, mesh.n_elements)[kind == 1]
    f0[kind == 2] = rng.standard_normal((int((kind == 2).sum()), 3))
    f0[kind == 3] = 0.0
    T = 3.0 * MU * rng.random(mesh.n_elements)
    af = AxisymmetricForces(mesh, LAWS[law], fibres=f0)
    f = af.forces(x, T)
    assert af.J.min() > 0.5

    eps = 1e-6 * h
    fd = np.zeros_like(f)
    for a in range(mesh.n_nodes):
        for c in range(2):
            xp, xm = x.copy(), x.copy()
            xp[a, c] += eps
            xm[a, c] -= eps
            fd[a, c] = -(af.energy(xp, T) - af.energy(xm, T)) / (2 * eps)
    err = np.linalg.norm(f - fd) / np.linalg.norm(fd)
    print(f"{law}: |f - f_FD| / |f_FD| = {err:.2e} ({mesh.n_nodes} nodes, "
          f"{touching.sum()} elements on the axis)")
    assert err < 1e-7
    # the axis elements' rows alone (the hoop term's limit there)
    ax = np.unique(mesh.cells[touching])
    assert np.linalg.norm(f[ax] - fd[ax]) / np.linalg.norm(fd[ax]) < 1e-7

    f_ref, J_ref = af.reference_forces(x, T)
    assert np.abs(f - f_ref).max() <= 1e-12 * np.abs(f_ref).max()
    F = af.deformation_gradients(x)
    np.testing.assert_allclose(af.J, np.linalg.det(F[:, :2, :2]) * F[:, 2, 2], rtol=1e-13)
    np.testing.assert_allclose(J_ref, af.J, rtol=1e-13)
    np.testing.assert_allclose(F[:, 2, 2], x[mesh.cells, 0].mean(1) / Rc, rtol=1e-15)


# -- symmetries --------------------------------------------------------------------------------
def test_identity_and_z_translation_are_force_free_r_translation_is_not():
    mesh = bell_meridian(R_BELL / 8)
    af = AxisymmetricForces(mesh, NEO, fibres=False)
    scale = MU * float(np.sum(mesh.volumes))         # N/rad: the forces of an O(1) strain
    X = mesh.points
    f_id = af.forces(X)
    f_z = af.forces(X + np.array([0.0, 0.37 * R_BELL]))
    print(f"identity max|f| / (mu A) = {np.abs(f_id).max() / scale:.1e}, "
          f"z translation {np.abs(f_z).max() / scale:.1e}")
    assert np.abs(f_id).max() <= 1e-13 * scale
    assert np.abs(f_z).max() <= 1e-13 * scale

    # a rigid shift in r stretches every hoop (F_tt = 1 + c / R_c): a net pull toward the axis
    c = 0.05 * R_BELL
    x = X + np.array([c, 0.0])
    f = af.forces(x)
    P = NEO.pk1(af.deformation_gradients(x))
    assert np.abs(f).max() > 1e-3 * scale
    assert np.all(P[:, 2, 2] > 0)
    assert f[:, 0].sum() < 0
    # totals: in-plane terms cancel per element; the hoop terms leave -sum A_e P_tt in r, 0 in z
    np.testing.assert_allclose(f[:, 0].sum(), -np.sum(mesh.volumes * P[:, 2, 2]), rtol=1e-12)
    assert abs(f[:, 1].sum()) <= 1e-12 * np.abs(f).sum()


# -- closed forms ------------------------------------------------------------------------------
@pytest.mark.parametrize("lam", [1.2, 0.9])
def test_thick_cylinder_uniform_expansion_matches_closed_form(lam):
    """``r = lambda R``: F = diag(lambda, 1, lambda) everywhere, P_rR = P_tt, so the interior is
    in equilibrium and the boundaries carry ``f = -R P N`` per unit length: the outer one
    ``-R_o H P_rR`` (inward for lambda > 1: the stretched wall pulls back), the inner one
    ``+R_i H P_rR`` (outward: radial stretch, nothing inside to balance it)."""
    Ri, Ro, H = 0.5, 1.0, 0.4
    mesh = rectangle(Ri, Ro, 0.0, H, 10, 8)
    af = AxisymmetricForces(mesh, NEO, fibres=False)
    x = mesh.points * np.array([lam, 1.0])
    f = af.forces(x)
    F = np.diag([lam, 1.0, lam])
    P = neo_P(F)
    R = mesh.points[:, 0]
    outer, inner = np.isclose(R, Ro), np.isclose(R, Ri)
    interior = ~(outer | inner | np.isclose(mesh.points[:, 1], 0) | np.isclose(mesh.points[:, 1], H))
    scale = Ro * H * abs(P[0, 0])
    e_int = np.abs(f[interior]).max() / scale
    e_out = abs(f[outer, 0].sum() / (-Ro * H * P[0, 0]) - 1)
    e_in = abs(f[inner, 0].sum() / (Ri * H * P[0, 0]) - 1)
    W = NEO.energy_density(F)
    e_E = abs(af.energy(x) / (W * H * (Ro**2 - Ri**2) / 2) - 1)
    print(f"lambda {lam}: interior {e_int:.1e}, outer {e_out:.1e}, inner {e_in:.1e}, energy {e_E:.1e}")
    assert max(e_int, e_out, e_in, e_E) < 1e-12
    sign = np.sign(lam - 1.0)
    assert np.all(sign * f[outer, 0] < 0)          # outer wall pulled back toward R_o
    assert sign * f[:, 0].sum() < 0                # net: inward for an expansion
    # the solid cylinder (R_i = 0, a section touching the axis): all boundary r forces inward
    solid = rectangle(0.0, Ro, 0.0, H, 10, 8)
    fs = AxisymmetricForces(solid, NEO, fibres=False).forces(solid.points * np.array([lam, 1.0]))
    so = np.isclose(solid.points[:, 0], Ro)
    np.testing.assert_allclose(fs[so, 0].sum(), -Ro * H * P[0, 0], rtol=1e-12)
    ax = axis_nodes(solid)
    assert np.abs(fs[ax, 0]).max() < 1e-12 * scale  # r = lambda R keeps the axis: no r reaction


def test_thick_cylinder_inflation_energy_converges_at_second_order():
    """Isochoric plane-strain inflation ``r^2 = R^2 + c``: W = mu/2 (R^2/r^2 + r^2/R^2 - 2) exactly
    (J = 1); the discrete energy (piecewise-linear r, centroid hoop) converges at O(h^2)."""
    Ri, Ro, H, c = 0.5, 1.0, 0.3, 0.3
    exact = H * quad(lambda R: 0.5 * MU * (R * R / (R * R + c) + (R * R + c) / (R * R) - 2) * R,
                     Ri, Ro, epsabs=0, epsrel=1e-13)[0]
    errs = []
    for n in (4, 8, 16):
        mesh = rectangle(Ri, Ro, 0.0, H, n, max(2, n // 2))
        x = np.stack([np.sqrt(mesh.points[:, 0] ** 2 + c), mesh.points[:, 1]], axis=1)
        errs.append(abs(AxisymmetricForces(mesh, NEO, fibres=False).energy(x) / exact - 1))
    orders = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    print(f"inflation energy rel. errors {['%.2e' % e for e in errs]}, orders {['%.2f' % o for o in orders]}")
    assert errs[-1] < 2e-3
    assert min(orders) > 1.8


def test_ball_uniform_dilation_energy_matches_closed_form():
    """``x = lambda X`` of a ball: F = lambda I in every element (the centroid hoop ratio of a
    linear field is exact), so E = W(lambda I) sum_e A_e R_c, and sum_e A_e R_c (the centroid
    rule, exact for R on a triangle) -> int R dR dZ = 2 R^3 / 3 over the half disc at O(h^2)."""
    lam, Rb = 1.15, 0.01
    W = NEO.energy_density(lam * np.eye(3))
    p = neo_P(lam * np.eye(3))[0, 0]
    errs = []
    for n in (4, 8, 16):
        mesh = half_disc(Rb, n)
        af = AxisymmetricForces(mesh, NEO, fibres=False)
        x = lam * mesh.points
        E = af.energy(x)
        assert abs(E / (W * np.sum(mesh.volumes * centroid_radii(mesh))) - 1) < 1e-12
        errs.append(abs(E / (W * 2 * Rb**3 / 3) - 1))
        f = af.forces(x)
        np.testing.assert_allclose(f[:, 0].sum(), -p * mesh.volume(), rtol=1e-12)   # hoop resultant
        assert abs(f[:, 1].sum()) < 1e-12 * np.abs(f).sum()
        # (the two poles, axis nodes on the surface, carry r forces -int N_a R p N_r dS != 0:
        # the reactions of the axis condition r = 0, which the solver imposes)
    orders = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    print(f"ball energy rel. errors {['%.2e' % e for e in errs]}, orders {['%.2f' % o for o in orders]}")
    assert errs[-1] < 2e-3
    assert min(orders) > 1.8


# -- 3D ----------------------------------------------------------------------------------------
def test_revolved_section_matches_3d_solid():
    """The meridian revolved into tets (one node per axis node, collapsed prisms' empty tets
    dropped), deformed axisymmetrically with hoop muscle tension: 2 pi E_axi vs E_3D, and the 3D
    forces summed round each ring vs 2 pi f_axi."""
    e_E, e_f = [], []
    for h in (R_BELL / 8, R_BELL / 16, R_BELL / 32):
        mesh = bell_meridian(h)
        n_az = 4 * math.ceil(2 * math.pi * R_BELL / (4 * h))
        rev = revolve(mesh, n_az)
        m3 = rev.mesh
        # conforming: the only boundary facets are the revolved section boundary's (an edge
        # off the axis gives 2 n_az triangles, one with an end on the axis n_az, one on it none)
        b = mesh.boundary_facets()
        on_ax = np.isin(b, axis_nodes(mesh)).sum(axis=1)
        expected = n_az * np.sum(np.choose(on_ax, [2, 1, 0]))
        assert m3.boundary_facets().shape[0] == expected
        assert m3.volume() < 2 * math.pi * np.sum(mesh.volumes * centroid_radii(mesh))  # chordal

        T = np.where(mesh.body_data.muscle, TENSION, 0.0)
        x = smooth_map(mesh.points)
        af = AxisymmetricForces(mesh, NEO)            # hoop fibres
        E_axi = af.energy(x, T)
        f_axi = af.forces(x, T)
        ef = ElasticForces(m3, NEO, fibres=rev.fibres)
        x3 = rev.positions(x)
        T3 = T[rev.owner]
        E_3d = ef.energy(x3, T3)
        f3 = ef.zeros()
        ef.nodal_forces(x3, T3, f3)
        # ring sums: sum_j f3(a, j) . e_r(phi_j) and . e_z
        phi = 2 * math.pi * np.arange(n_az) / n_az
        ring_r = np.sum(f3[rev.ids, 0] * np.cos(phi) + f3[rev.ids, 1] * np.sin(phi), axis=1)
        ring_z = np.sum(f3[rev.ids, 2], axis=1)
        ax = axis_nodes(mesh)
        ring_z[ax] = f3[rev.ids[ax, 0], 2]            # one node stands for the whole axis ring
        off = np.setdiff1d(np.arange(mesh.n_nodes), ax)
        g = np.concatenate([ring_r[off], ring_z]) / (2 * math.pi)
        g_axi = np.concatenate([f_axi[off, 0], f_axi[:, 1]])
        e_E.append(abs(E_3d / (2 * math.pi * E_axi) - 1))
        e_f.append(np.linalg.norm(g - g_axi) / np.linalg.norm(g_axi))
        print(f"h = R/{R_BELL / h:.0f}, n_az = {n_az}, {m3.n_elements} tets: energy {e_E[-1]:.2e}, "
              f"ring forces {e_f[-1]:.2e}")
    o_E = [math.log2(e_E[i] / e_E[i + 1]) for i in range(2)]
    o_f = [math.log2(e_f[i] / e_f[i + 1]) for i in range(2)]
    print(f"orders: energy {['%.2f' % o for o in o_E]}, ring forces {['%.2f' % o for o in o_f]}")
    assert e_E[-1] < 5e-4 and min(o_E) > 1.8
    assert e_f[-1] < 2e-3 and min(o_f) > 1.5


# -- the hoop muscle -------------------------------------------------------------------------
def test_hoop_muscle_pulls_the_margin_toward_the_axis():
    """The bell of cases/bell_swim_3d.toml (its body keys and node spacing), the case's tension
    on the muscle elements, fibres e_theta: P_tt gains T F_tt, every muscle node is pulled toward
    the axis (f_r < 0), the margin node among them, and no node moves in z at rest.

    Totals: the energy is invariant under z -> z + c, so sum f_z = 0; it is not invariant under
    r -> r + c (the hoops' length changes), so sum f_r != 0: it is the hoop resultant
    -sum_e A_e P_tt, here -T x (muscle section area) -- in 3D a ring of tension N (= T A) pulls
    inward N per radian, balanced round the circle (sum_j N e_r(phi_j) dphi = 0)."""
    mesh = bell_meridian(CASE_H)
    d = mesh.body_data
    muscle = d.muscle
    assert muscle.any() and not muscle.all()
    T = np.where(muscle, TENSION, 0.0)
    af = AxisymmetricForces(mesh, NEO)
    X = mesh.points
    f = af.forces(X, T)
    nodes = np.unique(mesh.cells[muscle])
    margin = d.margin_nodes["theta0"]
    assert margin in nodes and X[margin, 1] == 0.0 and X[margin, 0] > 0.9 * R_BELL
    assert np.all(f[nodes, 0] < 0) and f[margin, 0] < 0
    assert np.abs(f[:, 1]).max() <= 1e-12 * np.abs(f).max()          # at rest: P_2D = 0
    rest = np.setdiff1d(np.arange(mesh.n_nodes), nodes)
    assert np.abs(f[rest]).max() <= 1e-12 * np.abs(f).max()
    A_muscle = mesh.volumes[muscle].sum()
    np.testing.assert_allclose(f[:, 0].sum(), -TENSION * A_muscle, rtol=1e-12)
    print(f"{mesh.n_elements} elements, {muscle.sum()} muscle; sum f_r = {f[:, 0].sum():.4e} N/rad "
          f"= -T A_muscle; margin node f_r = {f[margin, 0]:.3e} N/rad")

    # a deformed bell (the margin already drawn in): the muscle's own forces still point inward
    # at the margin, the totals obey the same two identities
    x = smooth_map(X)
    f_act = af.forces(x, T) - af.forces(x)
    assert f_act[margin, 0] < 0 and np.all(f_act[nodes, 0] < 0)
    f = af.forces(x, T)
    P = NEO.pk1(af.deformation_gradients(x))
    P[:, 2, 2] += T * af.deformation_gradients(x)[:, 2, 2]
    assert abs(f[:, 1].sum()) <= 1e-12 * np.abs(f).sum()
    np.testing.assert_allclose(f[:, 0].sum(), -np.sum(mesh.volumes * P[:, 2, 2]), rtol=1e-10)


def test_input_checks():
    mesh = rectangle(-0.1, 1.0, 0.0, 1.0, 2, 2)
    with pytest.raises(ValueError, match="R < 0"):
        AxisymmetricForces(mesh, NEO)
    good = rectangle(0.0, 1.0, 0.0, 1.0, 2, 2)
    af = AxisymmetricForces(good, NEO)
    with pytest.raises(ValueError, match="tension"):
        af.forces(good.points, np.zeros(3))
    with pytest.raises(ValueError, match="fibres"):
        AxisymmetricForces(good, NEO, fibres=np.zeros((good.n_elements, 4)))
    with pytest.raises(ValueError, match="bell_section"):
        meridional_half(good)
