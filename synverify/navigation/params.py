"""Parameter sets of the navigation instance (paper §IV) and their TOML files.

Keys mirror the paper: obstacle ``p_o, r_o``; barrier ``ε, r_s, ϱ`` (`eqn:Phi_def`);
destination ``p_d``; hybrid ``Θ, γ_θ, k_p, k_θ, δ`` (Prop. 3); optional smooth ``γ_s, k_η, δ_s``
(Prop. 4); optional backstepping ``γ_b, k_b, δ_b`` (Prop. 2, applied to the smooth quadruple,
so it needs ``[smooth]``). The file format is described in ``docs/format.md``.

Every number must be finite and at most :data:`MAX_MAGNITUDE` (10¹²) in magnitude: the design's
arithmetic squares distances and multiplies them by gains, and a search box or a sample drawn
from values near the float range overflows. Every gain, radius, margin and hysteresis is > 0.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from importlib import resources

from ..errors import ParameterError
from ..tomlfile import MAX_FILE_BYTES, parse_toml, read_toml

__all__ = ["NavigationParameters", "load_parameters", "parse_parameters", "parse_toml", "preset",
           "is_paper_geometry", "PRESETS", "SECTIONS", "MAX_MAGNITUDE", "MAX_FILE_BYTES"]

PRESETS = ("paper", "fig2")

MAX_MAGNITUDE = 1e12
"""Largest magnitude accepted for any number of a parameter file (lengths, angles, gains, δ)."""

SECTIONS = {
    "obstacle": ("center", "radius"),
    "barrier": ("epsilon", "r_s", "rho"),
    "target": ("destination",),
    "hybrid": ("theta_set", "gamma_theta", "k_p", "k_theta", "delta"),
    "smooth": ("gamma_s", "k_eta", "delta_s"),
    "backstepping": ("gamma_b", "k_b", "delta_b"),
}
"""The sections of a parameter file and their keys, in file order."""

OPTIONAL_SECTIONS = ("smooth", "backstepping")


@dataclasses.dataclass(frozen=True)
class NavigationParameters:
    """A validated parameter set; every standing assumption of §IV holds.

    The smooth (Prop. 4) and backstepping (Prop. 2) gains are ``None`` when the file has no
    ``[smooth]`` or ``[backstepping]`` section; a backstepping section implies a smooth one.
    """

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
    gamma_s: float | None = None
    k_eta: float | None = None
    delta_s: float | None = None
    gamma_b: float | None = None
    k_b: float | None = None
    delta_b: float | None = None

    @property
    def r_d(self) -> float:
        """Distance d_o(p_d) from the destination to the obstacle."""
        return math.dist(self.destination, self.obstacle_center) - self.obstacle_radius

    @property
    def has_smooth(self) -> bool:
        """Whether the set has a ``[smooth]`` section (Prop. 4's γ_s, k_η, δ_s)."""
        return self.gamma_s is not None

    @property
    def has_backstepping(self) -> bool:
        """Whether the set has a ``[backstepping]`` section (Prop. 2's γ_b, k_b, δ_b)."""
        return self.gamma_b is not None

    def has_section(self, section: str) -> bool:
        """Whether ``section`` (a key of :data:`SECTIONS`) is present."""
        if section not in SECTIONS:
            raise ParameterError("section", f"unknown section; expected one of {', '.join(SECTIONS)}",
                                 section)
        return {"smooth": self.has_smooth, "backstepping": self.has_backstepping}.get(section, True)

    def to_toml_dict(self) -> dict:
        """The nested dict of the TOML format (``docs/format.md``), for certificates and round
        trips; absent optional sections are left out."""
        out = {
            "obstacle": {"center": list(self.obstacle_center), "radius": self.obstacle_radius},
            "barrier": {"epsilon": self.epsilon, "r_s": self.r_s, "rho": self.rho},
            "target": {"destination": list(self.destination)},
            "hybrid": {"theta_set": list(self.theta_set), "gamma_theta": self.gamma_theta,
                       "k_p": self.k_p, "k_theta": self.k_theta, "delta": self.delta},
        }
        if self.has_smooth:
            out["smooth"] = {"gamma_s": self.gamma_s, "k_eta": self.k_eta, "delta_s": self.delta_s}
        if self.has_backstepping:
            out["backstepping"] = {"gamma_b": self.gamma_b, "k_b": self.k_b, "delta_b": self.delta_b}
        return out

    def replace(self, **changes) -> "NavigationParameters":
        """A copy with some fields changed, validated again."""
        return parse_parameters(dataclasses.replace(self, **changes).to_toml_dict())


def _key_name(key) -> str:
    return str(key) if key != "" else "<empty name>"


def _suggestion(name, choices):
    """'; did you mean X?' for a close match of ``name`` among ``choices``, else ''."""
    match = difflib.get_close_matches(str(name).lower(), list(choices), n=1, cutoff=0.6)
    return f"; did you mean {match[0]}?" if match else ""


def _check_unknown(data):
    """Unknown sections and unknown keys, before anything is reported missing: a misspelled
    key is reported as the typo it is (with the close match), not as the correct key missing."""
    for section in data:
        if section not in SECTIONS:
            raise ParameterError(_key_name(section), "unknown section" + (
                _suggestion(section, SECTIONS) or f"; expected one of {', '.join(SECTIONS)}"))
    for section, keys in SECTIONS.items():
        if section not in data:
            continue
        table = data[section]
        if not isinstance(table, dict):
            raise ParameterError(section, "must be a table of keys", table)
        for key in table:
            if key in keys:
                continue
            home = [s for s, k in SECTIONS.items() if key in k]
            hint = (f"; {key} belongs in [{home[0]}]" if home else
                    _suggestion(key, keys) or f"; expected one of {', '.join(keys)}")
            raise ParameterError(f"{section}.{_key_name(key)}", "unknown key" + hint)


def _check_number(name, value, *, positive=False, entry=False):
    """``value`` as a float, or a ParameterError naming ``name``."""
    subject = "every entry " if entry else ""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(name, f"{subject}must be a number", value)
    if isinstance(value, float) and not math.isfinite(value):
        raise ParameterError(name, f"{subject}must be finite", value)
    if positive and value <= 0:
        raise ParameterError(name, f"{subject}must be > 0", value)
    if abs(value) > MAX_MAGNITUDE:  # exact for ints too: no float(10**400) overflow
        raise ParameterError(name, f"{subject}must be at most 1e12 in magnitude "
                             "(larger values overflow the design's arithmetic)", value)
    return float(value)


def _number(table, section, key, *, positive=False):
    name = f"{section}.{key}"
    if key not in table:
        raise ParameterError(name, "missing key; add it to the parameter file")
    return _check_number(name, table[key], positive=positive)


def _vector(table, section, key, length=None):
    name = f"{section}.{key}"
    if key not in table:
        raise ParameterError(name, "missing key; add it to the parameter file")
    value = table[key]
    if not isinstance(value, list):
        raise ParameterError(name, "must be an array of numbers", value)
    if length is not None and len(value) != length:
        raise ParameterError(name, f"must have exactly {length} entries", value)
    return tuple(_check_number(name, v, entry=True) for v in value)


def parse_parameters(data: dict) -> NavigationParameters:
    """Validate a nested dict (the parsed TOML) into :class:`NavigationParameters`.

    The checks run in this order, so the first message is the most useful one: unknown
    sections and keys (with a close match, if any), sections that are not tables, missing
    sections, then each key in file order (missing, type, finite, sign, magnitude), then the
    standing assumptions.

    Raises
    ------
    ParameterError
        On an unknown, missing or ill-typed key, a non-finite number, a number beyond
        :data:`MAX_MAGNITUDE`, a ``[backstepping]`` section without ``[smooth]``, or a broken
        standing assumption of §IV: r_o, ε, ϱ, gains > 0; r_s ∈ (ε, r_d); p_d in 𝒳_p;
        Θ non-empty without repeats. A Θ or γ_θ outside Lemma 3's *sufficient* ranges is not
        an error.
    """
    if not isinstance(data, dict):
        raise ParameterError("<file>", "must be a TOML table of sections", data)
    _check_unknown(data)
    for section in SECTIONS:
        if section not in data and section not in OPTIONAL_SECTIONS:
            raise ParameterError(section, f"missing section; add a [{section}] table")
    if "backstepping" in data and "smooth" not in data:
        raise ParameterError("backstepping", "needs a [smooth] section (Prop. 2 is applied to the "
                             "smooth quadruple of Prop. 4); add [smooth] or remove [backstepping]")
    obstacle, barrier, target, hybrid = (data[s] for s in ("obstacle", "barrier", "target", "hybrid"))
    params = dict(
        obstacle_center=_vector(obstacle, "obstacle", "center", 2),
        obstacle_radius=_number(obstacle, "obstacle", "radius", positive=True),
        epsilon=_number(barrier, "barrier", "epsilon", positive=True),
        r_s=_number(barrier, "barrier", "r_s", positive=True),
        rho=_number(barrier, "barrier", "rho", positive=True),
        destination=_vector(target, "target", "destination", 2),
        theta_set=_vector(hybrid, "hybrid", "theta_set"),
        gamma_theta=_number(hybrid, "hybrid", "gamma_theta", positive=True),
        k_p=_number(hybrid, "hybrid", "k_p", positive=True),
        k_theta=_number(hybrid, "hybrid", "k_theta", positive=True),
        delta=_number(hybrid, "hybrid", "delta", positive=True),
    )
    if not params["theta_set"]:
        raise ParameterError("hybrid.theta_set", "must be a non-empty array (Θ is a finite non-empty set)")
    if len(set(params["theta_set"])) != len(params["theta_set"]):
        raise ParameterError("hybrid.theta_set", "must not repeat a value", list(params["theta_set"]))
    for section in OPTIONAL_SECTIONS:
        if section in data:
            params.update({key: _number(data[section], section, key, positive=True)
                           for key in SECTIONS[section]})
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
    """Read and validate a TOML parameter file (format of ``docs/format.md``).

    Raises
    ------
    ParameterError
        Naming ``file`` for a path that cannot be read, is not a regular file, is larger than
        :data:`~synverify.tomlfile.MAX_FILE_BYTES`, is not UTF-8 or not TOML; naming the key
        otherwise (see :func:`parse_parameters`).
    """
    data = read_toml(path)
    if data.get("design") == {"name": "navigation"}:
        del data["design"]
    return parse_parameters(data)


def preset(name: str) -> NavigationParameters:
    """A built-in parameter set: ``paper`` (§IV-C) or ``fig2`` (Fig. 2's navigation function)."""
    if not isinstance(name, str) or name not in PRESETS:
        raise ParameterError("preset", f"unknown preset; choose one of {', '.join(PRESETS)}", name)
    text = resources.files("synverify").joinpath("presets").joinpath(f"{name}.toml").read_text(encoding="utf-8")
    return parse_parameters(parse_toml(text))


def is_paper_geometry(params: NavigationParameters) -> bool:
    """Whether ``params`` has the paper's scene (§IV-C: obstacle, margin ε, destination)."""
    paper = preset("paper")
    keys = ("obstacle_center", "obstacle_radius", "epsilon", "destination")
    return all(getattr(params, key) == getattr(paper, key) for key in keys)
