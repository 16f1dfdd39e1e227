"""Beyond the search box: the unbounded rest of 𝒳 × ℝʳ as finitely many compact boxes.

A point outside the box B = [lo, hi] (centre c, half-widths w) has a set S of coordinates
outside their slab, and among them a *lead* coordinate ℓ farthest out relative to ∞-norm:
with t = 1/|z_ℓ − c_ℓ| and signs σ,

    z_ℓ = c_ℓ + σ_ℓ / t,            t ∈ [0, 1/max_{j∈S} w_j]
    z_j = c_j + σ_j (w_j + v_j (1/t − w_j)),   v_j ∈ [0, 1]   (j ∈ S, j ≠ ℓ)
    z_j ∈ [lo_j, hi_j]                                     (j ∉ S)

so every such region is a compact box in (t, v, z_{∖S}), and the regions together cover the
complement of B (periodic coordinates are never outside: one period is their box). An
expression E grows like t⁻ᵏ there; sympy rewrites tᵏ·E in (t, v, z) with every negative power
of t cancelled (expansion, sin² = 1 − cos²), so its enclosure on a box that touches t = 0 is
finite: that is the compactification. Piecewise conditions are evaluated unscaled, in mpmath's
endpoint intervals, which carry infinite endpoints (a coordinate in [w_j, +∞] is outside the
box, so a barrier active only near an obstacle inside the box is certainly off).
"""

from __future__ import annotations

import dataclasses
import heapq
import itertools
import time
from functools import cached_property

import numpy as np
import sympy as sp

from .forms import MPMATH_IV, IntervalForm
from .paving import PavingBudget

__all__ = ["Region", "regions", "Compactified", "compactify", "ExteriorResult", "exterior_positive",
           "exterior_nonzero", "exterior_zero_free"]


@dataclasses.dataclass(frozen=True)
class Region:
    """One piece of the complement of the box: the coordinates outside it, the lead, signs."""

    outside: tuple   # indices of S
    lead: int
    signs: tuple     # σ_j for j in ``outside``, ±1

    def describe(self, names) -> str:
        parts = [f"{names[j]} {'>' if s > 0 else '<'} box" for j, s in zip(self.outside, self.signs)]
        return ", ".join(parts) + f" (lead {names[self.lead]})"


def regions(q) -> list:
    """Every region of the complement of q's search box (periodic coordinates stay inside)."""
    free = [j for j in range(q.n + q.r) if not q.periodic_mask[j]]
    out = []
    for size in range(1, len(free) + 1):
        for S in itertools.combinations(free, size):
            for lead in S:
                for signs in itertools.product((-1, 1), repeat=size):
                    out.append(Region(S, lead, signs))
    return out


_T = sp.Symbol("t_inv", positive=True)


def _negative_t_power(expr) -> bool:
    """True if some term of the expanded expression has t to a negative power outside
    function arguments (the rewrite is then not finite at t = 0)."""
    for term in sp.Add.make_args(expr):
        for factor in sp.Mul.make_args(term):
            if factor.is_Pow and factor.base == _T and factor.exp.is_negative:
                return True
            if factor.is_Pow and factor.exp.is_negative and factor.base.has(_T):
                return True
            if factor.is_Pow and not factor.exp.is_Integer and factor.base.has(_T):
                return True
    return False


def _expand(expr):
    """Products and powers multiplied out outside function arguments only: exp(−(s − 2)²)
    stays whole, since exp(−s²)·exp(4s) would be 0·∞ far out."""
    functions = {f: sp.Dummy("f") for f in expr.atoms(sp.Function)}
    expanded = sp.expand(expr.xreplace(functions), power_exp=False, power_base=False, log=False)
    return expanded.xreplace({d: f for f, d in functions.items()})


