"""Adding a body shape is one module plus its registration: a tiny square, defined
here and nowhere else, is validated, documented and run like a shipped shape."""

import numpy as np
import pytest

from ibfsi.bodies.registry import BODY_SHAPES, BodyShape
from ibfsi.io.case import CaseError, loads_case
from ibfsi.io.schema import SCHEMA, describe
from ibfsi.keys import Key
from ibfsi.simulation import Simulation
from ibfsi.solid.mesh import SolidMesh


def square_mesh(side, center, h):
    """A square of edge ``side`` about ``center``: a structured grid of right triangles."""
    n = max(2, int(np.ceil(side / h)))
    s = np.linspace(-side / 2, side / 2, n + 1)
    X, Y = np.meshgrid(s, s, indexing="ij")
    pts = np.stack([X.ravel(), Y.ravel()], axis=1) + np.asarray(center)[None, :2]
    k = np.arange((n + 1) * (n + 1)).reshape(n + 1, n + 1)
    a, b, c, d = k[:-1, :-1].ravel(), k[1:, :-1].ravel(), k[1:, 1:].ravel(), k[:-1, 1:].ravel()
    cells = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return SolidMesh(pts, cells)


SQUARE = BodyShape(
    name="square", dim=2, doc="a solid square (test shape)",
    keys={"side": Key("float", None, "square: edge length", unit="m", gt=0)}, required=("side",),
    build=lambda b, c, h: square_mesh(b.side, c, h), extent=lambda b: b.side / np.sqrt(2))

CASE = """
[grid]
cells = [32, 32]
length = [1.0, 1.0]
[fluid]
density = 1.0
viscosity = 0.05
[time]
t_end = 0.02
dt = 0.005
[output]
progress = false
[body]
shape = "square"
side = 0.3
initial_stretch = [1.1, 0.9]
[material]
shear_modulus = 1.0
"""


@pytest.fixture
def square():
    BODY_SHAPES.register(SQUARE)
    yield SQUARE
    BODY_SHAPES.unregister("square")


def test_a_registered_shape_is_in_the_schema_and_its_docs(square):
    assert "square" in SCHEMA["body"]["shape"].choices
    assert SCHEMA["body"]["side"].unit == "m"
    assert "square: edge length" in describe()


def test_its_keys_are_checked_like_any_other(square):
    with pytest.raises(CaseError, match=r"\[body\] side: is required for shape = 'square'"):
        loads_case(CASE.replace("side = 0.3", ""))
    with pytest.raises(CaseError, match=r"\[body\] side: must be > 0"):
        loads_case(CASE.replace("side = 0.3", "side = -1.0"))
    with pytest.raises(CaseError, match=r"\[body\] radius: applies to shape .* only, not 'square'"):
        loads_case(CASE.replace("side = 0.3", "side = 0.3\nradius = 0.1"))
    with pytest.raises(CaseError, match=r"\[body\] center: the body spans"):
        loads_case(CASE.replace("side = 0.3", "side = 0.3\ncenter = [0.1, 0.5]"))


def test_it_runs_and_gets_the_generic_body_probes(square, tmp_path):
    """A released stretch of the square: the solid probe (volume, J) and the aspect probe
    (initial_stretch) come with every body; the run conserves the solid's area to the
    P1 / incompressible-fluid level the shipped shapes reach (1e-3 in a few steps)."""
    s = Simulation(loads_case(CASE), tmp_path, overwrite=True).run()
    assert s["status"] == "completed" and s["steps"] == 4
    assert s["aspect_initial"] == pytest.approx(1.1 / 0.9, rel=1e-9)
    assert s["volume_change"] < 1e-3 and s["min_J"] > 0.9


def test_unknown_after_unregistering():
    assert "square" not in SCHEMA["body"]["shape"].choices
    with pytest.raises(CaseError, match="'square' is not allowed"):
        loads_case(CASE)
