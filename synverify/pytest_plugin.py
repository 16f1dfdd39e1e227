"""pytest plugin: point property tests at any design (registered as the ``pytest11`` entry point ``synverify``).

What it adds to any pytest run where synverify is installed:

- an option group ``synverify``: :data:`OPTION_CONFIG` (a design file: TOML whose ``[design]``
  table names a built-in design or a builder of your own, see :mod:`synverify.registry`; a
  file without ``[design]`` is the paper's navigation instance) or :data:`OPTION_PRESET` (a
  built-in design file, :data:`synverify.registry.PRESETS`; ``paper`` by default), and
  :data:`OPTION_BREAK`, a testing aid that breaks the design on purpose (see :data:`BREAKS`);
- session fixtures ``synverify_design`` (the :class:`~synverify.design.Design`),
  ``synverify_quadruple`` (parametrized over the quadruples hybrid, smooth, backstepping; one
  the design lacks is skipped, with the reason) and ``synverify_params`` (the
  :class:`~synverify.navigation.params.NavigationParameters` of the navigation instance; a test
  that asks for it is skipped, with the reason, on any other design);
- :func:`quadruple_or_skip` and the marker ``synverify_needs("smooth")`` (or
  ``"backstepping"``), which skip a test, with the reason, when the design has no such
  quadruple (both constructions are optional in a design file);
- hypothesis profiles :data:`PROFILE_CI` (derandomized, no example database, no deadline, few
  examples, no explain phase: it traces every line while a failure shrinks, about a fifth of a
  failing suite's time), :data:`PROFILE_SMOKE` (the same with a quarter of the examples: a
  pre-commit check that the suite runs on a design and catches a gross break) and
  :data:`PROFILE_THOROUGH` (many examples, random), which ``--hypothesis-profile thorough``
  selects. :func:`load_ci_profile` loads the CI profile unless a profile was chosen
  already, so that a run is reproducible: the plugin calls it when a ``--synverify-*`` option is
  given, and synverify's own suites (``synverify.properties``, the repository's) from their
  conftest; ``--hypothesis-profile synverify-ci`` chooses it anywhere.

In a run that gives no ``--synverify-*`` option the plugin changes nothing: hypothesis keeps
its profile and the report header has no synverify line (an unrelated test suite of an
environment where synverify is installed runs as without it).

A design file that does not load stops the run with a usage error: the one-line
:class:`~synverify.errors.SynverifyError` message, no traceback.

The generic property suite comes with the package: ``pytest --pyargs synverify.properties
--synverify-config my_design.toml`` (see :mod:`synverify.properties`).

Examples
--------
A property of your own, in any project's tests (the fixtures come with the entry point)::

    import numpy as np
    from hypothesis import given, strategies as st
    from synverify.strategies import quadruple_states, describe_state

    @given(data=st.data())
    def test_mu_is_zero_on_Theta(synverify_quadruple, data):
        q, cq = synverify_quadruple, synverify_quadruple.compiled()
        z = data.draw(quadruple_states(q))
        z[q.n:] = q.Theta[int(np.argmin(cq.V_over_Theta(z[None])[0]))]
        assert abs(cq.mu(z[None])[0]) <= 1e-12 * (1 + abs(cq.V(z[None])[0])), describe_state(q, z)

``pytest --synverify-config my_design.toml`` runs it on ``my_design.toml``, derandomized with
:data:`CI_MAX_EXAMPLES` examples; ``--hypothesis-profile thorough`` runs
:data:`THOROUGH_MAX_EXAMPLES`.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, Phase, settings

__all__ = ["OPTION_CONFIG", "OPTION_PRESET", "OPTION_BREAK", "INI_AUTO_CI", "DEFAULT_PRESET", "BREAKS",
           "PROFILE_CI", "PROFILE_SMOKE", "PROFILE_THOROUGH", "CI_MAX_EXAMPLES", "SMOKE_MAX_EXAMPLES",
           "THOROUGH_MAX_EXAMPLES",
           "QUADRUPLES", "MARKER_NEEDS", "examples", "apply_break", "quadruple_or_skip",
           "design_source", "navigation_parameters_or_skip", "load_ci_profile"]

OPTION_CONFIG = "--synverify-config"
OPTION_PRESET = "--synverify-preset"
OPTION_BREAK = "--synverify-break"
INI_AUTO_CI = "synverify_auto_ci_profile"
DEFAULT_PRESET = "paper"

BREAKS = {
    "varpi-sign": "ϖ ↦ −ϖ in every quadruple (C3 must fail)",
    "kappa-sign": "κ ↦ −κ in every quadruple (C3 must fail)",
}
"""Deliberate breaks of a design, for testing that the properties catch them."""

PROFILE_CI = "synverify-ci"
PROFILE_SMOKE = "synverify-smoke"
PROFILE_THOROUGH = "thorough"
CI_MAX_EXAMPLES = 100
SMOKE_MAX_EXAMPLES = 25
THOROUGH_MAX_EXAMPLES = 1000

QUADRUPLES = ("hybrid", "smooth", "backstepping")
MARKER_NEEDS = "synverify_needs"


def _register_reproducible(name, max_examples):
    """A derandomized profile without example database, deadline or explain phase."""
    settings.register_profile(name, derandomize=True, database=None, deadline=None,
                              phases=[p for p in Phase if p is not Phase.explain],
                              print_blob=True, max_examples=max_examples,
                              suppress_health_check=[HealthCheck.too_slow])


_register_reproducible(PROFILE_CI, CI_MAX_EXAMPLES)
_register_reproducible(PROFILE_SMOKE, SMOKE_MAX_EXAMPLES)
settings.register_profile(PROFILE_THOROUGH, deadline=None, max_examples=THOROUGH_MAX_EXAMPLES,
                          suppress_health_check=[HealthCheck.too_slow])

try:  # hypothesis prints the arguments of a failing example, fixtures included; a quadruple's
    # dataclass fields are pages of sympy, so print it by its one-line repr instead (a Design
    # has a one-line __repr__ of its own)
    from hypothesis.vendor.pretty import for_type_by_name
except ImportError:  # pragma: no cover - hypothesis moved its printer; fall back to its default
    pass
else:
    for_type_by_name("synverify.model.quadruple", "Quadruple",
                     lambda obj, printer, cycle: printer.text(repr(obj)))

_DESIGN = pytest.StashKey[object]()
_SOURCE = pytest.StashKey[str]()

_CONSTRUCTION_TABLES = {"smooth": "[smooth] table (gamma_s, k_eta, delta_s; Prop. 1)",
                        "backstepping": "[backstepping] table (gamma_b, k_b, delta_b; Prop. 2)"}


def examples(fraction, minimum=3) -> int:
    """``max_examples`` for an expensive property: a fraction of the active profile's.

    Call it at decoration time, ``@settings(max_examples=examples(0.1))``, so that the CI and
    ``thorough`` profiles scale it too.
    """
    return max(int(minimum), int(settings.default.max_examples * fraction))


def _missing_reason(name):
    return (f"the design has no {name} quadruple: its design file has no [{name}] section "
            f"(optional; a {_CONSTRUCTION_TABLES[name]} adds it)")


def quadruple_or_skip(design, name):
    """``design``'s quadruple ``name``, or skip the running test (with the reason) when the
    design has none (``[smooth]`` and ``[backstepping]`` are optional in a design file)."""
    if name not in QUADRUPLES:
        raise ValueError(f"quadruple: unknown {name!r}; choose one of {', '.join(QUADRUPLES)}")
    q = design.quadruples.get(name)
    if q is None:
        pytest.skip(_missing_reason(name))
    return q


def design_source(design) -> str:
    """How a design names itself: ``navigation``, ``circle``, ``module my_design.py:build`` …"""
    spec = getattr(design, "spec", {}) or {}
    if "name" in spec:
        return str(spec["name"])
    if "module" in spec:
        return f"module {spec['module']}"
    return type(design).__name__


def navigation_parameters_or_skip(design):
    """The :class:`~synverify.navigation.params.NavigationParameters` of ``design`` (its
    :meth:`~synverify.design.Design.property_parameters`), or skip the running test (with the
    reason) when ``design`` has none: it is not the paper's navigation instance."""
    params = design.property_parameters()
    if params is None:
        pytest.skip(f"navigation-only property: it uses the parameters of the paper's navigation "
                    f"instance, and the design under test is {design_source(design)}")
    return params


