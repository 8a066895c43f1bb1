"""The body-shape registry: each ``body.shape`` is one :class:`BodyShape` entry.

An entry owns the ``[body]`` keys only its shape (or a few shapes) use, with their
units and meaning, says which are required, how to build the mesh, how far the
body reaches (the box-fit check), whether it carries circumferential fibres (and
so can be activated), and which probes it brings.  The schema, the case checks,
the builder and the probe set all read the entry, so a new shape is one module
that calls ``BODY_SHAPES.register(BodyShape(...))`` and is imported by
:mod:`ibfsi.bodies.catalog` (or by the user before the case is loaded).

``build(b, center, h)`` gets the typed ``[body]`` section ``b`` (attribute
access, see :meth:`ibfsi.io.case.Case.section`), the body centre and the target
node spacing, and returns one :class:`ibfsi.solid.mesh.SolidMesh`; a fibred shape's
mesh carries its :class:`ibfsi.bodies.geometry.BodyData` (fibre directions, muscle,
activation azimuth, margin nodes, apex) as ``mesh.body_data``, any other's has
``body_data = None``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable

from ..keys import Key
from ..registry import Registry

if TYPE_CHECKING:
    from ..solid.mesh import SolidMesh


@dataclass(frozen=True)
class BodyShape:
    name: str
    dim: int | None                    # 2, 3, or None (any: a mesh file)
    doc: str
    build: Callable[[Any, Any, float], "SolidMesh"]
    keys: dict[str, Key] = field(default_factory=dict)
    required: tuple[str, ...] = ()
    extent: Callable[[Any], float | None] | None = None   # half-extent (radius-like), for the box fit
    axis_extents: Callable[[Any], list[float] | None] | None = None   # per-axis half-extents instead
    height: Callable[[Any], float] | None = None          # bells: vertical size, centred in the box
    volume: Callable[[Any], float] | None = None          # the solid's volume (area in 2D), m^d:
    #                                                       the memory estimate's node count
    fibres: bool = False               # circumferential fibres: can carry active tension
    azimuthal: bool = True             # has an azimuth about a vertical axis (the sector pattern)
    probes: tuple[str, ...] = ()       # names in ibfsi.probe.PROBES that this shape brings
    check: Callable[[Any, Callable], None] | None = None   # extra checks: check(b, err(key, msg))
    # a body of revolution: ``meridian(b, center, h)`` builds its meridional half (R >= 0, Z) for
    # grid.geometry = "axisymmetric" (center = (0, z_c)); with the probes it brings there
    meridian: Callable[[Any, Any, float], "SolidMesh"] | None = None
    meridian_probes: tuple[str, ...] = ()
    meridian_area: Callable[[Any], float] | None = None    # the meridian's area, m^2 (memory estimate)


BODY_SHAPES: Registry[BodyShape] = Registry("body", "body.shape")
