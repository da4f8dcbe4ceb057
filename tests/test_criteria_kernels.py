"""The criteria's numba kernels against the numpy operations they replace."""

from __future__ import annotations

import numpy as np
import pytest

from harness.core.jit import njit
from harness.scoring.criteria._kernels import _divide, closed_rate_loops
from harness.scoring.criteria._resolvent import triangular_solve
from harness.scoring.criteria.rate_loop import _closed


def _numpy_back_substitution(t: np.ndarray, rhs: np.ndarray, s: np.ndarray) -> np.ndarray:
    n, m = rhs.shape
    x = np.empty((n, m, s.size), dtype=complex)
    for i in range(n - 1, -1, -1):
        acc = np.einsum("k,kmf->mf", t[i, i + 1 :], x[i + 1 :]) + rhs[i][:, None]
        x[i] = acc / (s - t[i, i])
    return x


@pytest.mark.parametrize("n", [1, 2, 6, 9])
@pytest.mark.parametrize("m", [1, 2])
def test_back_substitution_solves_each_shifted_triangle(n: int, m: int) -> None:
    rng = np.random.default_rng(n * 10 + m)
    t = np.triu(rng.normal(size=(n, n)) + 1j * rng.normal(size=(n, n)))
    rhs = rng.normal(size=(n, m)) + 1j * rng.normal(size=(n, m))
    s = 1j * np.logspace(-2, 2, 97)
    x = triangular_solve(t, rhs, s)
    assert x.shape == (n, m, s.size)
    np.testing.assert_allclose(x, _numpy_back_substitution(t, rhs, s), rtol=1e-12)
    dense = np.linalg.solve(s[:, None, None] * np.eye(n) - t, np.broadcast_to(rhs, (s.size, n, m)))
    np.testing.assert_allclose(np.moveaxis(x, 2, 0), dense, rtol=1e-10)


def test_closed_rate_loops_equal_the_closed_form_and_its_ratio() -> None:
    rng = np.random.default_rng(7)
    v, f = 3, 50
    g = rng.normal(size=(2, 2, v, f)) + 1j * rng.normal(size=(2, 2, v, f))
    p = rng.normal(size=(v, f)) + 1j * rng.normal(size=(v, f))
    member = np.array([0, 0, 2, 1, 2], dtype=np.int64)
    gains = rng.uniform(0.1, 3.0, member.size)
    big_l, big_q = np.empty((2, member.size, f), dtype=complex)
    closed_rate_loops(g, p, member, gains, big_l, big_q)
    want_l, want_f = _closed(g[:, :, member], p[member], gains[:, None])
    np.testing.assert_allclose(big_l, want_l, rtol=1e-12)
    np.testing.assert_allclose(big_q, want_f / (1.0 + want_l), rtol=1e-12)


@njit(cache=False, error_model="numpy")  # lazy: ``_divide`` is rebound to its kernel
def _divide_all(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    for i in range(a.size):
        out[i] = _divide(a[i], b[i])


def test_kernel_division_is_numpys_to_the_bit_zeros_and_infinities_included() -> None:
    rng = np.random.default_rng(11)
    a = rng.normal(size=2000) + 1j * rng.normal(size=2000)
    b = rng.normal(size=2000) * 10.0 ** rng.integers(-8, 8, 2000) + 1j * rng.normal(size=2000)
    a[:4] = [0.0, 1.0, 1j, -2.0]
    b[:6] = [0.0, complex(0.0, -0.0), -0.0, np.inf, 1e-300j, 1e300]
    out = np.empty_like(a)
    _divide_all(a, b, out)
    with np.errstate(all="ignore"):
        want = a / b
    np.testing.assert_array_equal(out, want)