def _regular(expr, k):
    """tᵏ·expr rewritten without negative powers of t, or None."""
    scaled = _expand(_T ** k * expr)
    if not _negative_t_power(scaled):
        return scaled
    rule = lambda e: e.is_Pow and isinstance(e.base, sp.sin) and e.exp.is_Integer and e.exp >= 2
    scaled = _expand(scaled.replace(rule, lambda e: (1 - sp.cos(e.base.args[0]) ** 2) ** (e.exp // 2)
                                    * sp.sin(e.base.args[0]) ** (e.exp % 2)))
    return None if _negative_t_power(scaled) else scaled


@dataclasses.dataclass
class Compactified:
    """tᵏ·E for one set S, in the symbols w_j = t(z_j − c_j) (j ∈ S), t and the other z_j."""

    k: int
    expr: object           # Piecewise-free parts rewritten; conditions still in z
    w: dict                # j -> w_j symbol


def compactify(expr, q, S, k_max=4, parameters=None):
    """The smallest k ≤ k_max with tᵏ·E finite at t = 0 on region set S, per Piecewise branch
    (a branch that cannot be made finite is kept as it is: its enclosure is then wide, which is
    sound). Returns a :class:`Compactified` or None when even the branch-free part fails."""
    lo, hi = (np.asarray(b, float) for b in q.search_box)
    centre = (lo + hi) / 2
    coords = q.coordinates
    w = {j: sp.Dummy(f"w{j}", real=True) for j in S}
    into = {coords[j]: sp.Float(centre[j]) + w[j] / _T for j in S}
    expr = sp.sympify(expr).subs(parameters if parameters is not None else q.parameters)
    expr = sp.piecewise_fold(expr)
    branches = expr.args if isinstance(expr, sp.Piecewise) else ((expr, sp.true),)
    default = branches[-1][0].xreplace(into)
    for k in range(k_max + 1):
        if _regular(default, k) is None:
            continue
        pieces = []
        for branch, cond in branches:
            moved = branch.xreplace(into)
            regular = _regular(moved, k)
            pieces.append((regular if regular is not None else _T ** k * moved, cond))
        return Compactified(k, pieces[0][0] if len(pieces) == 1 else sp.Piecewise(*pieces), w)
    return None


class _RegionForm:
    """A compactified expression as an interval form over one region's box (mpmath.iv)."""

    def __init__(self, q, comp: Compactified, region: Region):
        lo, hi = (np.asarray(b, float) for b in q.search_box)
        self.centre, self.half = (lo + hi) / 2, (hi - lo) / 2
        self.region, self.q = region, q
        coords = q.coordinates
        sign = dict(zip(region.outside, region.signs))
        v = {j: sp.Dummy(f"v{j}", real=True) for j in region.outside if j != region.lead}
        slots = [(_T if j == region.lead else v[j] if j in v else coords[j]) for j in range(len(coords))]
        self.slots = slots
        w_of = {comp.w[region.lead]: sign[region.lead]}
        z_of = {coords[region.lead]: sp.Float(self.centre[region.lead]) + sign[region.lead] / _T}
        for j, vj in v.items():
            wj = sp.Float(self.half[j])
            w_of[comp.w[j]] = sign[j] * (_T * wj + vj * (1 - _T * wj))
            z_of[coords[j]] = sp.Float(self.centre[j]) + sign[j] * (wj + vj * (1 / _T - wj))
        expr = comp.expr.xreplace(w_of)
        # conditions are in the original coordinates: rewrite them through z_of
        expr = expr.replace(lambda e: isinstance(e, sp.Piecewise),
                            lambda e: sp.Piecewise(*[(b, c.xreplace(z_of)) for b, c in e.args]))
        self.form = IntervalForm([expr], slots, {}, MPMATH_IV)
        self.constraints = IntervalForm([sp.sympify(h).subs(q.parameters).xreplace(z_of)
                                         for h in list(q.domain) + list(q.manifold)], slots, {},
                                        MPMATH_IV)

    @cached_property
    def box(self):
        """The region's box in (t, v, z): t ∈ [0, 1/max w_S], v ∈ [0, 1], z in the search box."""
        lo, hi = (np.array(b, float) for b in self.q.search_box)
        for j in self.region.outside:
            if j == self.region.lead:
                lo[j], hi[j] = 0.0, 1.0 / max(self.half[list(self.region.outside)])
            else:
                lo[j], hi[j] = 0.0, 1.0
        return lo, hi

    def points(self, Y):
        """Region coordinates (t, v, z) back to z (t > 0)."""
        Y = np.atleast_2d(Y)
        Z = Y.copy()
        sign = dict(zip(self.region.outside, self.region.signs))
        with np.errstate(all="ignore"):
            t = Y[:, self.region.lead]
            Z[:, self.region.lead] = self.centre[self.region.lead] + sign[self.region.lead] / t
            for j in self.region.outside:
                if j != self.region.lead:
                    Z[:, j] = self.centre[j] + sign[j] * (self.half[j] + Y[:, j] * (1 / t - self.half[j]))
        return Z

    def where(self, box):
        q = self.q
        if not q.domain and not q.manifold:
            return "in"
        ev = MPMATH_IV
        values = self.constraints(box)
        k = len(q.domain)
        state = "in"
        for index, value in enumerate(values):
            lo, hi = ev.lower(value), ev.upper(value)
            if index < k:
                if hi < 0:
                    return "out"
                if not lo >= 0:
                    state = "partial"
            else:
                if lo > 0 or hi < 0:
                    return "out"
                state = "partial"
        return state


@dataclasses.dataclass
class ExteriorResult:
    """What the exterior argument established, region by region."""

    status: str                    # proved / refuted / undecided / not compactifiable
    k: dict = dataclasses.field(default_factory=dict)
    proved_regions: int = 0
    regions: int = 0
    undecided: list = dataclasses.field(default_factory=list)   # region descriptions
    witness: np.ndarray | None = None
    lower_bound: float = np.inf     # min over regions of the lower bound of tᵏ·E (positivity)
    boxes: int = 0
    seconds: float = 0.0

    def summary(self) -> dict:
        return {"status": self.status, "scaling_powers": self.k, "regions": self.regions,
                "regions_proved": self.proved_regions, "undecided_regions": self.undecided[:10],
                "boxes_evaluated": self.boxes, "seconds": round(self.seconds, 3),
                "evaluator": MPMATH_IV.name,
                "method": "compactification z_S = c_S + w/t of each region outside the search box"}


def _branch_and_bound(test, lo, hi, budget, deadline):
    """Split boxes until ``test(lo, hi)`` says "done" for each, best first by the key it
    returns, or the budget ends. ``test`` returns ("done" | "split" | witness point, key).
    Returns (complete, boxes, witness-or-None)."""
    scale = np.where(hi > lo, hi - lo, 1.0)
    heap, counter, boxes, complete = [(-np.inf, 0, lo, hi, 0)], 1, 0, True
    while heap:
        if boxes >= budget.max_boxes or time.perf_counter() > deadline:
            return False, boxes, None
        _, _, a, b, depth = heapq.heappop(heap)
        boxes += 1
        verdict, key = test(a, b)
        if isinstance(verdict, np.ndarray):
            return False, boxes, verdict
        if verdict == "done":
            continue
        if depth >= budget.max_depth * len(a):
            complete = False  # left undecided; keep looking for a witness elsewhere
            continue
        k = int(np.argmax((b - a) / scale))
        mid = 0.5 * (a[k] + b[k])
        left_hi, right_lo = b.copy(), a.copy()
        left_hi[k], right_lo[k] = mid, mid
        key = key if np.isfinite(key) else -np.inf
        heapq.heappush(heap, (key, counter, a, left_hi, depth + 1))
        heapq.heappush(heap, (key, counter + 1, right_lo, b, depth + 1))
        counter += 2
    return complete, boxes, None


def exterior_positive(q, expr, margin, budget=PavingBudget(), k_min=1):
    """Prove tᵏ·E > 0 on every region outside the search box (so E > 0 there, and E ≥ α·tᵏ⁻¹
    … grows like ‖z‖ᵏ when k ≥ 1), or find a far point where the float ``margin`` ≤ 0.

    ``k_min`` = 1 asks for growth (C1); 0 for positivity alone."""
    start = time.perf_counter()
    deadline = start + budget.seconds
    result = ExteriorResult("undecided")
    per_set = {}
    all_regions = regions(q)
    for region in all_regions:
        result.regions += 1
        if region.outside not in per_set:
            per_set[region.outside] = compactify(expr, q, region.outside)
        comp = per_set[region.outside]
        names = [str(c) for c in q.coordinates]
        if comp is None or comp.k < k_min:
            result.undecided.append(region.describe(names) + (": not compactifiable" if comp is None
                                                              else f": no growth (k = {comp.k})"))
            continue
        result.k[",".join(names[j] for j in region.outside)] = comp.k
        form = _RegionForm(q, comp, region)
        lowest = [np.inf]

        def test(a, b, form=form, lowest=lowest):
            box = MPMATH_IV.box(a, b)
            if form.where(box) == "out":
                return "done", 0.0
            low = MPMATH_IV.lower(form.form(box)[0])
            if low > 0:
                lowest[0] = min(lowest[0], low)
                return "done", low
            mid = (a + b) / 2
            z = form.points(mid)
            if mid[region.lead] > 0 and q.compiled().in_domain(z)[0]:
                with np.errstate(all="ignore"):
                    value = float(margin(z)[0])
                if np.isfinite(value) and value <= 0:
                    return z[0], low
            return "split", low

        lo, hi = form.box
        share = start + (deadline - start) * result.regions / len(all_regions)
        complete, boxes, witness = _branch_and_bound(test, lo, hi, budget, share)
        result.boxes += boxes
        if witness is not None:
            result.status, result.witness = "refuted", witness
            break
        if complete:
            result.proved_regions += 1
            result.lower_bound = min(result.lower_bound, lowest[0])
        else:
            result.undecided.append(region.describe(names))
    if result.status != "refuted":
        result.status = "proved" if result.proved_regions == result.regions else "undecided"
    result.seconds = time.perf_counter() - start
    return result


def exterior_nonzero(q, exprs, budget=PavingBudget(), coordinates=None):
    """Prove that on every region outside the search box some expression of ``exprs`` is
    non-zero: on each box some t^{k_i}·E_i has an enclosure without 0. With ``coordinates``
    (expressions that depend on those coordinates only, e.g. h(x)), the regions are those where
    only they leave the box: the statement is then "E ≠ 0 wherever these coordinates do"."""
    start = time.perf_counter()
    deadline = start + budget.seconds
    result = ExteriorResult("undecided")
    names = [str(c) for c in q.coordinates]
    wanted = None if coordinates is None else {q.coordinates.index(c) for c in coordinates}
    if wanted is not None and any(sp.sympify(e).free_symbols & (set(q.coordinates) - set(coordinates))
                                  for e in exprs):
        wanted = None
    all_regions = [r for r in regions(q) if wanted is None or set(r.outside) <= wanted]
    per_set = {}
    for region in all_regions:
        result.regions += 1
        if region.outside not in per_set:
            comps = [compactify(e, q, region.outside) for e in exprs]
            per_set[region.outside] = None if any(c is None for c in comps) else comps
        comps = per_set[region.outside]
        if comps is None:
            result.undecided.append(region.describe(names) + ": not compactifiable")
            continue
        forms = [_RegionForm(q, c, region) for c in comps]

        def test(a, b, forms=forms):
            box = MPMATH_IV.box(a, b)
            if forms[0].where(box) == "out":
                return "done", 0.0
            for form in forms:
                value = form.form(box)[0]
                low, high = MPMATH_IV.lower(value), MPMATH_IV.upper(value)
                if low > 0 or high < 0:
                    return "done", 0.0
            return "split", -float(np.prod(b - a))

        lo, hi = forms[0].box
        share = start + (deadline - start) * result.regions / len(all_regions)
        complete, boxes, _ = _branch_and_bound(test, lo, hi, budget, share)
        result.boxes += boxes
        if complete:
            result.proved_regions += 1
        else:
            result.undecided.append(region.describe(names))
    result.status = "proved" if result.proved_regions == result.regions else "undecided"
    result.seconds = time.perf_counter() - start
    return result


def exterior_zero_free(q, budget=PavingBudget()):
    """Prove F ≠ 0 on every region outside the search box (no critical point out there)."""
    return exterior_nonzero(q, list(q.closed_loop), budget)
