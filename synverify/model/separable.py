"""V as a sum of parts in disjoint coordinates: C1 and C2 decided part by part.

When V = V₁(z₁) + … + V_k(z_k) with the coordinates z = (z₁, …, z_k) split into disjoint
groups, 𝒳 × ℝʳ = Π 𝒳ᵢ (every constraint hⱼ of 𝒳 depends on one group) and 𝒜 = Π 𝒜ᵢ (the
points of 𝒜 are every combination of their projections), then

- C2 holds for V if it holds for every Vᵢ on 𝒳ᵢ w.r.t. 𝒜ᵢ: off 𝒜 some zᵢ ∉ 𝒜ᵢ, so
  Vᵢ(zᵢ) > 0 while every other Vⱼ ≥ 0; on 𝒜 every Vᵢ = 0;
- C1 holds for V if C1 and C2 hold for every Vᵢ: Vⱼ ≥ 0 gives {V ≤ c} ⊂ Π {Vᵢ ≤ c}, a closed
  subset of a product of compact sets.

:func:`separable_parts` finds the finest such split of V as written (its terms grouped by the
coordinates they share; nothing is expanded; constants moved so that each part vanishes on its
𝒜ᵢ when V vanishes on 𝒜) and writes each part as a :class:`Quadruple` of
its own (V, 𝒳, 𝒜, the search box and the periodic coordinates projected; no dynamics: only C1
and C2 are asked of it). A group without a switching coordinate joins the smallest group that
has one (a quadruple needs r ≥ 1).
"""

from __future__ import annotations

import dataclasses
import itertools

import sympy as sp

from .identity import as_written
from .quadruple import Quadruple

__all__ = ["Part", "separable_parts", "flow_parts"]


@dataclasses.dataclass(frozen=True)
class Part:
    """One part Vᵢ(zᵢ) of V: its quadruple and the indices of zᵢ among q's coordinates."""

    quadruple: Quadruple
    indices: tuple

    @property
    def label(self) -> str:
        return ", ".join(map(str, self.quadruple.coordinates))


def _groups(q, linked):
    """The coordinates' indices grouped so that the coordinates of each set in ``linked`` (and
    of every constraint of 𝒳) lie in one group, in the order of q's coordinates."""
    coordinates = q.coordinates
    index = {c: i for i, c in enumerate(coordinates)}
    parent = list(range(len(coordinates)))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for used in list(linked) + [sp.sympify(h).free_symbols for h in q.domain]:
        used = sorted(index[s] for s in used if s in index)
        for a, b in zip(used, used[1:]):
            parent[root(b)] = root(a)
    groups = {}
    for i in range(len(coordinates)):
        groups.setdefault(root(i), []).append(i)
    return [tuple(g) for g in sorted(groups.values())]


def _with_theta(q, groups):
    """The groups with a switching coordinate each: one without joins the smallest that has one."""
    n = q.n
    switching = [g for g in groups if any(i >= n for i in g)]
    for g in groups:
        if not any(i >= n for i in g):
            smallest = min(range(len(switching)), key=lambda k: len(switching[k]))
            switching[smallest] = tuple(sorted(switching[smallest] + g))
    return sorted(switching)


def _product(q, groups):
    """The projections of 𝒜 on each group, if 𝒜 is exactly their product; else None."""
    desired = {tuple(float(v) for v in a) for a in q.desired}
    projections = [sorted({tuple(a[i] for i in g) for a in desired}) for g in groups]
    product = set()
    for pieces in itertools.product(*projections):
        point = [0.0] * len(q.coordinates)
        for g, piece in zip(groups, pieces):
            for i, v in zip(g, piece):
                point[i] = v
        product.add(tuple(point))
    return projections if product == desired else None


