"""Kernel backend: the one and only place that calls ``ti.init``.

Everything else asks this module for the current precision (``real_dtype()``)
and never initialises Taichi itself.  The kernel library (Taichi, or its maintained fork
Quadrants: ``backend.kernels``) is chosen in ``ibfsi.kernel_lib``; ``ti`` below is that
library.  ``init`` may be called again in the same
process with other settings (arch, precision, threads); it resets Taichi first,
so kernels compiled for the previous settings are recompiled on next use.  Taichi's
start-up line and info messages are shown only with ``kernel_lib.verbose()``
(``ibfsi run --verbose``); otherwise its log level is WARN.  ``init`` also holds the BLAS
library to the same thread count (``_limit_blas``), so a run's round-off depends on its
``backend.threads`` only, not on how it was started.
"""

from __future__ import annotations

import contextlib
import io
import os
from dataclasses import dataclass

import numpy as np

from . import kernel_lib

ARCHS = ("cpu", "cuda", "vulkan", "metal", "gpu")
PRECISIONS = ("f64", "f32")
FFT_LIBRARIES = ("auto", "ducc0", "scipy")
# Where the fluid's arrays live: "numpy" (host arrays, FFT by ducc0/scipy: the default) or
# "torch" (torch tensors on the Taichi arch's device, passed to the kernels as ndarray
# arguments without copies, FFT by torch.fft: ``ibfsi.fluid.torch_path``; extra ibfsi[torch]).
ARRAYS = ("numpy", "torch")
KERNELS = kernel_lib.KERNELS  # "auto" (IBFSI_KERNELS, else taichi), "taichi", "quadrants"


@dataclass(frozen=True)
class BackendConfig:
    arch: str = "cpu"
    precision: str = "f64"
    threads: int = 0  # 0: all cores (os.cpu_count())
    fft: str = "auto"  # FFT library: auto (ducc0 when installed, else scipy), ducc0, scipy
    arrays: str = "numpy"  # fluid arrays: numpy (host) or torch (device tensors, torch.fft)
    kernels: str = "taichi"  # the kernel library bound in this process: taichi or quadrants

    @property
    def real(self) -> type:
        return np.float64 if self.precision == "f64" else np.float32


_current: BackendConfig | None = None
_reset_hooks: list = []


def on_reset(hook) -> None:
    """Register ``hook()`` to run before Taichi is reset (caches of fields and kernels)."""
    _reset_hooks.append(hook)


