"""``synverify recheck``: a certificate's proved claims re-checked with a second evaluator.

The paper's quick certificate re-checks (exit 0); a certificate edited after the verification —
a critical point moved, a parameter changed, a stored enclosure altered — does not (exit 1,
one line naming the claim); a file that is not a certificate is a user error (exit 2).
"""

import copy
import json
import math

import numpy as np
import pytest

from synverify.certificate import load_certificate, parameters_sha256, result_from_json
from synverify.cli import main
from synverify.proof.engine import interval_forms
from synverify.proof.forms import ARB, MPMATH_IV
from synverify.proof.krawczyk import krawczyk_step
from synverify.recheck import ClaimRecheck, Session
from synverify.recheck.critical import complete_by_engine, krawczyk_zero


@pytest.fixture(scope="module")
def certificate(paper_quick_json):
    """The paper's quick certificate, written by the command line (hybrid and smooth)."""
    return json.loads(paper_quick_json.read_text(encoding="utf-8"))


def recheck(capsys, tmp_path, data, *extra):
    path = tmp_path / "certificate.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    code = main(["recheck", str(path), *map(str, extra)])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def failed_lines(out):
    return out.split("\nfailed:\n", 1)[1].split("\nresult:", 1)[0].splitlines() if "\nfailed:\n" in out else []


def line_of(out, label):
    found = [line for line in failed_lines(out) if line.startswith(f"{label}: ")]
    assert found, f"no failure line for {label} in:\n{out}"
    return found[0]


# --- the certificate as written -----------------------------------------------------------------

def test_the_certificate_records_the_parameters_sha256(certificate):
    assert certificate["parameters_sha256"] == parameters_sha256(certificate["parameters"])
    assert len(certificate["parameters_sha256"]) == 64


def test_the_paper_quick_certificate_rechecks(capsys, tmp_path, certificate):
    out_json = tmp_path / "recheck.json"
    code, out, err = recheck(capsys, tmp_path, certificate, "--json", out_json)
    assert code == 0, out + err
    assert "every proved claim re-checks (exit 0)" in out and "failed:" not in out
    report = json.loads(out_json.read_text(encoding="utf-8"))
    assert report["exit_code"] == 0 and report["schema"] == "synverify-recheck/1"
    claims = {(c["quadruple"], c["condition"]): c for c in report["claims"]}
    # every proved claim of the certificate is in the re-check, and nothing else
    proved = {(name, condition) for name, entry in certificate["quadruples"].items()
              for condition, result in {"Ψ": entry["critical_set"], **entry["conditions"]}.items()
              if result["status"] == "proved"}
    assert set(claims) - {("", "parameters")} == proved
    assert all(c["ok"] for c in claims.values())
    # how each was re-checked: independent proofs and plain re-runs, said so; the identities
    # V̇ ≡ wᵀQw and κ ≡ ς + Υσ re-derived exactly, never only sampled
    for name in ("hybrid", "smooth"):
        assert "proof" in claims[(name, "C4")]["kinds"]
        assert claims[(name, "C3")]["kinds"] == ["proof"]
        assert any("V̇ ≡ wᵀQw: the residual is 0 exactly" in s["text"] for s in claims[(name, "C3")]["steps"])
        assert claims[(name, "C1")]["kinds"][-1] == "re-run, same evaluator"
    assert {"proof", "re-run, same evaluator"} <= set(claims[("hybrid", "Ψ")]["kinds"])
    # the smooth Ψ is the base's lifted (Prop. 1): its points re-checked, its premises cited
    assert {"proof", "consistency"} <= set(claims[("smooth", "Ψ")]["kinds"])
    assert any("base (hybrid) quadruple's Ψ: re-checked above" in s["text"]
               for s in claims[("smooth", "Ψ")]["steps"])
    assert "spot check" not in claims[("smooth", "A1")]["kinds"]
    assert any("κ ≡ ς + Υσ: the residual is 0 exactly" in s["text"] for s in claims[("smooth", "A1")]["steps"])
    assert set(claims[("hybrid", "T")]["kinds"]) == {"re-run, same evaluator"}
    for c in claims.values():  # a proof step names the second evaluator, never arb
        for step in c["steps"]:
            if step["kind"] == "proof":
                assert step["evaluator"] in ("mpmath.iv", "sympy, exact rationals",
                                             "the certificate's records"), step
    gap = claims[("hybrid", "C4")]["details"]["gap_enclosure_mpmath_iv"]
    assert gap[0] <= certificate["quadruples"]["hybrid"]["conditions"]["C4"]["gap"] <= gap[1] + 1e-12
    assert "re-run, same evaluator" in out and "spot check" in out  # the table says which is which
    assert "hybrid C4" in out and "smooth A1" in out
    assert report["not_rechecked_because_not_proved"] == ["smooth T: falsified"]