def _summands(q, groups, projections):
    """V's terms summed per group, V = Σ Vᵢ exactly: Tᵢ − Tᵢ(aᵢ) for every group but the first
    (aᵢ its first point of 𝒜ᵢ, read as written), the first taking V's constant terms and every
    Tᵢ(aᵢ), so that a V with V = 0 on 𝒜 has parts that vanish on their 𝒜ᵢ (1 − cos x₁ + 1 −
    cos x₂ is written 2 − cos x₁ − cos x₂); None where some Tᵢ(aᵢ) is not finite."""
    coordinates = q.coordinates
    terms = sp.Add.make_args(q.V)
    constant = sp.Add(*[t for t in terms if not t.free_symbols & set(coordinates)])
    sums = [sp.Add(*[t for t in terms if t.free_symbols & {coordinates[i] for i in g}]) for g in groups]
    values = {s: as_written(v) for s, v in q.parameters.items()}
    for k in range(1, len(groups)):
        at = sums[k].xreplace({coordinates[i]: as_written(v) for i, v in zip(groups[k], projections[k][0])})
        if not at.xreplace(values).is_finite:   # Tᵢ undefined at aᵢ (1/x², nan): no split
            return None
        sums[k] -= at
        constant += at
    sums[0] += constant
    return sums


def _part(q, g, V, desired, flow=None):
    """The quadruple of group ``g`` (indices of q's coordinates): V, 𝒜, 𝒳's constraints, the
    search box and the periodic coordinates of the group; the flow rows of ``flow`` (F's rows
    of the group as f and ϖ, no input) or none."""
    coordinates = q.coordinates
    own = {coordinates[i] for i in g}
    x = tuple(coordinates[i] for i in g if i < q.n)
    theta = tuple(coordinates[i] for i in g if i >= q.n)
    f = sp.zeros(len(x), 1) if flow is None else sp.Matrix(len(x), 1, [flow[i] for i in g if i < q.n])
    varpi = sp.zeros(len(theta), 1) if flow is None else sp.Matrix(len(theta), 1, [flow[i] for i in g if i >= q.n])
    lo, hi = q.search_box
    return Part(Quadruple(
        name=f"{q.name}[{', '.join(map(str, x + theta))}]", x=x, theta=theta, f=f, g=sp.zeros(len(x), 1),
        V=V, kappa=sp.zeros(1, 1), varpi=varpi, Theta=(tuple(0.0 for _ in theta),), delta=q.delta,
        desired=tuple(desired), domain=tuple(h for h in q.domain if sp.sympify(h).free_symbols & own),
        parameters=q.parameters, search_box=([lo[i] for i in g], [hi[i] for i in g]),
        periodic=tuple(c for c in q.periodic if c in own)), g)


def separable_parts(q) -> tuple | None:
    """V's parts in disjoint coordinates (at least two), each a :class:`Part`, or None when V
    does not split so (one group, a manifold 𝒳, or 𝒜 not the product of its projections)."""
    if q.manifold:
        return None
    groups = _with_theta(q, _groups(q, [t.free_symbols for t in sp.Add.make_args(q.V)]))
    if len(groups) < 2:
        return None
    projections = _product(q, groups)
    summands = None if projections is None else _summands(q, groups, projections)
    if summands is None:
        return None
    return tuple(_part(q, g, V, desired) for g, desired, V in zip(groups, projections, summands))


def flow_parts(q) -> tuple | None:
    """The closed loop's parts in disjoint coordinates (at least two) for Ψ, or None: F's row of
    each coordinate depends only on its group's coordinates (and every constraint of 𝒳 lies in
    one group), so the zeros of F in a product box are the products of the parts' zeros, a
    product of unique-zero boxes is a unique-zero box, and F ≠ 0 wherever one part's F does not
    vanish. Each part's quadruple carries its rows of F (its V: V's terms in its coordinates
    alone, only for display; 𝒜 projected). None on a manifold."""
    if q.manifold:
        return None
    flow = list(q.closed_loop)
    coordinates = q.coordinates
    groups = _with_theta(q, _groups(q, [sp.sympify(row).free_symbols | {c} for row, c in zip(flow, coordinates)]))
    if len(groups) < 2:
        return None
    terms = sp.Add.make_args(q.V)
    parts = []
    for g in groups:
        own = {coordinates[i] for i in g}
        V = sp.Add(*[t for t in terms if t.free_symbols & own and t.free_symbols & set(coordinates) <= own])
        desired = sorted({tuple(float(a[i]) for i in g) for a in q.desired})
        parts.append(_part(q, g, V, desired, flow))
    return tuple(parts)
