"""Sum-of-squares certificates for polynomial conditions, re-validated in exact rationals.

A polynomial p in the coordinates z is nonnegative on 𝒳 = {h ≥ 0} when

    p = σ₀ + Σₖ sₖ·gₖ,    σ₀ = m₀ᵀG₀m₀,  sₖ = mₖᵀGₖmₖ,  every Gₖ ⪰ 0,

with gₖ ≥ 0 on 𝒳 (the constraints hᵢ: the S-procedure; for C2 also ρ = Π_a‖z − a‖², whose
multiplier is a number ε > 0). The Gram matrices are found by cvxpy with Clarabel (monomial
bases from the Newton polytope, largest common smallest eigenvalue, so that the answer lies
inside the cone), and then — because a solver status "optimal" proves nothing — re-validated:
every Gₖ is rounded to rationals with a bounded denominator, G₀ is projected exactly onto
the affine space where the coefficients match (the closed form of Peyrl & Parrilo: each
monomial's residual spread evenly over the Gram entries that produce it), every Gₖ is shown
⪰ 0 by an exact LDLᵀ (all pivots ≥ 0, a zero pivot only on a zero row), and the identity is
multiplied out and compared coefficient by coefficient in rationals. Only then is the result
*proved*; otherwise it says what failed and the caller falls back on its other arguments.

Entry points for the quadruple's conditions: :func:`sos_positive_definite` (C2, Def. 1) and
:func:`sos_nonincreasing` (C3, `eqn:prop_kappa`). The coefficients of the expressions are
read exactly: parameters and floats as the rationals of their decimals.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import time
from fractions import Fraction

import numpy as np
import sympy as sp

__all__ = ["SOSResult", "Square", "Certificate", "NotPolynomial", "polynomial", "rho",
           "prove_nonnegative", "sos_positive_definite", "sos_nonincreasing", "exact_psd",
           "METHOD", "MAX_BASIS"]

METHOD = "SOS Gram certificate, validated in exact rationals (cvxpy/Clarabel, then rounding, " \
         "exact projection, exact LDLᵀ)"
MAX_BASIS = 40
"""Largest monomial basis of one Gram block; beyond it the SDP is not attempted."""
DENOMINATORS = (10 ** 4, 10 ** 8, 10 ** 12)
"""Rounding of the solver's Gram matrices to k/D, coarsest first (a coarse rounding often
lands exactly on the face the true certificate lies on)."""


NEGATIVE = 1e-6
"""A solver optimum t below −NEGATIVE (relative to the largest coefficient) means no Gram
matrix of these bases is PSD; above it, exact validation decides."""


class NotPolynomial(ValueError):
    """An expression is not a polynomial with rational coefficients in the coordinates."""


# ------------------------------------------------------------------ exact polynomials

def _exact(expr, parameters):
    """expr with parameters and floats replaced by the rationals of their decimals."""
    values = {s: sp.Rational(repr(float(v))) for s, v in parameters.items()}
    expr = sp.sympify(expr).xreplace(values)
    return expr.xreplace({f: sp.Rational(repr(float(f))) for f in expr.atoms(sp.Float)})


def polynomial(expr, coordinates, parameters=None, shift=None) -> dict:
    """{exponent tuple: Fraction} of expr(z + shift) as a polynomial in ``coordinates``.

    Raises :class:`NotPolynomial` (with the reason) for anything else: a function of a
    coordinate that is not a polynomial, a coordinate in a denominator, an irrational
    coefficient.
    """
    expr = _exact(expr, parameters or {})
    if not expr.is_polynomial(*coordinates):  # before expanding: non-polynomial V̇ can be large
        raise NotPolynomial(f"not a polynomial in {', '.join(map(str, coordinates))}: "
                            f"{_first_obstacle(expr, coordinates)}")
    if shift is not None:
        expr = expr.xreplace({c: c + a for c, a in zip(coordinates, shift)})
    try:
        poly = sp.Poly(sp.expand(expr), *coordinates)
    except (sp.PolynomialError, sp.GeneratorsNeeded) as error:
        raise NotPolynomial(f"not a polynomial in {', '.join(map(str, coordinates))}: {error}") from None
    if not (poly.domain.is_ZZ or poly.domain.is_QQ):
        raise NotPolynomial(f"coefficients are not rational (domain {poly.domain})")
    return {m: Fraction(int(c.p), int(c.q)) for m, c in poly.terms() if c != 0}


def _first_obstacle(expr, coordinates, shown=80):
    """A smallest subexpression that is not polynomial in the coordinates, for the message."""
    for node in sp.postorder_traversal(expr):
        if isinstance(node, sp.Expr) and node.has(*coordinates) and not node.is_polynomial(*coordinates):
            text = str(node)
            return text if len(text) <= shown else text[: shown - 1] + "…"
    return "?"


def _times(a: dict, b: dict) -> dict:
    out = {}
    for (ma, ca), (mb, cb) in itertools.product(a.items(), b.items()):
        m = tuple(i + j for i, j in zip(ma, mb))
        out[m] = out.get(m, 0) + ca * cb
    return {m: c for m, c in out.items() if c != 0}


def _plus(a: dict, b: dict, sign=1) -> dict:
    out = dict(a)
    for m, c in b.items():
        out[m] = out.get(m, 0) + sign * c
    return {m: c for m, c in out.items() if c != 0}


def _square_form(basis, G) -> dict:
    """mᵀGm multiplied out, exactly."""
    out = {}
    for i, j in itertools.product(range(len(basis)), repeat=2):
        if G[i, j] != 0:
            m = tuple(a + b for a, b in zip(basis[i], basis[j]))
            out[m] = out.get(m, 0) + G[i, j]
    return {m: c for m, c in out.items() if c != 0}


def rho(coordinates, desired):
    """ρ = Π_a ‖z − a‖² over the points a of 𝒜 (exact rationals of their decimals): ρ > 0
    off 𝒜 and ρ = 0 on it. C2's certificate proves V ≥ ε·ρ."""
    out = sp.Integer(1)
    for a in desired:
        out *= sum((c - sp.Rational(repr(float(v)))) ** 2 for c, v in zip(coordinates, a))
    return out