def test_a_certificate_without_a_hash_still_rechecks_and_says_so(capsys, tmp_path, certificate):
    data = copy.deepcopy(certificate)
    del data["parameters_sha256"]
    code, out, _ = recheck(capsys, tmp_path, data)
    assert code == 0
    assert "records no parameters_sha256" in out


# --- tampered certificates ----------------------------------------------------------------------

def _undesired(data, name="hybrid"):
    return next(p for p in data["quadruples"][name]["critical_set"]["critical_points"] if not p["desired"])


def test_a_moved_critical_point_fails(capsys, tmp_path, certificate):
    data = copy.deepcopy(certificate)
    _undesired(data)["point"]["p2"] += 1e-3  # well outside the 1e-7 box: no zero there
    code, out, _ = recheck(capsys, tmp_path, data)
    assert code == 1
    assert "Krawczyk" in line_of(out, "hybrid Ψ") and "no zero" in line_of(out, "hybrid Ψ")
    assert "hybrid C4" in [line.split(":")[0] for line in failed_lines(out)]
    assert "smooth A1" in [line.split(":")[0] for line in failed_lines(out)]  # rests on the base's Ψ
    assert "parameters" not in [line.split(":")[0] for line in failed_lines(out)]  # untouched


def test_an_edited_critical_point_listed_by_c4_fails(capsys, tmp_path, certificate):
    data = copy.deepcopy(certificate)
    data["quadruples"]["hybrid"]["conditions"]["C4"]["critical_points"][0]["p2"] = 7.4
    code, out, _ = recheck(capsys, tmp_path, data)
    assert code == 1
    assert "Krawczyk" in line_of(out, "hybrid C4")
    assert [line.split(":")[0] for line in failed_lines(out)] == ["hybrid C4"]


def test_delta_raised_above_the_gap_fails_and_the_hash_says_tampering(capsys, tmp_path, certificate):
    data = copy.deepcopy(certificate)
    data["parameters"]["hybrid"]["delta"] = 0.19  # the gap is 0.1856
    code, out, _ = recheck(capsys, tmp_path, data)
    assert code == 1
    assert "parameters changed after verification" in line_of(out, "parameters")
    c4 = line_of(out, "hybrid C4")
    assert "does not exceed δ = 0.19" in c4 and "δ = 0.0365 is not the parameters' δ = 0.19" in c4


def test_a_changed_gamma_theta_changes_the_recomputed_gap(capsys, tmp_path, certificate):
    data = copy.deepcopy(certificate)
    data["parameters"]["hybrid"]["gamma_theta"] = 2.5
    code, out, _ = recheck(capsys, tmp_path, data)
    assert code == 1
    assert "parameters changed after verification" in line_of(out, "parameters")
    assert "gap_enclosure" in line_of(out, "hybrid C4") and "disagree" in line_of(out, "hybrid C4")


def test_an_edited_gap_enclosure_fails(capsys, tmp_path, certificate):
    data = copy.deepcopy(certificate)
    data["quadruples"]["hybrid"]["conditions"]["C4"]["gap_enclosure"] = [0.18563, 0.18564]
    code, out, _ = recheck(capsys, tmp_path, data)
    assert code == 1
    assert "stored gap_enclosure [0.18563, 0.18564] disagrees" in line_of(out, "hybrid C4")
    assert [line.split(":")[0] for line in failed_lines(out)] == ["hybrid C4"]


def test_an_edited_c_kappa_fails(capsys, tmp_path, certificate):
    data = copy.deepcopy(certificate)
    data["quadruples"]["smooth"]["conditions"]["A1"]["c_kappa"] = 0.4983
    code, out, _ = recheck(capsys, tmp_path, data)
    assert code == 1
    assert "stored c_kappa 0.4983" in line_of(out, "smooth A1")
    assert [line.split(":")[0] for line in failed_lines(out)] == ["smooth A1"]


