"""Validation of the P1 reference mesh and of the mesh generators.

What is checked, and against what:
  * reference geometry of single elements (volumes, shape-function gradients, lumped volumes)
    against hand values; automatic re-orientation (the one rule, orient_positive) and the edge
    helpers; rejection of malformed input;
  * kinematics: under x = A X every element has J = det A and the volume scales by det A;
  * boundary: facets are outward (divergence theorem: sum N_f A_f = 0 and
    1/d sum x_f . N_f A_f = V), 2D loops run counter-clockwise outside and clockwise around holes;
  * generators (disk, annulus, ellipse, ball, spherical shell, ellipsoid): volume within 2% of
    the analytic value, positive elements, conforming (every facet in one or two elements),
    boundary nodes on the analytic surface, edges <= 1.5 h;
  * meshio round trip through a .vtu file.
"""

import math

import meshio
import numpy as np
import pytest

from ibfsi.solid import shapes
from ibfsi.solid.mesh import SolidMesh, edge_lengths, orient_positive, simplex_volumes, unique_edges

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
TET = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])


def test_unit_square_reference_geometry():
    """Two triangles of the unit square, one given clockwise: it is re-oriented; areas 1/2;
    sum_a grad N_a = 0 and sum_a X_a (x) grad N_a = I per element; lumped volumes 1/6, 1/3;
    four outward boundary edges forming one counter-clockwise loop of area 1."""
    mesh = SolidMesh(SQUARE, [[0, 1, 2], [0, 2, 3][::-1]])
    assert mesh.n_reoriented == 1 and mesh.cells.dtype == np.int32
    np.testing.assert_allclose(mesh.volumes, [0.5, 0.5])
    np.testing.assert_allclose(mesh.grad_N.sum(axis=1), 0.0, atol=1e-15)
    completeness = np.einsum("eai,eaj->eij", mesh.points[mesh.cells], mesh.grad_N)
    np.testing.assert_allclose(completeness, np.broadcast_to(np.eye(2), (2, 2, 2)), atol=1e-15)
    np.testing.assert_allclose(mesh.node_volumes, [1 / 3, 1 / 6, 1 / 3, 1 / 6])
    assert len(mesh.boundary_facets()) == 4
    centre = SQUARE.mean(axis=0)
    mid = mesh.points[mesh.boundary_facets()].mean(axis=1)
    assert np.all(np.einsum("ij,ij->i", mesh.facet_normals(), mid - centre) > 0)
    (loop,) = mesh.boundary_loops()
    assert mesh.enclosed_area_of_loop(None, loop) == pytest.approx(1.0)
    assert mesh.enclosed_volume() == pytest.approx(1.0)


def test_reference_tetrahedron():
    """Unit corner tetrahedron: V = 1/6, grad N_0 = -(1,1,1), grad N_k = e_k, Dm_inv = I;
    its four faces are the boundary, with outward normals of total zero."""
    mesh = SolidMesh(TET, [[0, 1, 3, 2]])  # negatively oriented on input: the last two swapped back
    assert mesh.n_reoriented == 1 and mesh.cells.tolist() == [[0, 1, 2, 3]]
    assert mesh.volume() == pytest.approx(1 / 6)
    np.testing.assert_allclose(mesh.Dm_inv[0], np.eye(3))
    np.testing.assert_allclose(mesh.grad_N[0], np.vstack([-np.ones(3), np.eye(3)]))
    np.testing.assert_allclose(mesh.node_volumes, np.full(4, 1 / 24))
    assert len(mesh.boundary_facets()) == 4
    np.testing.assert_allclose(mesh.facet_normals().sum(axis=0), 0.0, atol=1e-15)
    assert mesh.enclosed_volume() == pytest.approx(1 / 6)


