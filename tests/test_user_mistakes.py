"""A newcomer's mistakes in a design of their own, each one line on stderr and exit code 2.

Every case is a small design file and builder a user could write (a NaN in Θ, an infinite search
box, a builder that calls sys.exit or returns None …), run through ``synverify verify`` as they
would; then the builder path a certificate records (the folder moves, the builder changes), the
``--horizon`` and ``--debug`` options, the terminal table's reasons, and the pytest plugin in an
unrelated test suite.
"""

import json
import os
import shutil
import subprocess
import sys
import textwrap
import types

import numpy as np
import pytest
import sympy as sp

from synverify import Quadruple
from synverify.certificate import design_of, load_certificate
from synverify.cli import main
from synverify.errors import ModelError, SynverifyError

BUILDERS = textwrap.dedent('''
    import sys
    import numpy as np
    import sympy as sp
    from synverify import Quadruple

    X, T, A = sp.symbols("x theta a", real=True)


    def make(**changes):
        V = (X - T) ** 2 / 2 + T ** 2 / 20
        fields = dict(name="hybrid", x=(X,), theta=(T,), f=sp.Matrix([0]), g=sp.Matrix([1]), V=V,
                      kappa=sp.Matrix([-sp.diff(V, X)]), varpi=sp.Matrix([-sp.diff(V, T)]),
                      Theta=((3.0,),), delta=1.0, desired=((0.0, 0.0),), domain=(), parameters={},
                      search_box=(np.array([-10.0, -10.0]), np.array([10.0, 10.0])))
        fields.update(changes)
        return Quadruple(**fields)


    def scaled(a):
        V = a * (X - T) ** 2 / 2 + T ** 2 / 20
        return make(V=V, kappa=sp.Matrix([-sp.diff(V, X)]), varpi=sp.Matrix([-sp.diff(V, T)]),
                    parameters={A: a})


    def good(p): return make()
    def theta_nan(p): return make(Theta=((float("nan"),),))
    def exits(p): sys.exit(0)
    def infinite_box(p): return make(search_box=(np.array([-np.inf, -10.0]), np.array([np.inf, 10.0])))
    def nan_parameter(p): return scaled(float("nan"))
    def infinite_parameter(p): return scaled(float("inf"))
    def short_desired(p): return make(desired=((0.0,),))
    def nothing(p): return None
    def number(p): return 3
    def raises(p): return helper()
    def helper(): raise KeyError("height")
''')


