"""Any design: the circle example, a user's own design through every door, and round trips."""

import json
import math
import os
import pickle
import re
import subprocess
import sys
from pathlib import Path

import pytest

from synverify.certificate import SCHEMA, Certificate, design_of, load_certificate
from synverify.checks.result import Verdict
from synverify.errors import ParameterError
from synverify.registry import design_from_data, load_design, preset_design
from synverify.search.budget import budget
from synverify.verify import certify

README = Path(__file__).resolve().parents[1] / "README.md"
P, S = Verdict.PROVED, Verdict.PASSED


def _circle_gap(gamma, thetas):
    return max(1 - math.cos(t) - gamma * t * t / 2 for t in thetas)


@pytest.fixture(scope="module")
def circle_certificate(circle_quick_json):
    return Certificate.from_json(json.loads(circle_quick_json.read_text(encoding="utf-8")))


def test_circle_preset_verdicts_and_gap(circle_certificate):
    """Gap 1 − γπ²/8 by hand (the closed form); C3 and T proved (dissipation identity and
    tangency ∇e·ẋ ≡ 0); the quick budget leaves the interval engine short of C1, C2 and Ψ on
    S¹ × ℝ (standard proves them, below), so they and C4 are proved or inconclusive, never passed."""
    r = circle_certificate.results["hybrid"]
    assert r["C4"].details["gap"] == pytest.approx(1 - 0.2 * math.pi ** 2 / 8, abs=1e-9)
    assert {c: r[c].status for c in ("C3", "T")} == {"C3": P, "T": P}
    assert {r[c].status for c in ("C1", "C2", "C4", "Ψ")} <= {P, Verdict.INCONCLUSIVE}
    points = r["Ψ"].details["critical_points"]
    assert sorted((round(p["point"]["x1"], 9), p["desired"]) for p in points) == [(-1.0, False), (1.0, True)]


def test_circle_preset_is_proved_by_the_engine_at_standard(circle_standard_certificate):
    """Every condition proved without analytic arguments: the Lagrangian Taylor box at 𝒜 and
    paving (C2), Krawczyk on the Lagrange-augmented system plus the exterior (Ψ), μ on the
    enclosures (C4, the closed-form gap inside the enclosure)."""
    cert = circle_standard_certificate
    r = cert.results["hybrid"]
    assert {c: r[c].status for c in ("C1", "C2", "C3", "C4", "T", "Ψ")} == dict.fromkeys(
        ("C1", "C2", "C3", "C4", "T", "Ψ"), P)
    assert float(r["C4"].details["gap_enclosure"].mid()) == pytest.approx(1 - 0.2 * math.pi ** 2 / 8, abs=1e-9)
    assert cert.exit_code == 0


def test_a_users_circle_file_gives_the_closed_form_gap(tmp_path):
    path = tmp_path / "my_circle.toml"
    path.write_text('[design]\nname = "circle"\n[circle]\ngamma = 0.1\nk = 2.0\nk_theta = 0.5\n'
                    'theta_set = [-2.0, 2.0]\ndelta = 0.2\n', encoding="utf-8")
    cert = certify(load_design(path), budget=budget("quick"), simulate=False)
    assert cert.results["hybrid"]["C4"].details["gap"] == pytest.approx(_circle_gap(0.1, [2.0]), abs=1e-9)


def test_circle_with_gap_below_delta_is_falsified():
    design = design_from_data({"design": {"name": "circle"}, "circle": {
        "gamma": 0.2, "k": 1.0, "k_theta": 1.0, "theta_set": [-0.5, 0.5], "delta": 0.3}})
    cert = certify(design, budget=budget("quick"), simulate=False)
    c4 = cert.results["hybrid"]["C4"]
    assert c4.status == Verdict.FALSIFIED and c4.details["gap"] == pytest.approx(_circle_gap(0.2, [0.5]), abs=1e-9)


def _readme_file(name):
    text = README.read_text(encoding="utf-8")
    match = re.search(rf"<!-- file: {re.escape(name)} -->\n```\w+\n(.*?)```", text, re.S)
    assert match, f"README has no block for {name}"
    return match.group(1)


@pytest.fixture()
def user_design(tmp_path):
    """The README's own-design example, as the files a newcomer would copy."""
    (tmp_path / "my_design.py").write_text(_readme_file("my_design.py"), encoding="utf-8")
    (tmp_path / "my_design.toml").write_text(_readme_file("my_design.toml"), encoding="utf-8")
    return tmp_path


