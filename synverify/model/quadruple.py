"""The symbolic model: one definition of a synergistic feedback quadruple (Definition 1).

A :class:`Quadruple` holds sympy expressions in the state symbols ``x`` (x ∈ 𝒳 ⊂ ℝⁿ), the
switching symbols ``theta`` (θ ∈ ℝʳ) and free parameter symbols whose values live in
``parameters``. Everything numeric (sampling, optimisation, simulation) is compiled from it
(:mod:`synverify.model.compiled`); derivatives are taken by sympy, never copied by hand.

Symbolic work that depends on nothing but expressions (gradients, V̇, the constructions of
:mod:`synverify.model.constructions`) goes through :func:`cached_expressions`, which keeps the
result in the persistent cache (:mod:`synverify.cache`) keyed by the inputs' structure.
"""

from __future__ import annotations

import dataclasses
import functools
import pickle
from collections.abc import Mapping
from functools import cached_property

import numpy as np
import sympy as sp

from .. import cache
from ..errors import ModelError
from .calculus import gradient, jacobian

__all__ = ["Quadruple", "Decomposition", "Dissipation", "discover_dissipation", "gradient", "jacobian",
           "cached_gradient", "cached_expressions", "symbolic_inputs"]


def _digest(value) -> str:
    """The structure digest of a nest of tuples/lists of expressions, matrices (with their
    shape) and None, distinguishing every level of nesting."""
    from .compiled import structure_digest

    if value is None:
        return "None"
    if isinstance(value, (tuple, list)):
        return "(" + ",".join(map(_digest, value)) + ")"
    if isinstance(value, sp.MatrixBase):
        return f"Matrix{value.shape}" + structure_digest(list(value))
    return structure_digest([value])


@functools.lru_cache(maxsize=4096)
def _exact_expression(expr):
    """``expr`` with every Float replaced by the Rational of its binary value (``expr`` itself
    when it has none); memoized, since every copy of a quadruple (``with_changes``) asks again."""
    floats = expr.atoms(sp.Float)
    return expr.xreplace({f: sp.Rational(f) for f in floats}) if floats else expr


def _exact(value):
    """:func:`_exact_expression` through tuples and matrices; a value without Floats unchanged."""
    if value is None:
        return None
    if isinstance(value, (tuple, list)):
        parts = [_exact(v) for v in value]
        return value if all(a is b for a, b in zip(parts, value)) else type(value)(parts)
    if isinstance(value, sp.MatrixBase):
        entries = [_exact_expression(e) for e in value]
        if all(a is b for a, b in zip(entries, value)):
            return value
        return type(value)(value.rows, value.cols, entries)
    expr = value if isinstance(value, sp.Basic) else sp.sympify(value)
    exact = _exact_expression(expr)
    return value if exact is expr else exact


def cached_expressions(name, inputs, compute, sources=()):
    """``compute()`` — a nest of tuples of sympy expressions and matrices that depends on
    nothing but the expressions ``inputs`` — kept (pickled) in the persistent cache.

    The key covers the inputs' structure (:func:`~synverify.model.compiled.structure_digest`),
    ``name``, the sympy/numpy versions and the code of this module, of the compiled module
    and of ``sources`` (the caller's module). A stored value is used only if unpickling
    rebuilds exactly the trees that were stored (their digest is stored with them): the
    result is then the very expression a fresh computation gives.
    """
    from .compiled import expression_key

    key = expression_key("expressions", name, _digest(inputs), sources=(__file__, *sources))
    stored = cache.get(key)
    if stored is not None:
        try:
            digest, value = pickle.loads(stored)
        except Exception:  # an entry of another sympy build: a miss
            digest = value = None
        if digest is not None and digest == _digest(value):
            return value
    value = compute()
    payload = (_digest(value), value)
    cache.put(key, pickle.dumps(payload, protocol=pickle.HIGHEST_PROTOCOL))
    return value


def cached_gradient(expr, symbols) -> sp.Matrix:
    """:func:`gradient` through the persistent cache (:func:`cached_expressions`)."""
    symbols = tuple(symbols)
    return cached_expressions("gradient", (expr, symbols), lambda: gradient(expr, symbols))


def symbolic_inputs(q) -> tuple:
    """Every expression of ``q`` a symbolic construction may read (the key of its result)."""
    dec, dis = q.decomposition, q.dissipation
    return (q.x, q.theta, q.f, q.g, q.V, q.kappa, q.varpi,
            None if dec is None else (dec.varsigma, dec.Upsilon, dec.sigma),
            None if dis is None else (dis.w, dis.Q), q.lift)


