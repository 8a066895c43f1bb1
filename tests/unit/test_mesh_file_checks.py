"""User meshes (``body.shape = "mesh"``): every failure is one ``case.toml: [body] mesh_file:``
line before Taichi starts and before the run directory exists; suspicious meshes warn.
Table-driven, like the case-file table."""

import subprocess
import sys

import meshio
import numpy as np
import pytest

from ibfsi.io.case import CaseError, loads_case
from ibfsi.io.mesh_check import check_case_mesh

L = 0.1          # box edge (m); 32 cells: h = 3.125 mm


def _square(n=16, x0=0.03, size=0.04):
    """A square of 2 n^2 triangles, edge size / n (2.5 mm ~ 0.8 h by default)."""
    g = np.linspace(0, size, n + 1)
    X, Y = np.meshgrid(g, g, indexing="ij")
    pts = np.stack([X.ravel(), Y.ravel()], axis=1) + x0
    idx = lambda i, j: i * (n + 1) + j  # noqa: E731
    tris = []
    for i in range(n):
        for j in range(n):
            tris += [(idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)), (idx(i, j), idx(i + 1, j + 1), idx(i, j + 1))]
    return pts, np.array(tris)


def _write(path, pts, cells):
    meshio.write(path, meshio.Mesh(pts, cells))
    return path