def test_an_edited_argument_number_fails_the_rerun(capsys, tmp_path, certificate):
    data = copy.deepcopy(certificate)
    data["quadruples"]["hybrid"]["conditions"]["C1"]["analytic_alpha"] = 0.3
    code, out, _ = recheck(capsys, tmp_path, data)
    assert code == 1
    assert "analytic_alpha = 0.3, re-run gives 0.25" in line_of(out, "hybrid C1")



def test_epsilon_raised_until_p_star_leaves_x_is_rejected_not_a_crash(capsys, tmp_path, certificate):
    """ε = 0.45 > z* ≈ 0.269 (p* is 2.269 from p_o): the rebuilt design's Ψ_V ∖ 𝒜 is empty and
    the stored p* lies outside 𝒳. The hash recomputed, so only the claims can tell; the re-run
    argument gives no point (it used to crash reshaping an empty list: exit 4)."""
    data = copy.deepcopy(certificate)
    data["parameters"]["barrier"]["epsilon"] = 0.45
    data["parameters_sha256"] = parameters_sha256(data["parameters"])
    code, out, err = recheck(capsys, tmp_path, data)
    assert code == 1, out + err
    psi = line_of(out, "hybrid Ψ")
    assert "not certainly in 𝒳 (outside)" in psi
    assert "gives 0 undesired point(s), the certificate lists 1" in psi

# --- user errors: one line, exit 2 --------------------------------------------------------------

def _usage_error(code, out, err, name):
    assert code == 2, (code, out, err)
    assert out == "" and err.count("\n") == 1 and err.startswith(f"synverify: error: {name}: "), err


@pytest.mark.parametrize("content, name", [
    ("not json {", "certificate"),
    ('{"schema": "something-else/1"}', "certificate"),
    ('{"schema": "synverify-certificate/1", "design": {"name": "navigation"}}', "certificate.parameters"),
])
def test_not_a_certificate_is_a_user_error(capsys, tmp_path, content, name):
    path = tmp_path / "bad.json"
    path.write_text(content, encoding="utf-8")
    code = main(["recheck", str(path)])
    captured = capsys.readouterr()
    _usage_error(code, captured.out, captured.err, name)


def test_a_missing_file_is_a_user_error(capsys, tmp_path):
    code = main(["recheck", str(tmp_path / "missing.json")])
    captured = capsys.readouterr()
    assert code == 2 and captured.err.count("\n") == 1 and captured.out == ""


def test_a_malformed_field_is_a_user_error(capsys, tmp_path, certificate):
    data = copy.deepcopy(certificate)
    _undesired(data)["point"]["p2"] = "seven"
    code, out, err = recheck(capsys, tmp_path, data)
    _usage_error(code, out, err, "certificate.quadruples.hybrid.critical_set.critical_points[1].point.p2")


def test_the_json_output_must_not_overwrite_the_certificate(capsys, tmp_path, certificate):
    path = tmp_path / "certificate.json"
    path.write_text(json.dumps(certificate), encoding="utf-8")
    code = main(["recheck", str(path), "--json", str(path)])
    captured = capsys.readouterr()
    _usage_error(code, captured.out, captured.err, "--json")
    assert load_certificate(path) == certificate


def test_help_lists_recheck(capsys):
    assert main(["--help"]) == 0
    assert "recheck" in capsys.readouterr().out
    assert main(["recheck", "--help"]) == 0
    text = capsys.readouterr().out
    assert "CERT.json" in text and "mpmath.iv" in text and "--json" in text


# --- the pieces ---------------------------------------------------------------------------------

@pytest.mark.parametrize("evaluator", [ARB, MPMATH_IV], ids=["arb", "mpmath"])
def test_krawczyk_step_proves_the_paper_critical_point_in_either_evaluator(paper_design, evaluator):
    q = paper_design.hybrid
    iq = interval_forms(q, evaluator)
    z = np.array([0.0, 7.269029264254577, 0.0])
    r = 1e-7 * (1 + np.abs(z))
    lo, hi = krawczyk_step(iq.F, iq.jac_F, z - r, z + r, evaluator)
    assert np.all(lo > z - r) and np.all(hi < z + r)  # a unique zero, proved
    moved = z + np.array([0.0, 1e-3, 0.0])
    K = krawczyk_step(iq.F, iq.jac_F, moved - r, moved + r, evaluator)
    assert K is None or not (np.all(K[0] > moved - r) and np.all(K[1] < moved + r))


