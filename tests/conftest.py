"""Shared fixtures: Taichi is initialised once per session (cpu, f64, 2 threads)."""

import pytest

from ibfsi import backend


@pytest.fixture(scope="session", autouse=True)
def taichi_cpu_f64():
    backend.init("cpu", "f64", threads=2)
    yield
