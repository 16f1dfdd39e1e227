"""numpy backend: every expression of a quadruple compiled once, vectorized over points.

Arrays of points have shape (N, n + r) in the order of :attr:`Quadruple.coordinates`.
Outside the region where an expression is defined (e.g. inside the obstacle) values are NaN
or ±inf; callers treat those as "no evidence", never as a pass.

Every compilation goes through :func:`lambdify_by_key`, which keeps the source code sympy
generates in the persistent cache (:mod:`synverify.cache`): a second run of the same design
executes that source instead of printing the expressions again. Running generated code needs no
sympy (:mod:`synverify.model.generated`, which also defines the evaluators a simulation reads).
"""

from __future__ import annotations

import importlib
import inspect
import json
from functools import cached_property

import numpy as np
import sympy as sp

from .. import cache
from . import generated
from .generated import (SIMULATION_FUNCTIONS, Evaluators, _numpy_function, _point_pair, _scalar_function,
                        _sha256, _source, _vectorized, from_source)
from .calculus import gradient

__all__ = ["CompiledQuadruple", "compile_quadruple", "vectorize", "scalarize", "point_functions", "lambdify",
           "lambdify_by_key", "expression_key", "structure_digest", "generated_entry"]


def structure_digest(exprs) -> str:
    """sha256 of the expressions' whole structure: each node's class and, at the leaves,
    ``srepr`` (symbol names with their assumptions, exact numbers, float precisions).

    Equal digests mean identical trees, so identical generated code. A subtree shared by
    several nodes is hashed once; ``srepr`` prints it at every occurrence, 100–300× slower on
    the expressions of the paper's backstepping quadruple.
    """
    seen = {}  # id(node) → (node, digest); holding the node keeps its id from being reused

    def digest(node):
        if id(node) not in seen:
            if isinstance(node, sp.Basic) and node.args:
                head = f"{type(node).__module__}.{type(node).__qualname__}"
                if isinstance(node, sp.core.function.AppliedUndef):
                    head += sp.srepr(node.func)
                text = head + "(" + ",".join(digest(a) for a in node.args) + ")"
            else:
                text = sp.srepr(node)
            seen[id(node)] = node, _sha256(text)
        return seen[id(node)][1]

    return _sha256(",".join(digest(sp.sympify(e)) for e in exprs))


def expression_key(*parts, sources=()) -> str:
    """A :func:`synverify.cache.key` that also covers sympy's and numpy's versions, this module's
    code and that of :mod:`~synverify.model.generated`, which runs the entries (and that of the
    ``sources`` files: the caller's module)."""
    return cache.key(sp.__version__, np.__version__, *parts, sources=(__file__, generated.__file__, *sources))


def cached_answer(name, exprs, compute, choices, sources=()) -> str:
    """``compute()`` — a deterministic symbolic answer among ``choices`` (strings) — cached by
    the expressions' structure (:func:`structure_digest`) and the code of ``sources``; a stored
    value outside ``choices`` is ignored and computed again."""
    key = expression_key(name, structure_digest(list(exprs)), sources=sources)
    stored = cache.get(key)
    if stored is not None and stored.decode() in choices:
        return stored.decode()
    answer = compute()
    cache.put(key, answer.encode())
    return answer


def _binding(name: str, value):
    """How to bind ``value`` as ``name`` again without lambdify: ["module", m], ["float", repr]
    or ["attr", m, a] (checked to import the very object); None if it cannot be."""
    if inspect.ismodule(value):
        return ["module", value.__name__]
    if type(value) is float:
        return ["float", repr(value)]
    module = getattr(value, "__module__", None)
    for attr in dict.fromkeys([name, getattr(value, "__name__", None)]):
        try:
            if module and attr and getattr(importlib.import_module(module), attr, None) is value:
                return ["attr", module, attr]
        except ImportError:
            return None
    return None


def _namespace(modules) -> dict:
    """The names ``sp.lambdify`` binds for ``modules`` (their functions, builtins, range)."""
    return sp.lambdify((), (), modules=modules).__globals__


def _bindings(fn, modules):
    """``(bindings, rest)``: {name: binding} for the global names ``fn``'s code loads from the
    namespace lambdify gave it (numpy's or math's functions and constants, a function the
    printer imported such as functools' reduce for Max), and whether some of them can only be
    had from lambdify's namespace for ``modules`` again (e.g. the functions of a dict);
    None if a name is in neither (then nothing is cached).

    Binding just these names spares a later process lambdify's namespace: for numpy, a
    ``from numpy import *`` that imports numpy.testing, numpy.f2py, numpy.ma …"""
    codes, names = [fn.__code__], set()
    while codes:  # the function's code and any nested in it
        code = codes.pop()
        names.update(n for n in code.co_names if n in fn.__globals__ and not n.startswith("__"))
        codes += [c for c in code.co_consts if inspect.iscode(c)]
    bindings = {name: _binding(name, fn.__globals__[name]) for name in sorted(names)}
    rest = {name for name, binding in bindings.items() if binding is None}
    if rest and not rest <= _namespace(modules).keys():
        return None
    return {name: binding for name, binding in bindings.items() if binding is not None}, bool(rest)