def test_the_spot_check_catches_a_false_identity(paper_design):
    from synverify.recheck import ClaimRecheck, Session
    from synverify.recheck.common import identity_spot_check

    q = paper_design.hybrid
    claim = ClaimRecheck("hybrid", "C3")
    identity_spot_check(Session(), q, claim, "V ≡ V", [q.V], [q.V])
    identity_spot_check(Session(), q, claim, "V ≡ V + 10⁻⁶", [q.V], [q.V + 1e-6])
    assert [s.ok for s in claim.steps] == [True, False]
    assert claim.steps[1].kind == "spot check" and "disjoint" in claim.steps[1].text


# --- claims the interval engine proved ----------------------------------------------------------

ANGLE = '''"""The circle by its angle φ (periodic): φ̇ = u, V = 1 − cos(φ + θ) + γθ²/2, no analytic argument."""
import numpy as np
import sympy as sp

from synverify import Quadruple


def build(parameters):
    gamma = float(parameters["angle"]["gamma"])
    phi, theta = sp.symbols("phi theta", real=True)
    V = 1 - sp.cos(phi + theta) + sp.Float(gamma) / 2 * theta ** 2
    return Quadruple(name="hybrid", x=(phi,), theta=(theta,), f=sp.zeros(1, 1), g=sp.eye(1), V=V,
                     kappa=sp.Matrix([-sp.diff(V, phi)]), varpi=sp.Matrix([-sp.diff(V, theta)]),
                     Theta=((-np.pi / 2,), (np.pi / 2,)), delta=0.3, desired=((0.0, 0.0),),
                     domain=(), parameters={}, periodic=(phi,),
                     search_box=(np.array([-np.pi, -np.pi]), np.array([np.pi, np.pi])))
'''


DISK = '''"""𝒳 = {‖x‖ ≤ 2}, ẋ = u, κ = −x: the normal speed on ∂𝒳 is 2‖x‖² = 8, T proved by the engine."""
import numpy as np
import sympy as sp

from synverify import Quadruple


def build(parameters):
    x1, x2, theta = sp.symbols("x1 x2 theta", real=True)
    V = (x1 ** 2 + x2 ** 2) / 2 + theta ** 2 / 2
    return Quadruple(name="hybrid", x=(x1, x2), theta=(theta,), f=sp.zeros(2, 1), g=sp.eye(2), V=V,
                     kappa=-sp.Matrix([x1, x2]), varpi=sp.Matrix([-theta]), Theta=((1.0,),), delta=0.1,
                     desired=((0.0, 0.0, 0.0),), domain=(4 - x1 ** 2 - x2 ** 2,), parameters={},
                     search_box=(np.array([-3.0, -3.0, -3.0]), np.array([3.0, 3.0, 3.0])))
'''


def _verified(path, *arguments):
    assert main(["verify", *arguments, "--no-simulate", "--json", str(path)]) in (0, 3)
    return json.loads(path.read_text(encoding="utf-8"))


def _user_certificate(tmp_path_factory, name, source, tables="", effort="quick"):
    """The certificate (``effort`` budget) of a user design written as ``name``.py."""
    folder = tmp_path_factory.mktemp(name)
    (folder / f"{name}.py").write_text(source, encoding="utf-8")
    (folder / f"{name}.toml").write_text(f'[design]\nmodule = "{name}.py:build"\n{tables}', encoding="utf-8")
    return _verified(folder / f"{name}.json", str(folder / f"{name}.toml"), "--budget", effort)


@pytest.fixture(scope="module")
def angle_certificate(tmp_path_factory):
    """A user design whose C1 and C2 only the interval engine proves (standard budget: quick's 1 s
    engine share may not finish on a loaded machine)."""
    data = _user_certificate(tmp_path_factory, "angle", ANGLE, "\n[angle]\ngamma = 0.2\n", effort="standard")
    conditions = data["quadruples"]["hybrid"]["conditions"]
    assert conditions["C2"]["method"].startswith("interval engine")
    assert conditions["C1"]["method"].startswith("compactified exterior")
    return data