def _finite(value) -> bool:
    """``value`` is a finite real number (a float, an int, a numpy or sympy number)."""
    try:
        return bool(np.isfinite(float(value)))
    except (TypeError, ValueError, OverflowError):
        return False


@dataclasses.dataclass(frozen=True)
class Decomposition:
    """κ(x, θ) = ς(x) + Υ(x) σ(x, θ) (`eqn:kappa_decomp`)."""

    varsigma: sp.Matrix  # m × 1
    Upsilon: sp.Matrix   # m × s
    sigma: sp.Matrix     # s × 1


@dataclasses.dataclass(frozen=True)
class Dissipation:
    """A claimed identity V̇ ≡ wᵀ Q w with Q constant in the state.

    If the identity holds symbolically and Q ⪯ 0 for the parameter values, C3 is proved and
    𝓔 = {w = 0} when Q ≺ 0. The constructions of Prop. 1/2 extend (w, Q) block-wise, exactly
    as in the proofs `eqn:prop_kappa_s` and `eqn:prop_kappa_b`.
    """

    w: sp.Matrix
    Q: sp.Matrix


def discover_dissipation(q, sample):
    """A certificate V̇ ≡ ∇Vᵀ Q ∇V with Q constant, when the closed loop is a (skewed) gradient
    flow F = M∇V: M is fitted by least squares at sample points, rounded to rationals, and
    kept only if the symbolic identity then holds (``checks.engines.verify_dissipation``; recheck
    proves it exactly). None if not. ``sample(cq, n, seed)``: the caller's points of 𝒳
    (:func:`~synverify.search.sampling.domain_points`: the model does not search)."""
    cq = q.compiled()
    Z = sample(cq, 64, 5)
    if len(Z) < 2 * (q.n + q.r):
        return None
    with np.errstate(all="ignore"):
        G, F = cq.grad_V(Z), cq.F(Z)
    keep = np.all(np.isfinite(G), axis=1) & np.all(np.isfinite(F), axis=1)
    if keep.sum() < 2 * (q.n + q.r):
        return None
    M, *_ = np.linalg.lstsq(G[keep], F[keep], rcond=None)  # F ≈ G Mᵀ… per row: F = M ∇V
    M = M.T
    if not np.allclose(G[keep] @ M.T, F[keep], rtol=1e-8, atol=1e-10 * (1 + np.abs(F[keep]).max())):
        return None
    exact = sp.Matrix(M.shape[0], M.shape[1],
                      lambda i, j: sp.nsimplify(float(M[i, j]), rational=True, tolerance=1e-12))
    Q = (exact + exact.T) / 2
    return Dissipation(w=q.grad_V, Q=Q)


PERIOD = (float(np.nextafter(-np.pi, -np.inf)), float(np.nextafter(np.pi, np.inf)))
"""The search box along a periodic coordinate: the floats just outside ±fl(π), so that the box
holds the whole period [−π, π] (fl(π) < π by 1.2e-16)."""


