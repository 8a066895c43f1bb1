"""ibfsi: immersed-boundary fluid-structure interaction for soft swimmers (Python + Taichi)."""

__version__ = "0.1.0"
