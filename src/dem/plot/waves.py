"""Pictures of :mod:`dem.waves`: bin spectra, surface waves, kinks, the dispersion
law (fig 6.15) and the phase map (fig 3.8).
"""
from __future__ import annotations

from ..analysis.fields import _check_choice
from ..analysis.waves import (COMPONENTS, HARMONICS, PHENOMENA, THESIS_DISPERSION, Kinks, thesis_range,
                              SurfaceWaves, _check_bool, _check_kind, _dispersion_data, dispersion_law,
                              fit_dispersion)
import numpy as np
import pandas as pd
import xarray as xr
from bounceball.validation import check_real


# --------------------------------------------------------------------------- plots
def _new_axes(ax, figsize=(6.0, 3.5)):
    if ax is None:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots(figsize=figsize)
    return ax


def plot_bin_spectra(spectra: xr.Dataset, peaks: pd.DataFrame | None = None, ax=None, *,
                     components=("vx", "vy"), max_ratio: float = 2.0):
    """Bin-averaged spectra (log power against frequency / f) with the f/2 and
    f/4 lines marked (filled marker: detected). Returns the Axes."""
    _check_kind("spectra", spectra, "bin_spectra", "bin_spectra()")
    max_ratio = check_real("max_ratio", max_ratio, low=0.0, low_open=True)
    ax = _new_axes(ax)
    r = spectra.ratio.values
    sel = (r > 0) & (r <= max_ratio)
    for c in [components] if isinstance(components, str) else components:
        _check_choice("components", c, COMPONENTS)
        P = spectra.mean_power.sel(component=c).values
        line, = ax.semilogy(r[sel], P[sel], lw=0.8, label=c)
        if peaks is not None:
            for _, row in peaks[peaks["component"] == c].iterrows():
                k = int(np.argmin(np.abs(spectra.frequency.values - row["frequency"])))
                ax.plot(r[k], P[k], "o", ms=6, color=line.get_color(),
                        mfc=line.get_color() if row["detected"] else "none")
                ax.annotate(f"{row['harmonic']} ({row['significance']:.0f})", (r[k], P[k]),
                            textcoords="offset points", xytext=(4, 4), fontsize=7)
    for v in HARMONICS.values():
        ax.axvline(v, color="0.6", lw=0.6, ls=":")
    ax.set_xlabel("frequency / f")
    ax.set_ylabel("power per line [(m/s)$^2$]")
    ax.legend(frameon=False)
    return ax


def plot_surface_waves(waves: SurfaceWaves, axes=None, *, d: float | None = None):
    """Two panels: the mean profile with the wave shape on top, and the spatial
    spectrum against the number of peaks n (the chosen mode marked). Lengths
    in ``d`` when given. Returns the two Axes."""
    if not isinstance(waves, SurfaceWaves):
        raise ValueError(f"waves must be a SurfaceWaves, got {type(waves).__name__}")
    L, unit = (1.0, " [m]") if d is None else (check_real("d", d, low=0.0, low_open=True), "/d")
    if axes is None:
        import matplotlib.pyplot as plt
        _, axes = plt.subplots(1, 2, figsize=(9, 3.2))
    a0, a1 = axes
    a0.plot(waves.x / L, waves.mean_profile / L, color="k", lw=1, label="mean")
    if waves.subharmonic:
        s = waves.amplitude / max(float(np.sqrt(np.mean(waves.wave_profile ** 2))), 1e-300)
        for sgn in (1, -1):
            a0.plot(waves.x / L, (waves.mean_profile + sgn * s * waves.wave_profile) / L,
                    lw=0.9, label=f"{waves.subharmonic} wave, {'+' if sgn > 0 else '-'}")
    a0.set_xlabel("x" + unit)
    a0.set_ylabel("surface height" + unit)
    a0.set_title(f"n = {waves.n_peaks:g}, lambda = {waves.wavelength / L:.3g}{unit.strip()}, "
                 f"{waves.shape}", fontsize=8)
    a0.legend(frameon=False, fontsize=7)
    a1.semilogy(waves.spatial.index, waves.spatial.values, ".-", lw=0.8)
    a1.plot(waves.n_peaks, waves.spatial.loc[waves.n_peaks], "o", mfc="none", ms=9, color="C3")
    a1.set_xlabel("wave peaks across the width, n = W / lambda")
    a1.set_ylabel("spatial power")
    return a0, a1


