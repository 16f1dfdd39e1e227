"""What the figures say matches what they draw: titles inside the figure and apart from each
other, each panel its own limits, every controller's line style named in the legend, critical
points off the drawn slice marked so, HyEQ markers as their legend says, start names that say
what the start is, and simulate's time axis in seconds, logarithmic on request."""

import matplotlib
import numpy as np
import pytest
from matplotlib.lines import Line2D

from synverify.registry import preset_design
from synverify.report import catalog, figures, plots, runs
from synverify.report.figures import CONTROLLER_COLORS, hyeq_against_j
from synverify.simulation import HybridArc
from synverify.simulation.closed_loop import simulate


@pytest.fixture(scope="module")
def paper():
    return preset_design("paper")


def _run(design, label, controller, z0, T=20.0):
    q = design.quadruple(controller)
    return runs.Run(label, controller, simulate(q, q.lift_points(np.asarray(z0, float)[None])[0], T, 100,
                                                **runs.FIGURE_SOLVER))


def _data(design, points=()):
    return {"quadruples": {name: {"conditions": {}, "critical_set": {"critical_points": list(points)}}
                           for name in design.controllers}}


@pytest.fixture(scope="module")
def near_and_far(paper):
    """Every controller from (0, 12) (it jumps) and the hybrid one from 60 m away."""
    drawn = [_run(paper, "behind_obstacle_on_ray", name, [0.0, 12.0, 0.0]) for name in paper.controllers]
    return drawn + [_run(paper, "far_away", "hybrid", [-60.0, 5.0, 0.0], T=60.0)]


def _extent(artist, renderer):
    box = artist.get_window_extent(renderer)
    return box.x0, box.y0, box.x1, box.y1


def test_trajectory_panels_have_their_own_limits_and_titles_apart(paper, near_and_far):
    figure = plots.figure_trajectories(catalog.ReportContext(paper, _data(paper), near_and_far))
    near, far = figure.axes
    assert np.ptp(near.get_xlim()) < 20 < 60 < np.ptp(far.get_xlim())  # the far start shrinks only its own panel
    with matplotlib.rc_context(figures.FONTS):
        figure.canvas.draw()
    renderer = figure.canvas.get_renderer()
    width, height = figure.bbox.width, figure.bbox.height
    (title,) = [t for t in figure.texts if t.get_text().startswith("Every controller")]
    top = _extent(title, renderer)
    for ax in figure.axes:
        x0, y0, x1, y1 = _extent(ax.title, renderer)
        assert 0 <= x0 and x1 <= width and y1 <= height   # not clipped
        assert y1 < top[1]                                 # below the figure's title
        assert y0 > ax.get_window_extent(renderer).y1 - 1  # above its panel


def test_every_controller_has_its_own_visible_style_and_legend_entry(paper, near_and_far):
    ctx = catalog.ReportContext(paper, _data(paper), near_and_far)
    for figure in (plots.figure_trajectories(ctx), catalog.hybrid_time.figure_hybrid_time(ctx)):
        labels = [t.get_text() for t in figure.texts]
        styles = {}
        for name in paper.controllers:
            assert plots.controller_label(ctx, name) in labels
            (handle,) = [a for a in figure.artists if isinstance(a, Line2D) and a.get_color() == CONTROLLER_COLORS[name]
                         and a.get_linestyle() not in ("None", "none")]
            styles[name] = (handle.get_linestyle(), handle.get_linewidth())
        # where the constructions coincide, the one on top is thinner and dashed: both show
        assert styles["backstepping"][0] != styles["smooth"][0]
        assert styles["hybrid"][1] > styles["smooth"][1] > styles["backstepping"][1]


def test_critical_points_off_the_slice_are_hollow_with_their_own_legend_entry():
    design = preset_design("two-obstacles")
    points = [{"point": {"p1": 5.164765, "p2": 0.645596, "theta1": 0.0, "theta2": 0.0}, "desired": False, "V": 14.0},
              {"point": {"p1": 2.493781, "p2": 3.392360, "theta1": 0.0, "theta2": 4.444912}, "desired": False, "V": 20.0},
              {"point": {"p1": 0.0, "p2": 0.0, "theta1": 0.0, "theta2": 0.0}, "desired": True, "V": 0.0}]
    data = {"quadruples": {"hybrid": {"conditions": {}, "critical_set": {"critical_points": points}}}}
    ctx = catalog.ReportContext(design, data, [])
    figure = plots.figure_maps(ctx)
    off = [line for ax in figure.axes for line in ax.get_lines() if line.get_markerfacecolor() == "none"]
    assert off and {tuple(np.round(line.get_xydata()[0], 4)) for line in off} == {(2.4938, 3.3924)}
    solid = [line for ax in figure.axes for line in ax.get_lines() if line.get_marker() == (6, 2, 0)]
    assert {tuple(np.round(line.get_xydata()[0], 4)) for line in solid} == {(5.1648, 0.6456)}
    labels = [t.get_text() for t in figure.texts]
    assert "critical point off this slice (θ₂ = 4.44): undesired at (2.494, 3.392)" in labels
    assert any(label.startswith("level of each undesired critical point: V = 14") and "20" not in label
               for label in labels)  # no level is drawn for a point the slice does not hold


def test_hyeq_j_markers_are_the_jumps_as_the_legend_says():
    """Against j, as against t: an open marker at each pre-jump value, a filled one at each
    post-jump value; the arc's first and last samples are neither."""
    arc = HybridArc(t=[0.0, 1.0, 1.0, 2.0, 2.0, 3.0], j=[0, 0, 1, 1, 2, 2],
                    x=[[5.0], [4.0], [3.0], [2.0], [1.0], [0.5]])
    y = arc.x[:, 0]
    _, _, pre, post = hyeq_against_j(arc, y)
    assert pre[0].tolist() == [0, 1] and pre[1].tolist() == [4.0, 2.0]
    assert post[0].tolist() == [1, 2] and post[1].tolist() == [3.0, 1.0]


def test_a_user_design_s_default_start_is_not_called_the_paper_s(paper):
    assert plots.start_name(paper, "paper_stated_start") == "paper stated start"
    fig2 = preset_design("fig2")
    assert "paper stated" not in plots.start_name(fig2, "paper_stated_start")
    assert plots.start_name(fig2, "behind_obstacle_on_ray") == "behind obstacle on ray"


@pytest.mark.parametrize("log_time, scale", [(False, "linear"), (True, "symlog")])
def test_simulate_time_axis_is_in_seconds_and_logarithmic_on_request(tmp_path, monkeypatch, log_time, scale):
    from synverify.cli import main

    saved = []
    monkeypatch.setattr(figures, "_save", lambda figure, target: saved.append(figure) or target[0])
    args = ["simulate", "--preset", "paper", "--controller", "hybrid", "--x0", "0,12", "--T", "5",
            "--out", str(tmp_path / "out")] + (["--log-time"] if log_time else [])
    assert main(args) == 0
    time_axes = [ax for figure in saved for ax in figure.axes if ax.get_xlabel().startswith("t (s)")]
    assert len(time_axes) == 3  # θ's HyEQ figure, distance and θ, V
    assert {ax.get_xscale() for ax in time_axes} == {scale}
    labels = {ax.get_ylabel() for figure in saved for ax in figure.axes}
    assert {"θ (rad)", r"$\|p - p_d\|$ (m)", r"$\theta$ (rad)", "$p_2$ (m)"} <= labels
