"""The CUDA backend runs the same case to the same answer as the CPU backend (skipped without
an NVIDIA GPU).

Validated against the CPU run of the same case, field by field, in f64:

* the face velocity field u (max |u_cuda - u_cpu| / max |u_cpu|);
* the body's node positions, through their displacement from the reference mesh
  (max |x_cuda - x_cpu| / max |x_cpu - X|; the positions themselves are dominated by the
  body's offset in the box, which no backend difference touches);
* the summary's l2 error against the exact Taylor-Green solution (a scalar, as before).

Both backends do the same arithmetic in double precision; they differ only in the order
of sums (atomic spreading on the GPU, another FFT library), i.e. by round-off per step,
which a smooth, stable run does not amplify.  For scale, the same comparison between two
CPU runs with 1 and 2 threads (another summation order in the spreading) gave 8e-14
(velocity) and 3e-14 (displacement) on bell_swim_2d, 0 on taylor_green_2d.  The bound,
1e-8 relative after 100 steps, leaves such round-off several orders of room and is far
below any physical signal.  (Not yet measured on a GPU when written: the test prints the
differences; record them here when it first runs.)
"""

import numpy as np
import pytest

from tests.helpers import run_case

REL_TOL = 1e-8

CASES = {
    # fluid only: the analytic Taylor-Green vortex as shipped (64^2, 100 steps)
    "taylor_green_2d": {},
    # fluid + immersed body: the uniform bell swim, coarse grid, 100 steps
    "bell_swim_2d": {"grid.cells": [128, 128], "time.dt": 1e-3, "time.t_end": 0.1,
                     "output.diagnostics_every": 0.02},
}


def _run(name, out, arch, overrides):
    """(summary, velocity field, body node positions or None, reference positions or None,
    the arch Taichi actually ran on), copied out before Taichi is reset."""
    from ibfsi import backend

    try:
        summary, sim = run_case(name, out, **overrides, **{"backend.arch": arch})
        ran_on = backend.current().arch
        u = np.array(sim.model.state.u, dtype=np.float64, copy=True)
        body = sim.model.body
        x = None if body is None else np.array(body.x, dtype=np.float64, copy=True)
        X = None if body is None else np.array(body.mesh.points, dtype=np.float64, copy=True)
    finally:
        backend.init("cpu", "f64", threads=2)
    return summary, u, x, X, ran_on


def _max_rel(a, b, scale):
    return float(np.abs(a - b).max() / max(float(scale), 1e-300))


@pytest.mark.gpu
@pytest.mark.parametrize("name", sorted(CASES))
def test_cuda_fields_match_cpu(tmp_path, name):
    ov = CASES[name]
    cpu, u_cpu, x_cpu, X, arch_cpu = _run(name, tmp_path / "cpu", "cpu", ov)
    gpu, u_gpu, x_gpu, _, arch_gpu = _run(name, tmp_path / "cuda", "cuda", ov)
    assert arch_cpu == "cpu" and arch_gpu == "cuda"
    assert cpu["status"] == "completed" and gpu["status"] == "completed"
    assert gpu["steps"] == cpu["steps"] > 0
    assert u_gpu.shape == u_cpu.shape
    du = _max_rel(u_gpu, u_cpu, np.abs(u_cpu).max())
    msg = f"{name}: cuda vs cpu, velocity max rel. difference {du:.2e}"
    if x_cpu is not None:
        dx = _max_rel(x_gpu, x_cpu, np.abs(x_cpu - X).max())
        msg += f", body displacement max rel. difference {dx:.2e}"
    print(msg)
    assert du < REL_TOL
    if x_cpu is not None:
        assert np.abs(x_cpu - X).max() > 0  # the body did move: the comparison is not empty
        assert dx < REL_TOL
    if "l2_error_u" in cpu:
        assert abs(gpu["l2_error_u"] - cpu["l2_error_u"]) < REL_TOL * abs(cpu["l2_error_u"])