def plot_kinks(k: Kinks, ax=None, *, d: float | None = None):
    """The bins' f/2 projection against x with the sections shaded and the
    kinks marked. Returns the Axes."""
    if not isinstance(k, Kinks):
        raise ValueError(f"k must be a Kinks, got {type(k).__name__}")
    L, unit = (1.0, " [m]") if d is None else (check_real("d", d, low=0.0, low_open=True), "/d")
    ax = _new_axes(ax)
    colors = np.where(k.section > 0, "C0", np.where(k.section < 0, "C3", "0.6"))
    ax.bar(k.x / L, k.projection, width=0.9 * (k.x[1] - k.x[0]) / L if k.x.size > 1 else 1,
           color=colors)
    for xk in k.positions:
        ax.axvline(xk / L, color="k", lw=1, ls="--")
    ax.axhline(0, color="k", lw=0.5)
    sp = "" if k.spacing is None else f", l = {k.spacing / L:.3g}{unit.strip()}"
    ax.set_title(f"{k.n_kinks} kink(s){sp}", fontsize=8)
    ax.set_xlabel("x" + unit)
    ax.set_ylabel(f"f/2 projection of {k.signal}")
    return ax


def plot_dispersion(frequency, wavelength, ax=None, *, diameter: float, thesis: bool = True,
                    **scatter):
    """Fig 6.15: the runs' wavelength lambda/d against the drive frequency
    with the fit of :func:`fit_dispersion` (when two frequencies or more) and
    the thesis's fit. ``frequency`` [Hz] and ``wavelength`` [m] as for
    :func:`fit_dispersion`; ``scatter`` goes to ``Axes.scatter``. Returns the
    Axes."""
    f, lam, d = _dispersion_data(frequency, wavelength, diameter)
    thesis = _check_bool("thesis", thesis)
    ax = _new_axes(ax)
    ax.scatter(f, lam / d, **({"color": "C0", "label": "runs"} | scatter))
    grid = np.linspace(0.9 * f.min(), 1.1 * f.max(), 100)
    if np.unique(f).size >= 2:
        fit = fit_dispersion(f, lam, diameter=d)
        ax.plot(grid, dispersion_law(grid, fit["lambda0_over_d"], fit["g_eff_m_s2"], d), color="C0",
                label=f"fit: {fit['lambda0_over_d']:.1f} + {fit['g_eff_m_s2']:.2f} m/s$^2$/(d f$^2$)")
    if thesis:
        t = THESIS_DISPERSION
        ax.plot(grid, dispersion_law(grid, t["lambda0_over_d"], t["g_eff_m_s2"], d), color="0.4",
                ls="--",
                label=f"thesis: {t['lambda0_over_d']:g} + {t['g_eff_m_s2']:g} m/s$^2$/(d f$^2$)")
    ax.set_xlabel("f [Hz]")
    ax.set_ylabel(r"$\lambda/d$")
    ax.legend(fontsize=7)
    return ax


def plot_phase_map(pmap: pd.DataFrame, ax=None, *, thesis: bool = True, level: float = 0.5):
    """fig 3.8: one row per phenomenon, a marker at every Gamma, filled by the
    share of runs showing it; the thesis's ranges as grey bars. Returns the Axes."""
    if not isinstance(pmap, pd.DataFrame) or pmap.empty:
        raise ValueError("pmap must be the non-empty DataFrame of phase_map()")
    level = check_real("level", level, low=0.0, high=1.0, low_open=True)
    ax = _new_axes(ax, (7.0, 3.2))
    names = [c for c in PHENOMENA if c in pmap]
    g = pmap.index.to_numpy(dtype=float)
    gmax = max(7.0, float(g.max()) if g.size else 7.0)
    for i, c in enumerate(names):
        if thesis:
            lo, hi = thesis_range(c)
            ax.barh(i, (gmax if hi is None else hi) - lo, left=lo, height=0.6, color="0.85",
                    zorder=0, label="thesis (fig 3.8)" if i == 0 else None)
        share = pmap[c].to_numpy(dtype=float)
        ok = share >= 0
        ax.scatter(g[ok], np.full(ok.sum(), i), c=share[ok], cmap="Blues", vmin=0, vmax=1,
                   edgecolors="k", linewidths=0.5, s=28, zorder=2)
        seen = ok & (share >= level)
        ax.scatter(g[seen], np.full(seen.sum(), i), marker="x", color="C3", s=14, zorder=3,
                   label=f"share >= {level:g}" if i == 0 else None)
    ax.set_yticks(range(len(names)), [n.replace("_", " ") for n in names])
    ax.set_xlabel(r"$\Gamma$")
    ax.set_xlim(-0.1, gmax + 0.1)
    ax.legend(frameon=False, fontsize=7, loc="lower right")
    return ax


