"""The two-obstacles design: the preset's verdicts, independent cross-checks, broken variants
caught, and one-line ParameterErrors naming the key."""

import json
import math
import pickle
import tomllib
from importlib import resources

import numpy as np
import pytest

from synverify.certificate import Certificate
from synverify.checks.result import Verdict
from synverify.errors import ParameterError
from synverify.search.budget import budget
from synverify.two_obstacles import TwoObstaclesDesign
from synverify.verify import certify

PRESET = resources.files("synverify").joinpath("presets", "two-obstacles.toml")


def preset_data():
    return tomllib.loads(PRESET.read_text(encoding="utf-8"))


def variant(**changes):
    """The preset with ``{"section.key": value}`` changes (value None deletes the key)."""
    data = preset_data()
    for dotted, value in changes.items():
        section, _, key = dotted.partition(".")
        if not key:
            data.pop(section) if value is None else data.__setitem__(section, value)
        elif value is None:
            data[section].pop(key)
        else:
            data[section][key] = value
    return data


def hybrid_results(data, effort=budget("quick")):
    cert = certify(TwoObstaclesDesign(data), budget=effort, seed=0, simulate=False)
    return cert, cert.results["hybrid"]


@pytest.fixture(scope="module")
def preset():
    return hybrid_results(preset_data())


# ---------------------------------------------------------------- independent reference values

def dphi(z, r_s):
    """φ'(z) of eqn:DPhi_def, written out again here."""
    return 2 * (z - r_s) * math.log(r_s / z) - (z - r_s) ** 2 / z


def saddle_behind(center, radius, destination, rho, r_s):
    """The critical point behind one obstacle on the ray from p_d through its centre, by
    bisection of D + r + d + ϱφ'(d) = 0 on (0, r_s) (∇V_nav = 0 on the ray): (p*, s = ‖p* − c‖)."""
    c, pd = np.asarray(center, float), np.asarray(destination, float)
    D = float(np.linalg.norm(c - pd))
    lo, hi = 1e-12, r_s
    for _ in range(200):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if D + radius + mid + rho * dphi(mid, r_s) < 0 else (lo, mid)
    s = radius + (lo + hi) / 2
    return c + s * (c - pd) / D, s, D


def reference_saddles():
    data = preset_data()
    ob, ba, pd = data["obstacles"], data["barrier"], data["target"]["destination"]
    return [saddle_behind(ob["centers"][i], ob["radii"][i], pd, ba["rho"], ba["r_s"]) for i in range(2)]


# ---------------------------------------------------------------- the preset

def test_preset_is_synergistic_with_these_verdicts(preset):
    cert, r = preset
    status = {c: r[c].status for c in ("C1", "C2", "C3", "C4", "T", "Ψ")}
    assert status == {"C1": Verdict.PROVED, "C2": Verdict.PROVED, "C3": Verdict.PROVED,
                      "C4": Verdict.INCONCLUSIVE, "T": Verdict.PROVED, "Ψ": Verdict.INCONCLUSIVE}
    assert cert.exit_code == 3
    # Ψ (hence C4) is inconclusive, never passed: no analytic description of the critical set,
    # and the interval engine's Krawczyk paving of the 4-D box does not finish in the budget
    assert r["Ψ"].details["interval_engine"]["boxes_undecided"] > 0
    assert r["C4"].details["delta"] == 0.5 and r["C4"].margin > 1.0


def test_search_finds_the_saddle_behind_each_obstacle(preset):
    """Ψ's points against a bisection on the ray (blended design: the other obstacle's weight
    and barrier vanish there, so the one-obstacle equation is exact) — agreement to 1e-6."""
    _, r = preset
    found = np.array([list(p["point"].values()) for p in r["Ψ"].details["critical_points"]
                      if not p["desired"]])
    for p_star, _, _ in reference_saddles():
        distance = np.linalg.norm(found - np.array([*p_star, 0.0, 0.0]), axis=1).min()
        assert distance < 1e-6
    # more than the two: pairs in the weights' transition annuli, with θ ≠ 0
    assert len(found) >= 4 and (np.abs(found[:, 2:]).max(axis=1) > 1.0).sum() >= 2