@dataclasses.dataclass(frozen=True, eq=False)
class Quadruple:
    """A candidate synergistic feedback quadruple (V, κ, ϖ, Θ) for `eqn:new_affine_system`.

    Parameters
    ----------
    name : str
        Short label (``hybrid``, ``smooth``, ``backstepping`` …).
    x, theta : tuple of sympy.Symbol
        State symbols (n of them) and switching symbols (r ≥ 1).
    f, g : sympy.Matrix
        Drift (n × 1) and input gain (n × m) of ẋ = f(x) + g(x) u.
    V, kappa, varpi : sympy expressions
        V (scalar), κ (m × 1), ϖ (r × 1).
    Theta : tuple of tuple of float
        The finite set Θ ⊂ ℝʳ.
    delta : float
        The hysteresis δ of the flow and jump sets (`eqn:def_F_set`, `eqn:def_J_set`).
    desired : tuple of tuple of float
        The points of the compact desired set 𝒜 in (x, θ) coordinates.
    domain : tuple of sympy expressions
        𝒳 = {x : h_i(x) ≥ 0 for every i}; each h_i depends on ``x`` only.
    manifold : tuple of sympy expressions, optional
        Equality constraints e_j(x) = 0 (e.g. 1 − ‖x‖² for the circle S¹ ⊂ ℝ²): 𝒳 is then the
        set {h ≥ 0, e = 0}, searched by projecting samples onto it.
    periodic : tuple of sympy.Symbol, optional
        Coordinates that are angles (2π-periodic: every expression must be): one period
        [−π, π] is the search box along them, they are never searched "far away", and
        distances to 𝒜 are taken modulo 2π.
    parameters : mapping Symbol → float
        Values of the free symbols.
    search_box : (lower, upper) arrays over (x, θ)
        The region that sampling covers; checks say so and argue beyond it separately.
    decomposition, dissipation : optional
        See :class:`Decomposition` and :class:`Dissipation`.
    proofs : mapping str → callable, optional
        Analytic arguments for this quadruple, keyed by condition id (see ``checks``).
    base : Quadruple, optional
        The quadruple this one was constructed from (Prop. 1/2).
    charts : mapping int → (Symbol φ, sympy.Matrix X(φ), (lo, hi)), optional
        A parametrization x = X(φ), φ ∈ [lo, hi], of the whole component {h_i = 0} of ∂𝒳 (used
        by the certified start level, :mod:`synverify.checks.region`; h_i(X(φ)) ≡ 0 is checked).
    lift : sympy.Matrix, optional
        This quadruple's coordinates as expressions in the base coordinates: how the points
        of the base's 𝒜 and Ψ_V lift (η = σ(x, θ), u = κ̄(x, η)).
    """

    name: str
    x: tuple
    theta: tuple
    f: sp.Matrix
    g: sp.Matrix
    V: sp.Expr
    kappa: sp.Matrix
    varpi: sp.Matrix
    Theta: tuple
    delta: float
    desired: tuple
    domain: tuple
    parameters: Mapping
    search_box: tuple
    decomposition: Decomposition | None = None
    dissipation: Dissipation | None = None
    manifold: tuple = ()
    periodic: tuple = ()
    proofs: Mapping = dataclasses.field(default_factory=dict)
    base: "Quadruple | None" = None
    lift: sp.Matrix | None = None
    charts: Mapping = dataclasses.field(default_factory=dict)

    def __post_init__(self):
        """Check the quadruple's own data: one :class:`~synverify.errors.ModelError` naming the
        field, the rule and the value for the first thing wrong (types, shapes, finiteness)."""
        field = self._field
        if not isinstance(self.name, str) or not self.name:
            raise ModelError("Quadruple.name", "must be a non-empty string", self.name)
        for label in ("x", "theta"):
            symbols = getattr(self, label)
            if not isinstance(symbols, (tuple, list)) or not all(isinstance(s, sp.Symbol) for s in symbols):
                raise ModelError(field(label), "must be a tuple of sympy Symbols (sympy.symbols(...))", symbols)
        if len(set(self.coordinates)) != len(self.coordinates):
            raise ModelError(field("x, theta"), "the state and switching symbols must be distinct",
                             self.coordinates)
        for label in ("f", "g", "kappa", "varpi"):
            if not isinstance(getattr(self, label), sp.MatrixBase):
                raise ModelError(field(label), "must be a sympy.Matrix (column vectors: sympy.Matrix([...]))",
                                 getattr(self, label))
        if not isinstance(self.V, sp.Expr):
            raise ModelError(field("V"), "must be a scalar sympy expression", self.V)
        n, r, m = len(self.x), len(self.theta), self.g.cols
        if r < 1:
            raise ModelError(field("theta"), "a quadruple needs at least one switching variable (r ≥ 1)",
                             self.theta)
        shapes = {"f": (self.f, (n, 1)), "g": (self.g, (n, m)), "kappa": (self.kappa, (m, 1)),
                  "varpi": (self.varpi, (r, 1))}
        for label, (mat, shape) in shapes.items():
            if mat.shape != shape:
                raise ModelError(field(label), f"must have shape {shape} (n = {n} states, m = {m} "
                                 f"inputs, r = {r} switching variables)", mat.shape)
        self._check_points("Theta", self.Theta, r, f"a non-empty tuple of points θ̄, each {r} finite "
                           f"number(s) (r = {r}), e.g. (({', '.join(['1.0'] * r)},),)")
        if isinstance(self.delta, bool) or not _finite(self.delta) or not float(self.delta) > 0:
            raise ModelError(field("delta"), "must be a finite number > 0 (the hysteresis δ)", self.delta)
        self._check_points("desired", self.desired, n + r, "a non-empty tuple of points (x, θ), each "
                           f"{n + r} finite numbers, e.g. (({', '.join(['0.0'] * (n + r))}),)")
        self._check_parameters()
        allowed = set(self.x) | set(self.theta) | set(self.parameters)
        state = set(self.x) | set(self.parameters)
        for label, exprs in (("domain", self.domain), ("manifold", self.manifold)):
            for expr in exprs:
                stray = sp.sympify(expr).free_symbols - state
                if stray:
                    raise ModelError(field(label), "constraints depend on x and parameters only; unknown "
                                     "or θ symbols", sorted(map(str, stray)))
        for label, expr in (("V", self.V), ("kappa", self.kappa), ("varpi", self.varpi),
                            ("f", self.f), ("g", self.g)):
            stray = sp.sympify(expr).free_symbols - allowed
            if stray:
                raise ModelError(field(label), "unknown symbols: add them to parameters or to the state",
                                 sorted(map(str, stray)))
        lo, hi = self._search_box(n + r)
        stray = set(self.periodic) - set(self.coordinates)
        if stray:
            raise ModelError(field("periodic"), "must list coordinates of (x, θ)", sorted(map(str, stray)))
        if self.periodic:  # one period covers a periodic coordinate: [−π, π] rounded outward
            mask = self.periodic_mask   # (the float π is below π: [−fl(π), fl(π)] misses an arc at π)
            lo[mask], hi[mask] = PERIOD
            object.__setattr__(self, "search_box", (lo, hi))
        self._check_parts(m)
        self._exact_floats()

    def _exact_floats(self):
        """Every sympy Float of the expressions becomes the Rational of its exact binary value
        (the same function): sympy's Float arithmetic rounds (3·0.1 in a derivative, 4.0·(1/20)
        in an expansion), so a derivative of a Float expression is not exactly the derivative,
        and an identity such as V̇ ≡ wᵀQw leaves 1e-13 of round-off that no reduction removes.
        A part without Floats is kept as it is (the same object)."""
        for label in ("f", "g", "V", "kappa", "varpi", "domain", "manifold", "lift"):
            object.__setattr__(self, label, _exact(getattr(self, label)))
        dec, dis = self.decomposition, self.dissipation
        if dec is not None:
            parts = [_exact(p) for p in (dec.varsigma, dec.Upsilon, dec.sigma)]
            if any(a is not b for a, b in zip(parts, (dec.varsigma, dec.Upsilon, dec.sigma))):
                object.__setattr__(self, "decomposition", Decomposition(*parts))
        if dis is not None:
            w, Q = _exact(dis.w), _exact(dis.Q)
            if w is not dis.w or Q is not dis.Q:
                object.__setattr__(self, "dissipation", Dissipation(w, Q))

    def _field(self, label) -> str:
        """How a message names a field: ``Quadruple('hybrid').Theta``."""
        return f"Quadruple({self.name!r}).{label}" if isinstance(self.name, str) else f"Quadruple.{label}"

    def _check_points(self, label, points, size, rule):
        """``points``: a non-empty sequence of ``size``-sequences of finite numbers."""
        def bad():
            return ModelError(self._field(label), f"must be {rule}", points)
        if isinstance(points, (str, bytes)) or not hasattr(points, "__len__") or len(points) == 0:
            raise bad()
        for point in points:
            if isinstance(point, (str, bytes)) or not hasattr(point, "__len__") or len(point) != size:
                raise bad()
            if not all(_finite(v) and not isinstance(v, bool) for v in point):
                raise bad()

    def _check_parameters(self):
        if not isinstance(self.parameters, Mapping):
            raise ModelError(self._field("parameters"), "must be a mapping {sympy Symbol: number}",
                             self.parameters)
        for symbol, value in self.parameters.items():
            if not isinstance(symbol, sp.Symbol):
                raise ModelError(self._field("parameters"), "keys must be sympy Symbols", symbol)
            if isinstance(value, bool) or not _finite(value):
                raise ModelError(self._field(f"parameters[{symbol}]"), "must be a finite real number",
                                 value)

    def _search_box(self, size):
        """The search box as two float arrays; finite, lower < upper, one entry per coordinate."""
        rule = (f"must be (lower, upper): {size} finite numbers each (one per coordinate of (x, θ)), "
                "lower < upper, upper − lower finite")
        try:
            lo, hi = (np.array(b, float) for b in self.search_box)
        except (TypeError, ValueError):
            raise ModelError(self._field("search_box"), rule, self.search_box) from None
        with np.errstate(over="ignore", invalid="ignore"):
            ok = (lo.shape == (size,) and hi.shape == (size,) and np.all(np.isfinite(hi - lo))
                  and np.all(lo < hi))
        if not ok:
            raise ModelError(self._field("search_box"), rule, self.search_box)
        return lo, hi

    def _check_parts(self, m):
        """The decomposition κ = ς + Υσ and the dissipation (w, Q): sympy matrices of matching shapes."""
        dec, dis = self.decomposition, self.dissipation
        if dec is not None:
            parts = (dec.varsigma, dec.Upsilon, dec.sigma)
            if not all(isinstance(p, sp.MatrixBase) for p in parts):
                raise ModelError(self._field("decomposition"), "varsigma, Upsilon, sigma must be sympy "
                                 "matrices", tuple(type(p).__name__ for p in parts))
            s = dec.Upsilon.cols
            if (dec.varsigma.shape, dec.Upsilon.shape, dec.sigma.shape) != ((m, 1), (m, s), (s, 1)):
                raise ModelError(self._field("decomposition"), f"shapes must be ς ({m}, 1), Υ ({m}, s), "
                                 "σ (s, 1)", (dec.varsigma.shape, dec.Upsilon.shape, dec.sigma.shape))
        if dis is not None:
            if not (isinstance(dis.w, sp.MatrixBase) and isinstance(dis.Q, sp.MatrixBase)):
                raise ModelError(self._field("dissipation"), "w and Q must be sympy matrices",
                                 (type(dis.w).__name__, type(dis.Q).__name__))
            k = dis.w.rows
            if dis.w.shape != (k, 1) or dis.Q.shape != (k, k):
                raise ModelError(self._field("dissipation"), "shapes must be w (k, 1) and Q (k, k)",
                                 (dis.w.shape, dis.Q.shape))

    @property
    def n(self) -> int:
        return len(self.x)

    @property
    def r(self) -> int:
        return len(self.theta)

    @property
    def m(self) -> int:
        return self.g.cols

    @property
    def periodic_mask(self) -> np.ndarray:
        """True for the coordinates of (x, θ) declared periodic."""
        return np.array([c in set(self.periodic) for c in self.coordinates], dtype=bool)

    @property
    def coordinates(self) -> tuple:
        """All coordinates z = (x, θ), in the order of every numeric array."""
        return tuple(self.x) + tuple(self.theta)

    @cached_property
    def cache(self) -> dict:
        """Results derived from this quadruple (compiled code, identities), owned by it."""
        return {}

    @cached_property
    def grad_V(self) -> sp.Matrix:
        """∇V over (x, θ)."""
        return cached_gradient(self.V, self.coordinates)

    @cached_property
    def closed_loop(self) -> sp.Matrix:
        """F = (f + g κ, ϖ): the flow of `eqn:hybrid_closed_F`."""
        return cached_expressions("closed_loop", (self.f, self.g, self.kappa, self.varpi),
                                  lambda: (self.f + self.g * self.kappa).col_join(self.varpi))

    @cached_property
    def V_dot(self) -> sp.Expr:
        """⟨∇V, f_c + g_c κ⟩ of `eqn:prop_kappa` (on a cache hit neither factor is formed)."""
        inputs = (self.coordinates, self.V, self.f, self.g, self.kappa, self.varpi)
        return cached_expressions("V_dot", inputs, lambda: (self.grad_V.T * self.closed_loop)[0, 0])

    def with_changes(self, **changes) -> "Quadruple":
        """A copy with some fields replaced (for deliberately broken designs, tuning).

        Analytic arguments and the dissipation certificate were made for the original
        quadruple, so they are dropped unless ``proofs``/``dissipation`` are given again.
        """
        changes.setdefault("proofs", {})
        changes.setdefault("dissipation", None)
        return dataclasses.replace(self, **changes)

    def __getstate__(self):
        """The fields only: what is derived (``cache``, ∇V, V̇ …) is derived again where the
        quadruple is unpickled (a Dask worker), never shipped with it; so are its analytic
        arguments (``proofs``: closures over the design that no other process runs — a worker
        runs the engine, and a design is shipped as its class and parameters instead)."""
        state = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        state["proofs"] = {}
        return state

    def lift_points(self, Z):
        """Base points (N, n₀ + r) in this quadruple's coordinates (identity without a base)."""
        return self.compiled().lift_points(Z)

    def compiled(self):
        """The numpy backend of this quadruple (cached)."""
        from .compiled import compile_quadruple

        return compile_quadruple(self)

    def __repr__(self):
        return (f"Quadruple({self.name!r}, n={self.n}, r={self.r}, m={self.m}, "
                f"|Θ|={len(self.Theta)}, δ={self.delta:g})")
