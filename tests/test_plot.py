"""Image smoke tests of dem.plot and bounceball.plot: each checks what was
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
import dem  # noqa: E402
from bounceball import plot as bplot  # noqa: E402
from dem import plot as dplot  # noqa: E402

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def snapshot(n=9, width=0.012, floor_y=-2e-4, seed=1):
    rng = np.random.default_rng(seed)
    r = rng.uniform(4.5e-4, 5.5e-4, n)
    pos = np.column_stack([rng.uniform(0.001, width - 0.001, n), floor_y + rng.uniform(0.001, 0.006, n)])
    return {"t": 0.0125, "pos": pos, "vel": rng.normal(0, 0.1, (n, 2)), "omega": rng.normal(0, 40, n),
            "radius": r, "mass": np.full(n, 1.3e-6), "floor_y": floor_y}


def discs(ax, gid="discs"):
    found = [c for c in ax.collections if c.get_gid() == gid]
    assert len(found) == 1, f"expected one {gid} collection"
    return found[0]


# ---------------------------------------------------------------- dem.draw_bed
def test_draw_bed_discs_to_scale_with_walls_and_colorbar():
    s = snapshot()
    sc = dem.Scene(n_particles=9, width=0.012)
    ax = dplot.draw_bed(s, scene=sc, color_by="height")
    d = discs(ax)
    assert len(d.get_offsets()) == 9
    assert np.allclose(d.get_offsets(), s["pos"])
    assert np.allclose(d.get_widths(), 2 * s["radius"])            # diameters in data units
    assert np.allclose(d.get_array(), s["pos"][:, 1] - s["floor_y"])   # height above the base
    assert d.colorbar is not None and "height" in d.colorbar.ax.get_ylabel()
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert x0 <= 0.0 and x1 >= 0.012                                # the whole container
    assert y0 <= s["floor_y"] and y1 >= (s["pos"][:, 1] + s["radius"]).max()
    assert y1 < 0.05                       # the 1 m tall side walls are cut at the bed's top
    walls = {ln.get_gid(): ln for ln in ax.lines if str(ln.get_gid()).startswith("wall:")}
    assert set(walls) == {"wall:floor", "wall:left", "wall:right"}
    assert np.allclose(walls["wall:floor"].get_ydata(), s["floor_y"])   # lab frame: base moved
    assert np.allclose(walls["wall:right"].get_xdata(), 0.012)
    assert ax.get_aspect() == 1.0


def test_draw_bed_color_options_and_bad_input():
    s = snapshot()
    ax = dplot.draw_bed(s, color_by="speed")
    assert np.allclose(discs(ax).get_array(), np.hypot(s["vel"][:, 0], s["vel"][:, 1]))
    ax = dplot.draw_bed(s, color_by="spin")
    lo, hi = discs(ax).get_clim()
    assert lo == -hi == -np.abs(s["omega"]).max()                   # centred diverging map
    values = np.arange(9.0)
    ax = dplot.draw_bed(s, color_by=values)
    assert np.array_equal(discs(ax).get_array(), values) and discs(ax).colorbar is not None
    ax = dplot.draw_bed(s, color_by=None)
    assert discs(ax).get_array() is None and discs(ax).colorbar is None
    # without walls or a scene the base is still drawn at floor_y
    assert any(ln.get_gid() == "wall:floor" for ln in ax.lines)
    with pytest.raises(ValueError, match="color_by"):
        dplot.draw_bed(s, color_by="temperature")
    with pytest.raises(ValueError, match="color_by"):
        dplot.draw_bed(s, color_by=np.arange(4.0))
    with pytest.raises(ValueError, match="frame"):
        dplot.draw_bed(s, frame="body")
    with pytest.raises(ValueError, match="arrow_scale"):
        dplot.draw_bed(s, arrows=True, arrow_scale=-1.0)


def test_draw_bed_arrows_are_velocities_times_the_scale():
    s = snapshot()
    ax = dplot.draw_bed(s, arrows=True, arrow_scale=0.01)
    q = [c for c in ax.collections if c.get_gid() == "arrows"][0]
    assert np.allclose(q.U, s["vel"][:, 0] * 0.01) and np.allclose(q.V, s["vel"][:, 1] * 0.01)
    tips = s["pos"] + 0.01 * s["vel"]
    (x0, x1), (_, y1) = ax.get_xlim(), ax.get_ylim()
    assert x0 <= tips[:, 0].min() and tips[:, 0].max() <= x1 and tips[:, 1].max() <= y1


def test_draw_bed_periodic_images_and_container_frame():
    s = snapshot()
    s["pos"][0, 0] = 0.0002                        # crosses the seam at x = 0
    sc = dem.Scene(n_particles=9, width=0.012, lateral="periodic")
    ax = dplot.draw_bed(s, scene=sc)
    img = discs(ax, "images")
    assert len(img.get_offsets()) == 1
    assert np.allclose(img.get_offsets()[0], [0.0002 + 0.012, s["pos"][0, 1]])
    ax = dplot.draw_bed(s, scene=sc, frame="container")
    assert np.allclose(discs(ax).get_offsets()[:, 1], s["pos"][:, 1] - s["floor_y"])
    floor = [ln for ln in ax.lines if ln.get_gid() == "wall:floor"][0]
    assert np.allclose(floor.get_ydata(), 0.0)


def test_draw_bed_of_a_live_simulation():
    sc = dem.Scene(n_particles=15, width=0.008, settle_time=0.0)
    sim = dem.Simulation(sc)
    ax = dplot.draw_bed(sim)
    assert len(discs(ax).get_offsets()) == 15
    assert np.allclose(discs(ax).get_widths(), 2 * sim.radii)
    assert "15 particles" in ax.get_title()


def test_save_figure_writes_identical_pngs(tmp_path):
    ax = dplot.draw_bed(snapshot(), scene=dem.Scene(n_particles=9, width=0.012))
    a = dplot.save_figure(ax.figure, tmp_path / "a.png")
    b = dplot.save_figure(ax.figure, tmp_path / "b.png")
    data = a.read_bytes()
    assert data[:8] == PNG_MAGIC and len(data) > 2000
    assert data == b.read_bytes()
    assert b"Matplotlib" not in data                  # no software stamp


# ---------------------------------------------------------------- dem.animate
def test_animate_gif_has_one_frame_per_snapshot(tmp_path):
    from PIL import Image
    snaps = []
    for i in range(3):
        s = snapshot(seed=i)
        s["t"] = 0.01 * (2 - i)                    # given out of order: drawn in time order
        snaps.append(s)
    out = dplot.animate(snaps, tmp_path / "run.gif", fps=5,
                        scene=dem.Scene(n_particles=9, width=0.012))
    assert out == tmp_path / "run.gif" and out.read_bytes()[:6] == b"GIF89a"
    with Image.open(out) as im:
        assert im.n_frames == 3 and im.info["duration"] == 200


def test_animate_layout_is_the_same_in_every_frame(tmp_path):
    """Issue 27.7: the colour bar is on every frame (it was missing on the first
    two), the axes do not move between frames, and nothing is clipped at the
    frame's edges (the colour-bar label was)."""
    from PIL import Image, ImageSequence
    snaps = []
    for i in range(4):
        s = snapshot(n=20, seed=i)
        s["t"] = 0.01 * i
        s["vel"] = s["vel"] * (1 + 3 * i)           # speeds, and tick labels, change
        snaps.append(s)
    out = dplot.animate(snaps, tmp_path / "run.gif", dpi=60,
                        scene=dem.Scene(n_particles=20, width=0.012))
    boxes = []
    with Image.open(out) as im:
        for fr in ImageSequence.Iterator(im):
            a = np.asarray(fr.convert("RGB")).astype(int)
            dark = (a < 200).any(axis=2)
            rows, cols = np.nonzero(dark)
            black = (a < 80).all(axis=2)            # the spines of the axes and colour bar
            boxes.append((tuple(np.nonzero(black.sum(axis=0) > 0.4 * a.shape[0])[0]),
                          tuple(np.nonzero(black.sum(axis=1) > 0.4 * a.shape[1])[0])))
            # the colour bar's strip right of the axes holds colour on every frame
            colour = (a.max(axis=2) - a.min(axis=2)) > 60
            assert colour[:, int(0.8 * a.shape[1]):].sum() > 50
            # nothing touches the frame's edges
            assert rows.min() > 0 and cols.min() > 0
            assert rows.max() < a.shape[0] - 1 and cols.max() < a.shape[1] - 1
    assert len(set(boxes)) == 1, boxes


