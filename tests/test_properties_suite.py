"""Quality tests of the property suite (``properties/``): on deliberately broken designs it must
FAIL, for the right reason, and print the shrunk counterexample in the paper's terms.

Each case runs ``python -m pytest properties -k … --synverify-config/--synverify-break …`` in a
subprocess under the CI profile (derandomized); the cases run concurrently.
"""

import os
import re
import subprocess
import sys
from importlib.metadata import entry_points
from pathlib import Path
from types import SimpleNamespace

import pytest

from synverify.navigation.params import preset

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow


def write_parameters(path, params):
    """A parameter file of ``params`` (TOML, docs/format.md)."""
    text = "".join(f"[{section}]\n" + "".join(f"{k} = {v!r}\n" for k, v in table.items())
                   for section, table in params.to_toml_dict().items())
    path.write_text(text, encoding="utf-8")
    return path


CASES = {
    "paper": ["-k", "c3 or c4"],
    "delta": ["-k", "c4", "--synverify-config", "{delta}"],
    "gamma_theta": ["-k", "c4", "--synverify-config", "{gamma_theta}"],
    "varpi-sign": ["-k", "c3", "--synverify-break", "varpi-sign"],
    "kappa-sign": ["-k", "c3", "--synverify-break", "kappa-sign"],
    "bad file": ["--synverify-config", "{bad}"],
}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    if not any(ep.name == "synverify" for ep in entry_points(group="pytest11")):
        pytest.skip("the pytest11 entry point is not registered: pip install -e . first")
    folder = tmp_path_factory.mktemp("designs")
    paper = preset("paper")
    files = {"delta": write_parameters(folder / "delta.toml", paper.replace(delta=0.2)),
             "gamma_theta": write_parameters(folder / "gamma_theta.toml", paper.replace(gamma_theta=10.0)),
             "bad": folder / "bad.toml"}
    files["bad"].write_text(files["delta"].read_text().replace("delta = 0.2", "delta = -1.0"))
    env = {**os.environ, "CI": "true", "PYTHONPATH": str(ROOT)}
    processes = {
        name: subprocess.Popen([sys.executable, "-m", "pytest", "properties", "-q", "-p", "no:cacheprovider",
                                *(a.format(**files) for a in args)],
                               cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for name, args in CASES.items()}
    results = {}
    for name, process in processes.items():
        out, err = process.communicate(timeout=600)
        failed = re.findall(r"^FAILED (\S+)", out, flags=re.M)
        results[name] = SimpleNamespace(code=process.returncode, out=out, err=err, failed=failed)
    return results


def show(run):
    return f"exit {run.code}\n--- stdout ---\n{run.out[-6000:]}\n--- stderr ---\n{run.err[-2000:]}"


def test_the_selected_properties_pass_on_the_paper_design(runs):
    run = runs["paper"]
    assert run.code == 0, show(run)


@pytest.mark.parametrize("case", ["delta", "gamma_theta"])
def test_a_gap_below_delta_fails_C4(runs, case):
    """δ = 0.2 or γ_θ = 10 puts δ above the gap μ(p*, 0): exactly the C4 properties fail."""
    run = runs[case]
    assert run.code == 1, show(run)
    assert {"test_c4_gap_at_the_undesired_critical_point[hybrid]",
            "test_c4_gap_at_every_equilibrium_found[hybrid]"} <= {f.split("::")[-1] for f in run.failed}, show(run)
    assert all("test_c4_" in f for f in run.failed), show(run)
    # the condition, the numbers, and the shrunk counterexample in the paper's terms
    assert "C4 (eqn:mu_V_delta) fails for the hybrid quadruple at p = (" in run.out, show(run)
    assert re.search(r"μ_\{V,Θ\} = 0\.\d+ ≤ δ = " + ("0.2" if case == "delta" else "0.0365"), run.out), show(run)
    assert "Draw 1 (start)" in run.out and re.search(r"θ = -?\d", run.out), show(run)


@pytest.mark.parametrize("case", ["varpi-sign", "kappa-sign"])
def test_a_sign_flip_fails_C3(runs, case):
    """ϖ ↦ −ϖ or κ ↦ −κ: V increases somewhere, so the C3 properties fail on every quadruple."""
    run = runs[case]
    assert run.code == 1, show(run)
    failed = {f.split("::")[-1] for f in run.failed}
    assert {f"test_c3_V_does_not_increase_along_flows[{q}]" for q in ("hybrid", "smooth", "backstepping")} <= failed, show(run)
    assert all("test_c3_" in f for f in run.failed), show(run)
    assert re.search(r"C3 \(eqn:prop_kappa\) fails for the hybrid quadruple at p = \([^)]*\), θ = \S+: "
                     r"V̇ = ⟨∇V, F⟩ = \d", run.out), show(run)
    assert "Falsifying example" in run.out or "Failing test case" in run.out, show(run)
    assert "Draw 1 (z): array(" in run.out, show(run)


def test_a_bad_file_is_a_usage_error_with_one_line(runs):
    run = runs["bad file"]
    assert run.code == pytest.ExitCode.USAGE_ERROR, show(run)
    lines = [line for line in run.err.splitlines() if line.strip()]
    assert lines == ["ERROR: --synverify-config: hybrid.delta: must be > 0 (got -1.0)"], show(run)
