"""The criteria's numba kernels against the numpy operations they replace."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from harness.core.jit import njit
from harness.scoring.criteria._kernels import (
    _divide,
    closed_rate_loops,
    level_brackets,
    period_brackets,
    unwrapped_at,
)
from harness.scoring.criteria._resolvent import Resolvent, ResolventStack, triangular_solve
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
    path = np.array([1, 0, 2, 2, 0], dtype=np.int64)  # a pilot path of its own per row
    gains = rng.uniform(0.1, 3.0, member.size)
    big_l, big_q = np.empty((2, member.size, f), dtype=complex)
    closed_rate_loops(g, p, member, path, gains, big_l, big_q)
    want_l, want_f = _closed(g[:, :, member], p[path], gains[:, None])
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


def _awkward_values(rows: int, size: int) -> np.ndarray:
    """Responses turning many times, with noise, and with the values ``atan2`` reads at its
    edges: signed zeros on both axes, NaN, infinities, a run along the negative real
    axis with one ``-0.0`` imaginary part, subnormal tails."""
    rng = np.random.default_rng(3)
    w = np.linspace(0.0, 60.0, size)
    turn = np.exp(-1j * w * rng.uniform(0.2, 2.0, (rows, 1)))
    noise = 0.3 * (rng.normal(size=(rows, size)) + 1j * rng.normal(size=(rows, size)))
    z = rng.uniform(0.1, 3.0, (rows, 1)) * turn + noise
    z[0, 5:9] = [complex(-1, 0.0), complex(-1, -0.0), complex(1, 0.0), complex(-1, 1e-300)]
    z[1, 10], z[2, 0] = np.nan, 0.0
    z[3, 3:5] = [complex(-0.0, 0.0), complex(0.0, -0.0)]
    z[4, 20:30] = complex(-2.0, 0.0)
    z[4, 25] = complex(-2.0, -0.0)
    z[5, 50:52] = [np.inf, complex(-np.inf, np.inf)]
    z[6, 1:] = z[6, :-1] * 1e-310
    return z


def test_unwrapped_reads_are_unwrap_of_the_angles_to_the_bit() -> None:
    """Every column read, and a few read (the others left as they were), from rows in a
    shuffled order: ``np.unwrap(np.angle(...), axis=1)`` bit for bit, signed zeros included."""
    values = _awkward_values(40, 500)
    rows = np.random.default_rng(1).permutation(40).astype(np.int64)
    want = np.unwrap(np.angle(values[rows]), axis=1)
    out = np.full(want.shape, 7.0)
    unwrapped_at(values, rows, np.tile(np.arange(500, dtype=np.int64), (40, 1)), out)
    assert np.array_equal(out, want, equal_nan=True)
    assert np.array_equal(np.signbit(out), np.signbit(want))
    reads = np.tile(np.array([-1, -1, 0, 0, 3, 3, 499], dtype=np.int64), (40, 1))
    out = np.full(want.shape, 7.0)
    unwrapped_at(values, rows, reads, out)
    read = np.zeros(want.shape, dtype=bool)
    read[:, [0, 3, 499]] = True
    assert np.array_equal(out[read], want[read], equal_nan=True)
    assert np.all(out[~read] == 7.0)


def _run(kernel: Any, *args: Any) -> tuple[np.ndarray, ...]:
    """A bracket kernel's counting pass, then its filling pass: its outputs."""
    empty = np.empty((2, 0), dtype=np.int64)
    extra = (np.empty((3, 0)),) if kernel is period_brackets else ()
    n_at, n_br = kernel(*args, True, empty, empty, *extra)
    at, bracket = np.empty((2, n_at), dtype=np.int64), np.empty((2, n_br), dtype=np.int64)
    extra = (np.empty((3, n_br)),) if kernel is period_brackets else ()
    kernel(*args, False, at, bracket, *extra)
    return (at, bracket, *extra)


def test_level_brackets_are_the_array_comparisons() -> None:
    """Points on a level and steps across it (not touching it), NaNs neither, as
    ``np.nonzero`` of the comparisons orders them."""
    rng = np.random.default_rng(5)
    values = np.round(rng.normal(size=(6, 300)), 1)
    values[2, 40:45] = np.nan
    owner = np.array([0, 3, 3, 5, 2, 1, 0], dtype=np.int64)
    targets = np.array([0.0, 0.5, -0.3, 1.0, 0.1, np.nan, 0.2])
    at, bracket = _run(level_brackets, values, owner, targets)
    mine, t = values[owner], targets[:, None]
    above, below = mine > t, mine < t
    want = np.nonzero((above[:, :-1] & below[:, 1:]) | (below[:, :-1] & above[:, 1:]))
    assert at.shape[1] > 0 and bracket.shape[1] > 0
    assert np.array_equal(at, np.nonzero(mine == t))
    assert np.array_equal(bracket, want)


def test_period_brackets_are_the_array_scan() -> None:
    """Falling phases crossing -180 - n 360 deg, some landing on a level exactly, one
    NaN: the levels, brackets and end differences of the array scan, bit for bit."""
    rng = np.random.default_rng(9)
    phase = np.cumsum(-np.abs(rng.normal(scale=20.0, size=(5, 400))), axis=1)
    phase[1, 100], phase[3, 30] = -180.0, -540.0
    phase[2, 50] = np.nan
    at, bracket, target = _run(period_brackets, phase, -180.0, 360.0)
    u = (phase + 180.0) / 360.0
    level = np.floor(u)
    r, i = np.nonzero(level[:, :-1] != level[:, 1:])
    top = -180.0 + 360.0 * np.maximum(level[r, i], level[r, i + 1])
    v_lo, v_hi = phase[r, i] - top, phase[r, i + 1] - top
    keep = v_lo * v_hi < 0
    assert np.array_equal(at, np.nonzero(u == level)) and at.shape[1] == 2
    assert np.array_equal(bracket, np.stack([r[keep], i[keep]]))
    assert np.array_equal(target, np.stack([top[keep], v_lo[keep], v_hi[keep]]))


def test_stacked_back_substitution_is_the_numpy_forms_to_the_bit() -> None:
    """``ResolventStack.values`` (the compiled loop) against its numpy form (row products
    by ``einsum``, numpy's division) at pairs of 30 badly scaled 6-state systems."""
    rng = np.random.default_rng(2)
    systems = []
    for k in range(30):
        a = rng.normal(size=(6, 6)) * 10.0 ** rng.uniform(-2, 2)
        d = rng.normal(size=(1, 1)) * (k % 2)
        systems.append(Resolvent(a, rng.normal(size=(6, 1)), rng.normal(size=(1, 6)), d))
    stack = ResolventStack(systems)
    member, s = rng.integers(0, 30, 3000), 1j * 10.0 ** rng.uniform(-3, 3, 3000)
    t, n = stack.t[member], stack.t.shape[1]
    x = np.empty((member.size, n), dtype=complex)
    for i in range(n - 1, -1, -1):
        acc = stack.ub[member, i] + np.einsum("rj,rj->r", t[:, i, i + 1 :], x[:, i + 1 :])
        x[:, i] = acc / (s - t[:, i, i])
    want = np.einsum("rj,rj->r", stack.cu[member], x) + stack.d[member]
    assert np.array_equal(stack.values(member, s), want)
