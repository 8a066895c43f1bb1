"""Validation of the 1D IB kernels (ibfsi.coupling.delta).

What is checked, for each kernel (ib4, ib3, bspline3), at 2001 shifts r in [0, 1] plus
random shifts:

* zeroth moment   sum_j phi(r - j)          = 1      (|error| < 1e-12)
* first moment    sum_j (r - j) phi(r - j)  = 0      (|error| < 1e-12)
* sum of squares  sum_j phi(r - j)^2        = 3/8 (ib4), 1/2 (ib3) (|error| < 1e-12);
  the cubic B-spline has no such constant (its sum of squares varies by > 1e-2 with r)
* support and continuity: phi = 0 for |r| >= W/2, phi continuous at the support edge and
  at the interior break points (jumps < 1e-8 across r +- 1e-10)
* the Taichi versions (phi_ti and the closed-form stencil weights weights_ti) agree with
  the NumPy reference to 1e-14
* delta_h on an anisotropic lattice has unit mass: sum_x delta_h(x - X) h^d = 1 (1e-12).
"""

import numpy as np
import pytest

from ibfsi.coupling.delta import KERNELS, delta_h, get_kernel
from ibfsi.kernel_lib import ti

NAMES = list(KERNELS)
BREAKS = {"ib4": [1.0], "ib3": [0.5], "bspline3": [1.0]}


def shifts(n=2001, seed=0):
    rng = np.random.default_rng(seed)
    return np.concatenate([np.linspace(0.0, 1.0, n), rng.uniform(-3.0, 3.0, 500)])


def lattice_sums(kern, r, power=1, moment=0):
    j = np.arange(-5, 6)
    d = r[:, None] - j[None, :]
    return np.sum(d ** moment * kern.phi(d) ** power, axis=1)


@pytest.mark.parametrize("name", NAMES)
def test_zeroth_and_first_moments(name):
    kern = KERNELS[name]
    r = shifts()
    assert np.max(np.abs(lattice_sums(kern, r) - 1.0)) < 1e-12
    assert np.max(np.abs(lattice_sums(kern, r, moment=1))) < 1e-12


@pytest.mark.parametrize("name,value", [("ib4", 3.0 / 8.0), ("ib3", 0.5)])
def test_sum_of_squares(name, value):
    kern = KERNELS[name]
    assert kern.sum_sq == value
    assert np.max(np.abs(lattice_sums(kern, shifts(), power=2) - value)) < 1e-12


def test_bspline_has_no_sum_of_squares_constant():
    s2 = lattice_sums(KERNELS["bspline3"], shifts(), power=2)
    assert KERNELS["bspline3"].sum_sq is None
    assert s2.max() - s2.min() > 1e-2


@pytest.mark.parametrize("name", NAMES)
def test_support_and_continuity(name):
    kern = KERNELS[name]
    half = kern.support / 2
    far = np.concatenate([np.linspace(half, half + 3, 50), -np.linspace(half, half + 3, 50)])
    assert np.all(kern.phi(far) == 0.0)
    eps = 1e-10
    for b in BREAKS[name] + [half]:
        for s in (1.0, -1.0):
            assert abs(kern.phi(s * (b - eps)) - kern.phi(s * (b + eps))) < 1e-8
    assert np.all(kern.phi(np.linspace(-half, half, 1001)) >= 0.0)
    assert abs(kern.phi(0.3) - kern.phi(-0.3)) == 0.0  # even


@pytest.mark.parametrize("name", NAMES)
def test_stencil_covers_support(name):
    kern = KERNELS[name]
    s = shifts()
    base, r = kern.stencil(s)
    assert r.shape == s.shape + (kern.support,)
    # all nodes with phi != 0 are inside the stencil: the weights already sum to 1
    assert np.max(np.abs(kern.phi(r).sum(axis=-1) - 1.0)) < 1e-12
    assert np.all(np.abs(r) <= kern.support / 2 + 1e-12)


@pytest.mark.parametrize("name", NAMES)
def test_taichi_matches_numpy(name):
    kern = KERNELS[name]
    W = kern.support
    s = shifts()
    phi_out = np.empty_like(s)
    w_out = np.empty((s.size, W))
    base_out = np.empty(s.size, np.int32)

    @ti.kernel
    def evaluate(s: ti.types.ndarray(), phi_out: ti.types.ndarray(), w_out: ti.types.ndarray(),
                 base_out: ti.types.ndarray()):
        for i in range(s.shape[0]):
            phi_out[i] = kern.phi_ti(s[i])
            base, w = kern.weights_ti(s[i])
            base_out[i] = base
            for k in ti.static(range(W)):
                w_out[i, k] = w[k]

    evaluate(s, phi_out, w_out, base_out)
    assert np.max(np.abs(phi_out - kern.phi(s))) < 1e-14
    base, r = kern.stencil(s)
    assert np.array_equal(base_out, base)
    assert np.max(np.abs(w_out - kern.phi(r))) < 1e-14


@pytest.mark.parametrize("name", NAMES)
def test_delta_h_unit_mass_anisotropic(name):
    h = (0.1, 0.07)
    X = np.array([0.3137, 0.2221])
    xs = np.meshgrid(np.arange(-10, 20) * h[0], np.arange(-10, 20) * h[1], indexing="ij")
    r = np.stack([xs[0] - X[0], xs[1] - X[1]], axis=-1)
    total = delta_h(r, h, name).sum() * h[0] * h[1]
    assert abs(total - 1.0) < 1e-12
    phi = KERNELS[name].phi
    np.testing.assert_allclose(delta_h(r, h, name),
                               phi(r[..., 0] / h[0]) * phi(r[..., 1] / h[1]) / (h[0] * h[1]),
                               rtol=1e-14)


def test_unknown_kernel_is_rejected():
    with pytest.raises(ValueError, match="ib4"):
        get_kernel("ib5")
