"""The package's import graph keeps the layers of docs/architecture.md: no generic module imports
an instance (navigation, circle, two-obstacles: they are reached through the registry and the
Design hooks), and no two modules import each other, directly or around a circle. Every import
statement counts, those inside functions too (a lazy import still ties the two modules)."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "synverify"
INSTANCES = ("synverify.navigation", "synverify.circle", "synverify.two_obstacles", "synverify.torus")
MAY_IMPORT_INSTANCES = ("synverify.registry",)
"""Besides the instances themselves: the registry names the built-in designs."""

ALLOWED_CIRCLES = {}
"""Circles known today, each with its reason: remove an entry when its circle is gone."""

LAYERS = (
    ("errors", "cache", "progress", "tomlfile", "cluster"),
    ("model", "proof"),
    ("checks", "search"),
    ("simulation",),
    ("design", "registry"),
    ("verify", "certificate", "recheck"),
    ("cli", "__main__", "report", "tune", "pytest_plugin", "strategies", "properties"),
)
"""docs/architecture.md's layers, lowest first: a module imports only its own layer and those below."""


def modules(package=PACKAGE):
    """{dotted name: path} of every module of the package (a package by its __init__)."""
    found = {}
    for path in package.rglob("*.py"):
        parts = path.relative_to(package.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        found[".".join(parts)] = path
    return found


def _targets(name, path, node):
    """The dotted names an import statement of module ``name`` may refer to."""
    if isinstance(node, ast.Import):
        return [alias.name for alias in node.names]
    if node.level:
        base = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
        base = base[:len(base) - node.level + 1]
        prefix = ".".join(base + ([node.module] if node.module else []))
    else:
        prefix = node.module
    return [prefix] + [f"{prefix}.{alias.name}" for alias in node.names]


def import_graph(package=PACKAGE):
    """{module: the package's modules it imports}: each import resolved to the longest module
    name it names; a module's own parent packages are left out (importing a.b.c runs a and a.b
    anyway)."""
    found = modules(package)
    graph = {name: set() for name in found}
    for name, path in found.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not isinstance(node, (ast.Import, ast.ImportFrom)) or getattr(node, "module", None) == "__future__":
                continue
            for target in _targets(name, path, node):
                while target and target not in found:
                    target = target.rpartition(".")[0]
                if target and target != name and not name.startswith(target + "."):
                    graph[name].add(target)
    return graph


def circles(graph):
    """The strongly connected components of more than one module (Tarjan, iteratively)."""
    index, low, on_stack, stack, found = {}, {}, set(), [], []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = set()
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.add(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(frozenset(component))
    return found


def layer_of(name):
    """The index in :data:`LAYERS` of a module of the package (None for an instance or the package)."""
    top = name.split(".")[1] if name.count(".") else None
    return next((i for i, layer in enumerate(LAYERS) if top in layer), None)


def upward_imports(graph):
    return sorted(f"{name} imports {target}" for name, targets in graph.items() for target in targets
                  if layer_of(name) is not None and layer_of(target) is not None
                  and layer_of(target) > layer_of(name))


def _is_instance(name):
    return any(name == p or name.startswith(p + ".") for p in INSTANCES)


def generic_imports_of_instances(graph):
    return sorted(f"{name} imports {target}" for name, targets in graph.items() for target in targets
                  if _is_instance(target) and not _is_instance(name) and name not in MAY_IMPORT_INSTANCES)


@pytest.fixture(scope="module")
def graph():
    return import_graph()


def test_the_graph_sees_lazy_and_relative_imports(graph):
    # registry imports navigation.params inside a function, by a relative import
    assert "synverify.navigation.params" in graph["synverify.registry"]
    assert "synverify.design" in graph["synverify.navigation.design"]
    assert "synverify.model.compiled" in graph["synverify.model.quadruple"]


def test_the_circle_finder_finds_circles():
    toy = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a", "e"}, "e": {"d"}, "f": set()}
    assert sorted(map(sorted, circles(toy))) == [["a", "b", "c"], ["d", "e"]]


def test_no_generic_module_imports_an_instance(graph):
    assert generic_imports_of_instances(graph) == [], (
        "generic modules reach an instance through the registry and the Design hooks "
        "(docs/architecture.md)")


def test_every_generic_module_has_a_layer():
    unplaced = [name for name in modules() if name != "synverify" and not _is_instance(name)
                and layer_of(name) is None]
    assert unplaced == [], "place each new module in a layer of docs/architecture.md and LAYERS"


def test_no_module_imports_a_higher_layer(graph):
    assert upward_imports(graph) == [], "docs/architecture.md: each layer imports only those below it"


def test_the_layer_rule_sees_an_upward_import():
    toy = {"synverify.model.quadruple": {"synverify.checks.critical"}, "synverify.checks.critical": set()}
    assert upward_imports(toy) == ["synverify.model.quadruple imports synverify.checks.critical"]


_PROTOCOL = ("re-running the design's analytic arguments: their protocol (a Context in, the kernel's "
             "Argument out) and Prop. 1/2's lifted ones (Argument, Verdict) live with the kernel in checks/")
RECHECK_READS_CHECKS = {
    "synverify.recheck.common imports synverify.checks.context": _PROTOCOL,
    "synverify.recheck.common imports synverify.checks.lifted": _PROTOCOL,
    "synverify.recheck.critical imports synverify.checks.context": _PROTOCOL,
    "synverify.recheck.tangent imports synverify.checks.region":
        "c*'s lower bound is re-run, not re-read: region.py samples ∂𝒳 (search/) to validate the "
        "design's chart and find the witness, so it cannot move below search/",
    "synverify.recheck.tangent imports synverify.checks.tangent_chart":
        "recheck_tangent_chart rebuilds the chart paving's pieces, which validate the chart as above",
}
"""What recheck/ still imports of checks/, each with its reason: remove an entry when it is gone."""


def recheck_imports_of_checks(graph):
    inside = lambda name, package: name == package or name.startswith(package + ".")
    return sorted(f"{name} imports {target}" for name, targets in graph.items() for target in targets
                  if inside(name, "synverify.recheck") and inside(target, "synverify.checks"))


def test_recheck_imports_no_check(graph):
    """recheck/ mirrors checks/ and shares its mathematics through proof/ and model/, not the
    checks' code: a second reader that runs the first reader's code is not a second reader."""
    found = recheck_imports_of_checks(graph)
    assert [f for f in found if f not in RECHECK_READS_CHECKS] == [], "recheck/ imports proof/ and model/, not checks/"
    assert [k for k in RECHECK_READS_CHECKS if k not in found] == [], (
        "these imports are gone: remove them from RECHECK_READS_CHECKS to keep it so")


def test_the_recheck_rule_sees_an_import_of_a_check():
    toy = {"synverify.recheck.critical": {"synverify.checks.paving", "synverify.proof.paving"},
           "synverify.checks.paving": {"synverify.proof.paving"}}
    assert recheck_imports_of_checks(toy) == ["synverify.recheck.critical imports synverify.checks.paving"]

def test_no_import_circle_but_the_known_ones(graph):
    found = circles(graph)
    new = [sorted(c) for c in found if not any(c <= allowed for allowed in ALLOWED_CIRCLES)]
    assert new == [], "import circles (lazy imports count too)"


def test_every_allowed_circle_still_exists(graph):
    found = circles(graph)
    gone = [sorted(allowed) for allowed in ALLOWED_CIRCLES if not any(c <= allowed for c in found)]
    assert gone == [], "these circles are gone: remove them from ALLOWED_CIRCLES to keep it so"


def test_generic_code_reaches_the_instance_through_the_design_hooks():
    from synverify.model.frozen import FrozenDesign
    from synverify.navigation import analysis, scenarios
    from synverify.registry import hooks, preset_design

    paper, circle = preset_design("paper", proofs=False), preset_design("circle")
    assert paper.reference_starts() == scenarios.reference_starts(paper.params)
    assert paper.clearance_level() == float(analysis.level_keeping_epsilon(paper.params))
    assert type(paper).closed_form_gap(paper.parameters).linear == "gamma_theta"
    assert set(paper.run_labels()) == {"hybrid", "smooth", "nonhybrid", "backstepping"}
    # the generic defaults
    assert circle.reference_starts() == {} and circle.run_labels() == {}
    assert circle.clearance_level() is None and type(circle).closed_form_gap(circle.parameters) is None
    assert circle.start_name("paper_stated_start") == "paper stated start"
    with pytest.raises(NotImplementedError):
        circle.run("hybrid", (1.0, 0.0), 1.0)
    # a frozen copy is served by its registered class
    frozen = FrozenDesign("navigation", paper.spec, paper.parameters, {}, {})
    assert hooks(frozen) is type(paper) and hooks(circle) is type(circle)
