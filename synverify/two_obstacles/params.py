"""Validation of a ``two-obstacles`` parameter set (keys: see :mod:`synverify.two_obstacles`).

Every rule ends in a one-line :class:`~synverify.errors.ParameterError` naming the dotted key.
Checks run in this order: unknown sections and keys, missing sections, each key (missing, not a
number, not finite, magnitude > 10¹², sign), then the rules across keys (obstacles disjoint,
destination in the free space, ε < r_s < distance of p_d to each obstacle).
"""

from __future__ import annotations

import dataclasses
import difflib
import math

from ..errors import ParameterError

__all__ = ["TwoObstacleParameters", "parse", "SECTIONS", "MAX_MAGNITUDE"]

MAX_MAGNITUDE = 1e12

SECTIONS = {
    "obstacles": ("centers", "radii"),
    "barrier": ("epsilon", "r_s", "rho"),
    "target": ("destination",),
    "hybrid": ("theta_set", "gamma_theta", "k_p", "k_theta", "delta", "transform"),
    "blend": ("inner", "outer"),
}
REQUIRED = ("obstacles", "barrier", "target", "hybrid")
TRANSFORMS = ("blend", "compose")
OPTIONAL = ("smooth", "backstepping")   # validated by synverify.design._with_constructions
IGNORED = ("design",)                   # the registry pops it; tolerated when given the whole file


@dataclasses.dataclass(frozen=True)
class TwoObstacleParameters:
    """A validated parameter set. Per-obstacle tuples are in the order of ``centers``."""

    centers: tuple          # ((x, y), (x, y))
    radii: tuple            # (r₁, r₂)
    epsilon: float
    r_s: float
    rho: tuple              # (ϱ₁, ϱ₂)
    destination: tuple      # p_d
    theta_set: tuple        # ((a, b), …)
    gamma_theta: tuple      # (γ₁, γ₂)
    k_p: float
    k_theta: float
    delta: float
    transform: str = "blend"  # "blend" (weights wᵢ) or "compose" (𝒯 = 𝒯₂∘𝒯₁ everywhere)
    blend: tuple = ()         # (inner, outer) for "blend"

    def distance_to_obstacle(self, point, i) -> float:
        """dᵢ(point) = ‖point − cᵢ‖ − rᵢ."""
        return math.dist(point, self.centers[i]) - self.radii[i]


def _is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _number(key, value, positive):
    if not _is_number(value):
        raise ParameterError(key, "missing or not a number", value)
    try:
        value = float(value)
    except OverflowError:  # a TOML integer beyond the float range
        raise ParameterError(key, f"must be finite and at most {MAX_MAGNITUDE:g} in magnitude",
                             value) from None
    if not math.isfinite(value) or abs(value) > MAX_MAGNITUDE:
        raise ParameterError(key, f"must be finite and at most {MAX_MAGNITUDE:g} in magnitude", value)
    if positive and value <= 0:
        raise ParameterError(key, "must be > 0", value)
    return value


def _vector(key, value, length, positive=False):
    if not isinstance(value, list) or len(value) != length:
        raise ParameterError(key, f"must be an array of exactly {length} numbers", value)
    return tuple(_number(key, v, positive) for v in value)


def _per_obstacle(key, value):
    """A positive number for both obstacles, or an array of one per obstacle."""
    if isinstance(value, list):
        return _vector(key, value, 2, positive=True)
    v = _number(key, value, positive=True)
    return (v, v)


def _tables(parameters):
    if not isinstance(parameters, dict):
        raise ParameterError("file", "must be a TOML table of sections", parameters)
    known = set(SECTIONS) | set(OPTIONAL) | set(IGNORED)
    for section in parameters:
        if section not in known:
            close = difflib.get_close_matches(str(section), sorted(known), n=1)
            hint = f"; did you mean [{close[0]}]?" if close else f"; expected one of {sorted(SECTIONS)}"
            raise ParameterError(str(section), "unknown section" + hint)
    for section, keys in SECTIONS.items():
        table = parameters.get(section)
        if table is None:
            continue
        if not isinstance(table, dict):
            raise ParameterError(section, "must be a table", table)
        for key in table:
            if key not in keys:
                close = difflib.get_close_matches(str(key), keys, n=1)
                owner = [s for s, ks in SECTIONS.items() if key in ks]
                hint = (f"; {key} belongs in [{owner[0]}]" if owner else
                        f"; did you mean {close[0]}?" if close else f"; expected one of {list(keys)}")
                raise ParameterError(f"{section}.{key}", "unknown key" + hint)
    for section in REQUIRED:
        if section not in parameters:
            raise ParameterError(section, f"missing section; add a [{section}] table")
    return {s: parameters.get(s) for s in SECTIONS}


