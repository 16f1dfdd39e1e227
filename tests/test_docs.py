"""The documentation is part of the product: its examples run, its sample output is real, its
links resolve, and the public face of the package is what it says."""

import contextlib
import doctest
import importlib.util
import io
import re
import subprocess
import sys
from pathlib import Path

import pytest
from compare import recorded_releases

import synverify

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
DOCS = sorted((ROOT / "docs").glob("*.md"))
PAGES = [README, *DOCS]
HEAVY = ("numpy", "sympy", "scipy", "matplotlib", "cvxpy", "flint", "hypothesis")

FENCE = re.compile(r"^```(?P<lang>[\w-]*)[^\n]*\n(?P<body>.*?)^```[ \t]*$", re.M | re.S)


def _page_id(path):
    return str(path.relative_to(ROOT))


def _readme_script():
    spec = importlib.util.spec_from_file_location("readme_output", ROOT / "scripts" / "readme_output.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def examples(text):
    """(python code, expected output or None, line number) for every python block of ``text``;
    the expected output is a ``text`` block that follows the code with nothing but blank lines
    in between."""
    blocks = list(FENCE.finditer(text))
    found = []
    for k, block in enumerate(blocks):
        if block["lang"] != "python":
            continue
        expected = None
        after = blocks[k + 1] if k + 1 < len(blocks) else None
        if (after is not None and after["lang"] == "text"
                and not text[block.end():after.start()].strip()):
            expected = after["body"]
        found.append((block["body"], expected, text.count("\n", 0, block.start()) + 1))
    return found


def _lines(output):
    lines = [line.rstrip() for line in output.strip("\n").splitlines()]
    return "\n".join(lines)


# -- the public face ---------------------------------------------------------------------------

def _fresh_python(code):
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                          check=True)
    return done.stdout.split()


def test_import_synverify_loads_nothing_heavy():
    loaded = _fresh_python("import sys, synverify, synverify.cli, synverify.errors; "
                           f"print(*[m for m in {HEAVY!r} if m in sys.modules])")
    assert loaded == []


def test_version_prints_the_version():
    """(How fast it is: benchmarks/bench_startup.py.)"""
    done = subprocess.run([sys.executable, "-m", "synverify.cli", "--version"], capture_output=True,
                          text=True, cwd=ROOT)
    assert done.returncode == 0 and done.stdout.strip() == f"synverify {synverify.__version__}"


def test_every_public_name_resolves_and_is_listed():
    assert len(set(synverify.__all__)) == len(synverify.__all__)
    listed = dir(synverify)
    for name in synverify.__all__:
        assert name in listed, name
        value = getattr(synverify, name)
        if name != "__version__":
            module = importlib.import_module(synverify._EXPORTS[name])
            assert getattr(module, name) is value, name
    with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
        synverify.not_a_name


def test_the_names_the_readme_promises_are_exported():
    expected = {"Quadruple", "Decomposition", "Dissipation", "smooth", "backstepping", "verify_quadruple",
                "Certificate", "Verdict", "CheckResult", "Budget", "budget", "simulate", "HybridSystem",
                "solve_hybrid", "load_parameters", "preset", "build_design", "SynverifyError",
                "ParameterError", "ModelError", "__version__"}
    assert expected <= set(synverify.__all__)
    section = README.read_text(encoding="utf-8").split("## Python API", 1)[1].split("```", 1)[0]
    for name in set(synverify.__all__) - {"__version__"}:
        assert f"`{name}`" in section, f"README's Python API section does not list {name}"


def test_package_docstring_example():
    failures, _ = doctest.testmod(synverify, verbose=False)
    assert failures == 0


# -- the pages ---------------------------------------------------------------------------------

@pytest.mark.parametrize("page", PAGES, ids=_page_id)
def test_python_examples_run_and_print_what_the_page_shows(page):
    """Every python block runs (blocks of one page share a namespace, in order); where the
    page shows the output right after the code, the real output must equal it (under the
    recorded releases; under others, with the numbers left out: a search's points and a
    solver's sample counts follow numpy's, scipy's and hypothesis' releases)."""
    blocks = examples(page.read_text(encoding="utf-8"))
    namespace = {"__name__": "__docs__"}
    for code, expected, line in blocks:
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            exec(compile(code, f"{page.name}:{line}", "exec"), namespace)
        if expected is not None:
            shown, now = _lines(expected), _lines(out.getvalue())
            if not recorded_releases():
                shown, now = _unnumbered(shown), _unnumbered(now)
            assert now == shown, f"{page.name}, block at line {line}"


