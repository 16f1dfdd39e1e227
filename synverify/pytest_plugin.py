"""pytest plugin: point property tests at a design (registered as the ``pytest11`` entry point ``synverify``).

What it adds to any pytest run where synverify is installed:

- an option group ``synverify``: :data:`OPTION_CONFIG` (a TOML parameter file) or
  :data:`OPTION_PRESET` (a built-in set; ``paper`` by default), and :data:`OPTION_BREAK`, a
  testing aid that breaks the design on purpose (see :data:`BREAKS`);
- session fixtures ``synverify_params``, ``synverify_design`` and ``synverify_quadruple``
  (parametrized over the quadruples of the design; a quadruple whose section the parameter
  set lacks is skipped, with the reason);
- :func:`quadruple_or_skip` and the marker ``synverify_needs("smooth")`` (or
  ``"backstepping"``), which skip a test, with the reason, when the design has no such
  section (both constructions are optional in a parameter file);
- hypothesis profiles :data:`PROFILE_CI` (derandomized, no example database, no deadline, few
  examples; loaded automatically unless a profile was chosen already, so every run — CI or
  local — is reproducible) and :data:`PROFILE_THOROUGH` (many examples, random), which
  ``--hypothesis-profile thorough`` selects.

A parameter file that does not validate stops the run with a usage error: the one-line
:class:`~synverify.errors.ParameterError` message, no traceback.

Examples
--------
A property of your own, in any project's tests (the fixtures come with the entry point)::

    import numpy as np
    from hypothesis import given, strategies as st
    from synverify.strategies import states, describe_state

    @given(data=st.data())
    def test_mu_is_zero_on_Theta(synverify_quadruple, synverify_params, data):
        q, cq = synverify_quadruple, synverify_quadruple.compiled()
        z = data.draw(states(q, synverify_params))
        z[q.n:] = q.Theta[int(np.argmin(cq.V_over_Theta(z[None])[0]))]
        assert abs(cq.mu(z[None])[0]) <= 1e-12 * (1 + cq.V(z[None])[0]), describe_state(q, z)

``pytest --synverify-config my_design.toml`` runs it on ``my_design.toml``, derandomized with :data:`CI_MAX_EXAMPLES` examples; ``--hypothesis-profile thorough``
runs :data:`THOROUGH_MAX_EXAMPLES`.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, settings

__all__ = ["OPTION_CONFIG", "OPTION_PRESET", "OPTION_BREAK", "INI_AUTO_CI", "DEFAULT_PRESET", "BREAKS",
           "PROFILE_CI", "PROFILE_THOROUGH", "CI_MAX_EXAMPLES", "THOROUGH_MAX_EXAMPLES",
           "QUADRUPLES", "MARKER_NEEDS", "examples", "apply_break", "quadruple_or_skip"]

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
PROFILE_THOROUGH = "thorough"
CI_MAX_EXAMPLES = 100
THOROUGH_MAX_EXAMPLES = 1000

QUADRUPLES = ("hybrid", "smooth", "backstepping")
MARKER_NEEDS = "synverify_needs"

settings.register_profile(PROFILE_CI, derandomize=True, database=None, deadline=None,
                          print_blob=True, max_examples=CI_MAX_EXAMPLES,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile(PROFILE_THOROUGH, deadline=None, max_examples=THOROUGH_MAX_EXAMPLES,
                          suppress_health_check=[HealthCheck.too_slow])


def _short_pretty(render):
    return lambda obj, printer, cycle: printer.text(render(obj))


def _design_repr(design):
    shown = ", ".join(f"{n}={getattr(design, n)!r}" for n in QUADRUPLES)
    return f"NavigationDesign({shown})"


try:  # hypothesis prints the arguments of a failing example, fixtures included; a quadruple's
    # dataclass fields are pages of sympy, so print it by its one-line repr instead
    from hypothesis.vendor.pretty import for_type_by_name
except ImportError:  # pragma: no cover - hypothesis moved its printer; fall back to its default
    pass
else:
    for_type_by_name("synverify.model.quadruple", "Quadruple", _short_pretty(repr))
    for_type_by_name("synverify.navigation.model", "NavigationDesign", _short_pretty(_design_repr))

_PARAMS = pytest.StashKey[object]()
_SOURCE = pytest.StashKey[str]()


def examples(fraction, minimum=3) -> int:
    """``max_examples`` for an expensive property: a fraction of the active profile's.

    Call it at decoration time, ``@settings(max_examples=examples(0.1))``, so that the CI and
    ``thorough`` profiles scale it too.
    """
    return max(int(minimum), int(settings.default.max_examples * fraction))


def _missing_reason(name):
    return (f"the parameter set has no [{name}] section, so the design has no {name} quadruple "
            f"(the section is optional)")


def quadruple_or_skip(design, name):
    """``design``'s quadruple ``name``, or skip the running test (with the reason) when the
    parameter set has no such section (``[smooth]`` and ``[backstepping]`` are optional)."""
    q = getattr(design, name, None)
    if q is None:
        if name not in QUADRUPLES:
            raise ValueError(f"quadruple: unknown {name!r}; choose one of {', '.join(QUADRUPLES)}")
        pytest.skip(_missing_reason(name))
    return q


def apply_break(design, name):
    """The design with every quadruple broken as :data:`BREAKS` says (a testing aid).

    :meth:`Quadruple.with_changes` drops attached proofs and dissipation certificates, so the
    broken quadruples are judged by evaluation alone.
    """
    if name is None:
        return design
    field = {"varpi-sign": "varpi", "kappa-sign": "kappa"}[name]
    flipped = {n: getattr(design, n).with_changes(**{field: -getattr(getattr(design, n), field)})
               for n in QUADRUPLES if getattr(design, n) is not None}
    return design.with_quadruples(**flipped)


def pytest_addoption(parser):
    group = parser.getgroup("synverify", "synverify: properties of a synergistic hybrid feedback design")
    group.addoption(OPTION_CONFIG, metavar="FILE.toml", default=None, dest="synverify_config",
                    help="run the properties on this parameter file (TOML, the format of docs/format.md)")
    group.addoption(OPTION_PRESET, metavar="NAME", default=None, dest="synverify_preset",
                    help=f"run the properties on a built-in parameter set (default {DEFAULT_PRESET})")
    group.addoption(OPTION_BREAK, choices=tuple(BREAKS), default=None, dest="synverify_break",
                    help="testing aid: break the design on purpose, to check that the properties "
                         "catch it: " + "; ".join(f"{k}: {v}" for k, v in BREAKS.items()))
    parser.addini(INI_AUTO_CI, type="bool", default=True,
                  help=f"load the hypothesis profile {PROFILE_CI!r} when no profile was chosen, so "
                       "every run is reproducible (default true)")


@pytest.hookimpl(tryfirst=True)
def pytest_configure(config):
    config.addinivalue_line("markers", f"{MARKER_NEEDS}(*sections): skip the test when the design "
                            "under test has no such section (smooth, backstepping)")
    if (config.getini(INI_AUTO_CI) and not config.getoption("hypothesis_profile", None)
            and settings.get_current_profile_name() in ("default", "ci")):
        settings.load_profile(PROFILE_CI)
    path, name = config.getoption("synverify_config"), config.getoption("synverify_preset")
    if path is None and name is None:
        return  # the preset is loaded lazily, by the first fixture that needs it
    if path is not None and name is not None:
        raise pytest.UsageError(f"{OPTION_CONFIG} and {OPTION_PRESET} exclude each other; give one")
    from .errors import SynverifyError
    from .navigation.params import PRESETS, load_parameters, preset

    if name is not None and name not in PRESETS:
        raise pytest.UsageError(f"{OPTION_PRESET}: unknown preset {name!r}; choose one of {', '.join(PRESETS)}")
    try:
        params = load_parameters(path) if path is not None else preset(name)
    except SynverifyError as exc:
        raise pytest.UsageError(f"{OPTION_CONFIG if path is not None else OPTION_PRESET}: {exc}") from None
    config.stash[_PARAMS] = params
    config.stash[_SOURCE] = f"file {path}" if path is not None else f"preset {name}"


def _parameters(config):
    if _PARAMS not in config.stash:
        from .navigation.params import preset

        config.stash[_PARAMS] = preset(DEFAULT_PRESET)
        config.stash[_SOURCE] = f"preset {DEFAULT_PRESET} (default)"
    return config.stash[_PARAMS]


def pytest_runtest_setup(item):
    for marker in item.iter_markers(MARKER_NEEDS):
        for section in marker.args:
            if section not in ("smooth", "backstepping"):
                raise pytest.UsageError(f"{MARKER_NEEDS}: unknown section {section!r}; "
                                        "choose smooth or backstepping")
            if not _parameters(item.config).has_section(section):
                pytest.skip(_missing_reason(section))


def pytest_report_header(config):
    if config.getoption("synverify_config") is None and config.getoption("synverify_preset") is None:
        source = f"preset {DEFAULT_PRESET} (default)"
    else:
        source = config.stash[_SOURCE]
    broken = config.getoption("synverify_break")
    line = f"synverify: design from {source}; hypothesis profile {settings.get_current_profile_name()!r}"
    return line + (f"; BROKEN on purpose: {broken} ({BREAKS[broken]})" if broken else "")


@pytest.fixture(scope="session")
def synverify_params(pytestconfig):
    """The :class:`~synverify.navigation.params.NavigationParameters` under test."""
    return _parameters(pytestconfig)


@pytest.fixture(scope="session")
def synverify_design(pytestconfig, synverify_params):
    """The :class:`~synverify.navigation.model.NavigationDesign` under test (built once per session).

    Every compiled evaluator is warmed up here, so the first hypothesis example of a property
    does not pay for sympy's code generation.
    """
    import numpy as np

    from .navigation.model import build_design

    design = apply_break(build_design(synverify_params), pytestconfig.getoption("synverify_break"))
    for name in QUADRUPLES:
        q = getattr(design, name)
        if q is None:
            continue
        cq, z = q.compiled(), np.asarray(q.desired, float)[:1]
        for evaluate in (cq.V, cq.grad_V, cq.F, cq.V_dot, cq.kappa, cq.h):
            evaluate(z)
        if q.decomposition is not None:
            cq.sigma(z)
    return design


@pytest.fixture(scope="session", params=QUADRUPLES)
def synverify_quadruple(request, synverify_design):
    """Each quadruple of the design in turn (hybrid, smooth, backstepping); skips a missing one."""
    return quadruple_or_skip(synverify_design, request.param)