def plot_wavelengths(runs: pd.DataFrame, ax=None, *, diameter: float, thesis: bool = True):
    """The standing waves' wavelength of a set of runs (a
    :class:`dem.studies.StandingWavesResult` table: ``gamma``, ``frequency``,
    ``surface_subharmonic``, ``surface_wavelength_d``): fig 6.15 (lambda/d against
    f, :func:`plot_dispersion` of the runs with f/2 waves) when they span two
    frequencies or more with f/2 waves, else fig 6.14 (lambda/d against Gamma;
    o: a temporal subharmonic found, x: none). Returns the Axes."""
    from bounceball.validation import check_ax
    check_ax(ax)
    if not isinstance(runs, pd.DataFrame) or runs.empty:
        raise ValueError("runs must be a non-empty DataFrame of runs")
    missing = {"gamma", "frequency", "surface_subharmonic", "surface_wavelength_d"} - set(runs)
    if missing:
        raise ValueError(f"runs lack the columns {sorted(missing)}")
    d = check_real("diameter", diameter, low=0.0, low_open=True)
    f2 = runs[runs["surface_subharmonic"] == "f/2"]
    if f2["frequency"].nunique() >= 2:
        ax = plot_dispersion(f2["frequency"].to_numpy(float),
                             f2["surface_wavelength_d"].to_numpy(float) * d, ax, diameter=d,
                             thesis=thesis)
        ax.set_title(f"fig 6.15: {len(f2)} of {len(runs)} runs with f/2 surface waves",
                     fontsize=8)
        return ax
    ax = _new_axes(ax)
    for i, (f, grp) in enumerate(runs.groupby("frequency")):
        seen = grp["surface_subharmonic"].notna()
        ax.plot(grp["gamma"][seen], grp["surface_wavelength_d"][seen], "o", mfc="none",
                color=f"C{i}", label=f"{f:g} Hz")
        ax.plot(grp["gamma"][~seen], grp["surface_wavelength_d"][~seen], "x", color=f"C{i}")
    ax.set_xlabel(r"$\Gamma$")
    ax.set_ylabel(r"$\lambda/d$ (surface, dominant mode)")
    ax.set_title("fig 6.14: wavelength (o: a temporal subharmonic found; x: none)", fontsize=8)
    ax.legend(fontsize=7)
    return ax


def plot_kink_spacing(gamma, h0_over_l, ax=None, *, thesis: bool = True, depth=None):
    """h0/l of the kinks against Gamma (ch. 7.3) with the experiments' 0.27 (Gamma - 4)
    and Douady's 0.16 (Gamma - 4.2) when ``thesis``; runs without kinks (NaN)
    are left out; ``depth`` (h0/d of each point, optional) draws each depth in
    a colour of its own (fig 7.2's depths on one line). Returns the Axes."""
    from bounceball.validation import check_ax

    from ..analysis.kinks import h0_over_l as law
    check_ax(ax)
    g = np.asarray(gamma, dtype=float).ravel()
    r = np.asarray(h0_over_l, dtype=float).ravel()
    if g.size == 0 or g.shape != r.shape:
        raise ValueError(f"gamma and h0_over_l must be non-empty and of one length, got "
                         f"{g.size} and {r.size}")
    thesis = _check_bool("thesis", thesis)
    ax = _new_axes(ax)
    ok = np.isfinite(r)
    if depth is None:
        ax.plot(g[ok], r[ok], "o", color="C0", label="runs with kinks")
    else:
        try:
            h = np.asarray(depth, dtype=float).ravel()
        except (TypeError, ValueError):
            raise ValueError(f"depth must be a sequence of numbers (h0/d), got {depth!r}") from None
        if h.shape != g.shape or not np.all(np.isfinite(h)):
            raise ValueError(f"depth must be finite and of gamma's length {g.size}, got {h.size}")
        for k, hk in enumerate(np.unique(h)):
            m = ok & (h == hk)
            ax.plot(g[m], r[m], "o", color=f"C{k}", label=f"$h_0/d$ = {hk:g}")
    if thesis:
        grid = np.linspace(min(4.0, g.min()), max(7.5, g.max()), 50)
        ax.plot(grid, law(grid, "experiments"), "--", color="0.4",
                label=r"experiments: 0.27 ($\Gamma$ - 4)")
        ax.plot(grid, law(grid, "douady"), ":", color="0.4", label=r"Douady: 0.16 ($\Gamma$ - 4.2)")
    ax.set_xlabel(r"$\Gamma$")
    ax.set_ylabel(r"$h_0/l$")
    ax.legend(fontsize=7)
    return ax


