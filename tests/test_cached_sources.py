"""A generated function kept in the persistent cache comes back, in a later process, with its
global names bound to the very objects lambdify bound them to, without lambdify's namespace
(for numpy a ``from numpy import *``) where every name can be imported again."""

import json

import numpy as np
import pytest
import sympy as sp

from synverify import cache
from synverify.model import compiled

x, y = sp.symbols("x y", real=True)
EXPRESSIONS = [sp.Piecewise((sp.sin(x), x > 0), (sp.pi * y, True)), sp.Max(x, y, 1), sp.Abs(x) * sp.E,
               sp.Heaviside(x - y), sp.floor(x) + sp.sign(y)]


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    """An empty cache of this test, switched on."""
    monkeypatch.setenv(cache.DIR_ENV, str(tmp_path))
    monkeypatch.setenv(cache.NO_CACHE_ENV, "0")
    return tmp_path


@pytest.mark.parametrize("modules", ["numpy", "math"])
def test_a_cached_function_is_rebound_without_lambdifys_namespace(cache_dir, monkeypatch, modules):
    key = compiled.expression_key("test", modules)
    fresh = compiled.lambdify_by_key(key, [x, y], lambda: EXPRESSIONS, modules)
    entry = json.loads(cache.get(key))
    assert entry["bindings"] and not entry["namespace"]
    monkeypatch.setattr(compiled, "_namespace", lambda modules: pytest.fail("lambdify's namespace was built"))
    again = compiled.lambdify_by_key(key, [x, y], lambda: pytest.fail("built again"), modules)
    assert again.__globals__.keys() - {"__builtins__"} == set(entry["bindings"])
    assert all(again.__globals__[name] is fresh.__globals__[name] for name in entry["bindings"]
               if not isinstance(fresh.__globals__[name], float))
    points = np.array([[0.5, -2.0], [-1.5, 0.25], [3.0, 3.0], [-0.0, 0.0]])
    for z in points:
        with np.errstate(all="ignore"):
            assert np.array_equal(np.array(fresh(*z), float), np.array(again(*z), float), equal_nan=True)
