"""Uniform periodic staggered (MAC) grid, pure Python.

Box ``[0, L_1) x ... x [0, L_d)`` with ``N_a`` cells of size ``h_a = L_a / N_a``
along axis ``a``.  Pressure and other scalars live at cell centres
``x = (I + 1/2) h``.  Velocity component ``u_a`` lives on the faces normal to
axis ``a``; ``u_a[I]`` sits on the *low* face of cell ``I``:
``x_a = I_a h_a``, ``x_b = (I_b + 1/2) h_b`` for ``b != a``
(the jax-cfd convention: offset 0 along ``a``, 1/2 elsewhere).

A vector field is one array of shape ``(d, N_1, ..., N_d)``.

``geometry = "axisymmetric"`` (two axes, r then z): the meridional half-plane
``0 <= r < R``, ``0 <= z < L_z`` of a swirl-free axisymmetric flow, with the same
staggering: ``u_r[i, j]`` on the low r-face of cell ``(i, j)`` (``r = i h_r``; ``i = 0`` is
the axis, where ``u_r = 0``; the wall face ``r = R`` is not stored, ``u_r = 0`` there),
``u_z[i, j]`` at ``r = (i + 1/2) h_r``, ``z = j h_z``.  Periodic in z only; ``wall`` is the
boundary condition at ``r = R`` (``free_slip`` or ``no_slip``).  Volumes carry the measure
``2 pi r dr dz`` (:mod:`ibfsi.fluid.cylindrical`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Grid:
    cells: tuple[int, ...]
    length: tuple[float, ...]
    geometry: str = "cartesian"
    wall: str = "free_slip"

    def __post_init__(self):
        object.__setattr__(self, "cells", tuple(int(n) for n in self.cells))
        object.__setattr__(self, "length", tuple(float(v) for v in self.length))
        if len(self.cells) not in (2, 3) or len(self.length) != len(self.cells):
            raise ValueError("grid: cells and length must both have 2 or 3 entries")
        if min(self.cells) < 4 or min(self.length) <= 0:
            raise ValueError("grid: need at least 4 cells and positive lengths per axis")
        if self.geometry not in GEOMETRIES:
            raise ValueError(f"grid.geometry: {self.geometry!r} is not one of {', '.join(GEOMETRIES)}")
        if self.wall not in WALLS:
            raise ValueError(f"grid.wall: {self.wall!r} is not one of {', '.join(WALLS)}")
        if self.axisymmetric and len(self.cells) != 2:
            raise ValueError("grid.cells: the axisymmetric geometry takes two entries, [n_r, n_z]")

    @property
    def axisymmetric(self) -> bool:
        return self.geometry == "axisymmetric"

    @property
    def dim(self) -> int:
        return len(self.cells)

    @property
    def h(self) -> tuple[float, ...]:
        return tuple(L / n for L, n in zip(self.length, self.cells))

    @property
    def cell_volume(self) -> float:
        return float(np.prod(self.h))

    @property
    def n_cells(self) -> int:
        return int(np.prod(self.cells))

    @property
    def vector_shape(self) -> tuple[int, ...]:
        return (self.dim, *self.cells)

    def offset(self, component: int | None) -> tuple[float, ...]:
        """Staggered offset in cells: ``None`` = cell centre, ``a`` = faces normal to a."""
        return tuple(0.0 if b == component else 0.5 for b in range(self.dim))

    def coordinates(self, component: int | None = None) -> list[np.ndarray]:
        """Broadcastable coordinate arrays (``np.meshgrid(..., indexing='ij', sparse=True)``)."""
        off = self.offset(component)
        axes = [(np.arange(n) + o) * h for n, o, h in zip(self.cells, off, self.h)]
        return np.meshgrid(*axes, indexing="ij", sparse=True)

    def wavenumbers(self) -> list[np.ndarray]:
        """Angular wavenumbers k_a = 2 pi m / L_a for an rfftn over all axes (broadcastable)."""
        ks = []
        for a, (n, L) in enumerate(zip(self.cells, self.length)):
            m = np.fft.rfftfreq(n, 1.0 / n) if a == self.dim - 1 else np.fft.fftfreq(n, 1.0 / n)
            shape = [1] * self.dim
            shape[a] = m.size
            ks.append((2 * np.pi * m / L).reshape(shape))
        return ks


GEOMETRIES = ("cartesian", "axisymmetric")
WALLS = ("free_slip", "no_slip")   # the wall r = R of the axisymmetric geometry

POINT_DENSITY = 2.0   # default IB transfer points per grid cell (IBAMR's IB_POINT_DENSITY)


def default_mesh_spacing(h_min: float, point_density: float = POINT_DENSITY) -> float:
    """The solid's node spacing when ``body.mesh_spacing`` is not given: the smallest grid
    spacing over ``point_density`` (``body.point_density``, IBAMR's IB_POINT_DENSITY; 2, half a
    cell, by default), so that the nodes themselves are the transfer points at that density
    (the one copy of this rule: build.py and memory.py use it)."""
    return h_min / point_density

