"""Structure before arithmetic: recombine a zero system's rows by an exact matrix.

Interval arithmetic cannot see that two rows share a subexpression: for ẋ = u with a second
valley, F = (−W′(x − θ), W′(x − θ) − θ/10), the second row's enclosure carries W′'s full
dependency width although F₁ + F₂ = −θ/10. :func:`recombine` finds such combinations before
anything is evaluated: each row is expanded into a linear combination of terms (monomials of
the variables and of its non-polynomial subexpressions, each kept whole as one generator, as
:func:`~synverify.proof.factored.regroup` does), the rows' rational coefficient matrix is brought
to row echelon form with its most complicated terms as the first pivots, and the d simplest
(fewest, least complicated terms) linearly independent rows among the original and the echelon
rows are kept.

The result G′ = M·G with M a rational matrix checked invertible exactly: G′ and G have the same
zeros, and 𝒟G′ = M·𝒟G, so the Krawczyk operator of G′ proving a unique zero of G′ in a box
proves a unique zero of G there, and an enclosure of G′'s zero is one of G's. Expansion is not
always a gain: W′(x − θ) multiplied out into powers of x and θ is several times wider over a box
than kept whole. So each row is written, among identical candidates — G's own ways of writing
it, and for an echelon row its expanded combination (regrouped) and the plain Σⱼ Mᵢⱼ Gⱼ — the
way whose enclosures are the narrowest on a fixed set of boxes, and so is each entry of 𝒟G′
(the derivative of each candidate, regrouped or not): a choice among equal functions, sound
whichever is made.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import sympy as sp

from ..model.quadruple import cached_expressions
from . import factored, forms as forms_module
from .engine import critical_flow, interval_forms
from .exterior import exterior_nonzero
from .paving import PavingBudget
from .factored import FactoredForm, Intersection, _hide, exact_parameters, regroup
from .forms import ARB, IntervalForm

__all__ = ["Recombination", "critical_recombination", "critical_forms", "narrowest", "recombine",
           "exterior_zero_free"]


class Recombination:
    """``rows`` (the recombined expressions G′ = M·G), ``jacobian`` (𝒟G′, d² entries row by
    row) and ``M`` (a rational sympy Matrix, invertible); ``changed`` when M is not the identity."""

    def __init__(self, rows, jacobian, M):
        self.rows, self.jacobian, self.M = rows, jacobian, M

    @property
    def changed(self) -> bool:
        return self.M != sp.eye(self.M.rows)


def _exact(expr):
    """expr with every Float replaced by its exact binary value (what the interval forms read)."""
    expr = sp.sympify(expr)
    return expr.xreplace({f: sp.Rational(f) for f in expr.atoms(sp.Float)})


def _terms(rows):
    """Each row as {term: rational coefficient}, the terms shared across rows (one generator per
    non-polynomial subexpression), and the map from generators back to subexpressions."""
    atoms = {}
    expanded = [sp.expand(_hide(_exact(e), atoms, False)) for e in rows]
    back = {d: a for a, d in atoms.items()}
    out = []
    for e in expanded:
        coefficients = {}
        for term, c in e.as_coefficients_dict().items():
            if not c.is_Rational:  # a symbolic constant: part of the term
                term, c = term * c, sp.Integer(1)
            coefficients[term] = coefficients.get(term, 0) + c
        out.append({t: c for t, c in coefficients.items() if c != 0})
    return out, back


def _cost(coefficients, weight) -> int:
    return sum(weight[t] for t in coefficients)


def _echelon(C, order):
    """Row echelon form of the rational matrix C (rows × terms) with pivots taken in the column
    ``order``, each time from the sparsest remaining row: (E, T) with E = T·C, T invertible."""
    d = C.rows
    E, T = C.copy(), sp.eye(d)
    free = list(range(d))
    for col in order:
        candidates = [i for i in free if E[i, col] != 0]
        if not candidates:
            continue
        p = min(candidates, key=lambda i: (sum(1 for v in E.row(i) if v != 0), i))
        free.remove(p)
        for i in free:
            if E[i, col] != 0:
                factor = E[i, col] / E[p, col]
                E[i, :] = E[i, :] - factor * E[p, :]
                T[i, :] = T[i, :] - factor * T[p, :]
    return E, T


def _halton(index, d):
    """The unscrambled Halton point of ``index`` in [0, 1)ᵈ: the radical inverse of the index
    in the j-th prime base, coordinate j (what scipy's ``qmc.Halton(d, scramble=False)`` gives,
    without importing scipy.stats, ~0.6 s of a run)."""
    point = []
    for base in (sp.prime(j + 1) for j in range(d)):
        value, scale, i = 0.0, 1.0, index
        while i:
            i, digit = divmod(i, base)
            scale /= base
            value += digit * scale
        point.append(value)
    return np.array(point)


def _probe_boxes(lo, hi, evaluator, count=24):
    """Fixed boxes in [lo, hi] (centres from an unscrambled Halton sequence, three sizes: 10⁻¹,
    10⁻² and 10⁻³ of the box) on which candidate expressions are compared by their widths."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    centres = lo + np.array([_halton(i, len(lo)) for i in range(1, count + 1)]) * (hi - lo)
    return [evaluator.box(c - (hi - lo) * 10.0 ** -(1 + k % 3), c + (hi - lo) * 10.0 ** -(1 + k % 3))
            for k, c in enumerate(centres)]


