"""A forged certificate: a design verified, its parameters swapped for a variant's, the
``parameters_sha256`` recomputed as :func:`~synverify.certificate.parameters_sha256` does, the
claims kept. Only the re-check of the claims can tell, and it must: the variants break C3 (and
T) on a set too small for any sample — a narrow bump b(x) = exp(−10⁴‖x − c‖²).

The design: 𝒳 = {‖x‖ ≤ 2} ⊂ ℝ², ẋ = u + β·b(x − (2, 0))·x, κ = −x, θ̇ = −θ + α·b(x − (1, 0))·θ,
V = (‖x‖² + θ²)/2. With α = β = 0 every condition is proved (V̇ = −‖x‖² − θ², the normal speed
on ∂𝒳 is 8). α = 2: V̇ = −‖x‖² − θ²(1 − 2b) > 0 near x = (1, 0), θ ≠ 0, while the fitted
certificate V̇ ≡ −‖∇V‖² holds off the bump, so C3 is false; nothing else changes (F vanishes
only at 0, T is the same). β = 2: the normal speed 8(1 − 2b) < 0 on a tiny arc of ∂𝒳 around
(2, 0), so T is false (and V̇ > 0 there: C3 too).
"""

import copy
import json

import pytest

from synverify.certificate import parameters_sha256
from synverify.cli import main

BUMPED = '''"""𝒳 = {‖x‖ ≤ 2}, ẋ = u + β·b(x − (2, 0))·x, θ̇ = −θ + α·b(x − (1, 0))·θ, κ = −x (tests/test_recheck_forged.py)."""
import numpy as np
import sympy as sp

from synverify import Quadruple


def build(parameters):
    alpha, beta = (sp.Rational(str(parameters["bumps"][k])) for k in ("alpha", "beta"))
    x1, x2, theta = sp.symbols("x1 x2 theta", real=True)
    bump = lambda c: sp.exp(-10000 * ((x1 - c) ** 2 + x2 ** 2))
    return Quadruple(name="hybrid", x=(x1, x2), theta=(theta,), f=beta * bump(2) * sp.Matrix([x1, x2]),
                     g=sp.eye(2), V=(x1 ** 2 + x2 ** 2 + theta ** 2) / 2, kappa=-sp.Matrix([x1, x2]),
                     varpi=sp.Matrix([-theta + alpha * bump(1) * theta]), Theta=((1.0,),), delta=0.1,
                     desired=((0.0, 0.0, 0.0),), domain=(4 - x1 ** 2 - x2 ** 2,), parameters={},
                     search_box=(np.array([-3.0, -3.0, -3.0]), np.array([3.0, 3.0, 3.0])))
'''


@pytest.fixture(scope="module")
def certificate(tmp_path_factory):
    folder = tmp_path_factory.mktemp("bumped")
    (folder / "bumped.py").write_text(BUMPED, encoding="utf-8")
    (folder / "bumped.toml").write_text('[design]\nmodule = "bumped.py:build"\n[bumps]\nalpha = 0\nbeta = 0\n',
                                        encoding="utf-8")
    path = folder / "bumped.json"
    assert main(["verify", str(folder / "bumped.toml"), "--budget", "quick", "--no-simulate",
                 "--json", str(path)]) == 0
    data = json.loads(path.read_text(encoding="utf-8"))
    conditions = data["quadruples"]["hybrid"]["conditions"]
    assert conditions["C3"]["status"] == conditions["T"]["status"] == "proved"
    return data


def forged(data, **values):
    """``data`` with ``values`` in its design's one parameter table, the hash recomputed."""
    data = copy.deepcopy(data)
    (table,) = data["parameters"].values()
    table.update(values)
    data["parameters_sha256"] = parameters_sha256(data["parameters"])
    return data


def rechecked(capsys, tmp_path, data):
    path = tmp_path / "certificate.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    code = main(["recheck", str(path)])
    out = capsys.readouterr().out
    failed = out.split("\nfailed:\n", 1)[1].split("\nresult:", 1)[0].splitlines() if "\nfailed:\n" in out else []
    return code, out, {line.split(":")[0]: line for line in failed}


def test_the_certificate_as_written_rechecks(capsys, tmp_path, certificate):
    code, out, failed = rechecked(capsys, tmp_path, certificate)
    assert code == 0 and not failed, out
    assert "V̇ ≡ wᵀQw: the residual is 0 exactly" in out


def test_a_forged_certificate_whose_v_dot_identity_fails_on_a_bump_is_rejected(capsys, tmp_path,
                                                                               certificate):
    """α = 2: only C3 is false, and only near x = (1, 0). The re-check used to spot-check
    V̇ ≡ wᵀQw on 200 random boxes, all of which missed the bump: exit 0."""
    code, out, failed = rechecked(capsys, tmp_path, forged(certificate, alpha=2))
    assert code == 1, out
    assert "sha256 of the canonical parameters" in out  # the forgery passes the integrity check
    assert list(failed) == ["hybrid C3"]
    assert "V̇ ≡ wᵀQw is not re-derived" in failed["hybrid C3"]


