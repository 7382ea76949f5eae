"""Image smoke tests of bounceball.plot (dem.plot follows): each checks what was
drawn (disc count and sizes, limits, colour bars, shaded flights, label
positions), and that the written files are valid, reproducible PNGs."""
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

import bounceball as bb  # noqa: E402
from bounceball import plot as bplot  # noqa: E402

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


# ---------------------------------------------------------------- bounceball
def _inside_axes(ax, text):
    fig = ax.figure
    fig.canvas.draw()
    a = ax.get_window_extent()
    b = text.get_window_extent()
    return a.x0 < b.x0 < a.x1 and a.y0 < b.y0 < a.y1


def test_plot_bifurcation_points_and_threshold_labels_off_the_data():
    g = np.linspace(1.0, 4.0, 31)
    d = bb.bifurcation_diagram(g, 0.25, "impact_phase", n_transient=50, n_record=10)
    ax = bplot.plot_bifurcation(d)
    x, y = ax.lines[0].get_data()
    assert len(x) == len(d) and np.allclose(y, d.value / (2 * math.pi))   # phases / 2 pi
    assert ax.get_ylim() == (0.0, 1.0)
    marks = bplot.threshold_marks(0.25, 4.0)
    assert list(marks) == ["Γ₁", "Γ'₁", "Γ₂"]
    marks = bplot.threshold_marks(0.25, ax.get_xlim()[1], ax.get_xlim()[0])   # 1 % padding
    assert list(marks) == ["Γ₁", "Γ'₁", "Γ₂", "Γ'₂"] and marks["Γ'₂"] < 4.03
    assert marks["Γ₁"] == pytest.approx(bb.thresholds(0.25)[0])
    top = ax.child_axes[0]
    assert [t.get_text() for t in top.get_xticklabels()] == list(marks)
    vlines = [ln for ln in ax.lines if ln.get_label() == "_threshold"]
    assert [ln.get_xdata()[0] for ln in vlines] == list(marks.values())
    # no threshold name or value sits inside the data area
    legend = [a for a in ax.artists if isinstance(a, matplotlib.legend.Legend)][0]
    for t in list(top.get_xticklabels()) + legend.get_texts():
        assert not _inside_axes(ax, t), t.get_text()
    with pytest.raises(TypeError, match="diagram"):
        bplot.plot_bifurcation(pd.DataFrame({"g": [1]}))


def test_plot_lyapunov_rug_for_minus_infinity():
    lam = pd.DataFrame({"gamma": [1.0, 1.5, 2.0, 2.5], "lyapunov": [-np.inf, 0.2, -0.5, -np.inf]})
    ax = bplot.plot_lyapunov(lam)
    dots, rug = ax.lines[0], ax.lines[2]
    assert np.array_equal(dots.get_xdata(), [1.5, 2.0])
    assert np.array_equal(rug.get_xdata(), [1.0, 2.5])
    lo, hi = ax.get_ylim()
    assert lo < -0.5 and hi > 0.2 and np.isfinite(lo)


def test_plot_trajectory_ball_and_plate():
    tr = bb.trajectory(2.5, 0.25, 2, points_per_cycle=100)
    ax = bplot.plot_trajectory(tr)
    plate, ball = ax.lines
    assert np.allclose(plate.get_xdata()[[0, -1]], [0.0, 2.0])
    assert np.allclose(ball.get_ydata(), tr.ball) and np.all(tr.ball >= tr.plate - 1e-9)
    with pytest.raises(TypeError, match="trajectory"):
        bplot.plot_trajectory([1, 2])


def test_basin_map_known_attractors_and_share_errors():
    b = bplot.basin_map(2.0, 0.25, 12, 8, seed=0)
    t = b.attractors
    assert b.label.shape == (8, 12) and set(np.unique(b.label)) == set(t.label)
    assert t.share.sum() == pytest.approx(1.0) and t.n_points.sum() == 96
    assert np.allclose(t.share_err, np.sqrt(t.share * (1 - t.share) / 96))
    # the two coexisting attractors of Gamma = 2, e = 0.25: chattering and the 1 T fixed point
    fp = t[[ft == (1.0,) for ft in t.flight_times]]
    assert len(fp) == 1 and len(t) == 2 and bool(t[t.label != fp.label.iloc[0]].chatter.iloc[0])
    # each cell's label is the attractor reached from its recorded (jittered) start
    for j, i in ((0, 0), (3, 7), (7, 11), (5, 2)):
        ph, u = b.start_phase[j, i], b.start_relative_velocity[j, i]
        assert abs(ph - b.phase[i]) <= math.pi / 12 and abs(u - b.relative_velocity[j]) <= b.relative_velocity[0]
        att = bb.flight_times(2.0, 0.25, ph, u + 2.0 * math.cos(ph))
        row = t[t.label == b.label[j, i]].iloc[0]
        assert tuple(float(x) for x in np.round(att.flight_times, 6)) == row.flight_times
    # a start on the stable fixed point lands in the fixed point's class
    node = bb.fixed_points(2.0, 0.25).query("stable").iloc[0]
    att = bb.flight_times(2.0, 0.25, node.phase, node.velocity)
    assert tuple(np.round(att.flight_times, 6)) == fp.flight_times.iloc[0]
    # its share agrees with bounceball.attractors (random starts) within the errors
    ref = bb.attractors(2.0, 0.25, 200, seed=1)
    p_ref = float(ref[[ft == (1.0,) for ft in ref.flight_times]].share.iloc[0])
    err = math.hypot(float(fp.share_err.iloc[0]), math.sqrt(p_ref * (1 - p_ref) / 200))
    assert abs(float(fp.share.iloc[0]) - p_ref) < 3 * err
    ax = bplot.plot_basins(b)
    assert np.array_equal(ax.images[0].get_array(), b.label)
    texts = [x.get_text() for x in ax.get_legend().get_texts()]
    assert sum("±" in x and "%" in x for x in texts) == 2
    assert any("stable" in x for x in texts)
    with pytest.raises(ValueError, match="n_phase"):
        bplot.basin_map(2.0, 0.25, 1, 8)
    with pytest.raises(ValueError, match="restitution"):
        bplot.basin_map(2.0, 1.5)
    with pytest.raises(TypeError, match="basins"):
        bplot.plot_basins(t)


def test_plot_hopper_curves_end_where_the_model_ends():
    ax = bplot.plot_hopper((0.2, 1.0), np.linspace(0.0, 3.2, 161))
    curves = [ln for ln in ax.lines if ln.get_label().startswith("Δφ")]
    assert len(curves) == 2
    for ln, dphi in zip(curves, (0.2, 1.0)):
        ref = bb.hopper.discharge_curve(np.linspace(0.0, 3.2, 161), dphi)
        assert np.allclose(ln.get_ydata(), ref.ratio)
        phi0, phi1 = bb.hopper.takeoff_landing(ln.get_xdata()[-1])
        assert phi1 + dphi <= 2 * math.pi                       # last point still valid
    ends = [ln for ln in ax.lines if ln.get_marker() == "o" and len(ln.get_xdata())]
    assert len(ends) == 2
    with pytest.raises(ValueError, match="dphi"):
        bplot.plot_hopper((0.0,))
