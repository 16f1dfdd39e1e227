"""The local-minimum filter of Ψ's root-finder starts (synverify.checks.critical.local_minima):
the same starts as asking every sample for its neighbours, in a fraction of the queries."""

import types

import numpy as np
import pytest
from scipy.spatial import cKDTree

from synverify.checks.critical import local_minima


def _every_sample_asked(Z, values, q, count, neighbours=12):
    """The definition: every sample's k nearest neighbours (box-normalized), minima by value."""
    lo, hi = (np.asarray(b, float) for b in q.search_box)
    U = (Z - lo) / (hi - lo)
    _, index = cKDTree(U).query(U, k=min(neighbours, len(Z)))
    minima = np.flatnonzero(values <= values[index].min(axis=1))
    return Z[minima[np.argsort(values[minima], kind="stable")][:count]]


@pytest.mark.parametrize("d, n, count", [(3, 5000, 64), (7, 20000, 192), (7, 3000, 10_000), (2, 40, 5)])
def test_same_starts_as_every_sample_asked(d, n, count):
    rng = np.random.default_rng(d + n)
    q = types.SimpleNamespace(search_box=(-np.ones(d), 2 * np.ones(d)))
    Z = rng.uniform(-1, 2, size=(n, d))
    values = np.sin(3 * Z).sum(axis=1) ** 2 + 0.1 * rng.random(n)
    values[rng.integers(0, n, n // 10)] = values.min()  # ties, at the lowest value too
    assert np.array_equal(local_minima(Z, values, q, count), _every_sample_asked(Z, values, q, count))


def test_one_sample():
    q = types.SimpleNamespace(search_box=(np.zeros(2), np.ones(2)))
    Z = np.array([[0.5, 0.5]])
    assert np.array_equal(local_minima(Z, np.array([1.0]), q, 3), Z)