def test_snapshot_title_at_a_whole_cycle_is_phase_zero_of_the_next():
    """Issue 27.7: the last snapshot of a run (t = 6 T, w t mod 2 pi one
    rounding short of 2 pi) is titled cycle 6, phase 0, not phase 2.00 pi."""
    s = snapshot()
    s.update(t=0.3, cycle=5.999999999999999, phase=2 * math.pi - 4e-15)
    title = dplot.draw_bed(s).get_title()
    assert "phase 0.00 π" in title and "cycle 6.00" in title and "2.00 π" not in title
    s.update(cycle=2.5, phase=math.pi)
    assert "cycle 2.50, phase 1.00 π" in dplot.draw_bed(s).get_title()


def test_animate_without_a_writer_writes_png_frames(tmp_path, monkeypatch):
    from matplotlib import animation
    monkeypatch.setattr(animation.writers, "is_available", lambda name: False)
    folder = tmp_path / "snaps"
    folder.mkdir()
    for i in range(2):
        s = snapshot(seed=i)
        s["t"] = 0.01 * i
        np.savez(folder / f"snapshot_{i:08d}.npz", **s)
    with pytest.warns(RuntimeWarning, match="PNG frames"):
        out = dplot.animate(folder, tmp_path / "run.mp4")
    frames = sorted(out.glob("*.png"))
    assert out == tmp_path / "run_frames" and len(frames) == 2
    assert all(f.read_bytes()[:8] == PNG_MAGIC for f in frames)
    with pytest.raises(ValueError, match="path"):
        dplot.animate(folder, tmp_path / "run.avi")
    with pytest.raises(ValueError, match="snapshots"):
        dplot.animate(tmp_path / "empty_*.npz", tmp_path / "run.gif")
    with pytest.raises(ValueError, match="fps"):
        dplot.animate(folder, tmp_path / "run.gif", fps=0)


