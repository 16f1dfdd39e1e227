"""synverify: check synergistic hybrid feedback designs (Wang & Tayebi, IEEE TAC 2024).

Give it a candidate quadruple (V, κ, ϖ, Θ) — or a parameter set of the paper's navigation
instance — and it certifies or falsifies each condition of Definition 1 and Assumption 1,
says how each verdict was reached, and simulates the hybrid closed loop to confirm.

The names below are the public face of the package. They are loaded on first use (PEP 562), so
``import synverify`` itself stays cheap: it imports neither numpy, sympy, scipy nor matplotlib.

Model (:mod:`synverify.model`)
    :class:`Quadruple`, :class:`Decomposition`, :class:`Dissipation`; the constructions
    :func:`smooth` (Prop. 1) and :func:`backstepping` (Prop. 2).
Designs (:mod:`synverify.design`, :mod:`synverify.registry`)
    :class:`Design`; :func:`load_design` (a design file) and :func:`preset_design` (a preset).
Verification (:mod:`synverify.verify`, :mod:`synverify.checks`, :mod:`synverify.search`)
    :func:`certify` (a design), :func:`verify_quadruple` (one quadruple), :class:`Verdict`,
    :class:`CheckResult`, :class:`Budget` and :func:`budget` (``"quick"``, ``"standard"``,
    ``"thorough"``); :class:`Certificate`, :func:`load_certificate`, :func:`design_of`.
Simulation (:mod:`synverify.simulation`)
    :func:`simulate` (the closed loop of a quadruple), :class:`HybridSystem`,
    :func:`solve_hybrid`, :class:`Priority`, :class:`TerminationCause`.
Navigation instance of §IV (:mod:`synverify.navigation`)
    :func:`load_parameters`, :func:`preset`, :func:`build_design`.
Errors (:mod:`synverify.errors`)
    :class:`SynverifyError` and its subclasses :class:`ParameterError`, :class:`OptionError`,
    :class:`OutputError`, :class:`ModelError`: a user's mistake, never a bug.

Examples
--------
>>> import synverify
>>> q = synverify.build_design(synverify.preset("paper")).hybrid
>>> q
Quadruple('hybrid', n=2, r=1, m=2, |Θ|=1, δ=0.0365)

The documentation is in the repository's ``docs/`` folder (``format.md``, ``verdicts.md``,
``checks.md``, ``simulation.md``, ``architecture.md``, ``designs.md``).
"""

from importlib import import_module as _import_module

__version__ = "0.1.0"

# public name → module that defines it (imported on first access)
_EXPORTS = {
    "Quadruple": "synverify.model.quadruple",
    "Decomposition": "synverify.model.quadruple",
    "Dissipation": "synverify.model.quadruple",
    "smooth": "synverify.model.constructions",
    "backstepping": "synverify.model.constructions",
    "verify_quadruple": "synverify.verify",
    "certify": "synverify.verify",
    "Certificate": "synverify.certificate",
    "load_certificate": "synverify.certificate",
    "design_of": "synverify.certificate",
    "Design": "synverify.design",
    "load_design": "synverify.registry",
    "preset_design": "synverify.registry",
    "Verdict": "synverify.checks.result",
    "CheckResult": "synverify.checks.result",
    "Budget": "synverify.search.budget",
    "budget": "synverify.search.budget",
    "simulate": "synverify.simulation.closed_loop",
    "HybridSystem": "synverify.simulation.hybrid",
    "solve_hybrid": "synverify.simulation.hybrid",
    "Priority": "synverify.simulation.hybrid",
    "TerminationCause": "synverify.simulation.arcs",
    "load_parameters": "synverify.navigation.params",
    "preset": "synverify.navigation.params",
    "build_design": "synverify.navigation.design",
    "SynverifyError": "synverify.errors",
    "ParameterError": "synverify.errors",
    "ModelError": "synverify.errors",
    "OptionError": "synverify.errors",
    "OutputError": "synverify.errors",
}

__all__ = ["__version__", *_EXPORTS]


def __getattr__(name):
    """Load a public name from its module on first access, then keep it here."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'synverify' has no attribute {name!r}")
    value = getattr(_import_module(module), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
