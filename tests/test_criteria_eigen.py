"""The batched eigenvalue problems against each system's own call, bit for bit."""

from __future__ import annotations

import numpy as np

from harness.core.statespace import StateSpace
from harness.scoring.criteria._eigen import polynomial_roots, ss_eigenvalues
from harness.scoring.criteria._system import as_rational


def test_stacked_eigenvalues_give_each_systems_own_rational() -> None:
    """Realizations of two sizes, badly scaled, one with a non-finite entry (left to
    its own call): num, den and poles as ``as_rational`` finds them alone."""
    rng = np.random.default_rng(4)
    systems = []
    for k in range(12):
        n = 4 if k % 3 else 6
        a = rng.normal(size=(n, n)) * 10.0 ** rng.uniform(-2, 2)
        systems.append(StateSpace(a, rng.normal(size=(n, 1)), rng.normal(size=(1, n)),
                                  np.zeros((1, 1))))  # fmt: skip
    bad = systems[5].A.copy()
    bad[0, 0] = np.nan
    systems[5] = StateSpace(bad, systems[5].B, systems[5].C, systems[5].D)
    found = ss_eigenvalues(systems)
    assert found[5] is None and all(f is not None for i, f in enumerate(found) if i != 5)
    for system, eig in zip(systems, found, strict=True):
        if eig is None:
            continue
        mine, own = as_rational(system, eigenvalues=eig), as_rational(system)
        for x, y in ((mine.num, own.num), (mine.den, own.den), (mine.poles(), own.poles())):
            assert np.array_equal(x, y)


def test_polynomial_roots_are_np_roots() -> None:
    """Polynomials of three orders with leading and trailing zeros, a constant and a
    monomial: ``np.roots`` of each, bit for bit."""
    rng = np.random.default_rng(8)
    polys = [rng.normal(size=k) for k in (3, 5, 5, 7, 3)]
    polys += [np.array([0.0, 2.0, -1.0, 0.5, 0.0, 0.0]), np.array([3.0]), np.array([2.0, 0.0])]
    for got, p in zip(polynomial_roots(polys), polys, strict=True):
        assert np.array_equal(got, np.roots(p))
