"""Validation of IB spreading / interpolation (ibfsi.coupling.transfer, .points).

Grids: 2D 16 x 12 on [0,1) x [0,0.8) and 3D 12 x 10 x 14 on [0,1) x [0,0.9) x [0,1.2)
(anisotropic h, >= 10 cells per axis so the coloured spreading applies). Checks:

* against an independent NumPy evaluation of U_a(X) = sum u_a delta_h(x - X) h^d and
  f_a = sum F delta_h(x - X) (minimum-image distances): |error| < 1e-13, every kernel,
  2D and 3D, points anywhere on the real line (periodic wrap);
* adjointness <S F, u> h^d = <F, J u> to 1e-12 (relative), every kernel and every spreading
  method;
  the spreading methods (colour, sorted, atomic) agree to 1e-13, colour is bit-reproducible;
* conservation: sum_x f h^d = sum_q F_q (1e-12) and, for points off the periodic seam,
  grid torque sum_x (x x f) h^d (faces at their staggered positions) = sum_q X_q x F_q;
* interpolation of a constant is exact (1e-13); of a smooth periodic field the error
  converges at second order (polyfit slope of log err vs log h in [1.8, 2.3]);
* TransferPoints (P1 meshes, 2D triangles and 3D tetrahedra): nodes -> grid is the adjoint
  of grid -> nodes (1e-12), total force conserved, lumped volumes equal sum_e V_e/(d+1),
  a coarse mesh gets quadrature points with nearest-neighbour spacing and covering
  distance <= h / point_density, constant velocities are reproduced at the nodes, and the
  nodal mode is exactly plain spreading / interpolation at the nodes;
* float32 against float64 on the same inputs: spread, interpolate and TransferPoints agree
  to 1e-5 relative (backend re-initialised to f32, then restored to f64).
"""

import itertools

import numpy as np
import pytest
from scipy.spatial import cKDTree

from ibfsi import backend
from ibfsi.coupling.delta import KERNELS
from ibfsi.coupling.points import TransferPoints, barycentric_points, simplex_volumes
from ibfsi.coupling.transfer import SERIAL_BELOW, Transfer
from ibfsi.grid import Grid

GRIDS = {2: Grid((16, 12), (1.0, 0.8)), 3: Grid((12, 10, 14), (1.0, 0.9, 1.2))}
KERNEL_NAMES = list(KERNELS)


def rel(a, b):
    return abs(a - b) / max(abs(a), abs(b), 1e-300)


def reference_weights(grid, kernel, a, X):
    """prod_b phi((x_b - X_b) / h_b) for the faces of component a, shape (n, N_1..N_d)."""
    phi = KERNELS[kernel].phi
    w = 1.0
    for b, (xb, hb, Lb) in enumerate(zip(grid.coordinates(a), grid.h, grid.length)):
        Xb = X[:, b].reshape((-1,) + (1,) * grid.dim)
        r = xb[None] - Xb
        r -= Lb * np.round(r / Lb)  # minimum image
        w = w * phi(r / hb)
    return w


def random_points(rng, grid, n, lo=-1.5, hi=2.5):
    return rng.uniform(lo, hi, (n, grid.dim)) * np.array(grid.length)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kernel", KERNEL_NAMES)
def test_matches_numpy_reference(dim, kernel):
    grid = GRIDS[dim]
    rng = np.random.default_rng(1)
    X = random_points(rng, grid, 9)
    F = rng.standard_normal((9, dim))
    u = rng.standard_normal(grid.vector_shape)
    T = Transfer(grid, kernel)
    U = T.interpolate(u, X)
    f = T.spread(F, X)
    for a in range(dim):
        w = reference_weights(grid, kernel, a, X)
        U_ref = np.sum(w * u[a][None], axis=tuple(range(1, dim + 1)))
        f_ref = np.tensordot(F[:, a], w, axes=(0, 0)) / grid.cell_volume
        assert np.max(np.abs(U[:, a] - U_ref)) < 1e-13
        assert np.max(np.abs(f[a] - f_ref)) < 1e-13 / grid.cell_volume


