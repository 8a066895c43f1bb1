"""Counting Taichi kernel launches (benchmarks and tests; never active in a run).

    with count_launches() as c:
        model.step(dt)
    c.total, c.by_kernel   # 12, {"fill_rows": 1, "rhs": 1, ...}

How: for the duration of the ``with`` block, ``taichi.lang.kernel_impl.Kernel.__call__`` (the
entry point of every ``@ti.kernel`` launch, Taichi 1.7 and Quadrants 1.3) is replaced by a wrapper that counts
the call by the kernel's Python function name and then calls the original; on exit the
original is put back.  Outside the block nothing is wrapped, so the default path pays nothing.
Taichi's own ``kernel_profiler`` was not used: it times launches rather than counting them
and needs ``ti.init(kernel_profiler=True)`` (a re-initialisation) to work at all.
"""

from __future__ import annotations

from collections import Counter
from contextlib import contextmanager


class LaunchCount:
    """Launch totals of one ``count_launches`` block."""

    def __init__(self):
        self.by_kernel: Counter = Counter()

    @property
    def total(self) -> int:
        return sum(self.by_kernel.values())

    def __repr__(self) -> str:
        return f"LaunchCount(total={self.total}, by_kernel={dict(self.by_kernel)})"


@contextmanager
def count_launches():
    """Count every Taichi kernel launch in the block (see the module docstring)."""
    import importlib

    from . import kernel_lib

    kernel_impl = importlib.import_module(f"{kernel_lib.library().__name__}.lang.kernel_impl")

    count = LaunchCount()
    original = kernel_impl.Kernel.__call__

    def counted(self, *args, **kwargs):
        count.by_kernel[getattr(self.func, "__name__", "?")] += 1
        return original(self, *args, **kwargs)

    kernel_impl.Kernel.__call__ = counted
    try:
        yield count
    finally:
        kernel_impl.Kernel.__call__ = original


def launches_per_step(step, steps: int = 3) -> LaunchCount:
    """Launches of ``steps`` calls of ``step()`` (after one uncounted warm-up call), divided
    by ``steps`` into ``by_kernel`` as floats; ``total`` is per step."""
    step()
    with count_launches() as c:
        for _ in range(steps):
            step()
    per = LaunchCount()
    for k, v in c.by_kernel.items():
        per.by_kernel[k] = v / steps
    return per