def init(arch: str = "cpu", precision: str = "f64", threads: int | None = None,
         fft: str = "auto", arrays: str = "numpy", kernels: str = "auto", *,
         force: bool = False) -> BackendConfig:
    """Initialise (or re-initialise) the kernel library (Taichi or Quadrants).

    A call with the same settings as the active ones is a no-op unless
    ``force``.  Raises ``ValueError`` naming the allowed values on bad input.
    """
    global _current
    if arch not in ARCHS:
        raise ValueError(f"backend.arch: {arch!r} is not one of {', '.join(ARCHS)}")
    if precision not in PRECISIONS:
        raise ValueError(f"backend.precision: {precision!r} is not one of {', '.join(PRECISIONS)}")
    threads = int(threads or 0)
    if threads < 0:
        raise ValueError("backend.threads: must be >= 0 (0 = all cores)")
    if fft not in FFT_LIBRARIES:
        raise ValueError(f"backend.fft: {fft!r} is not one of {', '.join(FFT_LIBRARIES)}")
    if fft == "ducc0" and not _has_ducc0():
        raise ValueError("backend.fft: 'ducc0' is not installed (pip install 'ibfsi[fft]'), "
                         "or use 'auto' / 'scipy'")
    if arrays not in ARRAYS:
        raise ValueError(f"backend.arrays: {arrays!r} is not one of {', '.join(ARRAYS)}")
    if arrays == "torch" and not _has_torch():
        raise ValueError("backend.arrays: 'torch' needs PyTorch (pip install 'ibfsi[torch]')")
    kernels = kernel_lib.select(kernels)  # ValueError naming backend.kernels on a conflict
    cfg = BackendConfig(arch, precision, threads, fft, arrays, kernels)
    if _current == cfg and not force:
        return cfg
    if (_current is not None and not force
            and (_current.arch, _current.precision, _current.threads) == (arch, precision, threads)):
        _current = cfg  # only the FFT library / array kind changed: Taichi stays as it is
        return cfg
    ti = kernel_lib.library()

    if _current is not None:
        for hook in _reset_hooks:
            hook()
        ti.reset()
    kwargs = dict(
        arch={"cpu": ti.cpu, "cuda": ti.cuda, "vulkan": ti.vulkan,
              "metal": ti.metal, "gpu": ti.gpu}[arch],
        default_fp=ti.f64 if precision == "f64" else ti.f32,
        default_ip=ti.i32,
        log_level=ti.INFO if kernel_lib.verbose() else ti.WARN,
        offline_cache=True,
    )
    if arch == "cpu":
        kwargs["cpu_max_num_threads"] = threads or (os.cpu_count() or 1)
    if kernel_lib.verbose():
        ti.init(**kwargs)
    else:   # ti.init prints "[Taichi] Starting on arch=..." to stdout unconditionally
        with contextlib.redirect_stdout(io.StringIO()):
            ti.init(**kwargs)
    _current = cfg
    _limit_blas(threads or (os.cpu_count() or 1))
    if arch != "cpu" and arrays == "numpy":
        import warnings

        warnings.warn(
            f"backend.arch = {arch!r}: the fluid and solid state are host NumPy arrays in this "
            "version and the FFT runs on the host, so every kernel launch copies its arrays to "
            "the device and back; expect it to be slower than arch = 'cpu' (the device-resident "
            "path is not built yet)", RuntimeWarning, stacklevel=2)
    return cfg


def _limit_blas(n: int) -> None:
    """Hold the BLAS library (OpenBLAS, MKL: dense solves, ``numpy.linalg.norm``, ``dot``) to
    ``n`` threads, the run's ``backend.threads``, for the rest of the process.  A threaded BLAS
    splits a reduction among its threads, so the thread count changes its round-off: without
    this a run started by ``ibfsi run --threads 1`` (BLAS on every core) and the same run as a
    sweep point (whose runner sets ``OPENBLAS_NUM_THREADS``) differ in the last bit of a norm
    (``l2_error_u`` of the Taylor-Green case, 8.944583517493295e-05 against ...298e-05 on a
    2-core AMD EPYC), and a resumed run is not bitwise the uninterrupted one."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(int(n), user_api="blas")


def blas_threads() -> list[int]:
    """The thread counts of the BLAS libraries loaded in this process (threadpoolctl)."""
    from threadpoolctl import threadpool_info

    return [int(d["num_threads"]) for d in threadpool_info() if d.get("user_api") == "blas"]


def current() -> BackendConfig:
    """The active configuration; initialises the default (cpu, f64) if none."""
    if _current is None:
        return init()
    return _current


def real_dtype() -> type:
    """NumPy dtype of real arrays under the active precision."""
    return current().real


def fft_workers() -> int:
    """Threads for the FFT library, matching the Taichi CPU thread count."""
    cfg = current()
    return cfg.threads or (os.cpu_count() or 1)


def _has_ducc0() -> bool:
    try:
        import ducc0.fft  # noqa: F401
    except ImportError:
        return False
    return True


def _has_torch() -> bool:
    try:
        import torch  # noqa: F401
    except ImportError:
        return False
    return True


def torch_device() -> str:
    """The torch device of the active Taichi arch (``backend.arrays = "torch"``): "cuda" for
    arch cuda (or gpu), else "cpu".  Taichi takes a torch tensor as an ndarray argument in
    place when it lives on the device the kernels run on."""
    return "cuda" if current().arch in ("cuda", "gpu") else "cpu"


def fft_library() -> str:
    """The FFT library in use: 'ducc0' (``backend.fft`` auto with ducc0 installed) or 'scipy'."""
    choice = current().fft
    if choice == "auto":
        return "ducc0" if _has_ducc0() else "scipy"
    return choice
