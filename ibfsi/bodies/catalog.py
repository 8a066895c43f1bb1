"""The built-in body shapes, registered on import (order = the order ``ibfsi schema`` lists)."""

from . import simple_shapes, bell_shapes, mesh_file  # noqa: F401  (registration side effects)
from .registry import BODY_SHAPES, BodyShape  # noqa: F401