def plot_wave_shapes(shapes, axes=None):
    """Fig 6.13: the f/2 wave at each drive frequency (one row each, highest
    first: round at 25 Hz on top, cusped at 10 Hz below, in the thesis), its
    two extreme surfaces across the bed (left) and its mean shape over one
    wavelength, crest in the middle, beside a sine of the same fundamental
    (right), with :func:`dem.waves.wave_shape`'s label and cusp index.

    Parameters
    ----------
    shapes : list of dict
        One per run, as :meth:`dem.studies.StandingWavesResult.wave_shapes`
        (``frequency``, ``seed``, ``shape``, ``cusp_index``,
        ``cusp_index_error``, ``n_peaks``, ``surface_x_d``, ``surface_d``,
        ``profile_x_d``, ``profile_d``, lengths in d); the lowest seed of each
        frequency is drawn.
    axes : array (frequencies, 2) of Axes, optional

    Returns
    -------
    ndarray of Axes
    """
    if isinstance(shapes, dict) or not hasattr(shapes, "__iter__"):
        raise ValueError("shapes must be a list of per-run dicts (wave_shapes())")
    shapes = list(shapes)
    need = ("frequency", "seed", "shape", "surface_x_d", "surface_d", "profile_x_d", "profile_d")
    for s in shapes:
        if not isinstance(s, dict) or any(k not in s for k in need):
            raise ValueError(f"shapes must hold dicts with {list(need)} (runs with a series file)")
    if not shapes:
        raise ValueError("shapes must not be empty")
    freqs = sorted({float(s["frequency"]) for s in shapes}, reverse=True)
    if axes is None:
        import matplotlib.pyplot as plt
        _, axes = plt.subplots(len(freqs), 2, figsize=(9, 2.6 * len(freqs)), squeeze=False,
                               gridspec_kw={"width_ratios": [3, 1]})
    axes = np.asarray(axes).reshape(len(freqs), 2)
    for (a0, a1), f in zip(axes, freqs, strict=True):
        s = min((r for r in shapes if float(r["frequency"]) == f), key=lambda r: r["seed"])
        x, H = np.asarray(s["surface_x_d"]), np.asarray(s["surface_d"], dtype=float)
        for k, h in enumerate(H.reshape(-1, x.size)):
            a0.plot(x, h, lw=0.9, color=("C0", "C3")[k % 2], label=("cycle c", "cycle c + 1")[k % 2])
        a0.set_xlabel("x/d")
        a0.set_ylabel("surface - mean [d]")
        ci, err = s.get("cusp_index"), s.get("cusp_index_error")
        num = "" if ci is None or not np.isfinite(ci) else f", cusp index {ci:.3f} ± {err:.3f}"
        why = f" ({s['reason']})" if s["shape"] == "none" and s.get("reason") else ""
        a0.set_title(f"{f:g} Hz, seed {s['seed']}: {s['shape']}{why}{num}"
                     + (f", n = {s['n_peaks']:g}" if s.get("n_peaks") else ""), fontsize=8)
        a0.legend(frameon=False, fontsize=7, loc="upper right")
        px, pr = np.asarray(s["profile_x_d"]), np.asarray(s["profile_d"], dtype=float)
        if px.size:
            lam = float(px[0] + px[-1])                 # centres of equal cells over lambda
            amp = s.get("amplitude_over_d") or (pr.max() - pr.min()) / 2
            a1.plot(px, pr, color="k", lw=1.2, label="mean shape")
            a1.plot(px, amp * np.cos(2 * np.pi * (px - lam / 2) / lam), "--", color="0.5",
                    lw=0.9, label="its fundamental")
            a1.legend(frameon=False, fontsize=7)
        a1.set_xlabel("x/d (one wavelength)")
    return axes
