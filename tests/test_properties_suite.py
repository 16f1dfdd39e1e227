"""Quality tests of the property suites: the package's suite for any design
(``pytest --pyargs synverify.properties``) passes on the presets of every built-in design and on
the README's own design, run from another directory as a user would; on deliberately broken
designs it FAILS — exactly the properties of the broken condition — and prints the shrunk
counterexample in the design's own coordinates; a bad design file is a usage error in one line.
The repository's navigation-only suite (``properties/``) is checked on its broken designs too.
The package's suite on the paper preset itself is ``properties/test_generic.py`` of this very
run (the README's ``pytest`` runs both folders), so it is not run again in a subprocess here.

Every case is a ``python -m pytest`` subprocess under the smoke profile (the CI profile's
settings, derandomized, with a quarter of its examples: what is tested here is the plugin and
that each break is caught, not the examples' number; the CI profile's runs are this very run's
``properties/``); the cases run concurrently, a few at a time.
"""

import os
import re
import subprocess
import sys
import time
from importlib.metadata import entry_points
from pathlib import Path
from types import SimpleNamespace

import pytest

from synverify.navigation.params import preset
from synverify.pytest_plugin import PROFILE_SMOKE

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
pytestmark = pytest.mark.slow

CONCURRENT = 3
"""Cases running at once (each process holds sympy, numpy and the compiled design)."""

SUITE = ["--pyargs", "synverify.properties"]
QUADRUPLES = ("hybrid", "smooth", "backstepping")


def write_parameters(path, params):
    """A navigation parameter file of ``params`` (TOML, docs/format.md)."""
    text = "".join(f"[{section}]\n" + "".join(f"{k} = {v!r}\n" for k, v in table.items())
                   for section, table in params.to_toml_dict().items())
    path.write_text(text, encoding="utf-8")
    return path


def readme_file(name):
    """The README's block for ``name`` (``<!-- file: name -->`` followed by a fenced block)."""
    text = README.read_text(encoding="utf-8")
    match = re.search(rf"<!-- file: {re.escape(name)} -->\n```\w+\n(.*?)```", text, re.S)
    assert match, f"README has no block for {name}"
    return match.group(1)


# name: (where it runs, arguments); "user" is a directory outside the repository holding the
# README's my_design.py and my_design.toml and the other files, "repo" the repository root
CASES = {
    "circle": ("user", SUITE + ["--synverify-preset", "circle", "-rs"]),
    "two-obstacles": ("user", SUITE + ["--synverify-preset", "two-obstacles"]),
    "readme design": ("user", SUITE + ["--synverify-config", "my_design.toml", "-rs"]),
    "varpi-sign": ("user", SUITE + ["--synverify-preset", "paper", "--synverify-break", "varpi-sign"]),
    "circle gap": ("user", SUITE + ["--synverify-config", "circle_gap.toml"]),
    "kappa-sign": ("repo", ["properties", "-k", "c3 and not solutions", "--synverify-break", "kappa-sign"]),
    "delta": ("repo", ["properties", "-k", "c4", "--synverify-config", "{delta}"]),
    "gamma_theta": ("repo", ["properties", "-k", "c4", "--synverify-config", "{gamma_theta}"]),
    "bad file": ("repo", ["properties", "--synverify-config", "{bad}"]),
    "bad design": ("user", SUITE + ["--synverify-config", "missing_module.toml"]),
    "bad preset": ("user", SUITE + ["--synverify-preset", "nope"]),
}