def _from_source(entry: dict, modules, key: str):
    """The function a cache entry ({"source", "bindings", "namespace"}) describes, its global
    names bound to the objects lambdify bound them to (in lambdify's namespace for ``modules``
    where the entry needs it), and every name a dict of ``modules`` holds to that dict's object,
    as lambdify binds it: an entry written for other dicts with the same names (another interval
    arithmetic's functions) runs on these."""
    own = {} if isinstance(modules, str) else {k: v for m in modules if isinstance(m, dict) for k, v in m.items()}
    namespace = _namespace(modules) if entry["namespace"] else {}
    bindings = {name: binding for name, binding in entry["bindings"].items() if name not in own}
    return from_source({**entry, "bindings": bindings}, f"<synverify-cache-{key[:16]}>", {**namespace, **own})


_NO_DOCSTRING = {"docstring_limit": 0} if "docstring_limit" in inspect.signature(sp.lambdify).parameters else {}
"""lambdify's docstring prints the whole expression (sympy ≥ 1.13 can skip it): the function a
run keeps is made from the generated source (:func:`_from_source`), without it."""


def lambdify_by_key(key, args, build, modules, cse=True):
    """``sp.lambdify(args, build(), modules=modules, cse=cse)``, its generated source kept in
    the persistent cache under ``key``, which must cover everything ``build()`` depends on.

    The source is executed with its global names bound as lambdify bound them (:func:`_bindings`;
    numpy.select as its faster twin, `~synverify.model.generated._select`), on a miss too, so a
    cold run runs the code of a warm one; on a hit ``build`` is never called (so the expressions
    need not even be formed).
    An interval arithmetic's ``modules`` (a list of dicts) get no implementations of sympy's
    ``implemented_function`` (a float implementation is no enclosure: the caller refuses the
    name as unsound). For the floating-point modules (``modules`` a name) DiracDelta, in the
    derivatives of sign, Heaviside and Abs, is evaluated as 0: its value at every float but an
    exact zero of its argument (evidence, as every float evaluation is; the interval forms have
    no enclosure of it).
    """
    stored = cache.get(key)
    if stored is not None:
        return _from_source(json.loads(stored), modules, key)
    args, exprs = _unshadowed(args, build(), modules)
    if isinstance(modules, str):
        exprs = [_without_delta(sp.sympify(e)) for e in exprs]
    fn = sp.lambdify(args, exprs, modules=modules, cse=cse, use_imps=isinstance(modules, str), **_NO_DOCSTRING)
    source, bound = _source(fn), _bindings(fn, modules)
    if not source or bound is None:
        return fn
    entry = {"source": source, "bindings": bound[0], "namespace": bound[1]}
    cache.put(key, json.dumps(entry).encode())
    return _from_source(entry, modules, key)  # what a hit runs: the same code, the same bindings


def _unshadowed(args, exprs, modules):
    """``(args, exprs)`` with every argument renamed whose name is a global of the generated code
    for ``modules`` (the printer writes E as ``e`` and π as ``pi``, and calls ``exp``, ``sqrt`` …
    by name): an argument so named would shadow it, and E + e would be computed as e + e."""
    taken = _namespace(modules).keys()
    rename = {a: sp.Symbol(f"_synverify_argument{i}", **a.assumptions0)
              for i, a in enumerate(args) if isinstance(a, sp.Symbol) and a.name in taken}
    if not rename:
        return args, exprs
    return [rename.get(a, a) for a in args], [sp.sympify(e).xreplace(rename) for e in exprs]


def lambdify(args, exprs, modules, cse=True):
    """``sp.lambdify`` of a list of expressions, through the persistent cache (``modules`` a
    module name: the key names it)."""
    key = expression_key("lambdify", modules, str(cse), structure_digest(args), structure_digest(exprs))
    return lambdify_by_key(key, args, lambda: exprs, modules, cse)


def _without_delta(expr):
    return expr.replace(sp.DiracDelta, lambda *args: sp.Integer(0)) if expr.has(sp.DiracDelta) else expr


def vectorize(exprs, symbols, parameters):
    """Compile a list of sympy expressions into ``fn(Z) -> (N, len(exprs))`` float arrays.

    ``Z`` has one column per symbol; parameter values are bound at compile time.
    """
    return _vectorized(_generated(exprs, symbols, parameters, "numpy"))


def _generated(exprs, symbols, parameters, modules="math"):
    """``modules``' generated ``raw(*symbols, *parameters)`` and the parameters' values; None for
    no expressions (e.g. no domain constraints)."""
    exprs = [sp.sympify(e) for e in exprs]
    if not exprs:
        return None
    params = list(parameters)
    raw = lambdify(list(symbols) + params, exprs, modules)
    return raw, tuple(float(parameters[p]) for p in params)