@pytest.fixture(scope="module")
def disk_certificate(tmp_path_factory):
    # standard: the engine's time share at quick (1 s) does not always finish ∂𝒳 on a loaded machine
    data = _user_certificate(tmp_path_factory, "disk", DISK, effort="standard")
    assert data["quadruples"]["hybrid"]["conditions"]["T"]["method"].startswith("interval engine")
    return data


def _c2_engine(data):
    return data["quadruples"]["hybrid"]["conditions"]["C2"]["interval_engine"]


def _leaves_checked_in(record):
    """How the recheck says where a stored paving's leaves were verified again: never in the
    verification's arithmetic (arb, then mpmath.iv where arb is too wide, after crival;
    mpmath.iv after arb)."""
    return "verified in arb (" if record["evaluator"].startswith("crival") else "verified in mpmath.iv:"


def test_a_user_design_proved_by_the_engine_rechecks(capsys, tmp_path, angle_certificate):
    out_json = tmp_path / "recheck.json"
    code, out, err = recheck(capsys, tmp_path, angle_certificate, "--json", out_json)
    assert code == 0, out + err
    claims = {c["condition"]: c for c in json.loads(out_json.read_text(encoding="utf-8"))["claims"]}
    c2 = [s["text"] for s in claims["C2"]["steps"]]
    assert "proof" in claims["C2"]["kinds"]
    other = _leaves_checked_in(_c2_engine(angle_certificate)["box"])
    assert any(f"leaves of the stored paving {other}" in t for t in c2), c2
    assert any("Hessian positive definite on the stored box in mpmath.iv" in t for t in c2)
    # the sublevel sets closed by structure, then the exterior (it ran in arb, now mpmath.iv)
    assert claims["C1"]["kinds"] == ["consistency", "re-run, other evaluator"]
    assert claims["C3"]["ok"] and "found automatically" in claims["C3"]["steps"][0]["text"]


def _shrink(local):
    local["lower"], local["upper"] = [v / 2 for v in local["lower"]], [v / 2 for v in local["upper"]]


@pytest.mark.parametrize("edit, message", [
    # cos(φ + θ) < 0 on the enlarged box: the Hessian is indefinite there
    (lambda engine: engine["local"][0]["upper"].__setitem__(0, 3.0), "Hessian of V is not positive definite"),
    (lambda engine: _shrink(engine["local"][0]), "not inside a verified local box"),
    (lambda engine: engine["box"]["tree"].update(preorder=engine["box"]["tree"]["preorder"][:-1]),
     "the tree is incomplete"),
    (lambda engine: engine["box"]["tree"].update(preorder=engine["box"]["tree"]["preorder"].replace("P", "O", 1)),
     "not certainly outside"),
    (lambda engine: engine["box"]["tree"]["root"]["upper"].__setitem__(1, 4.0),
     "is not the rebuilt design's search box"),
], ids=["local box enlarged", "local box shrunk", "tree truncated", "leaf verdict", "root bound"])
def test_an_edited_engine_record_fails_naming_c2(capsys, tmp_path, angle_certificate, edit, message):
    data = copy.deepcopy(angle_certificate)
    edit(_c2_engine(data))
    code, out, _ = recheck(capsys, tmp_path, data)
    assert code == 1
    assert message in line_of(out, "hybrid C2")
    assert [line.split(":")[0] for line in failed_lines(out)] == ["hybrid C2"]


def test_without_a_stored_tree_the_paving_runs_again_in_mpmath(capsys, tmp_path, angle_certificate):
    data = copy.deepcopy(angle_certificate)
    del _c2_engine(data)["box"]["tree"]
    out_json = tmp_path / "recheck.json"
    code, out, _ = recheck(capsys, tmp_path, data, "--json", out_json)
    assert code == 0, out
    c2 = next(c for c in json.loads(out_json.read_text(encoding="utf-8"))["claims"] if c["condition"] == "C2")
    assert "re-run, other evaluator" in c2["kinds"]