# ---------------------------------------------------------------- dem.plot_probes
def synthetic_probes(frequency=20.0, weight=2.0, cycles=4, samples=200):
    """A bed that rests (force = weight) from phase 0 to 0.3 T, flies (force 0)
    until 0.9 T and lands with an impulse: one flight of 0.6 T per cycle."""
    t = np.arange(1, cycles * samples + 1) / (samples * frequency)
    ph = (t * frequency) % 1.0
    force = np.where(ph < 0.3, weight, 0.0)
    force = np.where((ph >= 0.9) & (ph < 0.95), 6 * weight, force)
    force = np.where(ph >= 0.95, weight, force)
    return pd.DataFrame({"time": t, "cycle": t * frequency, "floor_normal": force,
                         "com_height": 1e-3 + 1e-3 * np.where(force == 0, 1.0, 0.0)})


def test_plot_probes_shades_each_detected_flight():
    p = synthetic_probes()
    fl = dem.measure.detect_flights(p.time, p.floor_normal, 2.0, 20.0)
    assert len(fl) == 4 and np.allclose(fl.flight_time, 0.6, atol=0.02)
    fa, ha = dplot.plot_probes(p, weight=2.0)
    for a in (fa, ha):
        spans = [x for x in a.patches if x.get_gid() == "flight"]
        assert len(spans) == len(fl)
        x0 = spans[0].get_x()
        assert x0 == pytest.approx(fl.takeoff.iloc[0] * 20.0)
    assert np.allclose(fa.lines[0].get_ydata(), p.floor_normal / 2.0)   # in bed weights
    assert fa.get_shared_x_axes().joined(fa, ha)
    # one Axes: height on a twin axis, flights shaded once; weight estimated
    fig, ax = plt.subplots()
    fa2, ha2 = dplot.plot_probes(p, ax)
    assert fa2 is ax and ha2 is not ax
    assert len([x for x in ax.patches if x.get_gid() == "flight"]) == 4


def test_plot_probes_bad_input():
    with pytest.raises(ValueError, match="probes"):
        dplot.plot_probes(pd.DataFrame({"time": [0.0, 1.0]}))
    with pytest.raises(ValueError, match="weight"):
        dplot.plot_probes(synthetic_probes(), weight=-1.0)


