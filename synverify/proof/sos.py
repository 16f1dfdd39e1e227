"""Sum-of-squares certificates for polynomial conditions, re-validated in exact rationals.

A polynomial p in the coordinates z is nonnegative on 𝒳 = {h ≥ 0} when

    p = σ₀ + Σₖ sₖ·gₖ,    σ₀ = m₀ᵀG₀m₀,  sₖ = mₖᵀGₖmₖ,  every Gₖ ⪰ 0,

with gₖ ≥ 0 on 𝒳 (the constraints hᵢ: the S-procedure; for C2 also ρ = Π_a‖z − a‖², whose
multiplier is a number ε > 0). The Gram matrices are found by cvxpy with Clarabel (monomial
bases from the Newton polytope, largest common smallest eigenvalue, so that the answer lies
inside the cone), and then — because a solver status "optimal" proves nothing — re-validated:
every Gₖ is rounded to rationals with a bounded denominator, G₀ is projected exactly onto
the affine space where the coefficients match (the least change of its upper triangle, solved
in python-flint rationals, as Peyrl & Parrilo), every Gₖ is shown ⪰ 0 by an exact LDLᵀ (all
pivots ≥ 0, a zero pivot only on a zero row), and the identity is multiplied out and compared
coefficient by coefficient in rationals. Only then is the result *proved*; otherwise it says
what failed and the caller falls back on its other arguments.

A p with zeros besides the origin (a V̇ that vanishes at undesired critical points, a top form
that vanishes along a direction) has only singular Gram matrices, which rounding breaks. Then
the exact rational zeros of p (and of its top and lowest forms) are looked for numerically and
kept only if p vanishes there exactly; they force G·v = 0 for known rational v, so G = BĤBᵀ
with B exact, and the SDP is solved and validated again for Ĥ on that face (facial reduction).
Zeros forced by lower-degree terms (a top form y⁶ whose Gram block is rank one forces the
degree-2 block onto y² too) are not exact zeros of p; when the solver's Ĥ is then numerically
singular, its range, snapped to rationals, is the next face tried — a guess that only narrows
the search: the certificate on it is validated exactly like any other.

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

from ..model.identity import as_written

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


RAISE_BELOW = 10
"""Degree raising is tried only when σ₀'s basis had at most this many monomials (the raised
problem's is several times larger)."""
NEGATIVE = 1e-6
"""A solver optimum t below −NEGATIVE (relative to the largest coefficient) means no Gram
matrix of these bases is PSD; above it, exact validation decides."""


class NotPolynomial(ValueError):
    """An expression is not a polynomial with rational coefficients in the coordinates."""


# ------------------------------------------------------------------ exact polynomials

def _exact(expr, parameters):
    """expr with parameters and floats replaced by the rationals of their decimals."""
    values = {s: as_written(v) for s, v in parameters.items()}
    expr = sp.sympify(expr).xreplace(values)
    return expr.xreplace({f: as_written(f) for f in expr.atoms(sp.Float)})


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


def _polynomial_or_none(expr, coordinates, parameters, shift):
    """A constraint as a polynomial, or None: a constraint left out only enlarges the set on
    which p ≥ 0 is proved, so the S-procedure uses the polynomial ones."""
    try:
        return polynomial(expr, coordinates, parameters, shift)
    except NotPolynomial:
        return None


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
        out *= sum((c - as_written(v)) ** 2 for c, v in zip(coordinates, a))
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
            shown = str(d) if len(str(d)) <= 24 else f"≈ {float(d):.3g}"
            return False, f"pivot {k} of LDLᵀ is {shown}"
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
    doubled = [tuple(2 * a for a in m) for m in candidates]
    open_question = [d for d in doubled if d not in support]  # a point of the support is in it
    inside = dict(zip(open_question, _in_hull(S, open_question) if open_question else []))
    return [m for m, d in zip(candidates, doubled) if inside.get(d, True)]