def _run(args, cwd, env=None):
    return subprocess.run([sys.executable, "-m", "synverify.cli", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=600)


def test_readme_user_design_verifies_and_simulates(user_design):
    verify = _run(["verify", "my_design.toml", "--budget", "quick", "--json", "c.json"], user_design)
    assert verify.returncode == 0, verify.stdout + verify.stderr   # see the README: every condition proved
    table = verify.stdout.split("── what it means")[0]
    assert all(f"{c:<5}proved" in table for c in ("C1", "C2", "C3", "C4", "T", "Ψ")), table
    data = json.loads((user_design / "c.json").read_text(encoding="utf-8"))
    assert data["schema"] == SCHEMA and data["design"]["module"].endswith("my_design.py:build")
    assert data["quadruples"]["hybrid"]["conditions"]["C4"]["gap"] == pytest.approx(6.6943, abs=1e-4)
    run = _run(["simulate", "my_design.toml", "--x0", "4", "--T", "200"], user_design)
    assert run.returncode == 0, run.stderr
    assert re.search(r"hybrid\s+4\s+1\s", run.stdout), run.stdout   # one jump out of the valley


def test_a_design_module_in_a_package(tmp_path):
    """module = "pkg.mod:build", importable from PYTHONPATH, with a [smooth] construction: every
    condition of both quadruples proved at quick. Prop. 1's C3 is the dissipation identity on a
    V with the float 4.0 of the file: it reduces to 0 only in exact arithmetic (sympy's Float
    arithmetic left 1e-13 and C3, Ψ and C4 inconclusive), so the quadruple holds exact values."""
    package = tmp_path / "mypkg"
    package.mkdir()
    (package / "__init__.py").write_text("", encoding="utf-8")
    (package / "valleys.py").write_text(_readme_file("my_design.py"), encoding="utf-8")
    toml = _readme_file("my_design.toml").replace('"my_design.py:build"', '"mypkg.valleys:build"')
    (tmp_path / "d.toml").write_text(toml + "\n[smooth]\ngamma_s = 0.02\nk_eta = 10.0\ndelta_s = 0.1\n",
                                     encoding="utf-8")
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}
    verify = _run(["verify", "d.toml", "--budget", "quick", "--no-simulate", "--controller", "both"],
                  tmp_path, env)
    assert verify.returncode == 0, verify.stdout + verify.stderr
    smooth = verify.stdout.split("── smooth quadruple")[1].split("── what it means")[0]
    assert all(f"{c:<5}proved" in smooth for c in ("C1", "C2", "C3", "C4", "A1", "T", "Ψ")), smooth
    assert "dissipation certificate" in smooth.split("C3")[1].split("C4")[0], smooth


def test_round_trip_certificate_to_design(tmp_path, circle_certificate):
    path = tmp_path / "c.json"
    path.write_text(json.dumps(circle_certificate.to_json()), encoding="utf-8")
    data = load_certificate(path)
    again = design_of(data)
    assert again.parameters == preset_design("circle").parameters
    assert again.hybrid.V == preset_design("circle").hybrid.V


def test_designs_pickle_as_plain_data(user_design):
    for design in (preset_design("paper"), preset_design("circle"),
                   load_design(user_design / "my_design.toml")):
        again = pickle.loads(pickle.dumps(design))
        assert type(again) is type(design) and again.parameters == design.parameters
        assert again.controllers == design.controllers


@pytest.mark.parametrize("table, key", [
    ({"name": "moon"}, "design.name"),
    ({"module": "no_such_module_xyz:build"}, "design.module"),
    ({"module": "json:nothing"}, "design.module"),
    ({"name": "circle", "module": "x:y"}, "design"),
    ({"flavour": "x"}, "design.flavour"),
])
def test_bad_design_tables_name_the_key(table, key):
    with pytest.raises(ParameterError) as caught:
        design_from_data({"design": table})
    assert str(caught.value).startswith(key + ":")


def test_a_builder_that_fails_is_a_user_error(tmp_path):
    (tmp_path / "bad.py").write_text("def build(p):\n    return 1 / 0\n", encoding="utf-8")
    (tmp_path / "bad.toml").write_text('[design]\nmodule = "bad.py:build"\n', encoding="utf-8")
    result = _run(["verify", "bad.toml", "--budget", "quick"], tmp_path)
    assert result.returncode == 2 and result.stderr.count("\n") == 1
    assert "ZeroDivisionError" in result.stderr


def test_certificate_of_another_kind_is_refused(tmp_path):
    path = tmp_path / "x.json"
    path.write_text('{"schema": "something-else"}', encoding="utf-8")
    with pytest.raises(ParameterError, match="certificate"):
        load_certificate(path)


def test_an_entry_point_registers_a_design(monkeypatch):
    """Another package's design, found by name in the entry-point group synverify.designs."""
    from importlib import metadata

    import synverify.registry as registry
    from synverify.circle import CircleDesign

    class Renamed(CircleDesign):
        name = "my-circle"

    point = metadata.EntryPoint("my-circle", "x:y", registry.ENTRY_POINTS)
    monkeypatch.setattr(metadata.EntryPoint, "load", lambda self: Renamed)
    monkeypatch.setattr(metadata, "entry_points",
                        lambda group=None: [point] if group == registry.ENTRY_POINTS else [])
    circle = preset_design("circle").parameters
    design = design_from_data({"design": {"name": "my-circle"}, **circle})
    assert isinstance(design, Renamed) and design.spec == {"name": "my-circle"}
