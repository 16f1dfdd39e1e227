"""A design frozen for simulation: what ``synverify simulate`` reads of its quadruples, as plain
data that the persistent cache keeps and that is restored without sympy.

:func:`freeze` records a quadruple's names and numbers (n, r, Θ, δ, 𝒜, its base's) and the
generated code of the functions a simulation evaluates (:data:`~synverify.model.generated.
SIMULATION_FUNCTIONS`), as :func:`~synverify.model.compiled.generated_entry` gives it, with the
parameter values it is called with. :func:`thaw` makes a :class:`FrozenQuadruple` of that data:
its evaluators run that very code, so a simulation of a frozen design is bit for bit one of the
design it was frozen from. :func:`synverify.registry.simulation_design` keys and stores them.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from functools import cached_property

import numpy as np

from ..errors import ParameterError
from .generated import SIMULATION_FUNCTIONS, Evaluators, _sha256, from_source

__all__ = ["FrozenQuadruple", "FrozenDesign", "freeze", "thaw"]


def freeze(q, names=()) -> dict | None:
    """The data of quadruple ``q`` with the generated code of ``names`` (JSON-able); None if some
    of that code needs lambdify's namespace to run (then it cannot be frozen)."""
    from .compiled import generated_entry

    functions = {}
    for name in names:
        made = q.compiled().generated(name)
        if made is not None:
            entry = generated_entry(made[0], SIMULATION_FUNCTIONS[name])
            if entry is None:
                return None
            made = {**entry, "values": list(made[1])}
        functions[name] = made
    base = None if q.base is None else freeze(q.base)
    return {"name": q.name, "coordinates": [str(c) for c in q.coordinates], "n": q.n, "r": q.r,
            "Theta": np.asarray(q.Theta, dtype=float).tolist(), "delta": float(q.delta),
            "desired": np.asarray(q.desired, dtype=float).tolist(), "domain": [str(h) for h in q.domain],
            "manifold": [str(e) for e in q.manifold], "periodic": [str(c) for c in q.periodic],
            "base": base, "functions": functions}


def thaw(data: dict) -> "FrozenQuadruple":
    """The :class:`FrozenQuadruple` of :func:`freeze`'s data, its code executed now."""
    functions = {}
    for name, entry in data["functions"].items():
        functions[name] = None if entry is None else (
            from_source(entry, f"<synverify-frozen-{_sha256(entry['source'])[:16]}>", {}), tuple(entry["values"]))
    return FrozenQuadruple(
        name=data["name"], coordinates=tuple(data["coordinates"]), n=data["n"], r=data["r"],
        Theta=tuple(map(tuple, data["Theta"])), delta=data["delta"], desired=tuple(map(tuple, data["desired"])),
        domain=tuple(data["domain"]), manifold=tuple(data["manifold"]), periodic=tuple(data["periodic"]),
        base=None if data["base"] is None else thaw(data["base"]), functions=functions)


@dataclasses.dataclass(frozen=True, eq=False)
class FrozenQuadruple:
    """What a simulation reads of a :class:`~synverify.model.quadruple.Quadruple`: coordinate
    names, n, r, Θ, δ, 𝒜, the constraints h and e as text (the evaluators read their count), the
    periodic coordinates' names, the base, and ``functions``: {name: (raw, values) or None}."""

    name: str
    coordinates: tuple
    n: int
    r: int
    Theta: tuple
    delta: float
    desired: tuple
    domain: tuple
    manifold: tuple
    periodic: tuple
    base: "FrozenQuadruple | None"
    functions: Mapping

    @property
    def periodic_mask(self) -> np.ndarray:
        """True for the coordinates of (x, θ) declared periodic."""
        return np.array([c in set(self.periodic) for c in self.coordinates], dtype=bool)

    @cached_property
    def _evaluators(self):
        return FrozenEvaluators(self)

    def compiled(self) -> "FrozenEvaluators":
        return self._evaluators

    def lift_points(self, Z):
        """Base points (N, n₀ + r) in this quadruple's coordinates (identity without a base)."""
        return self.compiled().lift_points(Z)

    def __repr__(self):
        return f"FrozenQuadruple({self.name!r}, n={self.n}, r={self.r}, |Θ|={len(self.Theta)}, δ={self.delta:g})"


class FrozenEvaluators(Evaluators):
    """The evaluators of a :class:`FrozenQuadruple`: its frozen code."""

    def _generate(self, name):
        if name not in self.q.functions:
            raise LookupError(f"{name} of {self.q.name} was not frozen")
        return self.q.functions[name]


class FrozenDesign:
    """A design restored for simulation: its quadruples ({name: FrozenQuadruple}, the names it
    defines; those the run does not simulate without functions), its ``spec`` and ``parameters``,
    and ``facts``: values its own code computed for the run when it was frozen."""

    def __init__(self, name: str, spec: dict, parameters: dict, quadruples: dict, facts: dict):
        self.name, self.spec, self.parameters = name, spec, parameters
        self.quadruples, self.facts = quadruples, facts

    @classmethod
    def from_data(cls, data: dict, parameters: dict) -> "FrozenDesign":
        return cls(data["name"], data["spec"], parameters,
                   {name: thaw(q) for name, q in data["quadruples"].items()}, data["facts"])

    @property
    def controllers(self) -> tuple:
        return tuple(self.quadruples)

    @property
    def hybrid(self):
        return self.quadruples["hybrid"]

    def quadruple(self, name: str):
        if name not in self.quadruples:
            raise ParameterError(name, f"missing section: the {name} controller needs a [{name}] "
                                 "table in the design file")
        return self.quadruples[name]

    def __repr__(self):
        return f"FrozenDesign({self.name!r}, {', '.join(self.controllers)})"
