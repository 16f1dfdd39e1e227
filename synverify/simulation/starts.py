"""Initial states for confirming simulations of any quadruple (the kinds docs/checks.md names).

Kinds, interleaved so that a small count still gets one of each: next to every undesired
critical point (where a flow would stall), at such a point with θ ∈ Θ (in the jump set D when
the gap exceeds δ), on ∂𝒳, elsewhere in D, and ordinary points of 𝒳 in the search box. Points
are drawn in the nominal quadruple's coordinates and lifted (η = σ, u = κ̄) for constructions.
"""

from __future__ import annotations

import numpy as np

from ..search.sampling import boundary_points, domain_points

__all__ = ["generic_starts"]


def generic_starts(q, count: int, critical_points, seed: int = 0) -> dict:
    """Up to ``count`` starts {label: full state of q} (deterministic for a given seed)."""
    base = q.base if q.base is not None else q
    cq, bq = q.compiled(), base.compiled()
    rng = np.random.default_rng(seed)
    kinds = []
    for k, z in enumerate(np.atleast_2d(critical_points).reshape(-1, q.n + q.r)):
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
    starts = {}
    for label, z in kinds:
        if cq.in_domain(z[None])[0] and np.all(np.isfinite(cq.V(z[None]))):
            starts[label] = np.asarray(z, float)
        if len(starts) == count:
            break
    return starts
