"""Registry entries of the simple solids: disk, ellipse, annulus (2D); ball, ellipsoid,
spherical shell (3D).  Meshes from :mod:`ibfsi.solid.shapes`; the annulus and the
spherical shell carry circumferential fibres ``e_theta`` about the vertical axis
through the centre (hoop tension, the pressurised-ring test)."""

from __future__ import annotations

import math

import numpy as np

from ..keys import Key
from ..solid import shapes
from .geometry import BodyData, azimuth, e_theta
from .registry import BODY_SHAPES, BodyShape

RADIUS = Key("float", None, "disk / ball radius", unit="m", gt=0)
SEMI_AXES = Key("floats", None, "ellipse / ellipsoid semi-axes", unit="m", length=(2, 3), gt=0)
INNER = Key("float", None, "annulus / spherical shell inner radius R_i", unit="m", gt=0)
OUTER = Key("float", None, "annulus / spherical shell outer radius R_o", unit="m", gt=0)


def hoop_fibres(mesh, center) -> BodyData:
    """Body data (``kind = "hoop"``) of ``mesh``: fibres ``e_theta = (-sin theta, cos theta[, 0])``
    with ``theta = atan2(y - c_y, x - c_x)`` of each element centroid about the vertical axis
    through ``center``, every element muscle; no margin, apex or axis."""
    theta = azimuth(mesh.centroids()[:, :2], center[:2])
    return BodyData(kind="hoop", fibres=e_theta(theta, mesh.dim), theta=theta,
                    muscle=np.ones(mesh.n_elements, dtype=bool))


def with_hoop_fibres(mesh, center):
    """``mesh`` with :func:`hoop_fibres` about ``center`` attached as its ``body_data``."""
    mesh.body_data = hoop_fibres(mesh, center)
    return mesh


def _shell_check(b, err):
    if b.inner_radius is not None and b.outer_radius is not None and b.inner_radius >= b.outer_radius:
        err("inner_radius", f"must be smaller than outer_radius ({b.outer_radius:g} m)")


def _stretched(b):
    if b.semi_axes is None:
        return None
    ext = list(b.semi_axes)
    return [e * s for e, s in zip(ext, b.initial_stretch or [1.0] * len(ext))]


def _ball_volume(dim, semi_axes):
    """Area of an ellipse (pi a b) / volume of an ellipsoid (4/3 pi a b c)."""
    return (math.pi if dim == 2 else 4 * math.pi / 3) * math.prod(semi_axes)


def _solid(name, dim, mesher, doc, key, radius_of, **extra):
    axes = (lambda b: [b.radius] * dim) if key == "radius" else (lambda b: list(b.semi_axes))
    BODY_SHAPES.register(BodyShape(
        name=name, dim=dim, doc=doc, keys={key: {"radius": RADIUS, "semi_axes": SEMI_AXES}[key]},
        required=(key,), build=lambda b, c, h: mesher(b, c, h),
        extent=radius_of, axis_extents=_stretched if key == "semi_axes" else None,
        volume=lambda b: _ball_volume(dim, axes(b)), **extra))


def _shell(name, dim, mesher, doc, probes=()):
    BODY_SHAPES.register(BodyShape(
        name=name, dim=dim, doc=doc, keys={"inner_radius": INNER, "outer_radius": OUTER},
        required=("inner_radius", "outer_radius"),
        build=lambda b, c, h: with_hoop_fibres(mesher(b.inner_radius, b.outer_radius, c, h), c),
        extent=lambda b: b.outer_radius, fibres=True, check=_shell_check, probes=probes,
        volume=lambda b: _ball_volume(dim, [b.outer_radius] * dim) - _ball_volume(dim, [b.inner_radius] * dim)))


_solid("disk", 2, lambda b, c, h: shapes.disk(b.radius, c, h), "a solid disk", "radius", lambda b: b.radius)
_shell("annulus", 2, shapes.annulus, "a thick ring with hoop fibres (pressurised-ring test)",
       probes=("pressure_jump",))
_solid("ellipse", 2, lambda b, c, h: shapes.ellipse(b.semi_axes, c, h), "a solid ellipse", "semi_axes", None)
_solid("ball", 3, lambda b, c, h: shapes.ball(b.radius, c, h), "a solid ball", "radius", lambda b: b.radius,
       meridian=lambda b, c, h: shapes.half_disk(b.radius, c[1], h),   # axisymmetric: its meridian
       meridian_area=lambda b: 0.5 * math.pi * b.radius ** 2)

_shell("spherical_shell", 3, shapes.spherical_shell, "a thick spherical shell with hoop fibres")
_solid("ellipsoid", 3, lambda b, c, h: shapes.ellipsoid(b.semi_axes, c, h), "a solid ellipsoid",
       "semi_axes", None)
