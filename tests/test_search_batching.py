"""The batched local searches of synverify.search.optimize take the very steps of the sequential
methods they replace (issue 12): same points, same values, same evaluation counts, bit for bit."""

import numpy as np
import pytest
from scipy.optimize import minimize

from synverify.search.optimize import nelder_mead


def _rosenbrock(Y):
    return np.sum(100 * (Y[:, 1:] - Y[:, :-1] ** 2) ** 2 + (1 - Y[:, :-1]) ** 2, axis=1)


def _walled(Y):
    """A bowl that is +∞ outside a disc and flat (ties) on a plateau inside it."""
    r2 = np.sum((Y - 0.3) ** 2, axis=1)
    return np.where(r2 > 4.0, np.inf, np.maximum(np.floor(8 * r2) / 8, 0.25))


def _kink(Y):
    return np.abs(Y[:, 0] - 1e-3) + np.max(np.abs(Y[:, 1:]), axis=1) + 1e-9 * Y[:, 0] ** 2


CASES = [(_rosenbrock, np.array([-1.2, 1.0]), 200), (_rosenbrock, np.array([0.5, 0.0, -0.3, 2.0, 1.0]), 500),
         (_walled, np.array([0.1, -0.2, 0.0]), 300), (_walled, np.array([1.9, 0.0]), 7),
         (_kink, np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]), 700), (_kink, np.array([2.0, -1.0, 3.0]), 3),
         (_kink, np.array([2.0, -1.0, 3.0]), 13)]


@pytest.mark.parametrize("fun, x0, maxfev", CASES)
def test_nelder_mead_is_scipys_step_for_step(fun, x0, maxfev):
    calls = []

    def batch(Y):
        calls.append(len(Y))
        return fun(Y)

    x, value, nfev = nelder_mead(batch, x0, maxfev, xatol=1e-12, fatol=1e-15)
    res = minimize(lambda y: fun(y[None])[0], x0, method="Nelder-Mead",
                   options={"maxfev": maxfev, "xatol": 1e-12, "fatol": 1e-15})
    assert np.array_equal(x, res.x) and value == res.fun and nfev == res.nfev
    assert len(calls) < nfev or nfev <= len(x0) + 1  # fewer calls than scipy's one per point


@pytest.mark.parametrize("fun", [_walled, _kink])
def test_nelder_mead_stops_where_scipy_does_at_every_budget(fun):
    """Every budget from 1 to 60 evaluations: the budget runs out before the first iteration,
    in the middle of a shrink, after a contraction …"""
    x0 = np.array([1.5, -0.5, 0.25])
    for maxfev in range(1, 61):
        x, value, nfev = nelder_mead(fun, x0, maxfev, xatol=1e-12, fatol=1e-15)
        res = minimize(lambda y: fun(y[None])[0], x0, method="Nelder-Mead",
                       options={"maxfev": maxfev, "xatol": 1e-12, "fatol": 1e-15})
        assert np.array_equal(x, res.x) and value == res.fun and nfev == res.nfev, maxfev