def apply_break(design, name):
    """The design with every quadruple broken as :data:`BREAKS` says (a testing aid).

    :meth:`Quadruple.with_changes` drops attached proofs and dissipation certificates, so the
    broken quadruples are judged by evaluation alone.
    """
    if name is None:
        return design
    if name not in BREAKS:
        raise ValueError(f"break: unknown {name!r}; choose one of {', '.join(BREAKS)}")
    field = {"varpi-sign": "varpi", "kappa-sign": "kappa"}[name]
    flipped = {n: q.with_changes(**{field: -getattr(q, field)})
               for n, q in design.quadruples.items() if q is not None}
    return design.with_quadruples(**flipped)


def pytest_addoption(parser):
    from .registry import PRESETS

    group = parser.getgroup("synverify", "synverify: properties of a synergistic hybrid feedback design")
    group.addoption(OPTION_CONFIG, metavar="FILE.toml", default=None, dest="synverify_config",
                    help="run the properties on this design file (TOML; a [design] table names a "
                         "built-in design or module = 'pkg.mod:build'; without it, the navigation "
                         "parameter file of docs/format.md)")
    group.addoption(OPTION_PRESET, metavar="NAME", default=None, dest="synverify_preset",
                    help=f"run the properties on a built-in design file: {', '.join(PRESETS)} "
                         f"(default {DEFAULT_PRESET})")
    group.addoption(OPTION_BREAK, choices=tuple(BREAKS), default=None, dest="synverify_break",
                    help="testing aid: break the design on purpose, to check that the properties "
                         "catch it: " + "; ".join(f"{k}: {v}" for k, v in BREAKS.items()))
    parser.addini(INI_AUTO_CI, type="bool", default=True,
                  help=f"load the hypothesis profile {PROFILE_CI!r} when no profile was chosen, so "
                       "every run is reproducible (default true)")


