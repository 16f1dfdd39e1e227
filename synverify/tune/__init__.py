"""``synverify tune``: choose γ_θ, Θ (and δ, k_θ, γ_s, δ_s) for the largest certified gap, with
the trade-offs shown (docs/tuning.md).

- :mod:`.space` — what may vary, bounds, objective, constraints (plain data);
- :mod:`.models` — the gap at Ψ_V ∖ 𝒜: a design's closed forms (navigation), or the Ψ machinery;
- :mod:`.lp` — the inner LP over (γ_θ, δ, γ_s, δ_s) for a fixed Θ (cvxpy + Clarabel);
- :mod:`.search` — the outer global search over Θ (scipy's differential evolution);
- :mod:`.tasks` — plain-data tasks for the runner (:mod:`synverify.cluster`), :mod:`.sweep` its bar;
- :mod:`.driver` — one run: search, trade-off family, recommendation; :mod:`.output` — files;
- :mod:`.command` — the command line's side (options in, files and verification out).
"""

__all__ = ["tune", "TuneResult", "search_space", "parse_constraint", "Runner"]


def __getattr__(name):  # lazy: importing the package imports no numpy, scipy, cvxpy or dask
    if name in ("tune", "TuneResult"):
        from . import driver

        return getattr(driver, name)
    if name in ("search_space", "parse_constraint"):
        from . import space

        return getattr(space, name)
    if name == "Runner":
        from ..cluster import Runner

        return Runner
    raise AttributeError(name)
