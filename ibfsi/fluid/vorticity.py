"""Vorticity of the MAC velocity field, as the jellyfish measurements and the outputs use it.

Face velocities are averaged to cell centres and differenced centrally (second
order): ``omega_n = d u_v / d s - d u_s / d v`` on a vertical plane spanned by a
horizontal unit vector ``e_p`` (``s`` along it) and the vertical ``e_v`` (y in 2D,
z in 3D).  In 3D the cell-centred ``omega . (e_p x e_z)`` is sampled on the plane by
trilinear interpolation (``scipy.ndimage.map_coordinates``, periodic).
"""

from __future__ import annotations

import numpy as np


def cell_velocity(u: np.ndarray) -> np.ndarray:
    """Face velocities (d, N...) averaged to cell centres."""
    return np.stack([0.5 * (u[a] + np.roll(u[a], -1, axis=a)) for a in range(u.shape[0])])


def ddx(f, axis, h):
    """Central difference (f[i+1] - f[i-1]) / 2h along ``axis`` (periodic, second order)."""
    return (np.roll(f, -1, axis=axis) - np.roll(f, 1, axis=axis)) / (2 * h)


def cell_centred_velocity(u: np.ndarray, grid) -> np.ndarray:
    """The face velocities (d, N...) averaged to the cell centres, float64.  Cartesian: periodic
    (``cell_velocity``); axisymmetric: u_r between the faces r_i and r_{i+1}, with u_r = 0 on the
    wall face r = R (not stored), u_z periodic in z."""
    u = np.asarray(u, dtype=np.float64)
    if not getattr(grid, "axisymmetric", False):
        return cell_velocity(u)
    ur_next = np.zeros_like(u[0])
    ur_next[:-1] = u[0, 1:]
    return np.stack([0.5 * (u[0] + ur_next), 0.5 * (u[1] + np.roll(u[1], -1, axis=1))])


def axisymmetric_centre_vorticity(u: np.ndarray, grid) -> np.ndarray:
    """``omega_theta = du_r/dz - du_z/dr`` at the cell centres (N_r, N_z): the edge values
    (``azimuthal_vorticity``, 0 on the axis row) averaged over each cell's four edges; the wall
    row r = R is taken as 0, the free-slip wall's value (a no-slip wall's vorticity there is not
    formed, so the outermost cells read half their wall-side edges as 0)."""
    from ..bodies.axisymmetric_probes import azimuthal_vorticity

    nr, nz = grid.cells
    edges = np.zeros((nr + 1, nz))
    edges[:nr] = azimuthal_vorticity(np.asarray(u, dtype=np.float64), grid)   # the wall row: 0
    quad = edges + np.roll(edges, -1, axis=1)
    return 0.25 * (quad[:-1] + quad[1:])


def cell_vorticity(u: np.ndarray, grid, U: np.ndarray | None = None) -> np.ndarray:
    """The vorticity at the cell centres, float64: 2D ``omega_z = dv/dx - du/dy`` (N1, N2); 3D the
    vector ``(omega_x, omega_y, omega_z)`` (3, N1, N2, N3); axisymmetric ``omega_theta`` (N_r, N_z)
    (:func:`axisymmetric_centre_vorticity`).  Cartesian: central differences of the cell-centred
    velocity ``U`` (given, or formed here), as :func:`plane_vorticity`."""
    if getattr(grid, "axisymmetric", False):
        return axisymmetric_centre_vorticity(u, grid)
    h = grid.h
    U = cell_velocity(np.asarray(u, dtype=np.float64)) if U is None else U
    if grid.dim == 2:
        return ddx(U[1], 0, h[0]) - ddx(U[0], 1, h[1])
    return np.stack([ddx(U[2], 1, h[1]) - ddx(U[1], 2, h[2]),
                     ddx(U[0], 2, h[2]) - ddx(U[2], 0, h[0]),
                     ddx(U[1], 0, h[0]) - ddx(U[0], 1, h[1])])


def _meridional_plane_vorticity(u: np.ndarray, grid, origin):
    """The axisymmetric grid's plane through the axis, both halves: ``omega_theta = du_r/dz -
    du_z/dr`` on the edges (r_i, z_j), averaged to the cell centres, drawn at ``s = +r`` as the
    plane's ``omega_n = -omega_theta`` and mirrored at ``s = -r`` as ``+omega_theta`` (the same
    ring seen on both sides of the axis); ``S`` from the axis, ``V`` from ``origin``'s height."""
    nr, nz = grid.cells
    hr, hz = grid.h
    om_c = axisymmetric_centre_vorticity(u, grid)      # the wall row r = R: 0 (free slip)
    rc = (np.arange(nr) + 0.5) * hr
    s = np.concatenate([-rc[::-1], rc])
    om = np.concatenate([om_c[::-1], -om_c], axis=0)
    zc = (np.arange(nz) + 0.5) * hz
    v = (zc - origin[-1] + 0.5 * grid.length[1]) % grid.length[1] - 0.5 * grid.length[1]
    S, V = np.meshgrid(s, v, indexing="ij")
    return om, S, V, float(hr * hz)


def plane_vorticity(u: np.ndarray, grid, origin, e_p: np.ndarray):
    """``omega_n = d u_v/ds - d u_s/dv`` on the turn plane through ``origin``.

    Returns ``(omega, S, V, dA)``: samples on a lattice of spacing ``h`` covering
    one box period in ``s`` (along ``e_p``) and in ``v`` (vertical), centred on the
    origin; ``S``, ``V`` are the in-plane offsets from the origin, ``dA`` the area
    of one sample.
    """
    d = grid.dim
    h = np.asarray(grid.h)
    if getattr(grid, "axisymmetric", False):
        return _meridional_plane_vorticity(np.asarray(u, dtype=np.float64), grid, origin)
    U = cell_velocity(np.asarray(u, dtype=np.float64))
    if d == 2:
        om = e_p[0] * (ddx(U[1], 0, h[0]) - ddx(U[0], 1, h[1]))
        # the plane is the grid: sample at cell centres, offsets wrapped about the origin
        xs = [(np.arange(n) + 0.5) * hh for n, hh in zip(grid.cells, h)]
        S = (xs[0][:, None] - origin[0] + 0.5 * grid.length[0]) % grid.length[0] - 0.5 * grid.length[0]
        V = (xs[1][None, :] - origin[1] + 0.5 * grid.length[1]) % grid.length[1] - 0.5 * grid.length[1]
        S, V = np.broadcast_arrays(S * e_p[0], V)
        return om, S, V, float(h[0] * h[1])
    from scipy.ndimage import map_coordinates

    wx = ddx(U[2], 1, h[1]) - ddx(U[1], 2, h[2])
    wy = ddx(U[0], 2, h[2]) - ddx(U[2], 0, h[0])
    wn = wx * e_p[1] - wy * e_p[0]          # omega . (e_p x e_z)
    hs = float(min(h[0], h[1]))
    n_s = int(round(min(grid.length[0], grid.length[1]) / hs))
    n_v = grid.cells[2]
    s = (np.arange(n_s) - n_s // 2) * hs
    vv = (np.arange(n_v) - n_v // 2) * h[2]
    S, V = np.meshgrid(s, vv, indexing="ij")
    P = origin[None, None, :] + S[..., None] * e_p + V[..., None] * np.array([0.0, 0.0, 1.0])
    idx = [P[..., a] / h[a] - 0.5 for a in range(3)]
    om = map_coordinates(wn, idx, order=1, mode="grid-wrap")
    return om, S, V, hs * float(h[2])
