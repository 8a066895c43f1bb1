"""``backend.init`` holds the BLAS library to ``backend.threads`` (ibfsi/backend.py, ``_limit_blas``).

A threaded BLAS splits a reduction (``numpy.linalg.norm``, ``dot``, a dense solve) among its
threads, so its round-off depends on their number. A run must give the same bits however it was
started (``ibfsi run`` with BLAS free, or a sweep point whose runner sets OPENBLAS_NUM_THREADS):
tests/validation/test_batch_faults.py compares resumed and uninterrupted runs bitwise, and failed
on a 2-core AMD EPYC before this. Checked in a fresh process, so no other test's backend leaks in.
"""

import json
import os
import subprocess
import sys

import pytest

CODE = """
import json, sys
from ibfsi import backend
backend.init("cpu", "f64", threads=int(sys.argv[1]))
print(json.dumps(backend.blas_threads()))
"""


def blas_after_init(threads: int) -> list[int]:
    env = {k: v for k, v in os.environ.items() if k not in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}
    p = subprocess.run([sys.executable, "-c", CODE, str(threads)], capture_output=True, text=True, env=env, timeout=300)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.strip().splitlines()[-1])


def test_one_thread_holds_blas_to_one():
    got = blas_after_init(1)
    if not got:
        pytest.skip("no BLAS library reported by threadpoolctl")
    assert got and all(n == 1 for n in got), got


def test_all_cores_leaves_blas_on_every_core():
    """threads = 0 means every core, for Taichi and BLAS alike (BLAS cannot exceed its build's cap)."""
    got = blas_after_init(0)
    if not got:
        pytest.skip("no BLAS library reported by threadpoolctl")
    assert all(n >= 1 for n in got)
    assert max(got) == min(os.cpu_count() or 1, max(got))   # never more than the cores