def test_one_orientation_rule_and_edge_helpers():
    """orient_positive is the constructor's rule (last two nodes swapped where det D_m < 0,
    nothing else touched); edges() are the unique sorted node pairs, their lengths |x_j - x_i|."""
    rng = np.random.default_rng(1)
    pts = rng.normal(size=(30, 3))
    cells = np.array([rng.choice(30, 4, replace=False) for _ in range(40)])
    oriented = orient_positive(pts, cells)
    assert np.all(simplex_volumes(pts, oriented) > 0)
    neg = simplex_volumes(pts, cells) < 0
    assert np.array_equal(oriented[~neg], cells[~neg])
    assert np.array_equal(oriented[neg], cells[neg][:, [0, 1, 3, 2]])
    mesh = SolidMesh(pts, cells)
    assert np.array_equal(mesh.cells, oriented) and mesh.n_reoriented == neg.sum()
    brute = sorted({tuple(sorted((c[i], c[j]))) for c in cells for i in range(4) for j in range(i + 1, 4)})
    assert mesh.edges().tolist() == [list(e) for e in brute]
    assert np.array_equal(unique_edges(cells), mesh.edges())
    np.testing.assert_allclose(mesh.edge_lengths(), [np.linalg.norm(pts[j] - pts[i]) for i, j in brute], rtol=1e-14)
    np.testing.assert_array_equal(edge_lengths(pts, cells), mesh.edge_lengths())
    with pytest.raises(ValueError, match="degenerate"):
        orient_positive(pts, [[0, 1, 2, 2]])


@pytest.mark.parametrize("points, cells, message", [
    (SQUARE, [[0, 1, 4]], "indices"),
    (SQUARE, [[0, 1, -1]], "indices"),
    (SQUARE, [[0, 1, 1]], "degenerate"),
    (np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]), [[0, 1, 2]], "degenerate"),
    (SQUARE, [[0, 1, 2, 3]], "cells must have shape"),
    (SQUARE, np.array([[0.0, 1.0, 2.0]]), "integers"),
    (np.zeros((4, 4)), [[0, 1, 2, 3, 0]], "points must have shape"),
])
def test_malformed_input_is_rejected(points, cells, message):
    with pytest.raises(ValueError, match=message):
        SolidMesh(points, cells)


MESHES = {
    "disk": (lambda h: shapes.disk(1.0, (0.3, -0.1), h), math.pi, 2),
    "annulus": (lambda h: shapes.annulus(0.5, 1.0, (0.2, 0.0), h), 0.75 * math.pi, 2),
    "ellipse": (lambda h: shapes.ellipse((1.0, 0.6), None, h), 0.6 * math.pi, 2),
    "ball": (lambda h: shapes.ball(1.0, (0.1, 0.2, 0.3), h), 4 / 3 * math.pi, 3),
    "spherical_shell": (lambda h: shapes.spherical_shell(0.6, 1.0, None, h), 4 / 3 * math.pi * (1 - 0.6**3), 3),
    "ellipsoid": (lambda h: shapes.ellipsoid((1.0, 0.8, 0.5), None, h), 4 / 3 * math.pi * 0.4, 3),
}


def on_boundary_residual(name, x):
    """Distance-like residual of boundary nodes from the analytic boundary surfaces."""
    if name == "disk":
        return np.abs(np.linalg.norm(x - [0.3, -0.1], axis=1) - 1.0)
    if name == "annulus":
        r = np.linalg.norm(x - [0.2, 0.0], axis=1)
        return np.minimum(np.abs(r - 0.5), np.abs(r - 1.0))
    if name == "ellipse":
        return np.abs(np.linalg.norm(x / [1.0, 0.6], axis=1) - 1.0)
    if name == "ball":
        return np.abs(np.linalg.norm(x - [0.1, 0.2, 0.3], axis=1) - 1.0)
    if name == "spherical_shell":
        r = np.linalg.norm(x, axis=1)
        return np.minimum(np.abs(r - 0.6), np.abs(r - 1.0))
    return np.abs(np.linalg.norm(x / [1.0, 0.8, 0.5], axis=1) - 1.0)


@pytest.fixture(scope="module", params=list(MESHES))
def generated(request):
    make, exact, d = MESHES[request.param]
    h = 0.15 if d == 2 else 0.2
    return request.param, make(h), exact, d, h


def test_generated_mesh_quality(generated):
    """Volume within 2% of the analytic one, all elements positive, conforming, boundary on
    the analytic surface, longest edge <= 1.5 h."""
    name, mesh, exact, d, h = generated
    assert mesh.dim == d
    assert abs(mesh.volume() - exact) < 0.02 * exact
    assert mesh.volumes.min() > 0
    assert np.all(np.linalg.det(mesh.Dm_inv) > 0)
    assert np.all(mesh.node_volumes > 0)  # every node belongs to an element
    facets = np.sort(mesh.cells[:, [[a for a in range(d + 1) if a != b] for b in range(d + 1)]].reshape(-1, d),
                     axis=1)
    _, counts = np.unique(facets, axis=0, return_counts=True)
    assert counts.max() == 2
    assert on_boundary_residual(name, mesh.points[mesh.boundary_nodes()]).max() < 1e-12
    assert mesh.edge_lengths().max() <= 1.5 * h


