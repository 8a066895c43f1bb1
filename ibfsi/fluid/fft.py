"""Real FFTs over the spatial axes of ``(d, N_1, ..., N_d)`` arrays.

    xh[a, m] = sum_I x[a, I] exp(-2 pi i m.I / N)        (forward, unnormalised)
    x[a, I]  = (1/prod N) sum_m xh[a, m] exp(+2 pi i m.I / N)   (inverse)

with the half spectrum along the last axis (``numpy.fft.rfftn`` conventions).

Two libraries, the same transforms (checked against each other in tests/unit/test_fft.py):

* ``ducc0`` (M. Reinecke's ducc0.fft, the successor of the pocketfft that scipy.fft
  ships): writes into caller-owned arrays (``out=``) and may overwrite the input of the
  inverse, so the fluid step allocates nothing per step and avoids scipy's internal copy
  of the c2r input; it is the faster of the two on the CPU (``benchmarks/run.py`` prints
  both FFT floors).  It is GPL-2+; it is the optional extra ``ibfsi[fft]``.
* ``scipy`` (scipy.fft, BSD): always available; it returns new arrays, so the fluid step
  rebinds its velocity to the result instead of copying.

``backend.fft`` chooses (``auto``: ducc0 when installed).  Methods take a *buffer*: the
result is written there when the library can, and the result is always what is returned.
"""

from __future__ import annotations

import numpy as np

from .. import backend


class RealFFT:
    """Forward/inverse real FFTs of batched ``(B, N...)`` arrays over the last ``len(cells)`` axes."""

    def __init__(self, cells, library: str | None = None):
        self.cells = tuple(int(n) for n in cells)
        self.dim = len(self.cells)
        self.library = library or backend.fft_library()
        libraries = tuple(v for v in backend.FFT_LIBRARIES if v != "auto")
        if self.library not in libraries:
            raise ValueError(f"backend.fft: {self.library!r} is not one of {', '.join(libraries)}")
        if self.library == "ducc0":
            import ducc0.fft as dfft

            self._ducc = dfft
        else:
            import scipy.fft as sfft

            self._scipy = sfft

    def _axes(self, x) -> tuple:
        return tuple(range(x.ndim - self.dim, x.ndim))

    def forward(self, x: np.ndarray, buffer: np.ndarray | None = None) -> np.ndarray:
        """rfftn of ``x`` over its spatial axes (into ``buffer`` with ducc0)."""
        axes = self._axes(x)
        workers = backend.fft_workers()
        if self.library == "ducc0":
            if buffer is not None and _fits(buffer, x.shape[:-1] + (self.cells[-1] // 2 + 1,),
                                            complex_dtype(x.dtype)):
                return self._ducc.r2c(x, axes=axes, nthreads=workers, out=buffer)
            return self._ducc.r2c(x, axes=axes, nthreads=workers)
        return self._scipy.rfftn(x, axes=axes, workers=workers)

    def inverse(self, xh: np.ndarray, buffer: np.ndarray | None = None,
                overwrite_input: bool = False) -> np.ndarray:
        """irfftn of ``xh`` over its spatial axes, normalised by 1/prod(N) (into ``buffer``
        with ducc0; ``overwrite_input`` lets the library use ``xh`` as scratch)."""
        axes = self._axes(xh)
        workers = backend.fft_workers()
        if self.library == "ducc0":
            shape = xh.shape[:-1] + (self.cells[-1],)
            out = buffer if buffer is not None and _fits(buffer, shape, _real(xh.dtype)) else None
            if not overwrite_input:
                xh = xh.copy()
            return self._ducc.c2r(xh, axes=axes, lastsize=self.cells[-1], forward=False, inorm=2,
                                  nthreads=workers, out=out, allow_overwriting_input=True)
        return self._scipy.irfftn(xh, s=self.cells, axes=axes, workers=workers,
                                  overwrite_x=overwrite_input)


def complex_dtype(real_dtype) -> type:
    """The complex dtype of the Fourier coefficients of a real array of ``real_dtype``."""
    return np.complex64 if np.dtype(real_dtype) == np.float32 else np.complex128


def _real(dtype) -> type:
    return np.float32 if np.dtype(dtype) == np.complex64 else np.float64


def _fits(buffer: np.ndarray, shape: tuple, dtype) -> bool:
    return buffer.shape == tuple(shape) and buffer.dtype == dtype and buffer.flags.c_contiguous