@dataclasses.dataclass(frozen=True)
class Square:
    """One term sₖ·gₖ: sₖ = mᵀGm over the monomial ``basis`` (exponents in the shifted
    coordinates z − shift; g = None for σ₀, i.e. g = 1). In a certificate G is exact rational
    and ⪰ 0 (≻ 0 if ``strict``); before the solve it is None."""

    name: str
    g: dict | None
    basis: tuple
    gram: np.ndarray | None = None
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
            blocks.append(Square(name, g, tuple(basis), None, strict))
            support |= {tuple(2 * b + c for b, c in zip(m, gm)) for m in basis for gm in g}
    basis0 = _half_newton(support, math.ceil(order / 2), top // 2)
    return [Square("σ₀", None, tuple(basis0))] + blocks


# ------------------------------------------------------------------ the SDP

def _terms(block):
    """(monomial, column of vec(G) in column-major order, coefficient) of every term of
    sₖgₖ = Σᵢⱼ Gᵢⱼ·mᵢmⱼ·g."""
    N = len(block.basis)
    g = block.g or {(0,) * len(block.basis[0]): Fraction(1)}
    for i, j in itertools.product(range(N), repeat=2):
        for gm, gc in g.items():
            yield (tuple(a + b + c for a, b, c in zip(block.basis[i], block.basis[j], gm)), i + N * j,
                   float(gc))


def _coefficient_map(terms, index, N):
    """The coefficients of the monomials (``index``) as a sparse linear map of vec(Gₖ)."""
    from scipy.sparse import coo_matrix

    rows, cols, vals = zip(*((index[m], col, c) for m, col, c in terms))
    return coo_matrix((vals, (rows, cols)), shape=(len(index), N * N)).tocsr()


def _solve(p, blocks, face=None):
    """The SDP: maximize t with every Gram matrix ⪰ tI and the coefficients matched (p scaled
    to unit largest coefficient, t ≤ 1). With ``face`` = B, σ₀'s Gram matrix is B·Ĝ·Bᵀ and Ĝ
    the variable. Returns (status, t, [Gram matrices — Ĝ for σ₀ — as floats] or None)."""
    import cvxpy as cp

    terms = [list(_terms(b)) for b in blocks]
    index = {m: k for k, m in enumerate(sorted(set(p) | {m for block in terms for m, _, _ in block}))}
    scale = float(max(abs(c) for c in p.values()))
    rhs = np.zeros(len(index))
    for m, c in p.items():
        rhs[index[m]] = float(c) / scale
    t = cp.Variable()
    sizes = [len(b.basis) for b in blocks]
    if face is not None:
        sizes[0] = face.shape[1]
    grams = [cp.Variable((n, n), symmetric=True) for n in sizes]
    full = [grams[0] if face is None else np.asarray(face, float) @ grams[0] @ np.asarray(face, float).T]
    lhs = sum(_coefficient_map(T, index, len(b.basis)) @ cp.vec(G, order="F")
              for b, T, G in zip(blocks, terms, full + grams[1:]))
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


def _fmpq(values, rows, cols):
    import flint

    return flint.fmpq_mat(rows, cols, [flint.fmpq(v.numerator, v.denominator) for v in values])


@dataclasses.dataclass(frozen=True)
class _Affine:
    """The coefficients of (Bᵀm)ᵀĤ(Bᵀm) as an exact linear map A of Ĥ's upper triangle
    (``pairs``), restricted to a maximal independent set of its rows (``monomials``; the
    others follow, and the final identity check sees them); ``normal`` = AAᵀ."""

    pairs: list
    monomials: list
    reached: set
    A: object
    normal: object


def _affine(basis, B) -> _Affine:
    q = [{m: B[i, a] for i, m in enumerate(basis) if B[i, a] != 0} for a in range(B.shape[1])]
    pairs = [(a, b) for a in range(len(q)) for b in range(a, len(q))]
    products = [{m: (1 if a == b else 2) * c for m, c in _times(q[a], q[b]).items()} for a, b in pairs]
    monomials = sorted(set().union(*products))
    row = {m: k for k, m in enumerate(monomials)}
    entries = [[Fraction(0)] * len(pairs) for _ in monomials]
    for j, product in enumerate(products):
        for m, c in product.items():
            entries[row[m]][j] = c
    full = _fmpq([v for r in entries for v in r], len(monomials), len(pairs))
    reduced, rank = full.transpose().rref()  # pivot columns of rref(Aᵀ): independent rows of A
    rows = [next(j for j in range(reduced.ncols()) if reduced[i, j] != 0) for i in range(rank)]
    A = _fmpq([v for i in rows for v in entries[i]], rank, len(pairs))
    return _Affine(pairs, [monomials[i] for i in rows], set(monomials), A, A * A.transpose())


def _project(affine, H, target):
    """Ĥ moved exactly onto {Ĥ : coefficients match ``target``} (least change of its upper
    triangle: h + Aᵀ(AAᵀ)⁻¹(b − Ah)). None if the target has a monomial the basis does not
    reach."""
    if set(target) - affine.reached:
        return None
    h = _fmpq([Fraction(H[a, b]) for a, b in affine.pairs], len(affine.pairs), 1)
    b = _fmpq([Fraction(target.get(m, 0)) for m in affine.monomials], len(affine.monomials), 1)
    h = h + affine.A.transpose() * affine.normal.solve(b - affine.A * h)
    out = H.copy()
    for (a, c), v in zip(affine.pairs, h.entries()):
        out[a, c] = out[c, a] = Fraction(int(v.p), int(v.q))
    return out


def _validate(p, blocks, grams, face=None):
    """Exact certificate from the solver's answer, or (None, why it failed): every Gram matrix
    rounded to k/D, the multipliers' products subtracted exactly, σ₀'s (reduced) Gram matrix
    projected exactly onto the coefficient match, every one ⪰ 0 by an exact LDLᵀ, and the
    identity multiplied out."""
    basis = blocks[0].basis
    B = np.identity(len(basis), dtype=int).astype(object) if face is None else face
    affine = _affine(basis, B)
    why = "no rounding tried"
    for D in DENOMINATORS:
        exact = [_round(G, D) for G in grams]
        products = [_times(_square_form(b.basis, G), b.g) for b, G in zip(blocks[1:], exact[1:])]
        remainder = p
        for product in products:
            remainder = _plus(remainder, product, -1)
        H = _project(affine, exact[0], remainder)
        if H is None:
            return None, "a monomial of the target is not reached by σ₀'s basis"
        negative = [f"{b.name}: smallest eigenvalue {e:.3g} in floating point (no exact test run)"
                    for b, e in zip(blocks, map(_clearly_negative, [H] + exact[1:])) if e is not None]
        if negative:  # rejected without exact arithmetic: floats never prove, here they refuse
            why = f"rounded to 1/{D:.0e}: " + "; ".join(negative)
            continue
        exact[0] = B.dot(H).dot(B.T)
        checks = [exact_psd(G, strict=b.strict) for b, G in zip(blocks, exact)]
        failed = [f"{b.name}: {text}" for b, (ok, text) in zip(blocks, checks) if not ok]
        if failed:
            why = f"rounded to 1/{D:.0e}: " + "; ".join(failed)
            continue
        total = _square_form(basis, exact[0])
        for product in products:
            total = _plus(total, product)
        if total != p:
            why = f"rounded to 1/{D:.0e}: the identity does not match exactly"
            continue
        return [dataclasses.replace(b, gram=G) for b, G in zip(blocks, exact)], D
    return None, why


def _clearly_negative(G, tolerance=1e-9):
    """The smallest eigenvalue of G when it is below −tolerance·(1 + ‖G‖) in floating point
    (so the exact LDLᵀ, slow on large rationals, would fail), else None."""
    values = np.linalg.eigvalsh(np.array(G, dtype=float))
    return float(values[0]) if values[0] < -tolerance * (1 + np.abs(values).max()) else None


# ------------------------------------------------------------------ facial reduction

FACE_STARTS = 96
"""Newton starts (all at once) that look for exact rational zeros of p and of its extreme forms."""


def _value(p, z):
    """p at a point, exactly (Fractions)."""
    return sum(c * math.prod(Fraction(v) ** e for v, e in zip(z, m)) for m, c in p.items())


def _numeric(p):
    """p as a vectorized numpy function of (N, n) points."""
    E = np.array(list(p), float)
    c = np.array([float(v) for v in p.values()])
    return lambda Z: np.prod(np.asarray(Z, float)[:, None, :] ** E[None], axis=2) @ c


def _newton(p, Z, sphere=False, steps=40):
    """Newton steps for the critical points of p from every row of Z at once (pseudo-inverse
    of the Hessian, steps capped at 1 + ‖z‖). ``sphere``: of p on ‖z‖ = 1 (a form, whose plain
    Newton step only shrinks z), with the Riemannian gradient P∇p and Hessian P∇²pP −
    (zᵀ∇p)P, P = I − zzᵀ, and z back on the sphere after each step."""
    E = np.array(list(p), float)
    c = np.array([float(v) for v in p.values()])
    eye = np.eye(E.shape[1])
    g_coef, g_exp = c[:, None] * E, np.maximum(E[:, None, :] - eye[None], 0)
    h_coef = c[:, None, None] * E[:, :, None] * (E[:, None, :] - eye[None])
    h_exp = np.maximum(E[:, None, None, :] - eye[None, :, None, :] - eye[None, None, :, :], 0)
    with np.errstate(all="ignore"):  # far starts overflow; their rows turn non-finite and drop
        for _ in range(steps):
            g = np.einsum("ti,nti->ni", g_coef, np.prod(Z[:, None, None, :] ** g_exp[None], axis=-1))
            H = np.einsum("tij,ntij->nij", h_coef, np.prod(Z[:, None, None, None, :] ** h_exp[None], axis=-1))
            if sphere:
                P = eye[None] - Z[:, :, None] * Z[:, None, :]
                H = P @ H @ P - np.einsum("ni,ni->n", Z, g)[:, None, None] * P
                g = np.einsum("nij,nj->ni", P, g)
            step = np.einsum("nij,nj->ni", np.linalg.pinv(np.nan_to_num(H), rcond=1e-13), g)
            length = np.linalg.norm(step, axis=1, keepdims=True)
            Z = Z - step * np.minimum(1.0, (1 + np.linalg.norm(Z, axis=1, keepdims=True)) / length)
            if sphere:
                Z = Z / np.linalg.norm(Z, axis=1, keepdims=True)
    return Z[np.all(np.isfinite(Z), axis=1)]


def _rational_zeros(p, starts, sphere=False):
    """Points where p vanishes exactly: :func:`_newton` from the starts, each end snapped to
    the simplest fractions (denominators ≤ 10, …, 10⁴; for a form on the sphere, after scaling
    its largest coordinate to ±1) and kept only if p is exactly 0 there; so are their sign
    changes (a symmetric p has its zeros in every orthant, Newton reaches some)."""
    ends = np.unique(np.round(_newton(p, starts, sphere), 9), axis=0)
    if sphere:
        ends = ends / np.abs(ends).max(axis=1, keepdims=True)
    scale = float(max(abs(c) for c in p.values())) * (1 + np.abs(ends).max(axis=1)) ** _degree_range(p)[1]
    found = set()
    for v in ends[np.abs(_numeric(p)(ends)) <= 1e-9 * scale]:  # only near-zeros are snapped
        for D in (10, 100, 1000, 10 ** 4):
            snapped = tuple(Fraction(float(c)).limit_denominator(D) for c in v)
            if _value(p, snapped) == 0:
                found.add(snapped)
                break
    signs = list(itertools.product((1, -1), repeat=len(starts[0])))  # zeros come in sign patterns
    return found | {w for z in found for w in (tuple(a * b for a, b in zip(s, z)) for s in signs)
                    if _value(p, w) == 0}


def _along(p, z, i) -> list:
    """The t-coefficients (lowest first) of p(z + t·eᵢ), exactly."""
    out = {}
    for m, c in p.items():
        rest = c * math.prod(Fraction(v) ** e for j, (v, e) in enumerate(zip(z, m)) if j != i)
        for k in range(m[i] + 1) if rest else ():
            out[k] = out.get(k, 0) + rest * math.comb(m[i], k) * Fraction(z[i]) ** (m[i] - k)
    return [out.get(k, Fraction(0)) for k in range(max(out, default=-1) + 1)]


def _vanishing(p, basis, z, degree=None):
    """Vectors every PSD Gram matrix G of p (mᵀGm = p) annihilates, from an exact zero z: along
    each coordinate direction e, p(z + te) = Σ (cᵀm(z + te))² vanishes to some order 2k (all
    orders if ≡ 0), so does each cᵀm(z + te) to order k, and the t⁰ … t^(k−1) coefficients of
    m(z + te) are such vectors. ``degree``: only the basis monomials of that degree (z a zero of
    p's top or lowest form, whose Gram matrix is G's block on them)."""
    vectors = []
    for i in range(len(z)):
        along = _along(p, z, i)
        order = next((j for j, c in enumerate(along) if c != 0), None)
        columns = [_along({m: 1}, z, i) if degree is None or sum(m) == degree else [] for m in basis]
        depth = max(map(len, columns)) if order is None else order // 2
        vectors += [[c[j] if j < len(c) else Fraction(0) for c in columns] for j in range(depth)]
    return vectors


def _form(p, degree):
    return {m: c for m, c in p.items() if sum(m) == degree}


def _face(p, basis, box=None, seed=0):
    """An exact rational B (N × r) such that every PSD Gram matrix of p on ``basis`` is BĤBᵀ,
    or None: the vectors of :func:`_vanishing` at the exact zeros of p in ``box`` and at those
    of its top and lowest forms (zeros at infinity and at the origin's directions, where they
    bound the basis degree), and B a basis of their orthogonal complement (sympy, exact).
    Without a box only the top form's: σ₀ = p − ερ with deg ρ < deg p has p's top form
    whatever ε is, while its other zeros move with ε."""
    rng = np.random.default_rng(seed)
    n = len(basis[0])
    kernel = []
    if box is not None:
        lo, hi = (np.asarray(b, float) for b in box)
        kernel = [v for z in _rational_zeros(p, lo + (hi - lo) * rng.random((FACE_STARTS, n)))
                  for v in _vanishing(p, basis, z)]
    degrees = [sum(m) for m in basis]
    order, top = _degree_range(p)
    sphere = rng.normal(size=(FACE_STARTS, n))
    ends = ((top, max(degrees)), (order, min(degrees))) if box is not None else ((top, max(degrees)),)
    for end, degree in ends:
        if end == 2 * degree:
            form = _form(p, end)
            kernel += [v for d in _rational_zeros(form, sphere, sphere=True)
                       for v in _vanishing(form, basis, d, degree)]
    kernel = [v for v in kernel if any(v)]
    if not kernel:
        return None
    null = sp.Matrix([[sp.Rational(v.numerator, v.denominator) for v in row] for row in kernel]).nullspace()
    if not null:
        return None
    return np.array([[Fraction(int(e.p), int(e.q)) for e in row] for row in sp.Matrix.hstack(*null).tolist()],
                    dtype=object)


# ------------------------------------------------------------------ results

@dataclasses.dataclass(frozen=True)
class Certificate:
    """‖z − shift‖^(2·raised)·p = Σₖ sₖ·gₖ exactly (k = 0: σ₀ with g = 1), in the coordinates
    z − shift. With ``raised`` = 1 (degree raising, for p ≥ 0 that is not SOS itself, such as
    Motzkin's) it shows p ≥ 0 off the shift point, and p(shift) ≥ 0 is checked exactly."""

    coordinates: tuple
    shift: tuple
    squares: tuple
    denominator: int
    raised: int = 0

    def basis_text(self, square) -> list:
        z = [c - a for c, a in zip(self.coordinates, self.shift)]
        return [str(sp.Mul(*[zi ** e for zi, e in zip(z, m)])) for m in square.basis]

    def to_json(self) -> dict:
        """Bases as exponents of z − shift (``basis_exponents``, what a re-check reads) and as
        polynomials in the original coordinates (``basis``, for a person); Gram matrices as the
        rational strings of their upper triangles, row by row."""
        return {"coordinates": [str(c) for c in self.coordinates],
                "shift": [str(a) for a in self.shift], "denominator": self.denominator,
                "raised": self.raised,
                "squares": [{"name": s.name, "strict": s.strict, "basis": self.basis_text(s),
                             "basis_exponents": [list(m) for m in s.basis],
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
                      positive=None, box=None) -> SOSResult:
    """p ≥ 0 on {h ≥ 0 for h in ``constraints``} (on ℝⁿ without them; constraints that are
    not polynomial are left out) by an SOS certificate, validated exactly.

    With ``positive`` = ρ the target is p − ερ for some ε > 0 found with it (so p ≥ ερ is
    proved). ``shift`` moves the origin (e.g. to the point of 𝒜) so that the Newton polytope
    prunes the basis there. Tries without the constraints first, then with them, then (without
    ``positive``, when p ≥ 0 at the shift point) for ‖z − shift‖²·p. ``box`` = (lower, upper)
    is where exact zeros of p are looked for when σ₀ alone needs a facial reduction
    (:func:`_face`)."""
    shift = tuple(sp.Integer(0) for _ in coordinates) if shift is None else tuple(shift)
    try:
        p = polynomial(expr, coordinates, parameters, shift)
        extra = [] if positive is None else [("ε·ρ", polynomial(positive, coordinates, parameters, shift),
                                              [(0,) * len(coordinates)], True)]
    except NotPolynomial as error:
        return SOSResult("not applicable", str(error))
    gs = {i: g for i, g in enumerate(_polynomial_or_none(h, coordinates, parameters, shift)
                                     for h in constraints) if g is not None}
    if not p:
        if positive is not None:
            return SOSResult("not found", "the polynomial is identically 0: not positive definite")
        return SOSResult("proved", "the polynomial is identically 0",
                         Certificate(tuple(coordinates), shift, (), 1))
    attempts = [extra] + ([extra + [(f"s{i}·h{i}", g, None, False) for i, g in gs.items()]]
                          if gs else [])
    if box is not None:
        box = tuple(np.asarray(b, float) - np.array([float(a) for a in shift]) for b in box)
    for multipliers in attempts:
        result = _attempt(p, multipliers, coordinates, shift, box)
        if result.proved:
            return result
    if positive is not None or p.get((0,) * len(coordinates), 0) < 0 or result.sizes.get("σ₀", 0) > RAISE_BELOW:
        return result
    norm2 = {tuple(2 * int(i == j) for j in range(len(coordinates))): Fraction(1) for i in range(len(coordinates))}
    raised = _attempt(_times(p, norm2), attempts[-1], coordinates, shift, box, raised=1)
    return raised if raised.proved else dataclasses.replace(
        result, message=f"{result.message}; multiplied by ‖z − a‖²: {raised.message}")


def _attempt(p, multipliers, coordinates, shift, box, raised=0):
    """One SDP with the given multiplier blocks, then exact validation; for σ₀ alone, when
    that fails and ``box`` is given, once more on the face that p's exact zeros force."""
    start = time.perf_counter()
    blocks = _blocks(p, multipliers)
    sizes = {b.name: len(b.basis) for b in blocks}
    built = time.perf_counter()
    if not blocks[0].basis:
        return SOSResult("not found", "the Newton polytope leaves no monomial for σ₀", sizes=sizes)
    if max(sizes.values()) > MAX_BASIS:
        return SOSResult("not applicable", f"monomial bases {sizes}: larger than MAX_BASIS = {MAX_BASIS}",
                         sizes=sizes)
    status, t, grams = _solve(p, blocks)
    solved = time.perf_counter()
    seconds = {"bases": built - start, "solve": solved - built}
    if grams is None:
        return SOSResult("not found", f"the SDP has no solution (Clarabel: {status})", None, status,
                         sizes, seconds)
    if t < -NEGATIVE:
        return SOSResult("not found", f"no SOS certificate with these bases: the best Gram matrices "
                         f"have smallest eigenvalue {t:.3g} < 0 (Clarabel: {status})", None, status,
                         sizes, seconds)
    squares, how = _validate(p, blocks, grams)
    seconds["validate"] = time.perf_counter() - solved
    top = _degree_range(p)[1]
    only_rho = len(blocks) > 1 and all(b.name == "ε·ρ" and _degree_range(b.g)[1] < top for b in blocks[1:])
    if squares is None and ((len(blocks) == 1 and box is not None) or only_rho):
        squares, how, face, narrowed = _on_face(p, blocks, None if only_rho else box, how)
        sizes["face"] = face
        if narrowed:
            sizes["face_narrowed"] = narrowed
        seconds["face"] = time.perf_counter() - solved - seconds["validate"]
    if squares is None:
        return SOSResult("not validated", f"Clarabel says {status} (smallest eigenvalue {t:.3g}), but "
                         f"the exact validation failed: {how}", None, status, sizes, seconds)
    certificate = Certificate(tuple(coordinates), shift, tuple(squares), how, raised)
    face = (f", σ₀ on the {sizes['face']}-dimensional face that the exact zeros of the polynomial "
            "force" if "face" in sizes else "")
    if "face_narrowed" in sizes:
        face = (f", σ₀ on a {sizes['face']}-dimensional face (the one the exact zeros of the polynomial "
                f"force, narrowed {sizes['face_narrowed']}× to the range of the solver's Gram matrix, "
                "snapped to rationals)")
    face += ", for ‖z − a‖² times the polynomial (degree raised once)" if raised else ""
    return SOSResult("proved", f"SOS certificate with Gram bases {sizes}{face}, validated in exact "
                     f"rationals (denominators 1/{how:.0e}, Clarabel: {status})", certificate,
                     status, sizes, seconds)


def _on_face(p, blocks, box, why):
    """(squares, denominator or why not, size of the face or None, times narrowed): σ₀
    re-solved and validated on the face B·Ĥ·Bᵀ of :func:`_face` (its zeros looked for in
    ``box``), then on the smaller faces :func:`_range` suggests."""
    B = _face(p, blocks[0].basis, box)
    if B is None:
        return None, f"{why}; no exact zero of p gives a face to reduce to", None, 0
    for narrowed in range(FACE_ROUNDS):
        status, t, grams = _solve(p, blocks, face=B)
        if grams is None or t < -NEGATIVE:
            return (None, f"{why}; on the face of {B.shape[1]} dimensions the SDP fails ({status})",
                    B.shape[1], narrowed)
        squares, how = _validate(p, blocks, grams, face=B)
        if squares is not None:
            return squares, how, B.shape[1], narrowed
        why = f"{why}; on the face of {B.shape[1]} dimensions: {how}"
        smaller = _range(grams[0])
        if smaller is None:
            break
        B = B.dot(smaller)
    return None, why, B.shape[1], narrowed


FACE_ROUNDS = 3
"""Faces tried in :func:`_on_face`: the one of the exact zeros, then up to two smaller ones
that the solver's Ĥ suggests (:func:`_range`)."""


def _range(H, rank_gap=1e-6, D=1000):
    """An exact rational basis (columns) of a guess at the range of the solver's singular Ĥ, or
    None: when Ĥ's smallest eigenvalues are below ``rank_gap`` times its largest (an interior
    point solver then sits on a smaller face — the forced zeros come from lower-degree terms, not
    from exact zeros of p), its leading eigenvectors put in reduced echelon form and snapped to
    fractions of denominator ≤ D. Only a guess that restricts the search: whatever it is, the
    certificate found on it is validated exactly."""
    from scipy.linalg import qr

    values, vectors = np.linalg.eigh(np.asarray(H, float))
    keep = values > rank_gap * max(values[-1], 0)
    if keep.all() or not keep.any():
        return None
    R = vectors[:, keep].T                              # rows span the range
    pivots = qr(R, pivoting=True)[2][: R.shape[0]]      # columns where R is best conditioned
    C = np.linalg.solve(R[:, pivots], R)                # reduced echelon: C[:, pivots] = I
    snapped = np.array([[Fraction(float(v)).limit_denominator(D) for v in row] for row in C], dtype=object)
    snapped[:, pivots] = np.identity(len(pivots), dtype=int).astype(object)
    return snapped.T


# ------------------------------------------------------------------ the conditions

def _single_point(q):
    """𝒜 as one exact point (the basis is pruned there), or None."""
    if len(q.desired) != 1:
        return None
    return tuple(as_written(v) for v in q.desired[0])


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
    try:
        V = polynomial(q.V, q.coordinates, q.parameters)
    except NotPolynomial as error:
        return SOSResult("not applicable", str(error))
    for a in q.desired:
        at = sum(c * math.prod(Fraction(repr(float(v))) ** e for v, e in zip(a, m)) for m, c in V.items())
        if at != 0:
            return SOSResult("not applicable", f"V = {at} ≠ 0 at a point of 𝒜 (exactly)")
    result = prove_nonnegative(q.V, q.coordinates, q.parameters, q.domain, shift=_single_point(q),
                               positive=rho(q.coordinates, q.desired))
    if not result.proved:
        return result
    eps = next(s.gram[0, 0] for s in result.certificate.squares if s.name == "ε·ρ")
    return dataclasses.replace(result, message=(
        f"V − ε·Π_a‖z − a‖² = {_in_words(result.certificate)} with ε = {eps}, and V = 0 exactly on 𝒜: "
        f"V ≥ ε·Π_a‖z − a‖² > 0 on {_space(q)} ∖ 𝒜 ({result.message})"))


def _in_words(certificate):
    """What the certificate sums, in words."""
    if not certificate.squares:
        return "0 identically"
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
    result = prove_nonnegative(-q.V_dot, q.coordinates, q.parameters, q.domain, shift=_single_point(q),
                               box=q.search_box)
    if not result.proved:
        return result
    lhs = "‖z − a‖²·(−V̇)" if result.certificate.raised else "−V̇"
    also = ", and −V̇(a) ≥ 0 exactly at the point a where ‖z − a‖² = 0" if result.certificate.raised else ""
    return dataclasses.replace(result, message=(
        f"{lhs} = {_in_words(result.certificate)}{also}: V̇ ≤ 0 on all of {_space(q)} ({result.message})"))
