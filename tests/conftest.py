"""Shared fixtures: Taichi is initialised once per session (cpu, f64, 2 threads)."""

import pytest

from ibfsi import backend


@pytest.fixture(scope="session", autouse=True)
def taichi_cpu_f64():
    backend.init("cpu", "f64", threads=2)
    yield


def _has_cuda() -> bool:
    import shutil

    return shutil.which("nvidia-smi") is not None


def pytest_collection_modifyitems(config, items):
    if _has_cuda():
        return
    skip = pytest.mark.skip(reason="needs an NVIDIA GPU (CUDA backend)")
    for item in items:
        if "gpu" in item.keywords:
            item.add_marker(skip)