def test_gap_is_mu_at_the_saddle_behind_obstacle_1_recomputed_by_hand(preset):
    """μ at (p*, 0) is max over Θ of sD(1 − cos θ̄ᵢ) − ½γ‖θ̄‖² (Aᵢ(p*, t) = −sD(1 − cos t)):
    1.67522 behind obstacle 1, 2.67086 behind obstacle 2; the smallest over everything found is
    the first, to rounding (1e-9: μ is a difference of O(10) values of V)."""
    _, r = preset
    (_, s1, D1), (_, s2, D2) = reference_saddles()
    mu1 = s1 * D1 * (1 - math.cos(1.0)) - 0.5
    mu2 = s2 * D2 * (1 - math.cos(1.0)) - 0.5
    assert mu1 == pytest.approx(1.675224, abs=1e-6) and mu2 == pytest.approx(2.670858, abs=1e-6)
    assert r["C4"].details["gap"] == pytest.approx(mu1, abs=1e-9)
    assert r["C4"].details["gap_closed_form"] == pytest.approx([mu1, mu2], abs=1e-9)
    points = [p for p in r["Ψ"].details["critical_points"] if not p["desired"]]
    assert min(p["mu"] for p in points) == pytest.approx(mu1, abs=1e-9)
    assert all(p["mu"] > 0.5 for p in points)


def test_tangent_margin_is_the_closed_form_minimum(preset):
    """min over ∂𝒳₂ × ℝ² of n·κ = k_p(−ϱφ'(ε) − r₂ − ε − D₂) = 5.15118 (the smaller obstacle term)."""
    _, r = preset
    exact = -4.0 * dphi(0.1, 0.5) - 1.2 - 0.1 - math.hypot(1.0, 5.0)
    assert exact == pytest.approx(5.151182, abs=1e-6)
    assert r["T"].margin == pytest.approx(exact, abs=1e-8)


def test_c4_region_covers_every_theta_with_a_small_mu(preset):
    """Outside |θᵢ| ≤ √(2(M + δ)/γᵢ) no critical point can have μ ≤ δ; the box covers that."""
    _, r = preset
    q = TwoObstaclesDesign(preset_data()).hybrid
    radius = np.array(r["C4"].details["theta_radius"])
    assert np.all(q.search_box[1][2:] >= radius) and np.all(q.search_box[0][2:] <= -radius)
    # M: jump to (1, 0) from anywhere within outer = 1.5 of obstacle 2: ½(D₂ + r₂ + 1.5)² + ½
    assert r["C4"].details["c4_level"] == pytest.approx(0.5 * (math.hypot(1, 5) + 2.7) ** 2 + 0.5)


def test_design_pickles_and_rebuilds_from_its_parameters():
    design = TwoObstaclesDesign(preset_data())
    again = pickle.loads(pickle.dumps(design))
    assert type(again) is TwoObstaclesDesign and again.parameters == design.parameters


# ---------------------------------------------------------------- broken variants are caught

def test_delta_above_the_gap_is_falsified_at_the_saddle_behind_obstacle_1():
    cert, r = hybrid_results(variant(**{"hybrid.delta": 2.0}))
    assert r["C4"].status == Verdict.FALSIFIED and cert.exit_code == 1
    p_star = reference_saddles()[0][0]
    w = r["C4"].witness
    assert math.hypot(w["p1"] - p_star[0], w["p2"] - p_star[1]) < 1e-6
    assert abs(w["theta1"]) < 1e-9 and abs(w["theta2"]) < 1e-9
    assert r["C4"].details["confirmed_mu"] == pytest.approx(1.675224, abs=1e-6)


def test_no_rotation_about_obstacle_2_leaves_its_saddle_stuck(search_only):
    """Θ = {(1, 0)}: behind obstacle 2 the only jump changes nothing but adds ½γ, μ = −0.5.
    The search alone (no interval engine: at quick its Krawczyk paving of Ψ does not finish, and
    a falsification rests on the witness, never on it) catches it; the δ variant above runs the
    engine too."""
    _, r = hybrid_results(variant(**{"hybrid.theta_set": [[1.0, 0.0]]}), search_only)
    assert r["C4"].status == Verdict.FALSIFIED
    assert r["C4"].details["gap"] == pytest.approx(-0.5, abs=1e-9)
    p_star = reference_saddles()[1][0]
    w = r["C4"].witness
    assert math.hypot(w["p1"] - p_star[0], w["p2"] - p_star[1]) < 1e-6


def test_composed_rotations_carry_the_virtual_destination_into_obstacle_1(search_only):
    """transform = 'compose': the circle of radius ‖p_d − c₂‖ = 5.10 about c₂ passes within
    0.31 of c₁ (‖c₁ − c₂‖ = 5.41), so θ₂ ≈ −0.78 alone puts q(θ) inside obstacle 1: a critical
    point with a small V that no jump in Θ lowers (μ ≈ −13); found by the search alone."""
    data = variant(**{"hybrid.transform": "compose", "blend": None})
    _, r = hybrid_results(data, search_only)
    assert r["C4"].status == Verdict.FALSIFIED and r["C4"].details["gap"] < -10
    w = r["C4"].witness
    t1, t2 = w["theta1"], w["theta2"]
    rot = lambda t: np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])  # noqa: E731
    c1, c2, pd = np.array([4.0, 0.5]), np.array([1.0, 5.0]), np.zeros(2)
    q = c1 + rot(-t1) @ (c2 + rot(-t2) @ (pd - c2) - c1)  # q(θ) = 𝒯⁻¹(p_d, θ)
    assert np.linalg.norm(q - c1) < 1.0  # inside obstacle 1 itself
    assert abs(t1) < 1e-6 and -1.0 < t2 < -0.5


