"""The report's figures as numbers: the normal speed along ∂𝒳 and the region where T holds
(ρ* of the paper preset), the HyEQ hybrid-time figure and its automatic log-time rule, the
constructions' lifted planes, and the figure registry."""

import numpy as np
import pytest

from synverify.navigation.analysis import smooth_tangent_radius
from synverify.registry import preset_design
from synverify.report import boundary, catalog, hybrid_time
from synverify.simulation import HybridArc
from synverify.simulation.closed_loop import simulate


@pytest.fixture(scope="module")
def paper():
    return preset_design("paper")


def _data(design, **T):
    """The parts of a certificate the figures read: the quadruples, T's dependence, no Ψ."""
    conditions = {"T": {"components": [{"dependence_on_free_coordinates": "affine"}], **T}}
    return {"quadruples": {name: {"conditions": conditions if name != "hybrid" else {},
                                  "critical_set": {"critical_points": []}}
                           for name in ("hybrid", "smooth")}}


@pytest.fixture(scope="module")
def context(paper):
    rho = smooth_tangent_radius(paper.params)
    run = simulate(paper.hybrid, np.array([12.0, 0.0, 0.0]), 100.0, 100)
    return catalog.ReportContext(paper, _data(paper, holds_within_exact=rho), [("paper_stated_start", run)])


def test_boundary_samples_lie_on_the_margin_circle_in_angle_order(paper, context):
    phi, B = boundary.boundary_samples(context, 0)
    p = paper.params
    radius = np.linalg.norm(B[:, :2] - np.asarray(p.obstacle_center), axis=1)
    assert np.allclose(radius, p.obstacle_radius + p.epsilon, atol=1e-9)
    assert np.all(np.diff(phi) >= 0) and phi[0] < -170 and phi[-1] > 170


def test_construction_on_its_lift_moves_x_as_the_nominal_feedback(context):
    """On η = σ(x, θ) the smooth closed loop's x-velocity is f + gκ (Prop. 1), so the normal
    speeds agree; the paper preset's hybrid feedback points into 𝒳 everywhere (Prop. 4)."""
    _, B = boundary.boundary_samples(context, 0)
    hybrid = boundary.normal_speeds(context, "hybrid", B, 0)
    smooth = boundary.normal_speeds(context, "smooth", B, 0)
    assert hybrid.shape == (2, len(B))            # θ = 0 and θ = 0.2 ∈ Θ
    assert np.allclose(smooth, hybrid, rtol=1e-9, atol=1e-9)
    assert hybrid.min() > 0


def test_tangent_map_threshold_is_rho_star(paper, context):
    """The zero contour of min over ‖η‖ = r of the normal speed: its lowest point over the
    boundary is ρ* = 36.21 (the affine speed's exact threshold, `smooth_tangent_radius`)."""
    _, B = boundary.boundary_samples(context, 0)
    radii, speed, lifted, rho = boundary.tangent_map(context, "smooth", B, 0)
    assert rho == pytest.approx(36.2132549, rel=1e-6)
    holds_up_to = radii[np.argmax(speed < 0, axis=0)]  # first radius where T fails, per angle
    step = radii[1] - radii[0]
    assert holds_up_to.min() == pytest.approx(rho, abs=step + 1e-3 * rho)
    assert np.all(speed[radii <= 0.99 * rho] >= 0)
    assert lifted.max() < rho                      # the lift η = σ sits inside the region


def test_tangent_map_needs_an_affine_speed(paper, context):
    data = _data(paper)
    data["quadruples"]["smooth"]["conditions"]["T"]["components"][0]["dependence_on_free_coordinates"] = "other"
    other = catalog.ReportContext(paper, data, context.runs)
    _, B = boundary.boundary_samples(other, 0)
    assert boundary.tangent_map(other, "smooth", B, 0) is None


def _arc(settles_at, horizon=100.0):
    t = np.linspace(0.0, horizon, 2001)
    return HybridArc(t=t, j=np.zeros_like(t, dtype=int), x=np.exp(-5 * t / settles_at)[:, None])


class _Run:
    def __init__(self, arc):
        self.arc = arc


