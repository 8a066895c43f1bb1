"""Registry entry ``body.shape = "mesh"``: a user's meshio-readable simplex mesh, with
hoop fibres ``e_theta`` about the vertical axis through ``body.center`` (checked by
:mod:`ibfsi.io.mesh_check` before anything is allocated)."""

from __future__ import annotations

from ..keys import Key
from ..solid.mesh import SolidMesh
from .registry import BODY_SHAPES, BodyShape
from .simple_shapes import with_hoop_fibres

MESH_FILE = Key("str", None, "shape = 'mesh': a meshio-readable file (.msh/.vtu/.xdmf), relative to the case file")


def build(b, center, h):
    mesh = SolidMesh.read(b.mesh_file)          # build_mesh resolved it against the case folder
    if mesh.dim != len(center):
        raise ValueError(f"the mesh is {mesh.dim}D, the grid {len(center)}D")
    return with_hoop_fibres(mesh, center)


BODY_SHAPES.register(BodyShape(name="mesh", dim=None, doc="a user mesh file", build=build,
                               keys={"mesh_file": MESH_FILE}, required=("mesh_file",), fibres=True))