# ---------------------------------------------------------------- dem.plot_comparison
def comparison_table():
    return pd.DataFrame({"gamma": [2.0, 3.0, 4.2], "dem_flight_1": [0.68, 0.78, 0.65],
                         "dem_flight_2": [np.nan, np.nan, 1.0],
                         "dem_seed_std_1": [0.01, 0.02, np.nan],
                         "dem_seed_std_2": [np.nan, np.nan, np.nan],
                         "map_flight_1": [0.741, 0.95, 0.742],
                         "map_flight_2": [np.nan, np.nan, 1.167]})


def test_plot_comparison_from_a_table_or_a_result_object():
    t = comparison_table()
    ax = dplot.plot_comparison(t)
    labels = ax.get_legend_handles_labels()[1]
    assert "DEM flight 1 (mean ± seed std)" in labels and "map flight 2" in labels
    assert len(ax.containers) == 2                                 # two error-bar series
    x, y = ax.containers[0].lines[0].get_data()
    assert np.allclose(x, t.gamma) and np.allclose(y, t.dem_flight_1)
    # thresholds of the e = 0 map inside the axis range on the top axis (Gamma*_1 = 4.60
    # and Gamma_2 = 2 pi lie beyond 4.2 + 5 %)
    names = [tl.get_text() for a in ax.child_axes for tl in a.get_xticklabels()]
    assert sorted(names) == sorted(["Γ₁", "Δt = T", "Γ'₁"])

    class Result:
        summary = t
        flights = pd.DataFrame({"gamma": [2.0, 2.0, 3.0], "flight_time": [0.67, 0.69, 0.78]})
    ax = dplot.plot_comparison(Result())
    assert "DEM, every flight" in ax.get_legend_handles_labels()[1]
    with pytest.raises(TypeError, match="table"):
        dplot.plot_comparison([1, 2, 3])
    with pytest.raises(ValueError, match="gamma"):
        dplot.plot_comparison(pd.DataFrame({"x": [1]}))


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
    names = [t for a in ax.child_axes for t in a.get_xticklabels()]
    assert sorted(t.get_text() for t in names) == sorted(marks)
    vlines = [ln for ln in ax.lines if ln.get_label() == "_threshold"]
    assert [ln.get_xdata()[0] for ln in vlines] == list(marks.values())
    # no threshold name or value sits inside the data area
    legend = [a for a in ax.artists if isinstance(a, matplotlib.legend.Legend)][0]
    for t in names + legend.get_texts():
        assert not _inside_axes(ax, t), t.get_text()
    with pytest.raises(TypeError, match="diagram"):
        bplot.plot_bifurcation(pd.DataFrame({"g": [1]}))


def test_two_diagrams_on_one_axes_keep_readable_threshold_labels():
    """Issue 27.7: a second plot_bifurcation on the same axes merges its marks
    with the first's: one legend naming both sets, and no two names along the
    top overlap (they used to be drawn twice over each other)."""
    g = np.linspace(1.0, 5.0, 41)
    ax = bplot.plot_bifurcation(bb.bifurcation_diagram(g, 0.5, n_transient=30, n_record=5))
    bplot.plot_bifurcation(bb.bifurcation_diagram(g, 0.3, n_transient=30, n_record=5), ax=ax,
                           color="C3")
    fig = ax.figure
    fig.set_size_inches(7.5, 4.0)
    fig.canvas.draw()
    legends = [a for a in ax.artists if isinstance(a, matplotlib.legend.Legend)]
    assert len(legends) == 1
    texts = [t.get_text() for t in legends[0].get_texts()]
    lo, hi = ax.get_xlim()
    m05, m03 = bplot.threshold_marks(0.5, hi, lo), bplot.threshold_marks(0.3, hi, lo)
    assert len(m05) >= 6 and len(m03) >= 4
    assert len(texts) == len(m05) + len(m03)
    assert sum("[e = 0.5]" in t for t in texts) == len(m05)
    assert sum("[e = 0.3]" in t for t in texts) == len(m03)
    labels = [t for a in ax.child_axes for t in a.get_xticklabels() if t.get_text()]
    assert len(labels) == len(m05) + len(m03)
    r = fig.canvas.get_renderer()
    boxes = [t.get_window_extent(r) for t in labels]
    for i, b in enumerate(boxes):
        for c in boxes[i + 1:]:
            assert not b.overlaps(c), "two threshold names overlap"
    # one diagram alone: names as before (two rows at most), no set in the legend
    ax1 = bplot.plot_bifurcation(bb.bifurcation_diagram(g, 0.5, n_transient=30, n_record=5))
    leg = [a for a in ax1.artists if isinstance(a, matplotlib.legend.Legend)][0]
    assert not any("[e =" in t.get_text() for t in leg.get_texts())
    assert len(ax1.child_axes) <= 2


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
        assert abs(ph - b.phase[i]) <= math.pi / 12
        assert abs(u - b.relative_velocity[j]) <= b.relative_velocity[0]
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