def _files(user):
    """The design files of the cases, in ``user`` (a directory outside the repository)."""
    (user / "my_design.py").write_text(readme_file("my_design.py"), encoding="utf-8")
    (user / "my_design.toml").write_text(readme_file("my_design.toml"), encoding="utf-8")
    circle = (ROOT / "synverify" / "presets" / "circle.toml").read_text(encoding="utf-8")
    gap = re.sub(r"(?m)^delta = 0\.3\b", "delta = 0.9", circle)  # above the gap 1 − γπ²/8 = 0.7533
    assert gap != circle
    (user / "circle_gap.toml").write_text(gap, encoding="utf-8")
    (user / "missing_module.toml").write_text('[design]\nmodule = "missing.py:build"\n', encoding="utf-8")
    paper = preset("paper")
    files = {"delta": write_parameters(user / "delta.toml", paper.replace(delta=0.2)),
             "gamma_theta": write_parameters(user / "gamma_theta.toml", paper.replace(gamma_theta=10.0)),
             "bad": user / "bad.toml"}
    files["bad"].write_text(files["delta"].read_text().replace("delta = 0.2", "delta = -1.0"))
    return files


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    if not any(ep.name == "synverify" for ep in entry_points(group="pytest11")):
        pytest.skip("the pytest11 entry point is not registered: pip install -e . first")
    user = tmp_path_factory.mktemp("user")
    files = _files(user)
    # the user's runs see synverify as installed, nothing of the repository's tree
    user_env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    envs = {"user": {**user_env, "CI": "true"}, "repo": {**os.environ, "CI": "true", "PYTHONPATH": str(ROOT)}}
    cwds = {"user": user, "repo": ROOT}
    logs = tmp_path_factory.mktemp("logs")
    pending, running, results = list(CASES.items()), {}, {}
    while pending or running:
        while pending and len(running) < CONCURRENT:
            name, (where, args) = pending.pop(0)
            command = [sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "--hypothesis-profile",
                       PROFILE_SMOKE, *(a.format(**files) for a in args)]
            out, err = (open(logs / f"{name}.{k}", "w+", encoding="utf-8") for k in ("out", "err"))
            running[name] = (time.monotonic(), out, err, subprocess.Popen(
                command, cwd=cwds[where], env=envs[where], stdout=out, stderr=err, text=True))
        done = [name for name, (*_, process) in running.items() if process.poll() is not None]
        if not done:
            time.sleep(0.2)
            assert all(time.monotonic() - started < 600 for started, *_ in running.values()), running
            continue
        for name in done:
            started, out, err, process = running.pop(name)
            out.seek(0)
            err.seek(0)
            text, error = out.read(), err.read()
            out.close()
            err.close()
            failed = re.findall(r"^FAILED \S*?::(\S+)", text, flags=re.M)
            results[name] = SimpleNamespace(code=process.returncode, out=text, err=error,
                                            failed=set(failed), seconds=time.monotonic() - started)
    return results


def show(run):
    return f"exit {run.code}\n--- stdout ---\n{run.out[-6000:]}\n--- stderr ---\n{run.err[-2000:]}"


def _passed(run):
    match = re.search(r"(\d+) passed", run.out)
    return int(match.group(1)) if match else 0


@pytest.mark.parametrize("case, design", [("circle", "preset circle (circle)"),
                                          ("two-obstacles", "preset two-obstacles (two-obstacles)")])
def test_the_suite_passes_on_every_built_in_design(runs, case, design):
    run = runs[case]
    assert run.code == 0, show(run)
    assert f"synverify: design from {design}" in run.out, show(run)
    # Definition 1, the jumps and the simulations ran on the nominal quadruple at least
    assert _passed(run) >= 9, show(run)


def test_a_missing_construction_is_skipped_with_the_reason(runs):
    run = runs["circle"]
    assert "the design has no smooth quadruple" in run.out and "[smooth] table" in run.out, show(run)
    assert "Assumption 1 is a hypothesis of the constructions" in run.out, show(run)


def test_the_suite_passes_on_the_readme_design_from_its_directory(runs):
    """`pytest --pyargs synverify.properties --synverify-config my_design.toml`, as the README
    says, from the directory of the two files (no conftest, nothing of the repository)."""
    run = runs["readme design"]
    assert run.code == 0, show(run)
    assert re.search(r"synverify: design from file my_design\.toml \(module \S*my_design\.py:build\)",
                     run.out), show(run)
    assert _passed(run) >= 9 and "rootdir: " + str(ROOT) not in run.out, show(run)