def _load(config, path, name):
    """Build the design (a usage error in one line when it does not load) and stash it."""
    from .errors import SynverifyError
    from .registry import load_design, preset_design

    option = OPTION_CONFIG if path is not None else OPTION_PRESET
    try:
        design = load_design(path) if path is not None else preset_design(name)
    except SynverifyError as exc:
        raise pytest.UsageError(f"{option}: {exc}") from None
    config.stash[_DESIGN] = design
    config.stash[_SOURCE] = (f"file {path}" if path is not None else f"preset {name}") + \
        f" ({design_source(design)})"


def load_ci_profile(config) -> None:
    """Load :data:`PROFILE_CI` unless a profile was chosen (``--hypothesis-profile``, or one
    loaded already; hypothesis's own ``ci`` counts as none) or the ini option
    :data:`INI_AUTO_CI` is false. Call it before the test modules are imported (from
    ``pytest_configure``): hypothesis binds a test's settings when it decorates it."""
    if (config.getini(INI_AUTO_CI) and not config.getoption("hypothesis_profile", None)
            and settings.get_current_profile_name() in ("default", "ci")):
        settings.load_profile(PROFILE_CI)


def _options_given(config) -> bool:
    """A ``--synverify-*`` option is on the command line (the plugin is in use)."""
    return any(config.getoption(dest) is not None
               for dest in ("synverify_config", "synverify_preset", "synverify_break"))


@pytest.hookimpl(tryfirst=True)
def pytest_configure(config):
    config.addinivalue_line("markers", f"{MARKER_NEEDS}(*quadruples): skip the test when the design "
                            "under test has no such quadruple (smooth, backstepping)")
    if not _options_given(config):
        return  # nothing changes; the default preset is built lazily, by the first fixture that needs it
    load_ci_profile(config)
    path, name = config.getoption("synverify_config"), config.getoption("synverify_preset")
    if path is None and name is None:
        return  # --synverify-break alone: the default preset, built lazily
    if path is not None and name is not None:
        raise pytest.UsageError(f"{OPTION_CONFIG} and {OPTION_PRESET} exclude each other; give one")
    from .registry import PRESETS

    if name is not None and name not in PRESETS:
        raise pytest.UsageError(f"{OPTION_PRESET}: unknown preset {name!r}; choose one of {', '.join(PRESETS)}")
    _load(config, path, name)


def _design(config):
    """The design under test as loaded (unbroken), built on first use."""
    if _DESIGN not in config.stash:
        _load(config, None, DEFAULT_PRESET)
    return config.stash[_DESIGN]


def pytest_runtest_setup(item):
    for marker in item.iter_markers(MARKER_NEEDS):
        for section in marker.args:
            if section not in ("smooth", "backstepping"):
                raise pytest.UsageError(f"{MARKER_NEEDS}: unknown quadruple {section!r}; "
                                        "choose smooth or backstepping")
            if _design(item.config).quadruples.get(section) is None:
                pytest.skip(_missing_reason(section))


def pytest_report_header(config):
    if not (_options_given(config) or settings.get_current_profile_name() == PROFILE_CI):
        return None  # the plugin is not in use: no line in an unrelated suite's header
    if config.getoption("synverify_config") is None and config.getoption("synverify_preset") is None:
        source = f"preset {DEFAULT_PRESET} (the default)"
    else:
        source = config.stash[_SOURCE]
    broken = config.getoption("synverify_break")
    line = f"synverify: design from {source}; hypothesis profile {settings.get_current_profile_name()!r}"
    return line + (f"; BROKEN on purpose: {broken} ({BREAKS[broken]})" if broken else "")


def _warm_up(design):
    """Compile every evaluator the properties use, so the first hypothesis example of a
    property does not pay for sympy's code generation."""
    import numpy as np

    for q in design.quadruples.values():
        if q is None:
            continue
        cq, z = q.compiled(), np.asarray(q.desired, float)[:1]
        for evaluate in (cq.V, cq.grad_V, cq.F, cq.V_dot, cq.kappa):
            evaluate(z)
        if q.domain:
            cq.h(z)
        if q.manifold:
            cq.e(z)
        if q.decomposition is not None:
            cq.sigma(z)


@pytest.fixture(scope="session")
def synverify_design(pytestconfig):
    """The :class:`~synverify.design.Design` under test (built once per session; broken on
    purpose with ``--synverify-break``)."""
    design = apply_break(_design(pytestconfig), pytestconfig.getoption("synverify_break"))
    _warm_up(design)
    return design


@pytest.fixture(scope="session")
def synverify_params(synverify_design):
    """The :class:`~synverify.navigation.params.NavigationParameters` of the design under test;
    a test that asks for them is skipped, with the reason, when the design is not the
    navigation instance."""
    return navigation_parameters_or_skip(synverify_design)


@pytest.fixture(scope="session", params=QUADRUPLES)
def synverify_quadruple(request, synverify_design):
    """Each quadruple of the design in turn (hybrid, smooth, backstepping); skips a missing one."""
    return quadruple_or_skip(synverify_design, request.param)
