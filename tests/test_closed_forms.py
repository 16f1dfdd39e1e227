"""The paper's closed forms against independent computations (mpmath at 50 digits, the
generic search on the sympy model, arb enclosures), to 1e-8 or better."""


import mpmath as mp
import numpy as np
import pytest

from synverify.checks.context import Context

from synverify.checks.critical import check_critical_set
from synverify.checks.definition import check_c3
from synverify.navigation import analysis
from synverify.navigation.params import preset

mp.mp.dps = 50


def mp_critical_z(p):
    """z* from ∇V_nav = 0 on the ray, with mpmath: ϱφ'(z) + ‖p_o − p_d‖ + r_o + z = 0."""
    rs, rho = mp.mpf(str(p.r_s)), mp.mpf(str(p.rho))
    d = mp.sqrt(sum((mp.mpf(str(a)) - mp.mpf(str(b))) ** 2 for a, b in zip(p.obstacle_center, p.destination)))
    phi = lambda z: (z - rs) ** 2 * mp.log(rs / z)
    return mp.findroot(lambda z: rho * mp.diff(phi, z) + d + mp.mpf(str(p.obstacle_radius)) + z,
                       (mp.mpf("1e-6"), rs), solver="anderson")


@pytest.mark.parametrize("name", ["paper", "fig2"])
def test_critical_point_on_the_ray_three_ways(name, quick):
    from synverify.navigation.design import build_design

    p = preset(name)
    z_float, p_star, inside = analysis.critical_point_on_ray(p)
    z_mp = mp_critical_z(p)
    ball = analysis.critical_point_enclosure(p)
    assert inside
    assert abs(z_float - float(z_mp)) <= 1e-12
    assert ball.lower() <= z_mp <= ball.upper() and float(ball.rad()) < 1e-12
    q = build_design(p, proofs=False).hybrid  # no analytic help: the search alone
    context = Context()
    check_c3(q, quick, 0, context)
    result = check_critical_set(q, quick, 0, context)
    undesired = [c["point"] for c in result.details["critical_points"] if not c["desired"]]
    assert len(undesired) == 1
    found = np.array([undesired[0]["p1"], undesired[0]["p2"]])
    assert np.linalg.norm(found - p_star) <= 1e-8


def test_fig2_caption_value_differs_from_the_formula():
    """The caption's p* = (5.6865, 0) is not a critical point of eqn:def_navigation; ours is."""
    _, p_star, _ = analysis.critical_point_on_ray(preset("fig2"))
    assert p_star[0] == pytest.approx(5.694947, abs=1e-6)
    assert abs(p_star[0] - 5.6865) > 5e-3


def test_gap_closed_form_against_mpmath_and_model(paper, paper_design):
    z = mp_critical_z(paper)
    d1, d2, th = paper.obstacle_radius + z, mp.mpf(5), mp.mpf("0.2")
    gap_mp = d1 * d2 * (1 - mp.cos(th)) - mp.mpf("2.0264") / 2 * th ** 2
    z_f = float(z)
    assert analysis.gap_closed_form(paper, z_f) == pytest.approx(float(gap_mp), abs=1e-12)
    ball = analysis.gap_closed_form(paper, analysis.critical_point_enclosure(paper), num=analysis.to_arb)
    assert ball.lower() <= gap_mp <= ball.upper()
    cq = paper_design.hybrid.compiled()
    _, p_star, _ = analysis.critical_point_on_ray(paper)
    assert cq.mu(np.array([[*p_star, 0.0]]))[0] == pytest.approx(float(gap_mp), abs=1e-10)


def test_lemma_bounds_against_hand_values(paper):
    gamma_max, delta_star = analysis.lemma3(paper)
    d = mp.mpf(5)
    assert gamma_max == pytest.approx(float(4 * 2 * d / mp.pi ** 2), abs=1e-14)
    assert delta_star == pytest.approx(float((2 * 2 * d / mp.pi ** 2 - mp.mpf("2.0264") / 2) * mp.mpf("0.04")), abs=1e-14)
    assert analysis.lemma4_c_k(paper) == pytest.approx(float((1 - mp.cos(mp.mpf("0.2"))) * 25), abs=1e-14)


def test_c_kappa_direct_equals_lemma4(paper_certificate, paper):
    """Lemma 4 is tight here: σ(0) = 0 and ½‖σ(θ̄)‖² = (1 − cos θ̄)‖p_d − p_o‖²."""
    a1 = paper_certificate.results["smooth"]["A1"]
    assert a1.details["c_kappa"] == pytest.approx(analysis.lemma4_c_k(paper), abs=1e-12)


def test_boundary_normal_velocity_closed_form_against_brute_force(paper, paper_design):
    cq = paper_design.hybrid.compiled()
    a = np.linspace(0, 2 * np.pi, 721)
    th = np.linspace(-np.pi, np.pi, 361)
    A, TH = np.meshgrid(a, th)
    r = paper.obstacle_radius + paper.epsilon
    Z = np.column_stack([r * np.cos(A.ravel()), 5 + r * np.sin(A.ravel()), TH.ravel()])
    n = (Z[:, :2] - [0, 5]) / r
    speed = np.einsum("ij,ij->i", cq.kappa(Z), n)
    assert speed.min() == pytest.approx(analysis.boundary_normal_velocity_min(paper), rel=1e-4)
    assert speed.min() >= analysis.boundary_normal_velocity_min(paper) - 1e-9


def test_smooth_tangent_radius_is_exact(paper, paper_design):
    """At the worst boundary point, η = −ρ n is the first η that makes the normal speed negative."""
    rho = analysis.smooth_tangent_radius(paper)
    cq = paper_design.smooth.compiled()
    n = np.array([0.0, 1.0])                       # worst point: the far side, p = p_o + r̄ n
    p = np.array([0.0, 5.0]) + (paper.obstacle_radius + paper.epsilon) * n
    speeds = []
    for factor in (1 - 1e-6, 1 + 1e-6):
        eta = -factor * rho * n
        z = np.array([[*p, *eta, 0.0]])
        speeds.append(float(cq.F(z)[0, :2] @ n))
    assert speeds[0] > 0 > speeds[1]


def test_clearance_from_level_inverts_phi(paper):
    c_eps = analysis.level_keeping_epsilon(paper)
    assert analysis.clearance_from_level(paper, c_eps) == pytest.approx(paper.epsilon, rel=1e-12)
    for level in (0.01, 1.0, 72.0):
        z = analysis.clearance_from_level(paper, level)
        assert paper.rho * analysis.phi_value(z, paper.r_s) == pytest.approx(level, rel=1e-9)


def test_phi_second_derivative_is_the_stated_positive_sum():
    """Uniqueness of z* rests on φ'' > 0; compare the stated formula with mpmath's derivative."""
    rs = 0.5
    for z in (1e-3, 0.1, 0.27, 0.49):
        exact = mp.diff(lambda t: (t - rs) ** 2 * mp.log(rs / t), mp.mpf(z), 2)
        assert analysis.ddphi(z, rs) == pytest.approx(float(exact), rel=1e-12)
        assert analysis.ddphi(z, rs) > 0
