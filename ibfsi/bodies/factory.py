"""Build the ImmersedBody of a case: mesh (shape generator or file), material, fibres, activation."""

from __future__ import annotations

import numpy as np

from ..activation import Activation
from ..solid import shapes
from ..solid.materials import NeoHookean
from ..solid.mesh import SolidMesh
from .body import ImmersedBody
from .geometry import BodyGeometry, azimuth, e_theta, element_centroids

DEFAULT_BULK_RATIO = 2.0   # lambda = 2 mu_s unless given: a mild volumetric stabilisation


def body_center(case, geometry_height: float | None = None) -> np.ndarray:
    L = np.asarray(case["grid.length"], float)
    c = case["body.center"]
    if c is not None:
        return np.asarray(c, float)
    c = L / 2
    if geometry_height is not None:  # bells: centre the bell's height in the box
        c[-1] -= geometry_height / 2 if case.dim == 3 else 0.0
        if case.dim == 2:
            c[1] -= geometry_height / 2
    return c


def _material(case) -> NeoHookean:
    mu = case["material.shear_modulus"]
    lam = case["material.bulk_modulus"]
    return NeoHookean(mu, DEFAULT_BULK_RATIO * mu if lam is None else lam)


def build_geometry(case, grid) -> tuple[SolidMesh, BodyGeometry | None, np.ndarray | None]:
    """(mesh, geometry with fibres/muscle/theta or None, fibres or None)."""
    b = case.data["body"]
    shape = b["shape"]
    # default node spacing: half a grid cell, so that nodal spreading/interpolation does not
    # leak (IBAMR's rule of thumb); coarser meshes switch to quadrature points (body.transfer)
    h = b["mesh_spacing"] or 0.5 * min(grid.h)
    d = case.dim
    if shape in ("bell", "bell_section", "ring"):
        from . import bell, section

        r = b["radius"]
        height = b["height"] if b["height"] is not None else bell.HEIGHT_RATIO * r
        kw = dict(radius=r, height=b["height"], apex_thickness=b["apex_thickness"],
                  margin_thickness=b["margin_thickness"], h=h)
        if b["muscle_fraction"] is not None:
            kw["muscle_fraction"] = b["muscle_fraction"]
        if shape == "bell":
            geo = bell.bell_3d(center=tuple(body_center(case, height)), **kw)
        elif shape == "bell_section":
            geo = section.bell_section(center=tuple(body_center(case, height)), **kw)
        else:
            geo = section.ring(radius=r, thickness=b["thickness"], h=h,
                               center=tuple(body_center(case)))
        if case["activation.muscle"] == "all":
            geo.muscle = np.ones(len(geo.cells), dtype=bool)
        return SolidMesh(geo.points, geo.cells), geo, geo.fibres
    c = body_center(case)
    if shape == "disk":
        mesh = shapes.disk(b["radius"], c, h)
    elif shape == "ball":
        mesh = shapes.ball(b["radius"], c, h)
    elif shape == "ellipse":
        mesh = shapes.ellipse(b["semi_axes"], c, h)
    elif shape == "ellipsoid":
        mesh = shapes.ellipsoid(b["semi_axes"], c, h)
    elif shape == "annulus":
        mesh = shapes.annulus(b["inner_radius"], b["outer_radius"], c, h)
    elif shape == "spherical_shell":
        mesh = shapes.spherical_shell(b["inner_radius"], b["outer_radius"], c, h)
    elif shape == "mesh":
        mesh = SolidMesh.read(case.base_dir / b["mesh_file"])
        if mesh.dim != d:
            from ..io.case import CaseError

            raise CaseError([f"{case.source}: [body] mesh_file: the mesh is {mesh.dim}D, the grid {d}D"])
    else:  # pragma: no cover - validated earlier
        raise ValueError(shape)
    geo = None
    fibres = None
    if shape in ("annulus", "spherical_shell", "mesh"):
        cen = element_centroids(mesh.points, mesh.cells)
        theta = azimuth(cen[:, :2], c[:2])
        fibres = e_theta(theta, d)
        geo = BodyGeometry(points=mesh.points, cells=mesh.cells, fibres=fibres,
                           muscle=np.ones(len(mesh.cells), dtype=bool), theta=theta,
                           margin_nodes={}, axis=None, apex=None, info={})
    return mesh, geo, fibres


def build_activation(case) -> Activation | None:
    a = case.data["activation"]
    if a["pattern"] == "none":
        return None
    t_max = a["tension"] if a["tension"] is not None else a["tension_ratio"] * case["material.shear_modulus"]
    return Activation(pattern=a["pattern"], t_max=t_max, passage_time=a["passage_time"],
                      pacemaker_angle=a["pacemaker_angle"], rise=a["rise"], hold=a["hold"],
                      release=a["release"], period=a["period"], cycles=a["cycles"],
                      sector_fraction=a["sector_fraction"], sustained=a["profile"] == "step")


def transfer_mode(case, grid) -> str:
    """``body.transfer``; "auto" means nodal for a generated mesh whose target node spacing is
    at most h / point_density (IBAMR's rule for nodal coupling: about h/2; the longest edges of
    the structured simplex meshes reach 1.5x that, well inside the 4-cell kernel support) and
    the strict per-element rule of TransferPoints otherwise (user meshes, coarse spacings)."""
    mode = case["body.transfer"]
    if mode != "auto" or case["body.shape"] == "mesh":
        return mode
    target = case["body.mesh_spacing"] or 0.5 * min(grid.h)
    return "nodal" if target <= min(grid.h) / case["body.point_density"] * (1 + 1e-12) else "auto"


def build_body(case, grid) -> ImmersedBody:
    mesh, geo, fibres = build_geometry(case, grid)
    act = build_activation(case)
    x0 = None
    if case["body.initial_stretch"] is not None:
        c = mesh.points.mean(axis=0) if case["body.center"] is None else np.asarray(case["body.center"])
        x0 = c + (mesh.points - c) * np.asarray(case["body.initial_stretch"])
    body = ImmersedBody(mesh, _material(case), grid, fibres=fibres, activation=act,
                        x0=x0, kernel=case["body.kernel"], transfer=transfer_mode(case, grid),
                        point_density=case["body.point_density"], geometry=geo,
                        name=case["body.shape"])
    return body