def test_a_forged_certificate_whose_t_fails_on_a_tiny_arc_is_rejected(capsys, tmp_path, certificate):
    """β = 2: T fails on an arc of ∂𝒳 of length ≈ 0.02; its stored paving's leaf over (2, 0),
    verified in mpmath.iv on the rebuilt design, has a negative lower bound."""
    code, out, failed = rechecked(capsys, tmp_path, forged(certificate, beta=2))
    assert code == 1, out
    assert {"hybrid C3", "hybrid T"} <= set(failed)
    assert "normal speed ≥ 0 on component 0" in failed["hybrid T"]


PERIODIC_SPEED = '''"""𝒳 = {‖x‖ ≤ 2}, ẋ = u, κ = −(c + cos θ)x: the normal speed on ∂𝒳 is 8(c + cos θ) (tests/test_recheck_forged.py)."""
import numpy as np
import sympy as sp

from synverify import Quadruple


def build(parameters):
    c = sp.Rational(str(parameters["speed"]["c"]))
    x1, x2, theta = sp.symbols("x1 x2 theta", real=True)
    return Quadruple(name="hybrid", x=(x1, x2), theta=(theta,), f=sp.zeros(2, 1), g=sp.eye(2),
                     V=(x1 ** 2 + x2 ** 2 + theta ** 2) / 2, kappa=-(c + sp.cos(theta)) * sp.Matrix([x1, x2]),
                     varpi=sp.Matrix([-theta]), Theta=((1.0,),), delta=0.1, desired=((0.0, 0.0, 0.0),),
                     domain=(4 - x1 ** 2 - x2 ** 2,), parameters={},
                     search_box=(np.array([-3.0, -3.0, -3.0]), np.array([3.0, 3.0, 3.0])))
'''


def test_t_paved_over_less_than_a_period_of_a_free_angle_is_rejected(capsys, tmp_path):
    """The normal speed 8(c + cos θ) depends on the free θ periodically, but the search box's
    θ ∈ [−3, 3] is shorter than 2π: its paving says nothing about θ ∈ (3, π]. Forged to
    c = 0.995, T fails exactly there (c + cos θ < 0 for |θ| > 3.04), while every leaf of the
    stored paving still holds (c + cos 3 > 0): the re-check took 'periodic' as covered by the
    box and exited 0. It must not accept the paving as covering θ — for c = 1.5 either, where
    T is true but the stored argument does not show it."""
    (tmp_path / "speed.py").write_text(PERIODIC_SPEED, encoding="utf-8")
    (tmp_path / "speed.toml").write_text('[design]\nmodule = "speed.py:build"\n[speed]\nc = 1.5\n',
                                         encoding="utf-8")
    path = tmp_path / "speed.json"
    main(["verify", str(tmp_path / "speed.toml"), "--budget", "quick", "--no-simulate", "--json", str(path)])
    capsys.readouterr()
    data = json.loads(path.read_text(encoding="utf-8"))
    t = data["quadruples"]["hybrid"]["conditions"]["T"]
    assert t["interval_engine"][0]["box"]["status"] == "proved", t   # the paving of the box holds
    # the verifier no longer claims T from it (the next test): the claim is forged, as an older
    # synverify wrote it
    t.update(status="proved", argument_kind="paving", method="interval engine (crival)")
    for c in (1.5, 0.995):
        code, out, failed = rechecked(capsys, tmp_path, forged(data, c=c))
        assert code == 1, out
        assert "the box spans less than one period 2π of theta" in failed["hybrid T"]


def test_the_verifier_does_not_claim_a_period_the_box_does_not_span(tmp_path, quick):
    """The same design verified: with θ ∈ [−3, 3] the paving of ∂𝒳 shows nothing about
    θ ∈ (3, π], so the engine's T argument must not hold — for c = 0.995, where T fails there
    (c + cos θ < 0 for |θ| > 3.04), nor for c = 1.5, where it holds but is not shown."""
    from synverify.checks.paving import prove_tangent_component
    from synverify.model.boundary import normal_velocity, speed_dependence

    namespace = {}
    exec(PERIODIC_SPEED, namespace)
    for c in (0.995, 1.5):
        q = namespace["build"]({"speed": {"c": c}})
        assert speed_dependence(q, 0) == "periodic"
        argument, details = prove_tangent_component(q, 0, "periodic", quick, normal_velocity)
        assert argument is None or argument.holds is False, argument
        assert details["free_coordinates_covered"] is False