NOT_FINITE = 50.0
"""What a box whose enclosure is not finite adds to a candidate's score (log1p of a width ~ 10²¹)."""


def narrowest(groups, variables, boxes, evaluator=ARB) -> list:
    """From each group of identical expressions, the one whose enclosures on ``boxes`` are the
    narrowest (Σ log(1 + width); the first of equals): one form compiles them all."""
    flat = [e for group in groups for e in group]
    if all(len(group) == 1 for group in groups):
        return flat
    form = IntervalForm(flat, variables, {}, evaluator)
    score = np.zeros(len(flat))
    for box in boxes:
        for k, v in enumerate(form(box)):
            low, high = evaluator.lower(v), evaluator.upper(v)
            finite = np.isfinite(low) and np.isfinite(high)
            score[k] += math.log1p(high - low) if finite else NOT_FINITE
    out, k = [], 0
    for group in groups:
        out.append(group[int(np.argmin(score[k:k + len(group)]))])
        k += len(group)
    return out


def _unique(exprs) -> list:
    return list(dict.fromkeys(exprs))


def recombine(forms, variables, lo, hi, evaluator=ARB) -> Recombination:
    """G′ = M·G for the square system G in ``variables``, given as ``forms``: one or more lists
    of its rows written differently (sympy, parameters exact), e.g. regrouped and as the design
    wrote them; [lo, hi] the search box, where the candidate expressions are compared. M is the
    identity when no combination is simpler. Each row of G′ is the narrowest of its ways of
    writing (:func:`narrowest`), and each entry of 𝒟G′ the narrowest of the derivatives of
    those, regrouped (:func:`~synverify.proof.factored.regroup`) or not.

    A zero of G′ is a zero of G and conversely (M invertible, checked exactly), and 𝒟G′ =
    M·𝒟G: Krawczyk's uniqueness for G′ in a box is G's."""
    rows = list(forms[0])
    d = len(rows)
    coefficients, back = _terms(rows)
    columns = sorted({t for row in coefficients for t in row}, key=sp.default_sort_key)
    weight = {t: 1 + sp.count_ops(t.xreplace(back)) for t in columns}
    hidden = {t for t in columns if t.free_symbols & set(back)}   # terms of a non-polynomial subexpression
    C = sp.Matrix(d, len(columns), lambda i, j: coefficients[i].get(columns[j], 0))
    order = sorted(range(len(columns)), key=lambda j: -weight[columns[j]])  # stable: ties by sort key
    E, T = _echelon(C, order)
    identity = [sp.eye(d).row(i) for i in range(d)]
    candidates = [(_cost(coefficients[i], weight), 0, identity[i], None) for i in range(d)]
    for i in range(d):
        row = {columns[j]: E[i, j] for j in range(len(columns)) if E[i, j] != 0}
        if row and T.row(i) not in identity:
            candidates.append((_cost(row, weight), 1, T.row(i), row))
    for i, j in itertools.combinations(range(d), 2):   # two rows sharing a subexpression: cancel it
        for t in sorted(set(coefficients[i]) & set(coefficients[j]) & hidden, key=sp.default_sort_key):
            m = identity[i] - coefficients[i][t] / coefficients[j][t] * identity[j]
            row = {u: v for u in columns if (v := sum(m[k] * coefficients[k].get(u, 0) for k in (i, j))) != 0}
            if row:
                candidates.append((_cost(row, weight), 1, m, row))
    chosen = []
    for _, _, m, row in sorted(candidates, key=lambda c: (c[0], c[1])):
        if len(chosen) < d and sp.Matrix.vstack(*[c[0] for c in chosen], m).rank() == len(chosen) + 1:
            chosen.append((m, row))
    original = {tuple(r): i for i, r in enumerate(identity)}
    chosen.sort(key=lambda c: original.get(tuple(c[0]), d))  # rows of G first, in G's order
    M = sp.Matrix.vstack(*[m for m, _ in chosen])
    if M.det() == 0:  # the rank test excludes it; the proof rests on it, so it is checked
        raise ArithmeticError("the recombination matrix is singular")
    groups = []
    for m, row in chosen:
        if tuple(m) in original:
            groups.append(_unique(f[original[tuple(m)]] for f in forms))
        else:
            expanded = regroup(sp.Add(*[c * t for t, c in row.items()]).xreplace(back), variables)
            plain = [sp.Add(*[m[j] * f[j] for j in range(d) if m[j] != 0]) for f in forms]
            groups.append(_unique([expanded, *plain]))
    boxes = _probe_boxes(lo, hi, evaluator)
    out_rows = narrowest(groups, variables, boxes, evaluator)
    entries = [_unique(e for c in group for e in (regroup(sp.diff(c, v), variables), sp.diff(c, v)))
               for group in groups for v in variables]
    return Recombination(out_rows, narrowest(entries, variables, boxes, evaluator), M)