# ------------------------------------------------------------------ exact PSD

def exact_psd(G, strict=False):
    """(ok, message): the rational symmetric G is PSD (positive definite if ``strict``), by an
    exact LDLᵀ without pivoting: every pivot ≥ 0 (> 0 if strict), and a zero pivot only where
    the rest of its row of the Schur complement is zero too."""
    M = np.array(G, dtype=object)
    n = M.shape[0]
    if np.any(M != M.T):
        return False, "not symmetric"
    for k in range(n):
        d = M[k, k]
        if d < 0 or (strict and d == 0):
            return False, f"pivot {k} of LDLᵀ is {d} ({float(d):.3g})"
        if d == 0:
            if np.any(M[k, k + 1:] != 0):
                return False, f"pivot {k} of LDLᵀ is 0 with a nonzero row: not PSD"
            continue
        row = M[k, k + 1:]
        M[k + 1:, k + 1:] = M[k + 1:, k + 1:] - np.outer(row, row) / d
    return True, f"LDLᵀ pivots all {'> 0' if strict else '≥ 0'} ({n}×{n})"


# ------------------------------------------------------------------ bases

def _degree_range(exps):
    degrees = [sum(m) for m in exps]
    return min(degrees), max(degrees)


def _monomials(lo, hi, caps):
    """Exponents of total degree in [lo, hi], each coordinate's below its cap."""
    ranges = [range(c + 1) for c in caps]
    return [m for m in itertools.product(*ranges) if lo <= sum(m) <= hi]