def test_a_flipped_varpi_fails_exactly_the_C3_properties(runs):
    """ϖ ↦ −ϖ on the paper's design: V increases next to the points where ẋ = 0, so C3 fails on
    every quadruple, pointwise and along simulations; every other property still passes."""
    run = runs["varpi-sign"]
    assert run.code == 1, show(run)
    assert "synverify: design from preset paper (navigation)" in run.out, show(run)
    expected = {f"test_c3_V_does_not_increase_along_{where}[{q}]"
                for where in ("flows", "solutions") for q in QUADRUPLES}
    assert run.failed == expected, show(run)
    assert re.search(r"C3 \(eqn:prop_kappa\) fails for the hybrid quadruple at p = \([^)]*\), θ = \S+: "
                     r"V̇ = ⟨∇V, F⟩ = \d", run.out), show(run)
    assert "Draw 1 (z): array(" in run.out and "Draw 1 (start): array(" in run.out, show(run)


def test_a_flipped_kappa_fails_the_C3_properties(runs):
    run = runs["kappa-sign"]
    assert run.code == 1, show(run)
    assert {f"test_c3_V_does_not_increase_along_flows[{q}]" for q in QUADRUPLES} <= run.failed, show(run)
    assert all(f.startswith("test_c3_") for f in run.failed), show(run)
    assert "Falsifying example" in run.out or "Failing test case" in run.out, show(run)


def test_a_circle_with_delta_above_its_gap_fails_exactly_C4(runs):
    """δ = 0.9 above the circle's gap μ(−e₁, 0) = 1 − γπ²/8 = 0.7533: only C4 fails, at the
    undesired critical point, printed in the circle's coordinates (x, θ)."""
    run = runs["circle gap"]
    assert run.code == 1, show(run)
    assert run.failed == {"test_c4_gap_at_every_equilibrium_found[hybrid]"}, show(run)
    assert re.search(r"C4 \(eqn:mu_V_delta\) fails for the hybrid quadruple at x = \(-1, \S+\), θ = \S+: "
                     r"μ_\{V,Θ\} = 0\.753259\d* ≤ δ = 0\.9", run.out), show(run)


@pytest.mark.parametrize("case", ["delta", "gamma_theta"])
def test_a_gap_below_delta_fails_C4(runs, case):
    """δ = 0.2 or γ_θ = 10 puts δ above the gap μ(p*, 0): exactly the C4 properties fail."""
    run = runs[case]
    assert run.code == 1, show(run)
    assert {"test_c4_gap_at_the_undesired_critical_point[hybrid]",
            "test_c4_gap_at_every_equilibrium_found[hybrid]"} <= run.failed, show(run)
    assert all("test_c4_" in f for f in run.failed), show(run)
    # the condition, the numbers, and the shrunk counterexample in the paper's terms
    assert "C4 (eqn:mu_V_delta) fails for the hybrid quadruple at p = (" in run.out, show(run)
    assert re.search(r"μ_\{V,Θ\} = 0\.\d+ ≤ δ = " + ("0.2" if case == "delta" else "0.0365"), run.out), show(run)
    assert "Draw 1 (start)" in run.out and re.search(r"θ = -?\d", run.out), show(run)


@pytest.mark.parametrize("case, line", [
    ("bad file", "ERROR: --synverify-config: hybrid.delta: must be > 0 (got -1.0)"),
    ("bad design", re.compile(r"ERROR: --synverify-config: design\.module: the design file's Python "
                              r"module does not exist \(got '.*missing\.py'\)")),
    ("bad preset", "ERROR: --synverify-preset: unknown preset 'nope'; choose one of circle, fig2, "
                   "paper, torus-6d, two-obstacles"),
])
def test_a_bad_design_is_a_usage_error_with_one_line(runs, case, line):
    run = runs[case]
    assert run.code == pytest.ExitCode.USAGE_ERROR, show(run)
    lines = [text for text in run.err.splitlines() if text.strip()]
    assert len(lines) == 1, show(run)
    assert (line.fullmatch(lines[0]) if isinstance(line, re.Pattern) else lines[0] == line), show(run)