def _mk(kind, d):
    pts, tris = _square()
    if kind == "good":
        return _write(d / "m.vtu", pts, [("triangle", tris)])
    if kind == "garbage":
        (d / "m.msh").write_text("this is not a mesh\n1 2 3\n")
        return d / "m.msh"
    if kind == "truncated":
        p = _write(d / "m.msh", pts, [("triangle", tris)])
        b = p.read_bytes()
        p.write_bytes(b[: len(b) // 2])
        return p
    if kind == "unsupported":
        (d / "m.xyz").write_text("0 0 0\n")
        return d / "m.xyz"
    if kind == "missing":
        return d / "none.vtu"
    if kind == "tetra_in_2d":
        p3 = np.array([[0.03, 0.03, 0.03], [0.04, 0.03, 0.03], [0.03, 0.04, 0.03], [0.03, 0.03, 0.04]])
        return _write(d / "m.vtu", p3, [("tetra", np.array([[0, 1, 2, 3]]))])
    if kind == "quads":
        return _write(d / "m.vtu", pts, [("quad", np.array([[0, 17, 18, 1]]))])
    if kind == "mixed":
        return _write(d / "m.vtu", pts, [("triangle", tris), ("quad", np.array([[0, 17, 18, 1]]))])
    if kind == "degenerate":
        t = tris.copy()
        t[0] = [0, 1, 2]          # three nodes on one line
        return _write(d / "m.vtu", pts, [("triangle", t)])
    if kind == "inverted":
        t = tris.copy()
        t[:3, [1, 2]] = t[:3, [2, 1]]
        return _write(d / "m.vtu", pts, [("triangle", t)])
    if kind == "duplicate":
        p2 = np.concatenate([pts, pts[:1]])
        t = tris.copy()
        t[0, 0] = len(pts)        # one element uses a copy of node 0
        return _write(d / "m.vtu", p2, [("triangle", t)])
    if kind == "unreferenced":
        return _write(d / "m.vtu", np.concatenate([pts, [[0.05, 0.09]]]), [("triangle", tris)])
    if kind == "outside":
        return _write(d / "m.vtu", pts + 0.05, [("triangle", tris)])
    if kind == "coarse":
        p, t = _square(n=2)
        return _write(d / "m.vtu", p, [("triangle", t)])
    if kind == "fine":
        p, t = _square(n=8, size=0.001)
        return _write(d / "m.vtu", p, [("triangle", t)])
    if kind == "with_lines":
        return _write(d / "m.vtu", pts, [("triangle", tris), ("line", np.array([[0, 1]]))])
    raise ValueError(kind)


def _case(path):
    doc = f"""
[grid]
cells = [32, 32]
length = [{L}, {L}]
[fluid]
density = 1000.0
viscosity = 0.001
[time]
t_end = 0.002
dt = 0.001
[body]
shape = "mesh"
mesh_file = "{path.name}"
[material]
shear_modulus = 10.0
"""
    return loads_case(doc, source="case.toml", base_dir=path.parent)


TABLE = [  # kind, error substring (None = accepted), warning substring (None = no warning)
    ("good", None, None),
    ("garbage", "cannot read m.msh", None),
    ("truncated", "cannot read m.msh", None),
    ("unsupported", "cannot read m.xyz", None),
    ("missing", "no such file", None),
    ("tetra_in_2d", "no triangle cells for a 2D case; the file holds: tetra (1)", None),
    ("quads", "no triangle cells for a 2D case; the file holds: quad (1)", None),
    ("mixed", "mixed element types: triangle (512) with quad (1)", None),
    ("degenerate", "1 degenerate (zero-volume) element(s) of 512", None),
    ("inverted", None, "3 inverted element(s) of 512"),
    ("duplicate", "1 duplicate node(s)", None),
    ("unreferenced", None, "1 node(s) belong to no triangle"),
    ("outside", "outside the periodic box", None),
    ("coarse", None, "elements larger than the grid: longest edge 9.1 h"),
    ("fine", None, "elements much smaller than the grid"),
    ("with_lines", None, "ignoring lower-dimensional cells line (1)"),
]


@pytest.mark.parametrize("kind,error,warning", TABLE, ids=[t[0] for t in TABLE])
def test_user_mesh_table(kind, error, warning, tmp_path):
    case = _case(_mk(kind, tmp_path))
    if error:
        with pytest.raises(CaseError) as e:
            check_case_mesh(case)
        msg = e.value.messages[0]
        print(f"{kind}: {msg}")
        assert msg.startswith("case.toml: [body] mesh_file: ") and error in msg and "\n" not in msg
    else:
        w = check_case_mesh(case)
        print(f"{kind}: {w}")
        if warning:
            assert any(warning in x for x in w), w
        else:
            assert w == []


def test_bad_mesh_refused_before_taichi_and_run_dir(tmp_path):
    _mk("truncated", tmp_path)
    cf = tmp_path / "case.toml"
    cf.write_text(f"""[grid]\ncells = [32, 32]\nlength = [{L}, {L}]\n[fluid]\ndensity = 1000.0\nviscosity = 0.001
[time]\nt_end = 0.002\ndt = 0.001\n[body]\nshape = "mesh"\nmesh_file = "m.msh"\n[material]\nshear_modulus = 10.0\n""")
    out = tmp_path / "run"
    r = subprocess.run([sys.executable, "-m", "ibfsi.cli", "run", str(cf), "--out", str(out)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 3
    assert r.stderr.strip().startswith(f"{cf}: [body] mesh_file: cannot read m.msh")
    assert "Taichi" not in r.stdout + r.stderr
    assert not out.exists()


@pytest.mark.parametrize("kind", ["good", "inverted"])
def test_accepted_mesh_builds_with_hoop_fibres(kind, tmp_path):
    """An accepted file becomes one SolidMesh (read relative to the case file, inverted
    triangles re-oriented) carrying hoop fibres e_theta about the vertical axis through
    body.center, every element muscle."""
    from ibfsi.build import build_mesh, grid_of

    case = _case(_mk(kind, tmp_path))
    mesh = build_mesh(case, grid_of(case))
    assert mesh.n_elements == 512 and np.all(mesh.volumes > 0)
    assert mesh.n_reoriented == (3 if kind == "inverted" else 0)
    data = mesh.body_data
    assert data.kind == "hoop" and data.muscle.all()
    r = mesh.centroids() - L / 2
    assert np.allclose(np.linalg.norm(data.fibres, axis=1), 1.0)
    assert np.abs(np.einsum("nd,nd->n", data.fibres, r)).max() < 1e-15
