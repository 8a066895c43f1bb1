"""The torch (device-resident) fluid path agrees with the NumPy path field by field.

Skipped when PyTorch is not installed (extra ``ibfsi[torch]``).  CPU variants run here
(torch CPU tensors, arch = "cpu"); the ``gpu`` variants run the same on CUDA."""

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from ibfsi import backend  # noqa: E402
from ibfsi.fluid import initial  # noqa: E402
from ibfsi.fluid.navier_stokes import NavierStokes  # noqa: E402
from ibfsi.fluid.torch_path import TorchNavierStokes  # noqa: E402
from ibfsi.grid import Grid  # noqa: E402

TOL = {"f64": 1e-12, "f32": 1e-5}


def _pair(arch, precision, cells, u0, f, steps, dt=1e-3):
    backend.init(arch, precision, threads=2)
    try:
        g = Grid(cells, (1.0,) * len(cells))
        out = []
        for cls in (NavierStokes, TorchNavierStokes):
            ns = cls(g, 1.0, 1e-2)
            st = ns.new_state()
            ns.set_velocity(st, u0)
            ff = None if f is None else f.astype(ns.dtype)
            for _ in range(steps):
                ns.step(st, dt, ff)
            out.append((np.array(st.u, dtype=np.float64), np.array(st.n_old, dtype=np.float64),
                        ns.max_divergence(st), np.abs(st.u).max()))
        return out
    finally:
        backend.init("cpu", "f64", threads=2)


def _check(out, precision):
    (u_n, n_n, div_n, umax), (u_t, n_t, div_t, _) = out
    rel_u = np.abs(u_t - u_n).max() / np.abs(u_n).max()
    rel_n = np.abs(n_t - n_n).max() / max(np.abs(n_n).max(), 1e-300)
    assert rel_u < TOL[precision], rel_u
    assert rel_n < TOL[precision], rel_n
    eps = 1e-13 if precision == "f64" else 1e-4
    assert div_t < eps * umax * max(out[0][0].shape[1:]), div_t
    return rel_u, rel_n, div_t


def _taylor_green(cells):
    g = Grid(cells, (1.0,) * len(cells))
    return initial.taylor_green(g)


@pytest.mark.parametrize("precision", ["f64", "f32"])
def test_taylor_green_torch_cpu(precision):
    cells = (32, 32)
    _check(_pair("cpu", precision, cells, _taylor_green(cells), None, 10), precision)


@pytest.mark.parametrize("precision", ["f64", "f32"])
@pytest.mark.parametrize("cells", [(32, 48), (16, 16, 24)])
def test_random_forced_step_torch_cpu(precision, cells):
    g = Grid(cells, (1.0,) * len(cells))
    u0 = initial.random_field(g, 1.0, seed=1)
    f = np.random.default_rng(2).normal(size=g.vector_shape)
    _check(_pair("cpu", precision, cells, u0, f, 3), precision)


@pytest.mark.gpu
@pytest.mark.parametrize("precision", ["f64", "f32"])
def test_random_forced_step_torch_cuda(precision):
    cells = (32, 32, 32)
    g = Grid(cells, (1.0,) * 3)
    u0 = initial.random_field(g, 1.0, seed=1)
    f = np.random.default_rng(2).normal(size=g.vector_shape)
    # the NumPy reference runs on the CPU arch, the torch path on CUDA
    ref = _pair("cpu", precision, cells, u0, f, 3)[0]
    dev = _pair("cuda", precision, cells, u0, f, 3)[1]
    _check([ref, dev], precision)


@pytest.mark.parametrize("precision", ["f64"])
def test_bell_2d_step_torch_cpu(precision):
    """bell_turn_2d (coarsened), 3 steps: the body stays on the host (NumPy views of the CPU
    tensors), the fluid on torch; fields and node positions agree with the NumPy path."""
    from ibfsi.build import build_model
    from ibfsi.io.case import load_case
    from tests.helpers import CASES

    res = []
    for arrays in ("numpy", "torch"):
        backend.init("cpu", precision, threads=2, arrays=arrays)
        try:
            case = load_case(CASES / "bell_turn_2d.toml", {"grid.cells": [128, 128]})
            m = build_model(case)
            for _ in range(3):
                m.step(case["time.dt"])
            res.append((np.array(m.state.u), m.body.x.copy(), m.fluid.max_divergence(m.state)))
        finally:
            backend.init("cpu", "f64", threads=2)
    (u_n, x_n, _), (u_t, x_t, div_t) = res
    assert np.abs(u_t - u_n).max() / np.abs(u_n).max() < TOL[precision]
    assert np.abs(x_t - x_n).max() / np.abs(x_n).max() < TOL[precision]
    assert div_t < 1e-13 * np.abs(u_t).max() * 128