def test_log_time_is_automatic_when_the_motion_is_early():
    def V(x):
        return x[:, 0]

    early, late = [("a", _Run(_arc(1.0)))], [("a", _Run(_arc(60.0)))]
    assert hybrid_time.settle_time(early[0][1].arc, V(early[0][1].arc.x)) == pytest.approx(0.6, abs=0.05)
    wanted, threshold = hybrid_time.log_time_wanted(early, V)
    assert wanted and threshold == 0.01          # a power of ten below a tenth of the settle time
    assert not hybrid_time.log_time_wanted(late, V)[0]
    assert hybrid_time.log_time_wanted(late, V, forced=True)[0]


def test_hybrid_time_figure_is_hyeq_style(context):
    figure = hybrid_time.figure_hybrid_time(context)
    axes = figure.axes
    assert len(axes) == 6
    assert [ax.get_ylabel() for ax in axes[::2]] == ["‖p − p_d‖ (m)", "θ (rad)", "V"]
    assert axes[4].get_xscale() == "symlog"       # the paper start settles in about a second
    assert axes[5].get_xlabel() == "jump counter j"


def test_constructions_are_drawn_on_their_lift(paper, context):
    plane = context.plane("smooth")
    assert plane.slice == "η = σ(x, θ), θ = 0"
    sigma = paper.hybrid.compiled().sigma(context.plane("hybrid").Z)
    assert np.allclose(plane.Z[:, 2:4], sigma)
    figure = catalog.FIGURES[[s.stem for s in catalog.FIGURES].index("maps")].draw(context)
    titles = [ax.get_title() for ax in figure.axes if ax.get_title()]
    assert titles[2:] == ["smooth: level sets of V\nslice η = σ(x, θ), θ = 0", "smooth: μ_V,Θ and D\nslice η = σ(x, θ), θ = 0"]


def test_registry_stems_are_unique_and_every_figure_has_a_caption(context):
    stems = [spec.stem for spec in catalog.FIGURES]
    assert len(stems) == len(set(stems))
    assert all(callable(spec.draw) and callable(spec.caption) for spec in catalog.FIGURES)
    assert "ρ*" in catalog.FIGURES[stems.index("boundary")].caption(context)


@pytest.mark.skipif(not hasattr(__import__("os"), "fork"), reason="no fork on this platform")
def test_background_draws_each_figure_once_and_hands_back_its_errors(context, tmp_path):
    specs = [spec for spec in catalog.FIGURES if not spec.uses_runs][:2]  # maps, boundary
    rendered = catalog.Background.start(context, tmp_path, specs).finish()
    assert sorted(item.spec.stem for item in rendered) == sorted(spec.stem for spec in specs)
    for item in rendered:
        assert item.svg == (tmp_path / f"{item.spec.stem}.svg").read_bytes()
        assert (tmp_path / f"{item.spec.stem}.png").is_file()
    broken = catalog.FigureSpec("broken", "", lambda ctx: 1 / 0, lambda ctx: "")
    with pytest.raises((RuntimeError, ZeroDivisionError), match="ZeroDivisionError|division"):
        catalog.Background.start(context, tmp_path, [broken, broken]).finish()


def test_certified_region_panels_follow_the_level_status(paper):
    """One panel per construction with a certified level; the title gives the proved lower
    bound, or the witness's upper bound when the lower one was not proved."""
    from synverify.report import region

    levels = {"status": "proved", "level_lower": 72.2782177, "level_upper": 72.2782756,
              "witness": {"p1": 0.0, "p2": 7.1}}
    data = _data(paper, certified_level=levels)
    data["quadruples"]["backstepping"] = {"conditions": {"T": {"certified_level": {
        **levels, "status": "bounded", "level_lower": None}}}, "critical_set": {"critical_points": []}}
    ctx = catalog.ReportContext(paper, data, [])
    figure = region.figure_certified_region(ctx)
    titles = [ax.get_title() for ax in figure.axes if ax.get_title()]
    assert titles == ["smooth: c* ≥ 72.27822", "backstepping: c* ≤ 72.27828 (lower bound not proved)"]
    assert "smooth: c* ∈ [72.2782177, 72.2782756]" in region.caption(ctx)
    assert region.figure_certified_region(catalog.ReportContext(paper, _data(paper), [])) is None