def test_plot_hopper_curves_run_to_gamma_4_as_the_experiments():
    """Changed with issue 30: the curves used to stop at validity_limit(dphi)
    (landing + dphi after 2 pi, about 2.9); the extended model runs on, by
    default to Gamma = 4 (fig 8.6's experiments), with the flight-fills-the-
    cycle and period-doubling Gammas marked."""
    ax = bplot.plot_hopper((0.2, 1.0))
    curves = [ln for ln in ax.lines if ln.get_label().startswith("Δφ = ")]
    assert len(curves) == 2
    for ln, dphi in zip(curves, (0.2, 1.0)):
        ref = bb.hopper.discharge_curve(np.linspace(0.0, 4.0, 801), dphi)
        assert np.array_equal(ln.get_xdata(), ref.gamma) and np.allclose(ln.get_ydata(), ref.ratio)
        assert ln.get_xdata()[-1] == 4.0
        # no rest between sqrt(pi^2 + 1) and Gamma'_1: the impact alone, sqrt(dphi / 2 pi)
        flat = (ref.gamma > 3.31) & (ref.gamma < 3.72)
        assert np.allclose(ref.ratio[flat], math.sqrt(dphi / (2 * math.pi)), rtol=1e-9)
    marks = sorted(ln.get_xdata()[0] for ln in ax.lines if ln.get_label().startswith("Γ"))
    assert marks == [bb.hopper.GAMMA_FLIGHT_FILLS_CYCLE, bb.hopper.GAMMA_PERIOD_DOUBLING]
    # a range past the model's end: the curve stops at the last Gamma inside it
    ax = bplot.plot_hopper(0.2, np.linspace(0.0, 8.0, 81))
    (ln,) = [ln for ln in ax.lines if ln.get_label().startswith("Δφ = ")]
    assert ln.get_xdata()[-1] == pytest.approx(6.5)
    with pytest.raises(ValueError, match="dphi"):
        bplot.plot_hopper((0.0,))


# ---------------------------------------------------------------- figure scripts
@pytest.mark.parametrize("script, stored", [("bench_dem", "bench_dem.json"),
                                            ("bench_dem_energy", "bench_dem_energy.json")])
def test_benchmark_plots_redraw_from_the_stored_json(script, stored, tmp_path, monkeypatch):
    """The benchmarks' plot() draws the committed results without rerunning them."""
    import importlib
    import json
    import pathlib
    import sys
    figures = pathlib.Path(__file__).resolve().parents[1] / "figures"
    monkeypatch.syspath_prepend(str(figures))
    with matplotlib.rc_context():
        mod = importlib.import_module(script)
        saved = []
        monkeypatch.setattr(mod, "save", lambda fig, name: saved.append(
            dplot.save_figure(fig, tmp_path / name)))
        results = json.loads((figures / stored).read_text())
        if script == "bench_dem" and "beds" not in results:
            pytest.skip("the committed bench_dem.json predates the threaded benchmark "
                        "(rerun `make bench-dem` on an idle machine to replace it)")
        if script == "bench_dem":
            mod.plot(results, "bench_dem")
        else:
            mod.plot(results)
    assert len(saved) == 1 and saved[0].read_bytes()[:8] == PNG_MAGIC
    fig = plt.gcf()
    titles = [a.get_title() for a in fig.axes]
    assert not any("60 cycles in" in t for t in titles)      # numbers live in the JSON
    sys.modules.pop(script, None)