def test_the_circle_at_standard_rechecks(capsys, tmp_path, circle_standard_certificate):
    """Every claim of the circle preset is proved by the engine at the standard budget."""
    data = json.loads(json.dumps(circle_standard_certificate.to_json()))  # as verify --json writes it
    out_json = tmp_path / "recheck.json"
    code, out, err = recheck(capsys, tmp_path, data, "--json", out_json)
    assert code == 0, out + err
    claims = {c["condition"]: c for c in json.loads(out_json.read_text(encoding="utf-8"))["claims"]}
    proved = {c for c, r in data["quadruples"]["hybrid"]["conditions"].items() if r["status"] == "proved"}
    assert {"C1", "C2"} <= proved and proved <= set(claims)
    assert "proof" in claims["C2"]["kinds"]


def test_t_proved_by_paving_the_boundary_rechecks_and_an_edited_leaf_fails(capsys, tmp_path,
                                                                           disk_certificate):
    code, out, _ = recheck(capsys, tmp_path, disk_certificate)
    assert code == 0, out
    other = _leaves_checked_in(disk_certificate["quadruples"]["hybrid"]["conditions"]["T"]
                               ["interval_engine"][0]["box"])
    assert "normal speed ≥ 0 on component 0: all" in out and other in out, out
    data = copy.deepcopy(disk_certificate)
    tree = data["quadruples"]["hybrid"]["conditions"]["T"]["interval_engine"][0]["box"]["tree"]
    tree["preorder"] = tree["preorder"].replace("P", "O", 1)  # a box on ∂𝒳 said to miss it
    code, out, _ = recheck(capsys, tmp_path, data)
    assert code == 1
    assert "not certainly outside the region" in line_of(out, "hybrid T")


def test_a_paving_tree_gives_back_its_leaves():
    from synverify.proof.paving import Paving, leaves_of_tree

    paving = Paving(leaves={"0": "P", "10": "O", "11": "C"})
    assert paving.tree() == "SPSOC"
    leaves = list(leaves_of_tree(paving.tree(), [0.0, 0.0], [2.0, 1.0]))
    assert [code for code, _, _ in leaves] == ["P", "O", "C"]
    assert sum(np.prod(b - a) for _, a, b in leaves) == 2.0  # a partition of the box
    for bad in ("SP", "SPPP", "SPX"):
        with pytest.raises(ValueError):
            list(leaves_of_tree(bad, [0.0, 0.0], [2.0, 1.0]))


def recheck_one(data, name, condition):
    """The claim (name, condition) of certificate ``data`` re-checked on its own, as
    ``synverify recheck`` re-checks it among the others."""
    from synverify.certificate import Certificate, design_of
    from synverify.recheck import recheck_claim

    certificate = Certificate.from_json(data)
    return recheck_claim(Session(certificate), design_of(data, "").quadruple(name), name, condition,
                         certificate.results[name][condition])


def test_an_engine_only_certificate_rechecks_its_chart_paving(two_obstacles_engine_json):
    """T proved through the design's boundary chart (two-obstacles: one chart per obstacle) is
    re-checked leaf by leaf in mpmath.iv; a leaf verdict edited in the stored tree fails.
    (T's claim alone: the whole certificate's re-check is tested on the paper's.)"""
    data = json.loads(two_obstacles_engine_json.read_text(encoding="utf-8"))
    t = data["quadruples"]["hybrid"]["conditions"]["T"]
    assert t["status"] == "proved" and [c["route"] for c in t["interval_engine"]] == ["chart"] * 2
    claim = recheck_one(data, "hybrid", "T")
    assert claim.ok, claim.failure()
    assert sum("leaves of the stored chart paving verified in mpmath.iv" in s.text for s in claim.steps) == 2
    tampered = copy.deepcopy(data)
    tree = tampered["quadruples"]["hybrid"]["conditions"]["T"]["interval_engine"][1]["paving"]["tree"]
    tree["preorder"] = tree["preorder"].replace("P", "O", 1)
    assert not recheck_one(tampered, "hybrid", "T").ok