# every kernel with the default (CPU) method; the other methods with ib4 (each extra
# combination costs a Taichi compilation)
ADJOINT_CASES = [(k, "colour") for k in KERNEL_NAMES] + [("ib4", "sorted"), ("ib4", "atomic")]


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kernel,method", ADJOINT_CASES)
def test_adjoint(dim, kernel, method):
    grid = GRIDS[dim]
    rng = np.random.default_rng(2)
    X = random_points(rng, grid, 200)
    F = rng.standard_normal((200, dim))
    u = rng.standard_normal(grid.vector_shape)
    T = Transfer(grid, kernel, method=method, sort_interp=method != "atomic")
    lhs = np.sum(T.spread(F, X) * u) * grid.cell_volume
    rhs = np.sum(F * T.interpolate(u, X))
    assert rel(lhs, rhs) < 1e-12


@pytest.mark.parametrize("cells", [(40, 30), (20, 15, 25)])
def test_methods_agree_and_colour_is_deterministic(cells):
    """Blocks of 5 cells: several blocks per colour (4x2x4 blocks in 3D), uneven widths."""
    dim = len(cells)
    grid = Grid(cells, (1.0, 0.8, 1.1)[:dim])
    rng = np.random.default_rng(3)
    X = random_points(rng, grid, 4000)
    X[:2000] = 0.3 + 0.05 * rng.standard_normal((2000, dim))  # a crowded clump as well
    F = rng.standard_normal((4000, dim))
    u = rng.standard_normal(grid.vector_shape)
    fs = {m: Transfer(grid, method=m, block=5).spread(F, X) for m in ("colour", "sorted", "atomic")}
    scale = np.abs(fs["atomic"]).max()
    assert np.abs(fs["colour"] - fs["atomic"]).max() < 1e-13 * scale
    assert np.abs(fs["sorted"] - fs["atomic"]).max() < 1e-13 * scale
    assert np.array_equal(Transfer(grid, method="colour", block=5).spread(F, X), fs["colour"])
    U1 = Transfer(grid, sort_interp=True, block=5).interpolate(u, X)
    U2 = Transfer(grid, sort_interp=False).interpolate(u, X)
    assert np.array_equal(U1, U2)  # same arithmetic per point, only the traversal differs


@pytest.mark.parametrize("cells", [(40, 30), (20, 15, 25)])
@pytest.mark.parametrize("method", ["colour", "sorted", "atomic"])
def test_serial_loops_are_bitwise_the_parallel_ones(cells, method):
    """Small point sets run their loops on one thread (``serial_below``: a parallel loop costs
    ~0.1 ms to dispatch on the CPU).  The serial colour sweep visits the colours, and the blocks
    of a colour, in the order that makes every face receive the same adds in the same order as
    the parallel one, so spreading is bitwise equal; interpolation does the same arithmetic per
    point.  (Atomic spreading is only equal to round-off: its parallel order varies.)"""
    dim = len(cells)
    grid = Grid(cells, (1.0, 0.8, 1.1)[:dim])
    rng = np.random.default_rng(5)
    X = random_points(rng, grid, 3000)
    X[:1500] = 0.3 + 0.05 * rng.standard_normal((1500, dim))
    F = rng.standard_normal((3000, dim))
    u = rng.standard_normal(grid.vector_shape)
    par = Transfer(grid, method=method, block=5, serial_below=0)
    ser = Transfer(grid, method=method, block=5, serial_below=10**12)
    assert not par.serial(3000, "spread") and ser.serial(3000, "interpolate")
    fp, fs = par.spread(F, X), ser.spread(F, X)
    if method == "colour":
        assert np.array_equal(fp, fs)
    else:
        assert np.abs(fp - fs).max() < 1e-13 * np.abs(fp).max()
    for T in (par, ser):
        T._scratch["valid"] = False     # sort + interpolate, then interpolate the sorted points
    Ip, Is = par.interpolate(u, X), ser.interpolate(u, X)
    assert np.array_equal(Ip, Is)
    assert np.array_equal(par.interpolate(u, X), ser.interpolate(u, X))
    assert Transfer(grid).serial_below == SERIAL_BELOW


