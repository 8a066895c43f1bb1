"""The two FFT libraries (ducc0, scipy.fft) compute the same transforms, and the fluid step
gives the same answer with either (to round-off); ducc0 writes into the caller's arrays.

Reference: numpy.fft.rfftn / irfftn conventions (unnormalised forward, 1/prod(N) inverse).
"""

import numpy as np
import pytest

from ibfsi import backend
from ibfsi.fluid import initial
from ibfsi.fluid.fft import RealFFT
from ibfsi.fluid.navier_stokes import NavierStokes
from ibfsi.grid import Grid

ducc0 = pytest.importorskip("ducc0")


@pytest.mark.parametrize("cells", [(16, 12), (8, 10, 6), (9, 7)])
@pytest.mark.parametrize("dtype,tol", [(np.float64, 1e-12), (np.float32, 2e-5)])
def test_ducc0_and_scipy_agree_with_numpy(cells, dtype, tol):
    rng = np.random.default_rng(1)
    x = rng.standard_normal((len(cells),) + cells).astype(dtype)
    axes = tuple(range(1, len(cells) + 1))
    ref = np.fft.rfftn(x.astype(np.float64), axes=axes)
    scale = np.abs(ref).max()
    for lib in ("ducc0", "scipy"):
        fft = RealFFT(cells, lib)
        xh = fft.forward(x)
        assert xh.dtype == (np.complex64 if dtype == np.float32 else np.complex128)
        assert np.abs(xh - ref).max() < tol * scale, lib
        back = fft.inverse(xh.copy(), overwrite_input=True)
        assert back.dtype == dtype and back.shape == x.shape
        assert np.abs(back - x).max() < tol * np.abs(x).max(), lib


def test_ducc0_writes_into_buffers_and_keeps_input_unless_allowed():
    cells = (8, 6, 10)
    fft = RealFFT(cells, "ducc0")
    x = np.random.default_rng(2).standard_normal((3,) + cells)
    buf = np.empty((3, 8, 6, 6), np.complex128)
    xh = fft.forward(x, buf)
    assert xh is buf
    keep = xh.copy()
    out = np.empty_like(x)
    y = fft.inverse(xh, out)  # overwrite_input False: xh untouched
    assert y is out and np.array_equal(xh, keep)
    assert np.abs(y - x).max() < 1e-14
    wrong = np.empty((3, 8, 6, 5), np.complex128)  # wrong shape: a new array, not an error
    assert fft.forward(x, wrong) is not wrong


def test_fluid_step_same_with_ducc0_and_scipy():
    """Ten steps (start-up + AB2, with pressure) of a random 3D field: the two FFT libraries
    agree to 1e-12 relative."""
    g = Grid((12, 10, 8), (1.0, 1.1, 0.9))
    results = {}
    try:
        for lib in ("ducc0", "scipy"):
            backend.init("cpu", "f64", threads=2, fft=lib)
            ns = NavierStokes(g, 1.0, 0.01)
            st = ns.new_state()
            ns.set_velocity(st, initial.random_field(g, 1.0, seed=3))
            for n in range(10):
                ns.step(st, 0.01, want_pressure=(n == 9))
            results[lib] = (st.u.copy(), st.p.copy(), ns.max_divergence(st))
    finally:
        backend.init("cpu", "f64", threads=2)
    (ud, pd, divd), (us, ps, divs) = results["ducc0"], results["scipy"]
    assert np.abs(ud - us).max() < 1e-12 * np.abs(us).max()
    assert np.abs(pd - ps).max() < 1e-12 * np.abs(ps).max()
    assert divd < 1e-12 and divs < 1e-12


def test_backend_fft_choice_is_validated():
    with pytest.raises(ValueError, match="backend.fft: 'fftw' is not one of auto, ducc0, scipy"):
        backend.init("cpu", "f64", threads=2, fft="fftw")
    assert backend.init("cpu", "f64", threads=2).fft == "auto"
    assert backend.fft_library() == "ducc0"  # installed with the test extra


def test_fluid_step_writes_velocity_in_place_with_ducc0():
    """With ducc0 the step allocates no new velocity array: u^{n+1} overwrites u^n's buffer."""
    g = Grid((16, 12), (1.0, 1.0))
    try:
        backend.init("cpu", "f64", threads=2, fft="ducc0")
        ns = NavierStokes(g, 1.0, 0.01)
        st = ns.new_state()
        ns.set_velocity(st, initial.random_field(g, 1.0, seed=1))
        u_buffer = st.u
        for _ in range(3):
            ns.step(st, 0.01)
        assert st.u is u_buffer
    finally:
        backend.init("cpu", "f64", threads=2)
