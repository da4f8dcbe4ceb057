"""Values the criteria compute once and share: equal to a fresh computation, read-only."""

from __future__ import annotations

import numpy as np
import pytest

from harness.core.statespace import StateSpace
from harness.scoring.criteria._response import log_grid
from harness.scoring.criteria._system import as_rational
from harness.scoring.criteria.cap import airframe_eigenvalues, cap_from_longitudinal


def test_log_grid_is_shared_read_only_and_numpys_logspace() -> None:
    grid = log_grid(1e-3, 1e2)
    assert log_grid(1e-3, 1e2) is grid
    assert not grid.flags.writeable
    np.testing.assert_array_equal(grid, np.logspace(-3.0, 2.0, 2001))
    with pytest.raises(ValueError, match="0 < lo < hi"):
        log_grid(1.0, 1.0)


def test_airframe_eigenvalues_and_cap_with_them_equal_their_own() -> None:
    a = np.array([[-0.02, 0.04, 0.0, -9.81],
                  [-0.1, -1.2, 230.0, 0.0],
                  [0.0, -0.02, -1.4, 0.0],
                  [0.0, 0.0, 1.0, 0.0]])  # fmt: skip
    lam = airframe_eigenvalues(a)
    assert airframe_eigenvalues(a.copy()) is lam
    assert not lam.flags.writeable
    np.testing.assert_array_equal(lam, np.linalg.eigvals(a))
    assert cap_from_longitudinal(a, 230.0, eigenvalues=lam) == cap_from_longitudinal(a, 230.0)


def test_a_realizations_poles_and_denominator_are_its_eigenvalues() -> None:
    rng = np.random.default_rng(5)
    a = rng.normal(size=(5, 5)) - 3.0 * np.eye(5)
    b, c = rng.normal(size=(5, 1)), rng.normal(size=(1, 5))
    g = as_rational(StateSpace(a, b, c, np.zeros((1, 1))))
    np.testing.assert_array_equal(g.poles(), np.linalg.eigvals(a))
    np.testing.assert_array_equal(g.den, np.poly(a))