def test_a_stored_zero_across_a_jump_of_f_is_not_accepted():
    """κ = −(x − a) + ε for x ≤ a, −(x − a) − ε beyond (ε = 10⁻⁸, inside the recheck's 10⁻⁷ box):
    F changes sign at a without vanishing. Krawczyk from the midpoint a would 'prove' a unique
    zero there (K = a + ε ⊂ int X), since the mean value inclusion it rests on fails across
    the jump; the recheck must refuse to use it on a box where a switching function can vanish."""
    import sympy as sp

    from synverify.model.quadruple import Quadruple
    from synverify.recheck.critical import krawczyk_zero

    x, th = sp.symbols("x theta", real=True)
    a, eps = sp.Rational(1, 2), sp.Float(1e-8)
    kappa = sp.Piecewise((-(x - a) + eps, x <= a), (-(x - a) - eps, True))
    q = Quadruple(name="jump", x=(x,), theta=(th,), f=sp.zeros(1, 1), g=sp.eye(1),
                  V=x ** 2 / 2 + th ** 2 / 2, kappa=sp.Matrix([kappa]), varpi=sp.Matrix([-th]),
                  Theta=((1.0,),), delta=0.1, desired=((0.0, 0.0),), domain=(), parameters={},
                  search_box=(np.array([-2.0, -2.0]), np.array([2.0, 2.0])))
    zero = krawczyk_zero(q, np.array([0.5, 0.0]))
    assert not zero.ok and "jump" in zero.text


def _atan_claim(function):
    """Ψ of F = −function(x) − 1/2 (one undesired zero), re-checked from a stored claim."""
    import sympy as sp

    from synverify.certificate import result_from_json
    from synverify.model.quadruple import Quadruple
    from synverify.recheck import Session, recheck_claim

    x, th = sp.symbols("x theta", real=True)
    q = Quadruple(name="atan", x=(x,), theta=(th,), f=sp.zeros(1, 1), g=sp.eye(1),
                  V=x ** 2 / 2 + th ** 2 / 2, kappa=sp.Matrix([-function(x) - sp.Rational(1, 2)]),
                  varpi=sp.Matrix([-th]), Theta=((1.0,),), delta=0.1, desired=((0.0, 0.0),), domain=(),
                  parameters={}, search_box=(np.array([-2.0, -2.0]), np.array([2.0, 2.0])))
    zero = float(sp.solve(function(x) + sp.Rational(1, 2), x)[0])
    stored = {"status": "proved", "argument_kind": "analytic",
              "critical_points": [{"point": {"x": zero, "theta": 0.0}, "desired": False}]}
    return recheck_claim(Session(), q, "hybrid", "Ψ", result_from_json("Ψ", stored))


def test_a_claim_without_a_second_evaluator_fails_with_a_message_not_a_crash():
    """F = −asinh(x) − 1/2: mpmath.iv (the recheck's evaluator) has no asinh. The Ψ claim
    cannot be re-proved independently: it fails, saying why (it used to raise: exit 4)."""
    import sympy as sp

    claim = _atan_claim(sp.asinh)
    assert not claim.ok and any("no second evaluator" in step.text for step in claim.steps)


def test_a_zero_of_an_atan_design_is_proved_again_in_mpmath_iv():
    """F = −atan(x) − 1/2 vanishes at x = −tan(1/2): mpmath.iv now encloses atan, so Krawczyk
    proves that zero again (the claim still fails: nothing re-checks that Ψ is complete)."""
    import sympy as sp

    claim = _atan_claim(sp.atan)
    assert claim.steps[0].ok and claim.steps[0].text.startswith("Krawczyk: a unique zero of F")
    assert not any("no second evaluator" in step.text for step in claim.steps)


def _engine_psi():
    """A Ψ result proved by the interval engine, as a certificate stores it."""
    return result_from_json("Ψ", {"status": "proved", "argument_kind": "krawczyk",
                                  "interval_engine_outside_box": {"seconds": 0.1}})


def _angle_quadruple():
    """tests/designs.py's angle: V = 1 − cos(φ + θ) + θ²/10, φ periodic; the zeros of F in the
    period are (0, 0) ∈ 𝒜 and (π, 0) — on the seam φ = ±π of the search box."""
    from designs import angle

    return angle(periodic=True)


@pytest.mark.parametrize("phi", [-math.pi, math.pi, 3 * math.pi], ids=["-pi", "pi", "3pi"])
def test_psi_completeness_matches_a_zero_on_the_periodic_seam(phi):
    """The Krawczyk branch and bound over φ ∈ [−π, π] encloses the zero (π, 0) at both ends of
    the period; a stored point at φ = −π, π or 3π is that one point of S¹ × ℝ, so every
    enclosure holds a stored point (the recheck compared without reducing φ mod 2π: a stored
    −π left the enclosure at +π without one, a true Ψ was rejected)."""
    q = _angle_quadruple()
    claim = ClaimRecheck("angle", "Ψ")
    points = [np.array([0.0, 0.0]), np.array([phi, 0.0])]
    complete_by_engine(Session(), q, _engine_psi(), points, claim)
    assert claim.ok, claim.failure()
    assert "each a stored point, and every stored point in one" in claim.steps[0].text


