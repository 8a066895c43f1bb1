"""The CUDA backend runs the same case to the same answer (skipped without an NVIDIA GPU)."""

import pytest

from tests.helpers import run_case


@pytest.mark.gpu
def test_taylor_green_on_cuda_matches_cpu(tmp_path):
    cpu, _ = run_case("taylor_green_2d", tmp_path / "cpu")
    try:
        gpu, _ = run_case("taylor_green_2d", tmp_path / "gpu", **{"backend.arch": "cuda"})
    finally:
        from ibfsi import backend

        backend.init("cpu", "f64", threads=2)
    assert gpu["status"] == "completed"
    assert abs(gpu["l2_error_u"] - cpu["l2_error_u"]) < 1e-10