def parse(parameters) -> TwoObstacleParameters:
    """The validated :class:`TwoObstacleParameters` of a parsed parameter file (a dict)."""
    t = _tables(parameters)
    ob, ba, ta, hy = t["obstacles"], t["barrier"], t["target"], t["hybrid"]
    centers = ob.get("centers")
    if not isinstance(centers, list) or len(centers) != 2:
        raise ParameterError("obstacles.centers", "must be an array of exactly 2 points [x, y]", centers)
    centers = tuple(_vector("obstacles.centers", c, 2) for c in centers)
    radii = _vector("obstacles.radii", ob.get("radii"), 2, positive=True)
    epsilon = _number("barrier.epsilon", ba.get("epsilon"), True)
    r_s = _number("barrier.r_s", ba.get("r_s"), True)
    rho = _per_obstacle("barrier.rho", ba.get("rho"))
    destination = _vector("target.destination", ta.get("destination"), 2)
    thetas = hy.get("theta_set")
    if not isinstance(thetas, list) or not thetas:
        raise ParameterError("hybrid.theta_set", "must be a non-empty array of [θ₁, θ₂] pairs (Θ)", thetas)
    theta_set = tuple(_vector("hybrid.theta_set", th, 2) for th in thetas)
    if len(set(theta_set)) != len(theta_set):
        raise ParameterError("hybrid.theta_set", "must not repeat a pair", thetas)
    gamma_theta = _per_obstacle("hybrid.gamma_theta", hy.get("gamma_theta"))
    k_p = _number("hybrid.k_p", hy.get("k_p"), True)
    k_theta = _number("hybrid.k_theta", hy.get("k_theta"), True)
    delta = _number("hybrid.delta", hy.get("delta"), True)
    transform = hy.get("transform", "blend")
    if transform not in TRANSFORMS:
        raise ParameterError("hybrid.transform", f"must be one of {', '.join(map(repr, TRANSFORMS))}",
                             transform)
    blend = ()
    if transform == "blend":
        if t["blend"] is None:
            raise ParameterError("blend", "missing section; transform = 'blend' needs a [blend] table "
                                 "with inner and outer")
        blend = (_number("blend.inner", t["blend"].get("inner"), True),
                 _number("blend.outer", t["blend"].get("outer"), True))
    elif t["blend"] is not None:
        raise ParameterError("blend", "only used with transform = 'blend'; remove the [blend] table")

    gap = math.dist(*centers) - radii[0] - radii[1]
    if gap <= 2 * epsilon:
        raise ParameterError("obstacles.centers", "the obstacles, enlarged by the margin ε, must be "
                             f"disjoint: ‖c₁ − c₂‖ − r₁ − r₂ = {gap:.6g} must exceed 2ε = {2 * epsilon:g}",
                             [list(c) for c in centers])
    d_goal = [math.dist(destination, c) - r for c, r in zip(centers, radii)]
    if min(d_goal) <= epsilon:
        i = d_goal.index(min(d_goal))
        raise ParameterError("target.destination", f"must lie in the free space: its distance to "
                             f"obstacle {i + 1} is {d_goal[i]:.6g}, not above ε = {epsilon:g}",
                             list(destination))
    if not epsilon < r_s < min(d_goal):
        raise ParameterError("barrier.r_s", f"must lie in (ε, r_d) = ({epsilon:g}, {min(d_goal):.6g}), "
                             "r_d being the smallest distance of the destination to an obstacle", r_s)
    if blend:
        if not r_s <= blend[0]:
            raise ParameterError("blend.inner", f"must be at least r_s = {r_s:g} (the barrier acts "
                                 "where the weight is 1)", blend[0])
        if not blend[0] < blend[1]:
            raise ParameterError("blend.outer", f"must exceed blend.inner = {blend[0]:g}", blend[1])
        if not gap >= 2 * blend[1]:
            raise ParameterError("blend.outer", "the weights' supports {dᵢ < outer} must be disjoint: "
                                 f"outer ≤ (‖c₁ − c₂‖ − r₁ − r₂)/2 = {gap / 2:.6g}", blend[1])
    return TwoObstacleParameters(centers, radii, epsilon, r_s, rho, destination, theta_set,
                                 gamma_theta, k_p, k_theta, delta, transform, blend)