def test_psi_completeness_on_the_seam_still_needs_every_zero():
    """Without the seam's point stored, the enclosures at φ = ±π hold no stored point: fails."""
    q = _angle_quadruple()
    claim = ClaimRecheck("angle", "Ψ")
    complete_by_engine(Session(), q, _engine_psi(), [np.array([0.0, 0.0])], claim)
    assert not claim.ok and "enclosure(s) without a stored point" in claim.failure()


def test_a_stored_undesired_point_that_is_a_desired_one_mod_two_pi_is_refused():
    """(2π, 0) is the point (0, 0) of 𝒜 on S¹ × ℝ: Krawczyk proves a zero there, but it is not
    undesired (compared without reducing φ mod 2π, it passed as one)."""
    zero = krawczyk_zero(_angle_quadruple(), np.array([2 * math.pi, 0.0]))
    assert not zero.ok and "contains a point of 𝒜" in zero.text


def test_exterior_powers_other_than_the_stored_ones_still_recheck(circle_quick_json):
    """A region's recorded power is the least of the exterior's forms that decided its boxes,
    which depends on the evaluator (arb in the verification, crival in the re-run): the re-run
    must show the claim (tᵏV ≥ α with k ≥ 1), not the same powers; it says when they differ.
    A changed region count still fails."""
    data = json.loads(circle_quick_json.read_text(encoding="utf-8"))
    c1 = data["quadruples"]["hybrid"]["conditions"]["C1"]
    assert c1["status"] == "proved" and c1["argument_kind"] == "exterior"
    edited = copy.deepcopy(data)
    powers = edited["quadruples"]["hybrid"]["conditions"]["C1"]["interval_engine_outside_box"]["scaling_powers"]
    for region in powers:
        powers[region] += 1
    claim = recheck_one(edited, "hybrid", "C1")
    assert claim.ok, claim.failure()
    assert any("other than the stored ones" in step.text for step in claim.steps)
    edited["quadruples"]["hybrid"]["conditions"]["C1"]["interval_engine_outside_box"]["regions_proved"] -= 1
    assert not recheck_one(edited, "hybrid", "C1").ok


@pytest.mark.unit
@pytest.mark.parametrize("verified_in, arb_proves, tried_in, proved_in", [
    ("crival 0.2.1 (ival)", True, {"arb"}, "arb"), ("crival 0.2.1 (ival)", False, {"arb", "mpmath.iv"}, "mpmath.iv"),
    ("arb (python-flint)", True, {"mpmath.iv"}, "mpmath.iv")])
def test_a_stored_leaf_is_verified_in_arb_then_in_mpmath_never_in_the_verifications_arithmetic(
        verified_in, arb_proves, tried_in, proved_in):
    """A crival paving's leaves are verified in arb, and in mpmath.iv where arb's enclosure is too
    wide (here: arb's is made to fail); an arb paving's in mpmath.iv only."""
    from types import SimpleNamespace

    from synverify.recheck.common import paved

    tried = []

    def forms_in(ev):
        def form(box):
            tried.append(ev.name.split()[0])
            proves = ev is not ARB or arb_proves
            return [ev.interval(1.0, 2.0) if proves else ev.interval(-1.0, 2.0)]
        return form, lambda box: "in", None
    q = SimpleNamespace(search_box=(np.zeros(2), np.ones(2)))
    record = {"evaluator": verified_in, "status": "proved", "boxes": {"proved": 2, "outside": 0},
              "volume": {"proved": 1.0}, "tree": {"root": {"lower": [0.0, 0.0], "upper": [1.0, 1.0]},
                                                  "preorder": "SPP"}}
    claim = ClaimRecheck("hybrid", "C2")
    paved(None, q, record, "C2.box", claim, "V > 0", forms_in, strict=True)
    assert claim.ok, claim.steps
    assert set(tried) == tried_in and ("arb" not in tried or tried[0] == "arb")
    assert claim.steps[0].evaluator == proved_in, claim.steps