@pytest.mark.parametrize("kernel", KERNEL_NAMES)
@pytest.mark.parametrize("n", [20, 21, 23, 64])
def test_colour_blocks_of_one_colour_never_share_a_face(kernel, n):
    """The invariant behind the race-free colouring, per axis: the faces / centres touched
    by points of block j and of block j+2 (same colour) are disjoint, also for points
    within 1e-13 cells of cell boundaries (rounding may move them to the next cell).

    Every case has >= 4 blocks per axis, so same-colour neighbours exist and the check runs:
    n = 20 gives 4 blocks of exactly the minimum width (5 cells, the tightest case), 21 and
    23 uneven widths (5 and 6), 64 gives 12 blocks.  (With 2 blocks per axis, n < 20 at
    block = 5, a colour holds one block per axis and there is no pair to check.)"""
    T = Transfer(Grid((n, n), (1.0, 1.0)), kernel, method="colour", block=5)
    nb = T._nb[0]
    assert nb >= 4 and nb % 2 == 0, nb
    rng = np.random.default_rng(12)
    c = np.arange(n)
    s = np.concatenate([rng.uniform(0, n, 5000), c, c + 1e-13, c - 1e-13, c + 0.5, c + 0.5 - 1e-13])
    s = np.mod(s, n)
    cell = np.minimum(np.floor(s).astype(int), n - 1)
    block = cell * nb // n
    touched = [set() for _ in range(nb)]
    for off in (0.0, 0.5):  # faces along this axis / cell centres
        for ds in (-1e-12, 0.0, 1e-12):  # the kernel's own arithmetic may round differently
            base, _ = T.kernel.stencil(s - off + ds)
            for k in range(T.kernel.support):
                for j in range(nb):
                    touched[j].update(np.mod(base[block == j] + k, n).tolist())
    for j in range(nb):
        assert not touched[j] & touched[(j + 2) % nb], (j, nb)
    assert np.bincount(block, minlength=nb).min() > 0  # every block has points
    cells_per_block = np.bincount(np.arange(n) * nb // n, minlength=nb)
    assert cells_per_block.min() >= 5 and n // nb >= 5


@pytest.mark.parametrize("dim", [2, 3])
def test_periodic_wrap_and_accumulate(dim):
    grid = GRIDS[dim]
    rng = np.random.default_rng(4)
    X = random_points(rng, grid, 50, 0.0, 1.0)
    F = rng.standard_normal((50, dim))
    u = rng.standard_normal(grid.vector_shape)
    shift = rng.integers(-3, 4, (50, dim)) * np.array(grid.length)
    T = Transfer(grid)
    np.testing.assert_allclose(T.interpolate(u, X + shift), T.interpolate(u, X), atol=1e-12)
    f = T.spread(F, X)
    np.testing.assert_allclose(T.spread(F, X + shift), f, atol=1e-10)
    f2 = f.copy()
    T.spread(F, X, f2, accumulate=True)
    np.testing.assert_allclose(f2, 2 * f, atol=1e-12)
    T.spread(F, X, f2)  # zeroed first
    np.testing.assert_allclose(f2, f, atol=1e-12)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kernel", KERNEL_NAMES)
def test_force_and_torque_conserved(dim, kernel):
    grid = GRIDS[dim]
    rng = np.random.default_rng(5)
    L = np.array(grid.length)
    X = rng.uniform(0.3, 0.7, (40, dim)) * L  # >= 3 cells from the seam: no wrapped images
    F = rng.standard_normal((40, dim))
    f = Transfer(grid, kernel).spread(F, X)
    hd = grid.cell_volume
    total = f.reshape(dim, -1).sum(axis=1) * hd
    assert np.max(np.abs(total - F.sum(axis=0))) < 1e-12 * np.abs(F).sum()
    # first moments of every component on its own staggered lattice: sum_x x_b f_a h^d
    moment = np.array([[np.sum(grid.coordinates(a)[b] * f[a]) * hd for b in range(dim)]
                       for a in range(dim)])  # moment[a, b] = sum x_b f_a
    expected = F.T @ X  # [a, b] = sum_q F_qa X_qb
    scale = np.abs(F).sum() * L.max()
    assert np.max(np.abs(moment - expected)) < 1e-12 * scale
    if dim == 2:
        torque = moment[1, 0] - moment[0, 1]
        torque_pts = np.sum(X[:, 0] * F[:, 1] - X[:, 1] * F[:, 0])
        assert abs(torque - torque_pts) < 1e-12 * scale
    else:
        torque = np.array([moment[2, 1] - moment[1, 2], moment[0, 2] - moment[2, 0],
                           moment[1, 0] - moment[0, 1]])
        assert np.max(np.abs(torque - np.cross(X, F).sum(axis=0))) < 1e-12 * scale


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kernel", KERNEL_NAMES)
def test_interpolates_constant_exactly(dim, kernel):
    grid = GRIDS[dim]
    rng = np.random.default_rng(6)
    c = rng.standard_normal(dim)
    u = np.broadcast_to(c.reshape((dim,) + (1,) * dim), grid.vector_shape).copy()
    U = Transfer(grid, kernel).interpolate(u, random_points(rng, grid, 100))
    assert np.max(np.abs(U - c)) < 1e-13


def smooth_field(grid):
    """u_a = sin(2 pi x / L_x + a) cos(2 pi y / L_y) [* cos(2 pi z / L_z)] at the faces of a."""
    us = []
    for a in range(grid.dim):
        xs = grid.coordinates(a)
        L = grid.length
        v = np.sin(2 * np.pi * xs[0] / L[0] + a) * np.cos(2 * np.pi * xs[1] / L[1])
        if grid.dim == 3:
            v = v * np.cos(2 * np.pi * xs[2] / grid.length[2])
        us.append(np.broadcast_to(v, grid.cells))
    return np.stack(us)


def smooth_exact(X, length, a):
    v = np.sin(2 * np.pi * X[:, 0] / length[0] + a) * np.cos(2 * np.pi * X[:, 1] / length[1])
    if X.shape[1] == 3:
        v = v * np.cos(2 * np.pi * X[:, 2] / length[2])
    return v


@pytest.mark.parametrize("dim,kernel", [(2, "ib4"), (2, "ib3"), (2, "bspline3"), (3, "ib4")])
def test_interpolation_second_order(dim, kernel):
    length = (1.0, 0.8, 1.2)[:dim]
    rng = np.random.default_rng(7)
    X = rng.uniform(0.0, 1.0, (200, dim)) * np.array(length)
    hs, errs = [], []
    for n in (16, 32, 64):
        grid = Grid((n, n + n // 4, n)[:dim], length)
        U = Transfer(grid, kernel).interpolate(smooth_field(grid), X)
        exact = np.stack([smooth_exact(X, length, a) for a in range(dim)], axis=1)
        errs.append(np.abs(U - exact).max())
        hs.append(max(grid.h))
    rate = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert 1.8 < rate < 2.3, (rate, errs)
    assert errs[-1] < 0.05


def test_bad_arguments():
    grid = GRIDS[2]
    T = Transfer(grid)
    with pytest.raises(ValueError, match="shape"):
        T.interpolate(np.zeros(grid.vector_shape), np.zeros((4, 3)))
    with pytest.raises(ValueError, match="float64"):
        T.spread(np.zeros((4, 2)), np.zeros((4, 2)), np.zeros(grid.vector_shape, np.float32))
    with pytest.raises(ValueError, match="method"):
        Transfer(grid, method="gather")
    with pytest.raises(ValueError, match="colour"):
        Transfer(Grid((8, 8), (1.0, 1.0)), method="colour")
    assert Transfer(Grid((8, 8), (1.0, 1.0))).spread_method() == "sorted"


# ------------------------------------------------------------------ meshes


def square_mesh(n, lo, hi, jitter, rng):
    """Triangulated [lo, hi]^2 with (n+1)^2 nodes, interior nodes jittered."""
    t = np.linspace(lo, hi, n + 1)
    x, y = np.meshgrid(t, t, indexing="ij")
    pts = np.stack([x.ravel(), y.ravel()], axis=1)
    inner = np.all((pts > lo + 1e-12) & (pts < hi - 1e-12), axis=1)
    pts[inner] += rng.uniform(-jitter, jitter, (inner.sum(), 2)) * (hi - lo) / n
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    cells = []
    for i, j in itertools.product(range(n), range(n)):
        a, b, c, d = idx[i, j], idx[i + 1, j], idx[i + 1, j + 1], idx[i, j + 1]
        cells += [[a, b, c], [a, c, d]]
    return pts, np.array(cells)


def cube_mesh(n, lo, hi, jitter, rng):
    """[lo, hi]^3 split into n^3 hexahedra of 6 tetrahedra each (Kuhn), nodes jittered."""
    t = np.linspace(lo, hi, n + 1)
    g = np.stack(np.meshgrid(t, t, t, indexing="ij"), axis=-1).reshape(-1, 3)
    inner = np.all((g > lo + 1e-12) & (g < hi - 1e-12), axis=1)
    g[inner] += rng.uniform(-jitter, jitter, (inner.sum(), 3)) * (hi - lo) / n
    idx = np.arange((n + 1) ** 3).reshape(n + 1, n + 1, n + 1)
    cells = []
    for i, j, k in itertools.product(range(n), repeat=3):
        v = lambda a, b, c: idx[i + a, j + b, k + c]  # noqa: E731
        for perm in itertools.permutations(range(3)):
            path = [(0, 0, 0)]
            cur = [0, 0, 0]
            for ax in perm:
                cur[ax] = 1
                path.append(tuple(cur))
            cells.append([v(*p) for p in path])
    return g, np.array(cells)


def mesh(dim, n, lo, hi, seed=8):
    rng = np.random.default_rng(seed)
    return (square_mesh if dim == 2 else cube_mesh)(n, lo, hi, 0.15, rng)


@pytest.mark.parametrize("k,dim", [(1, 2), (3, 2), (5, 2), (1, 3), (4, 3)])
def test_barycentric_points(k, dim):
    lam = barycentric_points(k, dim)
    from math import comb
    assert lam.shape == (comb(k - 1 + dim, dim), dim + 1)
    assert np.max(np.abs(lam.sum(axis=1) - 1.0)) < 1e-14
    assert np.all(lam > 0)
    np.testing.assert_allclose(lam.mean(axis=0), 1.0 / (dim + 1), atol=1e-14)


@pytest.mark.parametrize("dim", [2, 3])
def test_transfer_points_quadrature(dim):
    grid = GRIDS[dim]
    pts, cells = mesh(dim, 3 if dim == 3 else 4, 0.25, 0.65)  # edges of ~1.5-2.5 h: coarse
    tp = TransferPoints(grid, pts, cells, point_density=2.0)
    assert tp.mode == "quadrature" and tp.orders.min() >= 2
    # lumped volumes computed from the points equal the P1 lumped volumes
    V = np.abs(simplex_volumes(pts, cells))
    m_ref = np.bincount(cells.ravel(), np.repeat(V / (dim + 1), dim + 1), minlength=len(pts))
    np.testing.assert_allclose(tp.node_volumes, m_ref, rtol=1e-13)
    assert abs(tp.point_weights.sum() - V.sum()) < 1e-14
    # spacing: nearest neighbours and covering distance <= h / density
    xq = tp.positions(pts)
    dist, _ = cKDTree(xq).query(xq, k=2)
    assert dist[:, 1].max() <= tp.spacing * (1 + 1e-12)
    assert tp.max_spacing() <= tp.spacing * (1 + 1e-12)
    rng = np.random.default_rng(9)
    b = rng.dirichlet(np.ones(dim + 1), size=(len(cells), 20))
    samples = np.einsum("eqi,eid->eqd", b, pts[cells]).reshape(-1, dim)
    assert cKDTree(xq).query(samples)[0].max() <= tp.spacing
    # adjointness nodes -> grid vs grid -> nodes, force conservation, constants
    x = pts + 0.01 * rng.standard_normal(pts.shape)
    Fn = rng.standard_normal(pts.shape)
    u = rng.standard_normal(grid.vector_shape)
    f = tp.nodes_to_grid(Fn, x)
    Un = tp.grid_to_nodes(u, x)
    assert rel(np.sum(f * u) * grid.cell_volume, np.sum(Fn * Un)) < 1e-12
    total = f.reshape(dim, -1).sum(axis=1) * grid.cell_volume
    assert np.max(np.abs(total - Fn.sum(axis=0))) < 1e-12 * np.abs(Fn).sum()
    c = rng.standard_normal(dim)
    uc = np.broadcast_to(c.reshape((dim,) + (1,) * dim), grid.vector_shape).copy()
    assert np.max(np.abs(tp.grid_to_nodes(uc, x) - c)) < 1e-13


@pytest.mark.parametrize("dim", [2, 3])
def test_transfer_points_nodal_is_plain_transfer(dim):
    grid = GRIDS[dim]
    h = min(grid.h)
    n = 12 if dim == 2 else 5
    pts, cells = mesh(dim, n, 0.3, 0.3 + n * 0.2 * h)  # edges <= ~0.4 h: fine
    T = Transfer(grid)
    tp = TransferPoints(T, pts, cells, point_density=2.0)
    assert tp.mode == "nodal" and tp.n_points == len(pts)
    rng = np.random.default_rng(10)
    Fn = rng.standard_normal(pts.shape)
    u = rng.standard_normal(grid.vector_shape)
    assert np.array_equal(tp.nodes_to_grid(Fn, pts), T.spread(Fn, pts))
    assert np.array_equal(tp.grid_to_nodes(u, pts), T.interpolate(u, pts))
    # forcing quadrature on the same mesh: still adjoint, still force conserving
    tq = TransferPoints(T, pts, cells, mode="quadrature")
    assert tq.orders.max() == 1 and tq.n_points == len(cells)
    f = tq.nodes_to_grid(Fn, pts)
    assert rel(np.sum(f * u) * grid.cell_volume, np.sum(Fn * tq.grid_to_nodes(u, pts))) < 1e-12


def test_transfer_points_rejects_bad_mesh():
    grid = GRIDS[2]
    pts, cells = mesh(2, 2, 0.3, 0.5)
    with pytest.raises(ValueError, match="no cell"):
        TransferPoints(grid, np.vstack([pts, [[0.1, 0.1]]]), cells)
    with pytest.raises(ValueError, match="mode"):
        TransferPoints(grid, pts, cells, mode="gauss")
    with pytest.raises(ValueError, match="shape"):
        TransferPoints(grid, pts, cells[:, :2])


def test_float32_matches_float64():
    """Single precision validated against double precision on the same inputs (values that
    are exact in float32, so only the arithmetic differs): spread, interpolate and
    TransferPoints grid -> nodes under f32 equal their f64 results to 1e-5 relative to the
    largest value (float32 round-off, eps = 6e-8, over the W^3 = 64-weight stencil sums and
    point positions up to ~40 cells from the origin), the f32 outputs are float32 and the f32
    spreading is still the adjoint of interpolation (1e-4); then f64 is restored and works."""
    grid = GRIDS[3]
    rng = np.random.default_rng(11)
    X = random_points(rng, grid, 500).astype(np.float32)
    F = rng.standard_normal((500, 3)).astype(np.float32)
    u = rng.standard_normal(grid.vector_shape).astype(np.float32)
    pts, cells = mesh(3, 2, 0.3, 0.6)
    pts = pts.astype(np.float32).astype(np.float64)  # the same nodes under both precisions
    try:
        backend.init("cpu", "f32", 2)
        T = Transfer(grid)
        f32 = T.spread(F, X)
        U32 = T.interpolate(u, X)
        assert f32.dtype == np.float32 and U32.dtype == np.float32
        lhs = np.sum(f32.astype(np.float64) * u) * grid.cell_volume
        assert rel(lhs, np.sum(F.astype(np.float64) * U32)) < 1e-4
        Un32 = TransferPoints(T, pts, cells).grid_to_nodes(u, pts)
        assert Un32.dtype == np.float32
    finally:
        backend.init("cpu", "f64", 2)
    T = Transfer(grid)
    f64 = T.spread(F.astype(np.float64), X.astype(np.float64))
    U64 = T.interpolate(u.astype(np.float64), X.astype(np.float64))
    Un64 = TransferPoints(T, pts, cells).grid_to_nodes(u.astype(np.float64), pts)
    assert f64.dtype == np.float64
    errs = {name: np.abs(a.astype(np.float64) - b).max() / np.abs(b).max()
            for name, a, b in (("spread", f32, f64), ("interpolate", U32, U64),
                               ("grid_to_nodes", Un32, Un64))}
    print("f32 vs f64, max relative difference: "
          + ", ".join(f"{k} {v:.1e}" for k, v in errs.items()))
    for name, err in errs.items():
        assert err < 1e-5, (name, err)
    # f64 works again: the adjoint identity to round-off
    lhs = np.sum(f64 * u) * grid.cell_volume
    assert rel(lhs, np.sum(F.astype(np.float64) * U64)) < 1e-12
