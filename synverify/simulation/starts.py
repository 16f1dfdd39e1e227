"""Initial states for confirming simulations of any quadruple (the kinds docs/checks.md names).

Kinds, interleaved so that a small count still gets one of each: next to every undesired
critical point (where a flow would stall), at such a point with θ ∈ Θ (in the jump set D when
the gap exceeds δ), on ∂𝒳, elsewhere in D, and ordinary points of 𝒳 in the search box. Points
are drawn in the nominal quadruple's coordinates and lifted (η = σ, u = κ̄) for constructions.

For a count beyond the first round (one of each kind, then up to 256 ordinary points),
`sampled_starts` adds as many as are missing, the four kinds in turn: next to every critical point (at distances
spread over 10⁻⁴ … 10⁻² of its size, in random directions), on every part of ∂𝒳, in D and
ordinary, labelled ``sampled_<kind>_<k>``.
"""

from __future__ import annotations

import numpy as np

from ..search.sampling import boundary_points, domain_points

__all__ = ["generic_starts", "sampled_starts"]


def _admissible(q, kinds, count, starts=None) -> dict:
    """The first ``count`` of ``kinds`` ((label, z) pairs) in 𝒳 with V finite, added to ``starts``."""
    cq = q.compiled()
    starts = {} if starts is None else starts
    for label, z in kinds:
        if len(starts) == count:
            break
        if cq.in_domain(z[None])[0] and np.all(np.isfinite(cq.V(z[None]))):
            starts[label] = np.asarray(z, float)
    return starts


def _near(points, m, rng, spread):
    """``m`` points next to each of ``points``, at log-uniform distances in ``spread`` × their size."""
    near = []
    for z in points:
        step = rng.normal(size=(m, len(z)))
        radius = np.exp(rng.uniform(*np.log(spread), size=(m, 1))) * (1 + np.abs(z).max())
        near.append(z + radius * step / np.linalg.norm(step, axis=1, keepdims=True))
    return near


def generic_starts(q, count: int, critical_points, seed: int = 0) -> dict:
    """Up to ``count`` starts {label: full state of q} (deterministic for a given seed)."""
    base = q.base if q.base is not None else q
    cq, bq = q.compiled(), base.compiled()
    rng = np.random.default_rng(seed)
    critical = np.atleast_2d(critical_points).reshape(-1, q.n + q.r)
    kinds = []
    for k, z in enumerate(critical):
        step = rng.normal(size=len(z))
        kinds.append((f"next_to_critical_point_{k}", z + 1e-3 * (1 + np.abs(z).max()) * step / np.linalg.norm(step)))
    ordinary = domain_points(bq, 256, seed + 3)
    lifted = q.lift_points(ordinary) if len(ordinary) else ordinary
    in_D = lifted[cq.mu(lifted) >= q.delta] if len(lifted) else lifted
    if len(in_D):
        kinds.append(("in_jump_set", in_D[0]))
    for index in range(len(base.domain)):
        B = boundary_points(bq, 64, seed + 5 + index, index)
        if len(B):
            kinds.append((f"on_boundary_{index}", q.lift_points(B[:1])[0]))
    kinds += [(f"ordinary_{k}", z) for k, z in enumerate(lifted[:count])]
    starts = _admissible(q, kinds, count)
    if count > len(kinds):  # more than the first round offers
        starts = _admissible(q, sampled_starts(q, count - len(starts), critical, seed).items(), count, starts)
    return starts


def sampled_starts(q, count: int, critical_points, seed: int = 0) -> dict:
    """``count`` more starts {``sampled_<kind>_<k>``: full state} (fewer when a kind has no
    points): next to each critical point, on each part of ∂𝒳, in D and ordinary, in turn."""
    base = q.base if q.base is not None else q
    cq, bq = q.compiled(), base.compiled()
    rng = np.random.default_rng(seed + 11)
    share = -(-count // 4)  # per kind, rounded up
    critical = np.atleast_2d(critical_points).reshape(-1, q.n + q.r)
    near = np.concatenate(_near(critical, -(-share // max(1, len(critical))), rng, (1e-4, 1e-2))) \
        if len(critical) else np.zeros((0, q.n + q.r))
    boundary = [boundary_points(bq, 4 * share, seed + 13 + index, index) for index in range(len(base.domain))]
    boundary = np.concatenate([B[: -(-share // len(boundary))] for B in boundary]) if boundary else near[:0]
    ordinary = domain_points(bq, 64 * share, seed + 17)
    lifted = q.lift_points(ordinary) if len(ordinary) else near[:0]
    in_D = lifted[cq.mu(lifted) >= q.delta] if len(lifted) else lifted
    groups = [("near_critical_point", near), ("on_boundary", q.lift_points(boundary) if len(boundary) else boundary),
              ("in_jump_set", in_D), ("ordinary", lifted[cq.mu(lifted) < q.delta] if len(lifted) else lifted)]
    kinds = [(f"sampled_{kind}_{k}", points[k]) for k in range(share) for kind, points in groups if k < len(points)]
    return _admissible(q, kinds, count)