def critical_recombination(q, evaluator=ARB) -> Recombination:
    """Ψ's zero system (:attr:`~synverify.proof.engine.IntervalQuadruple.critical_expressions`)
    recombined, written regrouped or (without a manifold) as the design wrote F, compared on
    the search box (λ ∈ [−1, 1], as the zero search bounds the multipliers). Cached in
    ``q.cache`` and in the persistent cache (a deterministic function of the rows, the box and
    the code). A batch evaluator's choice is arb's (the rows are sympy expressions: any choice is
    sound, and arb measures one box at a time)."""
    evaluator = ARB if evaluator.batch else evaluator
    key = ("critical_recombination", evaluator.name)
    if key not in q.cache:
        rows, _, variables = interval_forms(q, evaluator).critical_expressions
        forms = [rows]
        if not q.manifold:  # W′(x − θ) kept whole can be far narrower than multiplied out
            values = exact_parameters(q.parameters)
            forms.append([sp.sympify(e).xreplace(values) for e in critical_flow(q)])
        lo, hi = (np.asarray(b, float) for b in q.search_box)
        extra = len(variables) - len(lo)
        lo, hi = np.concatenate([lo, -np.ones(extra)]), np.concatenate([hi, np.ones(extra)])

        def compute():
            found = recombine(forms, variables, lo, hi, evaluator)
            return tuple(found.rows), tuple(found.jacobian), found.M
        box = tuple(sp.Rational(v) for v in (*lo, *hi))   # exact: the probe boxes follow from it
        rows, jacobian, M = cached_expressions(
            f"critical_recombination {evaluator.name} {forms_module.ARITHMETIC}",
            (tuple(map(tuple, forms)), tuple(variables), box), compute,
            sources=(__file__, factored.__file__, forms_module.__file__))
        q.cache[key] = Recombination(list(rows), list(jacobian), M)
    return q.cache[key]


def critical_system(q, arithmetic):
    """(G, 𝒟G, where, guard, evaluator) of Ψ's zero search on q (:func:`critical_forms`, q's region
    and branch guard) in the arithmetic of the evaluator so named: built here, or in a Dask
    worker from the pickled quadruple (the recipe of :class:`~synverify.proof.krawczyk.ZeroSystem`)."""
    from .batch import CRIVAL
    from .forms import MPMATH_IV

    evaluator = next(e for e in (CRIVAL, ARB, MPMATH_IV) if e.name == arithmetic)
    iq = interval_forms(q, evaluator)
    G, jac_G, _ = critical_forms(q, evaluator)
    return G, jac_G, iq.where, iq.critical_guard, evaluator


def critical_forms(q, evaluator=ARB):
    """(G, 𝒟G, variables) of Ψ's zero search: the critical system recombined by an exact
    invertible matrix M (:func:`~synverify.proof.recombine.recombine`: same zeros, same
    Krawczyk uniqueness), each row and Jacobian entry written the way (regrouped, or F as the
    design wrote it) whose enclosures measure narrowest; then each of G and 𝒟G the
    intersection of its natural and its factored enclosure (of M·F and M·𝒟F,
    :class:`~synverify.proof.factored.Intersection`), so a box straddling a weight's threshold
    is excluded by the tables' nearly exact ranges of the weight and its derivatives; natural
    only when there is nothing to factor or q has a manifold (Lagrange multipliers). Cached in
    ``q.cache``."""
    key = ("critical_forms", evaluator.name)
    if key not in q.cache:
        combined = critical_recombination(q, evaluator)
        variables = interval_forms(q, evaluator).critical_expressions[2]
        G = IntervalForm(combined.rows, variables, {}, evaluator)
        jac_G = IntervalForm(combined.jacobian, variables, {}, evaluator)
        if not q.manifold:
            M = combined.M
            F = M * critical_flow(q)
            coordinates = sp.Matrix(q.coordinates)
            DF = cached_expressions("jacobian", (F, coordinates), lambda: F.jacobian(coordinates))
            fG = FactoredForm(q, list(F), evaluator=evaluator)
            fJ = FactoredForm(q, list(DF), evaluator=evaluator)
            if fG.tables:
                G = Intersection(G, fG, evaluator=evaluator)
            if fJ.tables:
                jac_G = Intersection(jac_G, fJ, evaluator=evaluator)
        q.cache[key] = (G, jac_G, variables)
    return q.cache[key]


def exterior_zero_free(q, budget=PavingBudget(), evaluator=ARB):
    """Prove F ≠ 0 on every region outside the search box (no critical point out there): the
    rows of M·F, M invertible (:func:`critical_recombination`), whose
    zeros are F's; F itself on a manifold (Ψ's system there has multipliers)."""
    rows = list(q.closed_loop) if q.manifold else critical_recombination(q, evaluator).rows
    return exterior_nonzero(q, rows, budget, evaluator=evaluator)