@pytest.fixture()
def designs(tmp_path, monkeypatch):
    """A folder with the builders and one design file per builder, as the working directory."""
    (tmp_path / "builders.py").write_text(BUILDERS, encoding="utf-8")
    for name in ("good", "theta_nan", "exits", "infinite_box", "nan_parameter", "infinite_parameter",
                 "short_desired", "nothing", "number", "raises"):
        (tmp_path / f"{name}.toml").write_text(f'[design]\nmodule = "builders.py:{name}"\n', encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def run(capsys, *args):
    """``synverify ARGS`` in this process: (exit code, stdout, stderr)."""
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def one_line(code, err):
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("synverify: error: ") and "Traceback" not in err, err
    return err


@pytest.mark.parametrize("name, expected", [
    # each exited 0 (NaN in Θ, sys.exit(0)) or 4 with a traceback (the others) before the fix
    ("theta_nan", ["Quadruple('hybrid').Theta", "builders.py:theta_nan", "finite", "(got ((nan,),))"]),
    ("exits", ["design.module", "builders.py:exits", "called sys.exit(0)"]),
    ("infinite_box", ["Quadruple('hybrid').search_box", "finite", "inf"]),
    ("nan_parameter", ["Quadruple('hybrid').parameters[a]", "finite real number", "(got nan)"]),
    ("infinite_parameter", ["Quadruple('hybrid').parameters[a]", "(got inf)"]),
    ("short_desired", ["Quadruple('hybrid').desired", "each 2 finite numbers", "(got ((0.0,),))"]),
    ("nothing", ["design.module", "builders.py:nothing", "must return a Quadruple", "it returned None"]),
    ("number", ["design.module", "builders.py:number", "it returned int 3"]),
])
def test_a_broken_builder_is_one_line_naming_the_field(designs, capsys, name, expected):
    code, out, err = run(capsys, "verify", f"{name}.toml", "--budget", "quick", "--no-simulate")
    line = one_line(code, err)
    for text in expected:
        assert text in line, line
    assert out == ""


def test_a_builders_exception_points_to_debug_which_shows_the_traceback(designs, capsys):
    code, _, err = run(capsys, "verify", "raises.toml", "--budget", "quick")
    line = one_line(code, err)
    assert "builders.py:raises raised KeyError: 'height'" in line
    assert line.rstrip().endswith("run with --debug for the traceback")
    code, _, err = run(capsys, "verify", "raises.toml", "--budget", "quick", "--debug")
    assert code == 2
    lines = err.strip().splitlines()
    assert lines[0] == "Traceback (most recent call last):"
    assert any("builders.py" in line and "in helper" in line for line in lines), err
    assert lines[-1].startswith("synverify: error: design.module:") and "--debug" not in lines[-1]


def test_sys_exit_anywhere_in_a_run_is_a_user_mistake(designs, capsys, monkeypatch):
    """A design's code that exits later than its builder (a hook) still gives one line, exit 2."""
    import synverify.cli.verify as verify

    def exiting(args):
        raise SystemExit(0)

    monkeypatch.setattr(verify, "run", exiting)
    code, _, err = run(capsys, "verify", "good.toml")
    assert "called sys.exit(0)" in one_line(code, err)


@pytest.mark.parametrize("field, value, key", [
    ("Theta", ((float("nan"),),), "Theta"),
    ("Theta", (), "Theta"),
    ("Theta", ((1.0, 2.0),), "Theta"),
    ("delta", 0.0, "delta"),
    ("delta", float("inf"), "delta"),
    ("desired", ((0.0, float("nan")),), "desired"),
    ("search_box", (np.array([-1.0, 0.0]), np.array([1.0, 0.0])), "search_box"),
    ("search_box", (np.array([-1e308, -1.0]), np.array([1e308, 1.0])), "search_box"),
    ("f", [0], "f"),
    ("V", sp.Matrix([1]), "V"),
    ("x", ("x",), "x"),
    ("parameters", {"a": 1.0}, "parameters"),
])
def test_a_quadruple_checks_its_own_data(field, value, key):
    """Quadruple(...) refuses bad data with a ModelError naming the field and showing the value
    (before: NaN, infinite and overflowing values were accepted, wrong types were AttributeErrors)."""
    x, theta = sp.symbols("x theta", real=True)
    V = (x - theta) ** 2 / 2
    fields = dict(name="hybrid", x=(x,), theta=(theta,), f=sp.Matrix([0]), g=sp.Matrix([1]), V=V,
                  kappa=sp.Matrix([theta - x]), varpi=sp.Matrix([x - theta]), Theta=((3.0,),),
                  delta=1.0, desired=((0.0, 0.0),), domain=(), parameters={},
                  search_box=(np.array([-10.0, -10.0]), np.array([10.0, 10.0])))
    with pytest.raises(ModelError) as caught:
        Quadruple(**{**fields, field: value})
    assert isinstance(caught.value, SynverifyError) and isinstance(caught.value, ValueError)
    assert caught.value.key == f"Quadruple('hybrid').{key}", str(caught.value)
    assert str(caught.value).count("\n") == 0


def verify_good(capsys, folder, *extra):
    code, out, err = run(capsys, "verify", str(folder / "good.toml"), "--budget", "quick",
                         "--json", str(folder / "c.json"), *extra)
    assert code in (0, 3), out + err
    return out


def test_a_certificate_finds_its_builder_after_the_folder_moved(designs, capsys, monkeypatch):
    """The certificate records the builder relative to the design file, with its sha256: the moved
    folder re-checks (before: only the absolute path was recorded and the builder was not found),
    and so does a certificate copied elsewhere alone (from the builder's path at verification)."""
    verify_good(capsys, designs, "--no-simulate")
    data = json.loads((designs / "c.json").read_text(encoding="utf-8"))
    table = data["design"]
    assert table["module"] == "builders.py:good" and table["design_file"] == "good.toml"
    assert len(table["builder_sha256"]) == 64 and table["builder_file"] == str(designs / "builders.py")
    alone = designs.parent / (designs.name + "_certificate")   # the certificate copied elsewhere alone
    alone.mkdir()
    shutil.copy(designs / "c.json", alone / "c.json")
    assert run(capsys, "recheck", str(alone / "c.json"))[0] == 0
    moved = designs.parent / (designs.name + "_moved")   # the folder moved: its old path is gone
    shutil.move(str(designs), moved)
    monkeypatch.chdir(moved.parent)
    code, out, err = run(capsys, "recheck", str(moved / "c.json"))
    assert code == 0, out + err
    assert "only re-run with the evaluator that proved it (not independent)" in out
    design = design_of(load_certificate(moved / "c.json"), moved / "c.json")
    assert design.hybrid.Theta == ((3.0,),)
    with open(moved / "builders.py", "a", encoding="utf-8") as builder:
        builder.write("# changed\n")
    code, _, err = run(capsys, "recheck", str(moved / "c.json"))
    line = one_line(code, err)
    assert "design.builder_sha256" in line and str(moved / "builders.py") in line and "changed" in line


def test_report_accepts_the_moved_certificate_and_refuses_a_changed_builder(designs, capsys, tmp_path_factory):
    from synverify.cli.common import matching_certificate
    from synverify.errors import OptionError
    from synverify.registry import load_design

    verify_good(capsys, designs, "--no-simulate")
    moved = tmp_path_factory.mktemp("elsewhere") / "design"
    shutil.copytree(designs, moved)
    data = load_certificate(moved / "c.json")
    matching_certificate(load_design(moved / "good.toml"), data, "c.json")  # accepted
    older = {**data, "design": {"module": f"{designs / 'builders.py'}:good"}}  # an older certificate
    matching_certificate(load_design(designs / "good.toml"), older, "c.json")
    assert design_of(older).hybrid.delta == 1.0
    (moved / "builders.py").write_text(BUILDERS + "# changed\n", encoding="utf-8")
    with pytest.raises(OptionError, match="another version of the builder"):
        matching_certificate(load_design(moved / "good.toml"), data, "c.json")


@pytest.mark.parametrize("value", ["0", "-5", "inf", "nan", "1e13", "ten", "１０"])
def test_horizon_must_be_a_positive_finite_number_of_seconds(designs, capsys, value):
    code, _, err = run(capsys, "verify", "good.toml", "--budget", "quick", f"--horizon={value}")
    line = one_line(code, err)
    assert line.startswith("synverify: error: --horizon: must be a number of seconds") and value in line


def test_horizon_with_no_simulate_is_refused(designs, capsys):
    code, _, err = run(capsys, "verify", "good.toml", "--horizon", "10", "--no-simulate")
    assert "--horizon" in one_line(code, err) and "--no-simulate" in err


def test_horizon_is_used_and_recorded(designs, capsys):
    """verify --horizon replaces the budget's confirmation horizon; the certificate records it."""
    out = verify_good(capsys, designs, "--horizon", "0.5")
    data = json.loads((designs / "c.json").read_text(encoding="utf-8"))
    assert data["budget"] == "quick" and data["horizon"] == 0.5
    assert "horizon 0.5 s" in out
    confirmation = data["confirmations"]["hybrid"]
    assert confirmation["status"] == "inconclusive", confirmation   # 0.5 s is too short to converge
    assert "--horizon SECONDS" in out


def test_the_table_prints_why_a_condition_is_inconclusive():
    """The reason of an inconclusive (or falsified) verdict reaches the terminal, not only the JSON
    (before: only the summary's one line per condition; Ψ's and C3's reasons never)."""
    from synverify.checks.result import CheckResult, Verdict
    from synverify.report.table import render_table

    def result(condition, status, message, **details):
        return CheckResult(condition, status, None, None, "a method", message, details=details)

    results = {"C3": result("C3", Verdict.INCONCLUSIVE, "max V̇ found 0.1 ≤ 0 on samples only",
                            certificate="certificate not usable: V̇ ≢ wᵀQw at x = 1"),
               "C4": result("C4", Verdict.FALSIFIED, "gap 0.1 < δ 1 at (x=2)", gap=0.1, delta=1.0),
               "Ψ": result("Ψ", Verdict.INCONCLUSIVE, "completeness not proved: 3 boxes left",
                           critical_points=[])}
    certificate = types.SimpleNamespace(results={"hybrid": results}, sufficient=None, summary=[],
                                        budget="quick", confirmations={})
    table = render_table(certificate)
    for text in ("↳ max V̇ found 0.1 ≤ 0 on samples only", "dissipation certificate: certificate not usable",
                 "↳ gap 0.1 < δ 1 at (x=2)", "↳ completeness not proved: 3 boxes left", "--budget standard"):
        assert text in table, table


def test_report_provenance_names_engine_only_only_when_arguments_were_left_out():
    from synverify.report.page import _analytic_arguments

    plain, proofs = types.SimpleNamespace(has_proofs=False), types.SimpleNamespace(has_proofs=True)
    assert "--engine-only" not in _analytic_arguments(plain, {"analytic_arguments": False})
    assert "no analytic arguments" in _analytic_arguments(plain, {"analytic_arguments": False})
    assert "--engine-only" in _analytic_arguments(proofs, {"analytic_arguments": False})
    assert "--engine-only" not in _analytic_arguments(proofs, {"analytic_arguments": True})


UNRELATED = textwrap.dedent('''
    from hypothesis import given, settings, strategies as st

    def test_hypothesis_profile_is_untouched():
        assert settings.get_current_profile_name() == "default"
        assert settings.default.derandomize is False and settings.default.database is not None

    @given(st.integers())
    def test_a_property(n):
        assert n == n
''')


def test_the_plugin_leaves_an_unrelated_suite_alone(tmp_path):
    """With the plugin loaded (as the pytest11 entry point loads it) and no --synverify-* option,
    hypothesis keeps its default profile and the header has no synverify line; with an option the
    plugin's reproducible profile is loaded (before: always, in every pytest run)."""
    (tmp_path / "test_unrelated.py").write_text(UNRELATED, encoding="utf-8")
    env = {k: v for k, v in os.environ.items() if k not in ("CI", "PYTEST_ADDOPTS")}
    env["PYTEST_DISABLE_PLUGIN_AUTOLOAD"] = "1"
    command = [sys.executable, "-m", "pytest", "-p", "synverify.pytest_plugin", "-p", "no:cacheprovider",
               "--rootdir", str(tmp_path), "test_unrelated.py"]
    plain = subprocess.run(command, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert plain.returncode == 0, plain.stdout + plain.stderr
    assert "synverify:" not in plain.stdout
    used = subprocess.run(command + ["--synverify-preset", "circle", "-k", "profile"], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=300)
    assert used.returncode == 1 and "hypothesis profile 'synverify-ci'" in used.stdout, used.stdout