def test_readme_has_python_examples_with_output():
    blocks = examples(README.read_text(encoding="utf-8"))
    assert len([b for b in blocks if b[1] is not None]) >= 2


def test_readme_output_block_is_the_real_output():
    """The "What you get" block equals what its command prints today, timing line aside
    (regenerate it with ``python scripts/readme_output.py``)."""
    script = _readme_script()
    command, _, _, block = script.marked_block(README.read_text(encoding="utf-8"))
    assert "--budget quick" in command  # the block claims quick: a fast, honest test
    shown, now = script.block_text(block), script.shown(script.run(command))
    if not recorded_releases():
        # the witnesses and searched margins are a search's samples, which follow numpy's,
        # scipy's and hypothesis' releases: under others, only every row, verdict and method
        shown, now = _unnumbered(shown), _unnumbered(now)
    assert shown == now, "README.md's output block is stale: run python scripts/readme_output.py"


def _unnumbered(text):
    """``text`` with every number one ``#`` (not a name's digits: C1, p2) and every run of blanks
    one space."""
    return re.sub(r"[ \t]+", " ", re.sub(r"(?<![\w.])[-+]?(?:\d+\.?\d*|\.\d+)(?:e[-+]?\d+)?", "#", text))


def test_unnumbered_keeps_the_words_and_drops_the_numbers():
    row = "C1   proved              0.3222  (p1=7.753, p2=-1.7e+11, theta=.5)"
    assert _unnumbered(row) == "C1 proved # (p1=#, p2=#, theta=#)"
    assert _unnumbered(row) != _unnumbered(row.replace("proved", "passed"))


def test_readme_output_drops_only_timing_lines():
    script = _readme_script()
    output = "── hybrid ──\nC1   proved   0.3\n\nresult: exit 1; budget quick, seed 0, 6.6 s\n"
    assert script.shown(output) == "── hybrid ──\nC1   proved   0.3"


def test_readme_keeps_the_two_newcomer_commands():
    text = README.read_text(encoding="utf-8")
    assert ("python3 -m venv .venv && .venv/bin/pip install . && .venv/bin/synverify verify "
            "--preset paper") in text
    assert 'python3 -m venv .venv && .venv/bin/pip install ".[test]" && .venv/bin/pytest' in text


def test_ci_runs_the_readmes_test_command():
    """.ci/run installs the test extra and runs the README's pytest command, word for word."""
    command = re.search(r'pip install "\.\[test\]" && \.venv/bin/(pytest[^\n`]*)', README.read_text(encoding="utf-8"))
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert command and '-m pip install --quiet ".[test]"' in ci
    assert command.group(1).strip() in [line.strip() for line in ci.splitlines()], command.group(1)


def test_readme_lists_every_exit_code():
    text = README.read_text(encoding="utf-8")
    for code in range(5):
        assert re.search(rf"^\| {code} \|", text, re.M), f"exit code {code} is not in the README's table"


@pytest.mark.parametrize("page", PAGES, ids=_page_id)
def test_no_page_sends_the_reader_to_files_outside_the_repository(page):
    assert "DESIGN.md" not in page.read_text(encoding="utf-8")


def _anchor(heading):
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower().replace("`", ""))
    return text.replace(" ", "-")


@pytest.mark.parametrize("page", PAGES, ids=_page_id)
def test_relative_links_resolve(page):
    text = page.read_text(encoding="utf-8")
    for target, anchor in re.findall(r"\]\(([^)#\s]*)(?:#([^)\s]*))?\)", text):
        if target.startswith(("http://", "https://", "mailto:")):
            continue
        path = (page.parent / target).resolve() if target else page
        assert path.exists(), f"{page.name}: link to missing {target}"
        if anchor:
            headings = re.findall(r"^#+ (.+)$", path.read_text(encoding="utf-8"), re.M)
            assert anchor in {_anchor(h) for h in headings}, f"{page.name}: no heading #{anchor} in {target}"


def test_format_page_documents_every_key_of_the_loader():
    page = (ROOT / "docs" / "format.md").read_text(encoding="utf-8")
    for section, table in synverify.preset("paper").to_toml_dict().items():
        assert f"[{section}]" in page
        for key in table:
            assert f"`{section}.{key}`" in page, f"docs/format.md does not document {section}.{key}"


def test_checks_page_has_a_section_per_condition():
    page = (ROOT / "docs" / "checks.md").read_text(encoding="utf-8")
    from synverify.verify import CONDITIONS

    for condition in (*CONDITIONS, "Ψ", "S"):
        assert re.search(rf"^## {condition} — ", page, re.M), condition