def generated_entry(raw, modules) -> dict | None:
    """What :func:`~synverify.model.generated.from_source` needs to make ``raw`` (lambdify's
    function for ``modules``, or one this module made from the cache) again without sympy:
    {"source", "bindings"}; None if some global name of it can only come from lambdify."""
    source, bound = _source(raw), _bindings(raw, modules)
    if not source or bound is None or bound[1]:
        return None
    return {"source": source, "bindings": bound[0]}


def point_functions(exprs, symbols, parameters):
    """``(fast, safe)``: the expressions' values at one point z (1-D float array) as a list, by
    the ``math`` module's generated code (no array overhead: ODE right-hand sides, event functions).

    ``safe(z)`` runs it on numpy scalars: ±inf where they give it (1/0, an overflow), NaN for
    every value on a domain error. ``fast(z)`` gives the same values or raises (a caller falls
    back on ``safe`` then): it runs the code on Python floats, 2–3× faster — the same IEEE
    operations and libm calls, but 1/0, overflows, a negative base to a fractional power
    (:class:`~synverify.model.generated._RealPowers`) and a list z raise.
    """
    raw, values = _generated(exprs, symbols, parameters)
    return _point_pair(raw, values, len(exprs))


def scalarize(exprs, symbols, parameters):
    """Compile expressions into ``fn(z) -> ndarray`` for one point (the values of
    :func:`point_functions`: Python floats, numpy scalars where those raise). Domain errors give NaN."""
    return _scalar_function(*_generated(exprs, symbols, parameters), len(exprs))


def compile_quadruple(q) -> "CompiledQuadruple":
    """The :class:`CompiledQuadruple` of ``q``, kept in ``q.cache`` (it lives as long as q does:
    a module-level cache would keep every checked quadruple alive)."""
    if "compiled" not in q.cache:
        q.cache["compiled"] = CompiledQuadruple(q)
    return q.cache["compiled"]


class CompiledQuadruple(Evaluators):
    """Vectorized evaluators of V, ∇V, F, V̇, μ_{V,Θ}, κ, σ and the domain constraints; those a
    simulation reads (:class:`~synverify.model.generated.Evaluators`) from :meth:`_generate`."""

    def _generate(self, name):
        q, modules = self.q, SIMULATION_FUNCTIONS[name]
        if name == "lift":
            return None if q.base is None else _generated(list(q.lift), q.base.coordinates, q.base.parameters, modules)
        if name == "nonhybrid_point":
            dec = q.decomposition
            return None if dec is None else _generated(list(q.f + q.g * dec.varsigma), q.coordinates, q.parameters)
        exprs = {"V": lambda: [q.V], "V_point": lambda: [q.V], "F_point": lambda: list(q.closed_loop),
                 "h": lambda: list(q.domain), "e": lambda: list(q.manifold),
                 "grad_e": lambda: [d for e in q.manifold for d in gradient(e, q.x)]}[name]()
        return _generated(exprs, q.coordinates, q.parameters, modules)

    def _fn(self, exprs):
        return vectorize(exprs, self.q.coordinates, self.q.parameters)

    @cached_property
    def _grad_V(self):
        return self._fn(list(self.q.grad_V))

    @cached_property
    def _F(self):
        return self._fn(list(self.q.closed_loop))

    @cached_property
    def _V_dot(self):
        return self._fn([self.q.V_dot])

    @cached_property
    def _jac_F(self):
        """Keyed by F itself: on a hit the Jacobian is never formed."""
        q, F = self.q, self.q.closed_loop
        args = list(q.coordinates) + list(q.parameters)
        key = expression_key("jacobian", structure_digest(q.coordinates), structure_digest(args),
                             structure_digest(list(F)))
        raw = lambdify_by_key(key, args, lambda: list(F.jacobian(sp.Matrix(q.coordinates))), "numpy")
        return _numpy_function(raw, [float(v) for v in q.parameters.values()])

    @cached_property
    def _kappa(self):
        return self._fn(list(self.q.kappa))

    @cached_property
    def _sigma(self):
        return self._fn(list(self.q.decomposition.sigma))

    @cached_property
    def _grad_h(self):
        return self._fn([d for h in self.q.domain for d in gradient(h, self.q.x)])

    @cached_property
    def _w(self):
        return self._fn(list(self.q.dissipation.w))

    def grad_V(self, Z):
        return self._grad_V(Z)

    def F(self, Z):
        """Closed-loop flow (f + g κ, ϖ), shape (N, n + r)."""
        return self._F(Z)

    def jac_F(self, Z):
        """𝒟F, shape (N, n + r, n + r)."""
        d = self.q.n + self.q.r
        return self._jac_F(Z).reshape(-1, d, d)

    def V_dot(self, Z):
        """⟨∇V, F⟩ at each point (`eqn:prop_kappa`), shape (N,); one fused expression."""
        return self._V_dot(Z)[:, 0]

    def kappa(self, Z):
        return self._kappa(Z)

    def sigma(self, Z):
        return self._sigma(Z)

    def w(self, Z):
        return self._w(Z)

    def grad_h(self, Z):
        """∇ₓ h_i, shape (N, k, n)."""
        return self._grad_h(Z).reshape(len(np.atleast_2d(Z)), len(self.q.domain), self.q.n)