def _in_hull(points, targets):
    """Which targets lie in the convex hull of points (an LP each, scipy/HiGHS)."""
    from scipy.optimize import linprog

    P = np.array(points, float).T
    A_eq = np.vstack([P, np.ones(P.shape[1])])
    inside = []
    for t in targets:
        res = linprog(np.zeros(P.shape[1]), A_eq=A_eq, b_eq=np.append(t, 1.0), bounds=(0, None),
                      method="highs")
        inside.append(res.status == 0)
    return inside


def _half_newton(support, lo, hi):
    """Monomials α of degree [lo, hi] with 2α in the convex hull of ``support`` (the half
    Newton polytope; for a target of the S-procedure the support includes the multipliers')."""
    S = np.array(sorted(support))
    caps = S.max(axis=0) // 2
    candidates = _monomials(lo, hi, caps)
    keep = _in_hull(S, [2 * np.array(m) for m in candidates]) if candidates else []
    return [m for m, k in zip(candidates, keep) if k]


@dataclasses.dataclass(frozen=True)
class _Block:
    """sₖ·gₖ with sₖ = mᵀGm over ``basis``; ``g`` is None for σ₀ (g = 1)."""

    name: str
    g: dict | None
    basis: list
    strict: bool = False


def _blocks(p, multipliers):
    """σ₀ and the multiplier blocks for p = σ₀ + Σ sₖgₖ, degrees matched to p's (see module
    doc); ``multipliers`` is a list of (name, g, fixed basis or None, strict)."""
    n = len(next(iter(p)))
    order, top = _degree_range(p)
    top = max([top] + [_degree_range(g)[1] for _, g, _, _ in multipliers])
    top += top % 2
    blocks, support = [], set(p)
    for name, g, basis, strict in multipliers:
        g_lo, g_hi = _degree_range(g)
        if basis is None:
            lo, hi = max(0, math.ceil((order - g_lo) / 2)), (top - g_hi) // 2
            basis = _monomials(lo, hi, [hi] * n) if lo <= hi else []
        if basis:
            blocks.append(_Block(name, g, basis, strict))
            support |= {tuple(2 * b + c for b, c in zip(m, gm)) for m in basis for gm in g}
    basis0 = _half_newton(support, math.ceil(order / 2), top // 2)
    return [_Block("σ₀", None, basis0)] + blocks


# ------------------------------------------------------------------ the SDP

def _coefficient_map(block, index):
    """Sparse rows: coefficient of each monomial (``index``) in sₖgₖ as a linear map of
    vec(Gₖ) (column-major)."""
    from scipy.sparse import coo_matrix

    N = len(block.basis)
    g = block.g or {(0,) * len(block.basis[0]): Fraction(1)}
    rows, cols, vals = [], [], []
    for i, j in itertools.product(range(N), repeat=2):
        pair = tuple(a + b for a, b in zip(block.basis[i], block.basis[j]))
        for gm, gc in g.items():
            rows.append(index[tuple(a + b for a, b in zip(pair, gm))])
            cols.append(i + N * j)
            vals.append(float(gc))
    return coo_matrix((vals, (rows, cols)), shape=(len(index), N * N)).tocsr()


def _solve(p, blocks):
    """The SDP: maximize t with every Gₖ ⪰ tI and the coefficients matched (p scaled to unit
    largest coefficient, t ≤ 1). Returns (status, t, [Gₖ as float arrays] or None)."""
    import cvxpy as cp

    monomials = set(p)
    for b in blocks:
        g = b.g or {(0,) * len(b.basis[0]): 1}
        monomials |= {tuple(x + y + z for x, y, z in zip(m1, m2, gm))
                      for m1 in b.basis for m2 in b.basis for gm in g}
    index = {m: k for k, m in enumerate(sorted(monomials))}
    scale = float(max(abs(c) for c in p.values()))
    rhs = np.zeros(len(index))
    for m, c in p.items():
        rhs[index[m]] = float(c) / scale
    t = cp.Variable()
    grams = [cp.Variable((len(b.basis), len(b.basis)), symmetric=True) for b in blocks]
    lhs = sum(_coefficient_map(b, index) @ cp.vec(G, order="F") for b, G in zip(blocks, grams))
    constraints = [lhs == rhs, t <= 1] + [G - t * np.eye(G.shape[0]) >> 0 for G in grams]
    problem = cp.Problem(cp.Maximize(t), constraints)
    try:
        problem.solve(solver=cp.CLARABEL)
    except cp.SolverError as error:
        return f"solver error: {error}", None, None
    if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or t.value is None:
        return problem.status, None, None
    return problem.status, float(t.value), [scale * (G.value + G.value.T) / 2 for G in grams]


# ------------------------------------------------------------------ validation

def _round(G, D):
    R = np.array([[Fraction(round(v * D), D) for v in row] for row in G], dtype=object)
    upper = np.triu(np.ones(R.shape, bool))
    return np.where(upper, R, R.T)


def _project(basis, G, target):
    """G₀ projected exactly onto {G : mᵀGm = target} (Peyrl–Parrilo: the residual of each
    monomial spread evenly over its Gram entries). None if a target monomial is no product of
    two basis monomials."""
    classes = {}
    for i, j in itertools.product(range(len(basis)), repeat=2):
        classes.setdefault(tuple(a + b for a, b in zip(basis[i], basis[j])), []).append((i, j))
    if set(target) - set(classes):
        return None
    G = G.copy()
    for m, pairs in classes.items():
        residual = target.get(m, 0) - sum(G[i, j] for i, j in pairs)
        for i, j in pairs:
            G[i, j] += Fraction(residual) / len(pairs)
    return G


def _validate(p, blocks, grams):
    """Exact certificate from the solver's Gram matrices, or (None, why it failed)."""
    why = "no rounding tried"
    for D in DENOMINATORS:
        exact = [_round(G, D) for G in grams]
        products = [_times(_square_form(b.basis, G), b.g) for b, G in zip(blocks[1:], exact[1:])]
        remainder = p
        for product in products:
            remainder = _plus(remainder, product, -1)
        G0 = _project(blocks[0].basis, exact[0], remainder)
        if G0 is None:
            return None, "a monomial of the target is no product of two basis monomials"
        exact[0] = G0
        checks = [exact_psd(G, strict=b.strict) for b, G in zip(blocks, exact)]
        failed = [f"{b.name}: {text}" for b, (ok, text) in zip(blocks, checks) if not ok]
        if failed:
            why = f"rounded to 1/{D:.0e}: " + "; ".join(failed)
            continue
        total = _square_form(blocks[0].basis, G0)
        for product in products:
            total = _plus(total, product)
        if total != p:
            why = f"rounded to 1/{D:.0e}: the identity does not match exactly"
            continue
        return [Square(b.name, b.g, tuple(b.basis), G, b.strict) for b, G in zip(blocks, exact)], D
    return None, why


# ------------------------------------------------------------------ results

@dataclasses.dataclass(frozen=True)
class Square:
    """One term sₖ·gₖ of a certificate: sₖ = mᵀGm over the monomial ``basis`` (exponents in
    the shifted coordinates z − shift), G exact rational and ⪰ 0 (≻ 0 if ``strict``)."""

    name: str
    g: dict | None
    basis: tuple
    gram: np.ndarray
    strict: bool = False


@dataclasses.dataclass(frozen=True)
class Certificate:
    """p = Σₖ sₖ·gₖ exactly (k = 0: σ₀ with g = 1), in the coordinates z − shift."""

    coordinates: tuple
    shift: tuple
    squares: tuple
    denominator: int

    def basis_text(self, square) -> list:
        z = [c - a for c, a in zip(self.coordinates, self.shift)]
        return [str(sp.Mul(*[zi ** e for zi, e in zip(z, m)])) for m in square.basis]

    def to_json(self) -> dict:
        """Bases as polynomials in the original coordinates; Gram matrices as the rational
        strings of their upper triangles, row by row."""
        return {"coordinates": [str(c) for c in self.coordinates],
                "shift": [str(a) for a in self.shift], "denominator": self.denominator,
                "squares": [{"name": s.name, "strict": s.strict, "basis": self.basis_text(s),
                             "gram_upper": [str(s.gram[i, j]) for i in range(len(s.basis))
                                            for j in range(i, len(s.basis))]}
                            for s in self.squares]}


@dataclasses.dataclass(frozen=True)
class SOSResult:
    """``status``: proved / not applicable / not found (the solver found none) / not validated
    (the solver's answer did not survive exact validation)."""

    status: str
    message: str
    certificate: Certificate | None = None
    solver_status: str | None = None
    sizes: dict = dataclasses.field(default_factory=dict)
    seconds: dict = dataclasses.field(default_factory=dict)

    @property
    def proved(self) -> bool:
        return self.status == "proved"

    def summary(self) -> dict:
        out = {"status": self.status, "message": self.message, "solver_status": self.solver_status,
               "sizes": self.sizes, "seconds": {k: round(v, 4) for k, v in self.seconds.items()}}
        if self.certificate is not None:
            out["certificate"] = self.certificate.to_json()
        return out


def prove_nonnegative(expr, coordinates, parameters=None, constraints=(), *, shift=None,
                      positive=None) -> SOSResult:
    """p ≥ 0 on {h ≥ 0 for h in ``constraints``} (on ℝⁿ without them) by an SOS certificate,
    validated exactly. With ``positive`` = ρ the target is p − ερ for some ε > 0 found with it
    (so p ≥ ερ is proved). ``shift`` moves the origin (e.g. to the point of 𝒜) so that the
    Newton polytope prunes the basis there. Tries without the constraints first."""
    shift = tuple(sp.Integer(0) for _ in coordinates) if shift is None else tuple(shift)
    try:
        p = polynomial(expr, coordinates, parameters, shift)
        gs = [polynomial(h, coordinates, parameters, shift) for h in constraints]
        extra = [] if positive is None else [("ε·ρ", polynomial(positive, coordinates, parameters, shift),
                                              [(0,) * len(coordinates)], True)]
    except NotPolynomial as error:
        return SOSResult("not applicable", str(error))
    if not p:
        return SOSResult("proved" if positive is None else "not found",
                         "the polynomial is identically 0" if positive is None else
                         "V ≡ 0 is not positive definite")
    attempts = [extra] + ([extra + [(f"s{i}·h{i}", g, None, False) for i, g in enumerate(gs)]]
                          if gs else [])
    last = None
    for multipliers in attempts:
        last = _attempt(p, multipliers, coordinates, shift)
        if last.proved:
            return last
    return last


def _attempt(p, multipliers, coordinates, shift):
    start = time.perf_counter()
    blocks = _blocks(p, multipliers)
    sizes = {b.name: len(b.basis) for b in blocks}
    if not blocks[0].basis or max(sizes.values()) > MAX_BASIS:
        return SOSResult("not applicable" if blocks[0].basis else "not found",
                         f"monomial bases {sizes}: " + ("larger than MAX_BASIS = "
                                                        f"{MAX_BASIS}" if blocks[0].basis else
                                                        "the Newton polytope leaves none"), sizes=sizes)
    status, t, grams = _solve(p, blocks)
    solved = time.perf_counter()
    seconds = {"solve": solved - start}
    if grams is None:
        return SOSResult("not found", f"the SDP has no solution (Clarabel: {status})", None, status,
                         sizes, seconds)
    if t < -NEGATIVE:
        return SOSResult("not found", f"no SOS certificate with these bases: the best Gram matrices "
                         f"have smallest eigenvalue {t:.3g} < 0 (Clarabel: {status})", None, status,
                         sizes, seconds)
    squares, how = _validate(p, blocks, grams)
    seconds["validate"] = time.perf_counter() - solved
    if squares is None:
        return SOSResult("not validated", f"Clarabel says {status} (smallest eigenvalue {t:.3g}), but "
                         f"the exact validation failed: {how}", None, status, sizes, seconds)
    certificate = Certificate(tuple(coordinates), shift, tuple(squares), how)
    return SOSResult("proved", f"SOS certificate with Gram bases {sizes}, validated in exact "
                     f"rationals (denominators 1/{how:.0e}, Clarabel: {status})", certificate,
                     status, sizes, seconds)


# ------------------------------------------------------------------ the conditions

def _single_point(q):
    """𝒜 as one exact point (the basis is pruned there), or None."""
    if len(q.desired) != 1:
        return None
    return tuple(sp.Rational(repr(float(v))) for v in q.desired[0])


def _applies(q):
    if q.manifold:
        return "𝒳 has equality constraints (a manifold): the S-procedure here handles h ≥ 0 only"
    return None


def sos_positive_definite(q) -> SOSResult:
    """C2 (Def. 1) for a polynomial V: V − ε·ρ = σ₀ + Σ sᵢhᵢ with ε > 0, ρ = Π_a‖z − a‖²
    (:func:`rho`), and V(a) = 0 exactly at every a ∈ 𝒜; then V ≥ ερ > 0 on 𝒳 × ℝʳ ∖ 𝒜."""
    reason = _applies(q)
    if reason:
        return SOSResult("not applicable", reason)
    exact_V = _exact(q.V, q.parameters)
    for a in q.desired:
        at = exact_V.xreplace({c: sp.Rational(repr(float(v))) for c, v in zip(q.coordinates, a)})
        if sp.simplify(at) != 0:
            return SOSResult("not applicable", f"V = {at} ≠ 0 at a point of 𝒜 (exactly)")
    result = prove_nonnegative(q.V, q.coordinates, q.parameters, q.domain, shift=_single_point(q),
                               positive=rho(q.coordinates, q.desired))
    if not result.proved:
        return result
    eps = next(s.gram[0, 0] for s in result.certificate.squares if s.name == "ε·ρ")
    return dataclasses.replace(result, message=(
        f"V − ε·Π_a‖z − a‖² = {_terms(result.certificate)} with ε = {eps}, and V = 0 exactly on 𝒜: "
        f"V ≥ ε·Π_a‖z − a‖² > 0 on {_space(q)} ∖ 𝒜 ({result.message})"))


def _terms(certificate):
    """What the certificate sums, in words."""
    if any(s.name.startswith("s") for s in certificate.squares):
        return "σ₀ + Σ sᵢhᵢ with SOS σ₀, sᵢ (exact rational Gram matrices; hᵢ ≥ 0 on 𝒳)"
    return "σ₀, an SOS (exact rational Gram matrix)"


def _space(q):
    return "𝒳 × ℝʳ" if q.domain else "𝒳 × ℝʳ = ℝⁿ⁺ʳ"


def sos_nonincreasing(q) -> SOSResult:
    """C3 (`eqn:prop_kappa`) for a polynomial V̇: −V̇ = σ₀ + Σ sᵢhᵢ, so V̇ ≤ 0 on all of 𝒳 × ℝʳ."""
    reason = _applies(q)
    if reason:
        return SOSResult("not applicable", reason)
    result = prove_nonnegative(-q.V_dot, q.coordinates, q.parameters, q.domain, shift=_single_point(q))
    if not result.proved:
        return result
    return dataclasses.replace(result, message=(
        f"−V̇ = {_terms(result.certificate)}: V̇ ≤ 0 on all of {_space(q)} ({result.message})"))
