"""Shared fixtures: the kernel library (Taichi, or Quadrants with ``IBFSI_KERNELS=quadrants``)
is initialised once per session (cpu, f64, 2 threads; 1 in each pytest-xdist worker)."""

import os

import pytest

from ibfsi import backend, kernel_lib

# No quick-look figures at the end of the suite's runs (matplotlib costs ~3 s a run); the tests of
# the figures turn them back on with the ``figures`` fixture.  Subprocesses inherit this.
os.environ.setdefault("IBFSI_FIGURES", "0")


@pytest.fixture
def figures(monkeypatch):
    """Runs in this test write their quick-look figures (as a user's runs do)."""
    monkeypatch.setenv("IBFSI_FIGURES", "1")


def pytest_xdist_auto_num_workers(config):
    """``pytest -n auto``: one worker per CPU this process may use (its affinity, and a cgroup v2
    CPU quota where there is one: a container's two cores on a larger host), at most one per
    2 GiB of memory."""
    import math

    n = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    try:
        quota, period = open("/sys/fs/cgroup/cpu.max").read().split()[:2]
        if quota != "max":
            n = min(n, max(1, math.ceil(int(quota) / int(period))))
    except (OSError, ValueError):
        pass
    try:
        memory = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
        n = min(n, max(1, memory // 2**31))
    except (ValueError, OSError, AttributeError):
        pass
    return max(1, n)


def pytest_report_header(config):
    return f"ibfsi kernel library: {kernel_lib.name()} (set {kernel_lib.ENV}=taichi|quadrants)"


@pytest.fixture(scope="session", autouse=True)
def taichi_cpu_f64():
    # under pytest-xdist (README: ``pytest -n auto``) each worker is one process on one core
    backend.init("cpu", "f64", threads=1 if os.environ.get("PYTEST_XDIST_WORKER") else 2)
    yield


def _has_cuda() -> bool:
    import shutil

    return shutil.which("nvidia-smi") is not None


def pytest_collection_modifyitems(config, items):
    """``gpu`` tests skip without an NVIDIA GPU; ``slow`` tests (the soak) run only when asked
    for with ``-m slow``."""
    want_slow = "slow" in (config.getoption("-m") or "")
    skip_slow = pytest.mark.skip(reason="slow: run with -m slow")
    skip_gpu = None if _has_cuda() else pytest.mark.skip(reason="needs an NVIDIA GPU (CUDA backend)")
    for item in items:
        if "slow" in item.keywords and not want_slow:
            item.add_marker(skip_slow)
        if skip_gpu is not None and "gpu" in item.keywords:
            item.add_marker(skip_gpu)