# ---------------------------------------------------------------- bad parameters

BAD = [
    ({"obstacles.centers": [[4.0, 0.5], [5.0, 1.0]]}, "obstacles.centers"),      # overlapping
    ({"obstacles.centers": [[4.0, 0.5]]}, "obstacles.centers"),
    ({"obstacles.centers": [[4.0, 0.5], [1.0, "5"]]}, "obstacles.centers"),
    ({"obstacles.radii": [1.0, -1.2]}, "obstacles.radii"),
    ({"obstacles.radii": [1.0, 1.2, 1.0]}, "obstacles.radii"),
    ({"barrier.epsilon": float("nan")}, "barrier.epsilon"),
    ({"barrier.r_s": 3.5}, "barrier.r_s"),                                        # beyond d₁(p_d)
    ({"barrier.r_s": 0.05}, "barrier.r_s"),                                       # below ε
    ({"barrier.rho": 1e13}, "barrier.rho"),
    ({"barrier.rho": True}, "barrier.rho"),
    ({"barrier.rho": [4.0, float("inf")]}, "barrier.rho"),
    ({"target.destination": [4.0, 0.5]}, "target.destination"),                   # in obstacle 1
    ({"target.destination": None}, "target.destination"),
    ({"hybrid.theta_set": []}, "hybrid.theta_set"),
    ({"hybrid.theta_set": [[1.0, 0.0], [1.0, 0.0]]}, "hybrid.theta_set"),
    ({"hybrid.theta_set": [[1.0]]}, "hybrid.theta_set"),
    ({"hybrid.theta_set": [[1.0, -1e13]]}, "hybrid.theta_set"),
    ({"hybrid.gamma_theta": 0.0}, "hybrid.gamma_theta"),
    ({"hybrid.k_p": -1.0}, "hybrid.k_p"),
    ({"hybrid.delta": None}, "hybrid.delta"),
    ({"hybrid.transform": "rotate"}, "hybrid.transform"),
    ({"hybrid.ktheta": 1.0}, "hybrid.ktheta"),                                    # typo
    ({"obstacle": {"center": [0, 0]}}, "obstacle"),                               # unknown section
    ({"target": None}, "target"),
    ({"blend": None}, "blend"),
    ({"blend.inner": 0.3}, "blend.inner"),                                        # below r_s
    ({"blend.outer": 2.0}, "blend.outer"),                                        # supports overlap
    ({"hybrid.transform": "compose"}, "blend"),                                   # [blend] unused
    ({"smooth": {"gamma_s": -1.0, "k_eta": 1.0, "delta_s": 0.1}}, "smooth.gamma_s"),
]


@pytest.mark.parametrize("changes, key", BAD, ids=[f"{k}-{i}" for i, (_, k) in enumerate(BAD)])
def test_bad_parameters_give_one_line_naming_the_key(changes, key):
    with pytest.raises(ParameterError) as info:
        TwoObstaclesDesign(variant(**changes))
    message = str(info.value)
    assert message.startswith(key + ":") and "\n" not in message


@pytest.mark.slow
def test_the_engine_alone_proves_every_condition_at_the_standard_budget(two_obstacles_engine_json):
    """With --engine-only (no analytic argument of the design) at the standard budget the
    generic engine proves every condition: Ψ complete (every zero of F in the search box
    enclosed by Krawczyk, F ≠ 0 on every compactified region outside it), so C4 rests on μ
    enclosed in arb at each enclosure; T by the chart of each obstacle's boundary. The
    enclosure of the gap holds μ at the saddle behind obstacle 1 recomputed by hand."""
    cert = Certificate.from_json(json.loads(two_obstacles_engine_json.read_text(encoding="utf-8")))
    r = cert.results["hybrid"]
    assert {c: r[c].status for c in ("C1", "C2", "C3", "C4", "T", "Ψ")} == dict.fromkeys(
        ("C1", "C2", "C3", "C4", "T", "Ψ"), Verdict.PROVED)
    assert all(r[c].argument_kind != "analytic" for c in r)
    assert cert.exit_code == 0
    outside = r["Ψ"].details["interval_engine_outside_box"]
    assert outside["status"] == "proved" and outside["regions_proved"] == outside["regions"] == 216
    (_, s1, D1), _ = reference_saddles()
    lo, hi = r["C4"].details["gap_enclosure"]
    assert lo <= s1 * D1 * (1 - math.cos(1.0)) - 0.5 <= hi and hi - lo < 1e-9
