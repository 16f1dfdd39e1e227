"""hypothesis as a search backend: ``target()`` steers generation toward the worst margin
(hypothesis is imported when a search runs, not with the module)."""

from __future__ import annotations

import numpy as np

__all__ = ["hypothesis_minimum", "box_points"]


def box_points(lower, upper):
    """Strategy of points (numpy arrays) in the box [lower, upper]."""
    from hypothesis import strategies as st

    return st.tuples(*[st.floats(float(a), float(b), allow_nan=False, allow_infinity=False)
                       for a, b in zip(lower, upper)]).map(np.array)


def hypothesis_minimum(margin, cq, examples, seed, label, box=None, keep=None):
    """Smallest ``margin(Z) -> (N,)`` seen over ``examples`` hypothesis points of 𝒳 in the box.

    Returns (best point or None, best value, number of valid examples).
    """
    from hypothesis import HealthCheck, Phase, assume, given, seed as hseed, settings, target

    lo, hi = box if box is not None else cq.q.search_box
    record = {"z": None, "v": np.inf, "count": 0}

    @hseed(seed)
    @settings(max_examples=examples, database=None, deadline=None, phases=[Phase.generate, Phase.target],
              suppress_health_check=list(HealthCheck))
    @given(box_points(lo, hi))
    def search(z):
        z = cq.project(z[None])[0]
        assume(cq.in_domain(z[None])[0] and (keep is None or keep(z[None])[0]))
        value = float(margin(z[None])[0])
        assume(np.isfinite(value))
        record["count"] += 1
        target(-value, label=label)
        if value < record["v"]:
            record["z"], record["v"] = z, value

    search()
    return record["z"], record["v"], record["count"]
