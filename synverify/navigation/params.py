"""Parameter sets of the navigation instance (paper §IV) and their TOML files.

Keys mirror the paper: obstacle ``p_o, r_o``; barrier ``ε, r_s, ϱ`` (`eqn:Phi_def`);
destination ``p_d``; hybrid ``Θ, γ_θ, k_p, k_θ, δ`` (Prop. 3); smooth ``γ_s, k_η, δ_s``
(Prop. 4); optional backstepping ``γ_b, k_b, δ_b`` (Prop. 2).
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from importlib import resources
from pathlib import Path

from ..errors import ParameterError

__all__ = ["NavigationParameters", "load_parameters", "parse_parameters", "preset", "PRESETS"]

PRESETS = ("paper", "fig2")


@dataclasses.dataclass(frozen=True)
class NavigationParameters:
    """A validated parameter set; every standing assumption of §IV holds."""

    obstacle_center: tuple[float, float]
    obstacle_radius: float
    epsilon: float
    r_s: float
    rho: float
    destination: tuple[float, float]
    theta_set: tuple[float, ...]
    gamma_theta: float
    k_p: float
    k_theta: float
    delta: float
    gamma_s: float
    k_eta: float
    delta_s: float
    gamma_b: float | None = None
    k_b: float | None = None
    delta_b: float | None = None

    @property
    def r_d(self) -> float:
        """Distance d_o(p_d) from the destination to the obstacle."""
        return math.dist(self.destination, self.obstacle_center) - self.obstacle_radius

    @property
    def has_backstepping(self) -> bool:
        return self.gamma_b is not None

    def to_toml_dict(self) -> dict:
        """The nested dict of the TOML format (DESIGN.md), for certificates and round trips."""
        out = {
            "obstacle": {"center": list(self.obstacle_center), "radius": self.obstacle_radius},
            "barrier": {"epsilon": self.epsilon, "r_s": self.r_s, "rho": self.rho},
            "target": {"destination": list(self.destination)},
            "hybrid": {"theta_set": list(self.theta_set), "gamma_theta": self.gamma_theta,
                       "k_p": self.k_p, "k_theta": self.k_theta, "delta": self.delta},
            "smooth": {"gamma_s": self.gamma_s, "k_eta": self.k_eta, "delta_s": self.delta_s},
        }
        if self.has_backstepping:
            out["backstepping"] = {"gamma_b": self.gamma_b, "k_b": self.k_b, "delta_b": self.delta_b}
        return out

    def replace(self, **changes) -> "NavigationParameters":
        """A copy with some fields changed, validated again."""
        return parse_parameters(dataclasses.replace(self, **changes).to_toml_dict())


def _number(table, section, key, *, positive=False):
    name = f"{section}.{key}"
    if key not in table:
        raise ParameterError(name, "missing key; add it to the parameter file")
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(name, "must be a number", value)
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(name, "must be finite", value)
    if positive and value <= 0:
        raise ParameterError(name, "must be > 0", value)
    return value


def _vector(table, section, key, length=None):
    name = f"{section}.{key}"
    if key not in table:
        raise ParameterError(name, "missing key; add it to the parameter file")
    value = table[key]
    if not isinstance(value, list):
        raise ParameterError(name, "must be an array of numbers", value)
    if length is not None and len(value) != length:
        raise ParameterError(name, f"must have exactly {length} entries", value)
    return tuple(_number({key: v}, section, key) for v in value)


def _section(data, section, required=True):
    if section not in data:
        if required:
            raise ParameterError(section, "missing section; add a [" + section + "] table")
        return None
    table = data[section]
    if not isinstance(table, dict):
        raise ParameterError(section, "must be a table", table)
    return table


def parse_parameters(data: dict) -> NavigationParameters:
    """Validate a nested dict (the parsed TOML) into :class:`NavigationParameters`.

    Raises
    ------
    ParameterError
        On a missing or ill-typed key, a non-finite number, or a broken standing
        assumption of §IV: r_o, ε, ϱ, gains > 0; r_s ∈ (ε, r_d); p_d in 𝒳_p; Θ non-empty.
        A Θ or γ_θ outside Lemma 3's *sufficient* ranges is not an error.
    """
    if not isinstance(data, dict):
        raise ParameterError("<file>", "must be a TOML table of sections", data)
    known = {"obstacle", "barrier", "target", "hybrid", "smooth", "backstepping"}
    for section in data:
        if section not in known:
            raise ParameterError(section or "<empty name>",
                                 f"unknown section; expected one of {sorted(known)}")
    obstacle, barrier = _section(data, "obstacle"), _section(data, "barrier")
    target, hybrid, smooth = _section(data, "target"), _section(data, "hybrid"), _section(data, "smooth")
    back = _section(data, "backstepping", required=False)

    theta_set = _vector(hybrid, "hybrid", "theta_set")
    if not theta_set:
        raise ParameterError("hybrid.theta_set", "must be a non-empty array (Θ is a finite non-empty set)")
    if len(set(theta_set)) != len(theta_set):
        raise ParameterError("hybrid.theta_set", "must not repeat a value", list(theta_set))
    params = dict(
        obstacle_center=_vector(obstacle, "obstacle", "center", 2),
        obstacle_radius=_number(obstacle, "obstacle", "radius", positive=True),
        epsilon=_number(barrier, "barrier", "epsilon", positive=True),
        r_s=_number(barrier, "barrier", "r_s", positive=True),
        rho=_number(barrier, "barrier", "rho", positive=True),
        destination=_vector(target, "target", "destination", 2),
        theta_set=theta_set,
        gamma_theta=_number(hybrid, "hybrid", "gamma_theta", positive=True),
        k_p=_number(hybrid, "hybrid", "k_p", positive=True),
        k_theta=_number(hybrid, "hybrid", "k_theta", positive=True),
        delta=_number(hybrid, "hybrid", "delta", positive=True),
        gamma_s=_number(smooth, "smooth", "gamma_s", positive=True),
        k_eta=_number(smooth, "smooth", "k_eta", positive=True),
        delta_s=_number(smooth, "smooth", "delta_s", positive=True),
    )
    if back is not None:
        params.update(gamma_b=_number(back, "backstepping", "gamma_b", positive=True),
                      k_b=_number(back, "backstepping", "k_b", positive=True),
                      delta_b=_number(back, "backstepping", "delta_b", positive=True))
    for section, table, keys in (("obstacle", obstacle, {"center", "radius"}),
                                 ("barrier", barrier, {"epsilon", "r_s", "rho"}),
                                 ("target", target, {"destination"}),
                                 ("hybrid", hybrid, {"theta_set", "gamma_theta", "k_p", "k_theta", "delta"}),
                                 ("smooth", smooth, {"gamma_s", "k_eta", "delta_s"}),
                                 ("backstepping", back or {}, {"gamma_b", "k_b", "delta_b"})):
        for key in table:
            if key not in keys:
                raise ParameterError(f"{section}.{key or '<empty name>'}",
                                     f"unknown key; expected one of {sorted(keys)}")
    result = NavigationParameters(**params)
    r_bar = result.obstacle_radius + result.epsilon
    if math.dist(result.destination, result.obstacle_center) < r_bar:
        raise ParameterError("target.destination",
                             f"p_d must lie in the free space 𝒳_p: ‖p_d − p_o‖ ≥ r_o + ε = {r_bar:g}",
                             list(result.destination))
    if not result.epsilon < result.r_s < result.r_d:
        raise ParameterError("barrier.r_s",
                             f"must lie in (ε, r_d) = ({result.epsilon:g}, {result.r_d:g}), "
                             "r_d = d_o(p_d) being the destination's distance to the obstacle",
                             result.r_s)
    return result


def load_parameters(path) -> NavigationParameters:
    """Read and validate a TOML parameter file (format of DESIGN.md)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ParameterError(str(path), f"cannot read the parameter file: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise ParameterError(str(path), "is not UTF-8 text; a parameter file is TOML") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(str(path), f"is not valid TOML: {exc}") from None
    return parse_parameters(data)


def preset(name: str) -> NavigationParameters:
    """A built-in parameter set: ``paper`` (§IV-C) or ``fig2`` (Fig. 2's navigation function)."""
    if name not in PRESETS:
        raise ParameterError("--preset", f"unknown preset; choose one of {', '.join(PRESETS)}", name)
    text = resources.files("synverify").joinpath("presets").joinpath(f"{name}.toml").read_text(encoding="utf-8")
    return parse_parameters(tomllib.loads(text))
