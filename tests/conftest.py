"""Shared reference problems: the paper preset, its design and its quick certificate; and which
tests share a worker under ``pytest -n`` (pytest-xdist, ``--dist loadgroup``)."""

import os

import pytest

from synverify.navigation.certify import certify_design
from synverify.navigation.design import build_design
from synverify.navigation.params import preset
from synverify.search.budget import budget

ONE_WORKER = (
    "paper_certificate",
    "test_properties_suite::runs", "test_report::paper_report", "test_report::circle_report",
    "paper_quick_json", "test_recheck::angle_certificate", "test_recheck::disk_certificate",
    "test_region::paper_levels", "test_region::regional_certificate", "test_engine_only::engine_certificate",
    "test_simulation_paper::evident_runs", "test_sos::certificate",
    "test_tangent_chart::paper_t", "test_report_figures::context", "test_report_figures::paper_runs",
    "test_two_obstacles::preset", "circle_standard_certificate", "circle_quick_json",
    "two_obstacles_engine_json", "test_certificate_roundtrip::written", "test_separable::valley_certificate",
)
"""Fixtures that take seconds to compute (a session's by name, a module's as module::name): the
tests using one run on one worker, which computes it once, in their order (the first listed
that a test uses decides); every other test goes to whichever worker is free."""


def _shared_fixture(item):
    """The first fixture of `ONE_WORKER` that ``item`` uses, or None."""
    for entry in ONE_WORKER:
        module, _, name = entry.rpartition("::")
        if name in getattr(item, "fixturenames", ()) and module in ("", item.path.stem):
            return entry
    return None


TIERS = {
    "unit": ("test_batch", "test_cached_sources", "test_crival", "test_critical_minima", "test_figures_export", "test_kernel",
             "test_hybrid_overhead", "test_hybrid_solver", "test_hyeq_semantics", "test_krawczyk",
             "test_params", "test_point_functions", "test_proof_engine", "test_report_figures",
             "test_search_batching", "test_sobol", "properties/"),
    "trust": ("test_broken_designs", "test_broken_suite", "test_trust", "test_adversarial_engine",
              "test_input_fuzz", "test_left_undecided"),
}
"""The tiers (pyproject's markers) by module, or by folder (a name ending in /). ``unit``: no
subprocess, no verification at a budget; ``trust``: the checks against broken designs and
inputs; every other test, and the tests of `NOT_UNIT`, are ``e2e``."""

NOT_UNIT = ("test_sobol::test_sobol_box_does_not_import_scipy_stats",
            "test_params::test_plugin_skips_a_construction_whose_section_is_absent")
"""Tests of unit modules that start a Python process."""


def _tier(item):
    module, folder = item.path.stem, item.path.parent.name + "/"
    if f"{module}::{getattr(item, 'originalname', item.name)}" not in NOT_UNIT:
        for tier, modules in TIERS.items():
            if module in modules or folder in modules:
                return tier
    return "e2e"


def pytest_collection_modifyitems(items):
    for item in items:
        item.add_marker(_tier(item))
        entry = _shared_fixture(item)
        if entry is not None:
            item.add_marker(pytest.mark.xdist_group(entry))


@pytest.fixture(scope="session", autouse=True)
def session_cache_dir(tmp_path_factory):
    """The persistent cache (synverify.cache) in a directory of this run: tests neither read a
    user's cache nor write to it (subprocesses inherit the variable). The workers of ``pytest -n``
    share it (synverify.cache is safe for concurrent writers), so each compiles a design once."""
    from synverify.cache import DIR_ENV

    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):  # each worker's base is a folder of the run's
        root = root.parent
    saved = os.environ.get(DIR_ENV)
    os.environ[DIR_ENV] = str(root / "synverify-cache")
    os.makedirs(os.environ[DIR_ENV], exist_ok=True)
    yield os.environ[DIR_ENV]
    if saved is None:
        del os.environ[DIR_ENV]
    else:
        os.environ[DIR_ENV] = saved


@pytest.fixture(scope="session", autouse=True)
def one_process_per_worker():
    """Under ``pytest -n`` the workers already use every core: a verification's work pool
    (synverify.simulation.pool) would only add forks and contention, so each worker computes
    its confirmations itself (``SYNVERIFY_JOBS=1``), unless the variable was set;
    tests/test_pool.py sets it to test the pool."""
    if os.environ.get("PYTEST_XDIST_WORKER") and "SYNVERIFY_JOBS" not in os.environ:
        os.environ["SYNVERIFY_JOBS"] = "1"
        yield
        os.environ.pop("SYNVERIFY_JOBS", None)  # a test may have removed it
    else:
        yield


@pytest.fixture(scope="session")
def paper():
    return preset("paper")


@pytest.fixture(scope="session")
def paper_design(paper):
    return build_design(paper)


@pytest.fixture(scope="session")
def paper_certificate(paper_design):
    return certify_design(paper_design, ("hybrid", "smooth", "backstepping"), budget("quick"), seed=0)


@pytest.fixture(scope="session")
def paper_quick_json(tmp_path_factory):
    """The paper's quick certificate as ``synverify verify --preset paper --budget quick
    --no-simulate --json`` writes it (hybrid and smooth): its path (read it, never write it)."""
    from synverify.cli import main

    path = tmp_path_factory.mktemp("paper-quick") / "paper.json"
    assert main(["verify", "--preset", "paper", "--budget", "quick", "--no-simulate", "--json", str(path)]) == 1
    return path


@pytest.fixture(scope="session")
def circle_quick_json(tmp_path_factory):
    """The circle's quick certificate as ``synverify verify --preset circle --budget quick
    --no-simulate --json`` writes it (C3 dissipation, C1 exterior, C2 paving, Ψ Krawczyk, C4
    critical set, T symbolic): its path (read it, never write it)."""
    from synverify.cli import main

    path = tmp_path_factory.mktemp("circle-quick") / "circle.json"
    main(["verify", "--preset", "circle", "--budget", "quick", "--no-simulate", "--json", str(path)])
    return path


@pytest.fixture(scope="session")
def two_obstacles_engine_json(tmp_path_factory):
    """The two-obstacles preset's hybrid certificate at the standard budget by the generic
    engine alone, as ``synverify verify --preset two-obstacles --budget standard --no-simulate
    --engine-only --controller hybrid --json`` writes it: its path (read it, never write it)."""
    from synverify.cli import main

    path = tmp_path_factory.mktemp("two-obstacles-engine") / "two.json"
    main(["verify", "--preset", "two-obstacles", "--budget", "standard", "--no-simulate", "--engine-only",
          "--controller", "hybrid", "--json", str(path)])
    return path


@pytest.fixture(scope="session")
def circle_standard_certificate():
    """The circle preset's certificate at the standard budget, without simulations (what
    ``synverify verify --preset circle --budget standard --no-simulate`` computes)."""
    from synverify.registry import preset_design
    from synverify.verify import certify

    return certify(preset_design("circle"), budget=budget("standard"), simulate=False)


@pytest.fixture(scope="session")
def quick():
    return budget("quick")


@pytest.fixture(scope="session")
def search_only(quick):
    """The quick budget without the interval engine: the sampling searches on their own."""
    import dataclasses

    return dataclasses.replace(quick, name="quick-search-only", proof_boxes=0)
