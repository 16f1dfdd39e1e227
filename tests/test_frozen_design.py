"""The frozen design of ``synverify simulate`` (synverify.model.frozen, registry.simulation_design):
a cached run is bit for bit the uncached one, a changed design or controller never meets a stale
entry, a warm run imports no sympy, the switches bypass it, and a user's module is never frozen."""

import subprocess
import sys
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from synverify import cache
from synverify.model.frozen import FrozenDesign
from synverify.navigation.runs import run_controller
from synverify.registry import preset_design, simulation_design


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    """An empty cache of this test, switched on."""
    folder = tmp_path / "cache"
    monkeypatch.setenv(cache.DIR_ENV, str(folder))
    monkeypatch.setenv(cache.NO_CACHE_ENV, "0")
    return folder


def entries(folder):
    return sorted(p.name for p in folder.iterdir() if not p.name.startswith(".")) if folder.exists() else []


def same_run(a, b):
    """Same arc (times, jump counters, states), same jump times, same final state, same outcome."""
    for x, y in ((a.solution.arc.t, b.solution.arc.t), (a.solution.arc.j, b.solution.arc.j),
                 (a.solution.arc.x, b.solution.arc.x), (a.solution.arc.jump_times, b.solution.arc.jump_times),
                 (a.solution.final_state, b.solution.final_state)):
        if not np.array_equal(x, y):
            return False
    return (a.outcome, a.min_clearance, a.final_distance, a.solution.termination_cause) == \
        (b.outcome, b.min_clearance, b.final_distance, b.solution.termination_cause)


def test_a_cached_run_is_bit_for_bit_the_uncached_one(cache_dir, monkeypatch):
    cold = simulation_design("paper", controller="all")
    warm = simulation_design("paper", controller="all")
    assert not isinstance(cold, FrozenDesign) and isinstance(warm, FrozenDesign)
    assert warm.controllers == cold.controllers == ("hybrid", "smooth", "backstepping")
    assert warm.spec == cold.spec and warm.parameters == cold.parameters and warm.params == cold.params
    monkeypatch.setenv(cache.NO_CACHE_ENV, "1")
    plain = preset_design("paper", proofs=False)  # today's path, nothing read from the cache
    for controller, start in (("hybrid", (0.0, 12.0)), ("hybrid", (12.0, 0.0)), ("smooth", (0.0, 12.0)),
                              ("nonhybrid", (0.0, 12.0)), ("backstepping", (0.0, 12.0))):
        runs = [run_controller(design, controller, start, 30.0) for design in (plain, cold, warm)]
        assert same_run(runs[0], runs[1]) and same_run(runs[0], runs[2]), (controller, start)
    assert run_controller(warm, "hybrid", (0.0, 12.0), 30.0).solution.arc.jump_count >= 1


def test_a_changed_design_or_controller_never_meets_a_stale_entry(cache_dir, tmp_path):
    text = resources.files("synverify").joinpath("presets", "paper.toml").read_text(encoding="utf-8")
    assert "k_p = 12.0" in text
    path = tmp_path / "design.toml"
    path.write_text(text, encoding="utf-8")
    assert not isinstance(simulation_design(path=path, controller="hybrid"), FrozenDesign)
    assert isinstance(simulation_design(path=path, controller="hybrid"), FrozenDesign)
    assert not isinstance(simulation_design(path=path, controller="smooth"), FrozenDesign)
    frozen = simulation_design(path=path, controller="hybrid")
    path.write_text(text.replace("k_p = 12.0", "k_p = 6.0"), encoding="utf-8")
    changed = simulation_design(path=path, controller="hybrid")
    assert not isinstance(changed, FrozenDesign) and changed.params.k_p == 6.0
    warm = simulation_design(path=path, controller="hybrid")
    assert isinstance(warm, FrozenDesign) and warm.params.k_p == 6.0
    old, new, again = (run_controller(d, "hybrid", (0.0, 12.0), 20.0) for d in (frozen, changed, warm))
    assert same_run(new, again) and not np.array_equal(old.solution.final_state, new.solution.final_state)


def test_the_switches_and_an_unreadable_entry_bypass_it(cache_dir, monkeypatch):
    simulation_design("paper", controller="hybrid")
    stored = entries(cache_dir)
    monkeypatch.setenv(cache.NO_CACHE_ENV, "1")
    assert not isinstance(simulation_design("paper", controller="hybrid"), FrozenDesign)
    monkeypatch.setenv(cache.NO_CACHE_ENV, "0")
    assert isinstance(simulation_design("paper", controller="hybrid"), FrozenDesign)
    frozen = [name for name in stored if b'"quadruples"' in cache.get(name)]
    assert len(frozen) == 1
    cache.put(frozen[0], b'{"name": "navigation"}')  # intact (its checksum matches), unreadable
    assert not isinstance(simulation_design("paper", controller="hybrid"), FrozenDesign)


def test_a_users_module_is_not_frozen(cache_dir, tmp_path):
    (tmp_path / "mine.py").write_text(
        "from synverify.registry import preset_design\n\n"
        "def build(parameters):\n    return preset_design('paper', proofs=False).hybrid\n", encoding="utf-8")
    (tmp_path / "mine.toml").write_text('[design]\nmodule = "mine.py:build"\n', encoding="utf-8")
    for _ in range(2):
        assert not isinstance(simulation_design(path=tmp_path / "mine.toml", controller="hybrid"), FrozenDesign)


def package_text():
    return [Path(path).read_bytes() for path in cache.package_sources()]


WARM_RUN = """
import sys
from synverify.cli import main
code = main(sys.argv[1:])
print("exit", code, "sympy", "sympy" in sys.modules)
"""


@pytest.mark.parametrize("controller", ["hybrid", "all"])
def test_a_warm_simulate_imports_no_sympy(cache_dir, controller):
    argv = [sys.executable, "-c", WARM_RUN, "simulate", "--preset", "paper", "--controller", controller,
            "--x0", "0,12", "--T", "20"]
    sources = package_text()
    cold, warm, bypassed = (subprocess.run(argv + extra, capture_output=True, text=True, check=True).stdout
                            for extra in ([], [], ["--no-cache"]))
    if package_text() != sources:  # the key covers them: an edit between the runs is a miss
        pytest.skip("synverify's sources were edited during the test")
    *table, last = cold.splitlines()
    assert last == "exit 0 sympy True" and len(table) >= 2
    assert warm.splitlines() == [*table, "exit 0 sympy False"]
    assert bypassed.splitlines() == [*table, "exit 0 sympy True"]


def test_only_the_navigation_instance_is_frozen(cache_dir):
    for _ in range(2):
        assert not isinstance(simulation_design("circle", controller="hybrid"), FrozenDesign)