def test_boundary_is_closed_and_outward(generated):
    """Divergence theorem on the boundary facets: sum_f N_f A_f = 0 and
    (1/d) sum_f x_f . N_f A_f = V, with x_f the facet centroid."""
    _, mesh, _, d, _ = generated
    nA = mesh.facet_normals()
    centroid = mesh.points[mesh.boundary_facets()].mean(axis=1)
    assert np.abs(nA.sum(axis=0)).max() < 1e-12
    assert np.einsum("ij,ij->", centroid, nA) / d == pytest.approx(mesh.volume(), rel=1e-12)


def test_affine_kinematics(generated):
    """x = A X + c: J = det A in every element, current volume = det A * V."""
    _, mesh, _, d, _ = generated
    A = np.eye(d) + 0.2 * np.random.default_rng(0).standard_normal((d, d))
    x = mesh.points @ A.T + 1.0
    np.testing.assert_allclose(mesh.jacobians(x), np.linalg.det(A), rtol=1e-10)
    assert mesh.current_volume(x) == pytest.approx(np.linalg.det(A) * mesh.volume(), rel=1e-12)
    np.testing.assert_allclose(mesh.deformation_gradients(x), np.broadcast_to(A, (mesh.n_elements, d, d)),
                               atol=1e-12)


def test_annulus_loops_and_enclosed_area():
    """The annulus has two loops: the outer one counter-clockwise (area ~ pi r_o^2), the hole
    clockwise (~ -pi r_i^2); enclosed_volume is the area inside the outer loop, also after a
    uniform scaling by 1.1 (area x 1.21)."""
    mesh = shapes.annulus(0.5, 1.0, h=0.1)
    loops = mesh.boundary_loops()
    areas = sorted(mesh.enclosed_area_of_loop(None, lp) for lp in loops)
    assert len(loops) == 2
    assert areas[0] == pytest.approx(-math.pi * 0.25, rel=0.01)
    assert areas[1] == pytest.approx(math.pi, rel=0.01)
    assert areas[1] + areas[0] == pytest.approx(mesh.volume(), rel=1e-12)
    assert mesh.enclosed_volume() == pytest.approx(areas[1])
    assert mesh.enclosed_volume(1.1 * mesh.points) == pytest.approx(1.21 * areas[1])


def test_shell_enclosed_volume_counts_only_outer_surface():
    """A spherical shell has two boundary surfaces; enclosed_volume is that of the outer one
    (solid volume plus the cavity)."""
    mesh = shapes.spherical_shell(0.5, 1.0, h=0.25)
    assert len(mesh.boundary_surfaces()) == 2
    ball_like = mesh.enclosed_volume()
    assert ball_like == pytest.approx(4 / 3 * math.pi, rel=0.02)
    assert ball_like > mesh.volume() * 1.1


@pytest.mark.parametrize("make", [lambda: shapes.annulus(0.4, 1.0, h=0.3), lambda: shapes.ball(1.0, h=0.5)],
                         ids=["2d", "3d"])
def test_meshio_round_trip(tmp_path, make):
    """write/read through .vtu keeps points, cells and attached data (2D read back as 2D)."""
    mesh = make()
    path = tmp_path / "solid.vtu"
    u = np.random.default_rng(0).standard_normal(mesh.points.shape)
    mesh.write(path, point_data={"u": u}, cell_data={"J": np.ones(mesh.n_elements)})
    back = SolidMesh.read(path)
    assert back.dim == mesh.dim
    np.testing.assert_array_equal(back.points, mesh.points)
    np.testing.assert_array_equal(back.cells, mesh.cells)
    raw = meshio.read(path)
    np.testing.assert_array_equal(raw.point_data["u"][:, :mesh.dim], u)
    np.testing.assert_array_equal(raw.cell_data["J"][0], 1.0)


def test_from_meshio_flat_triangles():
    """Triangles with z = 0 become a 2D mesh; a curved surface mesh is refused."""
    pts3 = np.c_[SQUARE, np.zeros(4)]
    mesh = SolidMesh.from_meshio(meshio.Mesh(pts3, [("triangle", [[0, 1, 2], [0, 2, 3]])]))
    assert mesh.dim == 2 and mesh.volume() == pytest.approx(1.0)
    pts3[2, 2] = 0.5
    with pytest.raises(ValueError, match="z != 0"):
        SolidMesh.from_meshio(meshio.Mesh(pts3, [("triangle", [[0, 1, 2], [0, 2, 3]])]))
