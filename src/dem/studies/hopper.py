"""The vibrated wedge hopper (thesis ch. 8) as two studies.

:class:`HopperDischarge` (figs 8.2, 8.4, 8.6 and Beverloo's law): an open hopper
(Table 8.1) at every Gamma, frequency and seed, each seed's bed poured once
(seeded) and discharged with recycling (:func:`dem.hopper.run_discharge`), beside
the zero-vibration rate D0 of the same bed; optionally D0 over outlet widths
W_e/d at a fixed head h0 = ``head`` W_e for Beverloo's fit::

    scene = dem.Scene.preset("table_8_1", width_d=6, n_particles=200, overlap=0.05,
                             settle_time=0.15)
    study = dem.studies.HopperDischarge(scene, gammas=[0.4, 1.2, 2.0, 3.5], seeds=(0, 1, 2),
                                        cycles=30, transient=3, widths=[5, 6, 8, 10])
    print(study.estimate())
    result = study.run(store="runs/hopper", workers=2)
    result.ratios()        # D/D0 per Gamma (fig 8.2/8.6), the seeds pooled
    result.phase_rate(2.0) # the rate per phase bin over D0 (fig 8.4)
    result.beverloo()      # D0 against W_e, fitted k of D0 ~ (W_e - k d)^(3/2)
    result.summary()       # beside fig 8.2's experiment and the model (8.5)/(8.6)
    result.plot()

:class:`ClosedHopper` (fig 8.3, Table 8.2): a closed hopper's long-term velocity up
the inclined walls and down the centre, per wall, and the walls' shear on the bed
by phase, per seed, with Table 8.2's formulas or its printed constants
(``printed``), and the initial bed optionally mirrored left-right (``mirror``) so
that an asymmetry between the walls can be told from a bias of the seeded bed.

Each run is one :func:`dem.run_sweep` point; with a store the table is
``runs.parquet`` and each run's series (the exit crossings, or the velocity field
and the shear by phase) go to ``series/<key>.nc``.
"""
from __future__ import annotations

import dataclasses
import json
import math
import time

import numpy as np
import pandas as pd

from bounceball.validation import check_bool, check_gammas, check_int, check_real

from ..scene import Scene
from .base import Plan, Runs, Study, StudyResult, check_hopper_scene, check_seeds

__all__ = ["HopperDischarge", "HopperDischargeResult", "ClosedHopper", "ClosedHopperResult",
           "discharge_point", "closed_point", "read_hopper_series", "pair_restitution",
           "with_constants",
           "THESIS_FIG_8_2"]

SAMPLES_PER_CYCLE = 20
THESIS_FIG_8_2 = {0.3: 1.05, 0.7: 1.0, 2.8: 0.75}
"""Fig 8.2's experimental D/D0 at a w / sqrt(g d) = 0.3, 0.7, 2.8 (thesis text)."""
THESIS_SIMULATION = "D/D0 decreases monotonically with a w/sqrt(g d); no rise"
THESIS_FIG_8_3 = ("particles move up along the inclined walls and down in the centre (fig 8.3, "
                  "20 cycles averaged); f/2 waves on the free surface")


# --------------------------------------------------------------------------- shared checks
def _floats(name: str, values, *, low: float, low_open: bool = True, high: float = 1e6) -> list:
    if isinstance(values, (str, bytes, bool)) or not hasattr(values, "__iter__"):
        values = [values]
    out = [check_real(name, v, low=low, low_open=low_open, high=high) for v in values]
    if not out:
        raise ValueError(f"{name} must not be empty")
    return out


def _printed_list(printed) -> list[bool]:
    if isinstance(printed, (bool, np.bool_)):
        return [bool(printed)]
    if isinstance(printed, (str, bytes)) or not hasattr(printed, "__iter__"):
        raise TypeError(f"printed must be True, False or a sequence of them, got {printed!r}")
    out = [check_bool("printed", p) for p in printed]
    if not out or len(set(out)) != len(out):
        raise ValueError(f"printed must be a non-empty sequence of distinct booleans, got "
                         f"{printed!r}")
    return out


def with_constants(scene: Scene, printed: bool) -> Scene:
    """``scene`` with its thesis table's printed contact constants (``printed``)
    or the formulas (2.14)-(2.21): the fields in which ``Scene.preset(name,
    printed=True)`` differs from ``Scene.preset(name)``, taken from the one
    asked for (the scene must be a thesis preset)."""
    from ..scene import PRESETS
    if scene.name not in PRESETS:
        raise ValueError(f"printed needs a scene of a thesis table (Scene.preset), got "
                         f"{scene.name!r}")
    a, b = Scene.preset(scene.name), Scene.preset(scene.name, printed=True)
    want = b if printed else a
    diff = {f.name: getattr(want, f.name) for f in dataclasses.fields(Scene)
            if f.name != "extra" and getattr(a, f.name) != getattr(b, f.name)}
    return scene.replace(**diff)


def pair_restitution(scene: Scene) -> float:
    """The particle-pair restitution the scene's spring and dashpot give
    (linear spring-dashpot, m* = m/2 of the mean particle; eqs (2.14)-(2.18))."""
    from ..parameters import particle_mass
    c = scene.contacts()
    m_eff = 0.5 * particle_mass(scene.d_mean, scene.density)
    zeta = c["nu_pp"] / (2.0 * math.sqrt(c["kn_pp"] * m_eff))
    return float(math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta * zeta))) if zeta < 1 else 0.0


def _write(path, frames: dict, **attrs) -> None:
    """Tables (one netCDF group each, its columns prefixed by its name)."""
    import xarray as xr
    parts = []
    for name, df in frames.items():
        ds = xr.Dataset({f"{name}_{c}": (f"{name}_row", np.asarray(df[c]))
                         for c in df.columns})
        parts.append(ds)
    merged = xr.merge(parts) if parts else xr.Dataset()
    merged.attrs = {k: (json.dumps(v) if isinstance(v, (list, dict, bool)) or v is None else v)
                    for k, v in attrs.items()}
    merged.to_netcdf(path)


def read_hopper_series(path, name: str | None = None):
    """A run's series from the store (``series`` column of the table): the
    tables a discharge run keeps (``crossings``, ``inventory``) or a closed
    hopper's (``shear``; its ``field`` as an :mod:`xarray` Dataset under
    ``field``), as a dict, or the one named ``name``."""
    import xarray as xr
    with xr.open_dataset(path) as f:
        data = f.load()
    out: dict = {}
    groups = sorted({str(v).split("_", 1)[0] for v in data.data_vars})
    for g in groups:
        if g == "field":
            continue
        cols = [v for v in data.data_vars if str(v).startswith(g + "_")
                and data[v].dims == (f"{g}_row",)]
        out[g] = pd.DataFrame({str(v)[len(g) + 1:]: data[v].values for v in cols})
    field = [v for v in data.variables if str(v).startswith("field__")]
    if field:
        ds = data[[v for v in field if v not in data.dims]]
        ds = ds.rename({v: str(v)[len("field__"):] for v in ds.variables})
        ds.attrs = json.loads(data.attrs.get("field_attrs", "{}"))
        out["field"] = ds
    if name is not None:
        if name not in out:
            raise ValueError(f"name must be one of {sorted(out)} for {path}, got {name!r}")
        return out[name]
    return out


# --------------------------------------------------------------------------- discharge
def discharge_point(scene: str, gamma: float, frequency: float, seed: int, cycles: float,
                    transient: float, samples_per_cycle: int = SAMPLES_PER_CYCLE,
                    role: str = "discharge", width_d: float | None = None,
                    threads: int | None = None, series: str | None = None) -> dict:
    """One discharge run (a :func:`dem.run_sweep` worker): the open hopper
    ``scene`` (TOML text) at ``gamma``, ``frequency``, ``seed``, poured with the
    exit closed (:func:`dem.hopper.pour`, without vibration: one bed per seed,
    whatever the drive) and discharged with recycling for ``cycles`` cycles,
    the rate measured after ``transient`` (:func:`dem.hopper.run_discharge`).

    Returns the :class:`dem.hopper.Rate` fields (``rate``, ``rate_error``,
    ``mass_rate``, ``mass_rate_error``, ``blocks``, ``block``, ``exits``), the
    vibration velocity ``a w / sqrt(g d)``, ``fill_height_over_we``, ``clogged``
    (a cycle without exits), ``exit_phases`` (JSON: the drive phases of the
    crossings inside the measured window, for fig 8.4), the flags and costs;
    the crossings and inventory go to ``series`` (netCDF) when given.
    ``role`` ("discharge" or "beverloo") and ``width_d`` label the run."""
    from .. import hopper as H
    t0 = time.perf_counter()
    sc = Scene.from_toml_text(scene).replace(gamma=gamma, frequency=frequency, seed=seed)
    bed = H.pour(sc.replace(gamma=0.0), threads=threads)
    run = H.run_discharge(sc, cycles=cycles, transient_cycles=transient, bed=bed,
                          threads=threads, samples_per_cycle=samples_per_cycle)
    cross = run.crossings
    win = cross[(cross["time"] >= run.start) & (cross["time"] < run.stop)]
    r = run.rate
    out = dict(rate=r.rate, rate_error=r.error, mass_rate=r.mass_rate, mass_rate_error=r.mass_error,
               blocks=r.blocks, block=r.block, exits=r.exits,
               velocity=H.velocity_amplitude(sc), n_particles=sc.n_particles,
               fill_height_over_we=run.fill_height / sc.width,
               clogged=H.clogged(cross["time"], run.start, run.stop, 1.0 / sc.frequency),
               exit_phases=json.dumps(win["phase"].to_numpy().tolist()),
               flags=len(run.flags), engine_flags="; ".join(run.flags),
               seconds=run.seconds, total_seconds=time.perf_counter() - t0)
    if series is not None:
        _write(series, {"crossings": cross, "inventory": run.inventory}, role=role,
               gamma=gamma, frequency=frequency, seed=seed, cycles=cycles, transient=transient,
               start=run.start, stop=run.stop)
        out["series_written"] = True
    return out


class HopperDischarge(Study):
    """The plan of a discharge study (thesis figs 8.2, 8.4, 8.6; Beverloo).

    Parameters
    ----------
    scene : dem.Scene
        An open wedge hopper (``Scene.preset("table_8_1", width_d=..., h0_d=...)``).
    gammas : sequence of float
        Gamma values (> 0; the zero-vibration D0 is always run).
    frequencies : sequence of float, optional
        Drive frequencies [Hz] (default: the scene's); one D0 per frequency and
        seed (its cycles are periods of that frequency).
    seeds : sequence of int
        Seeds of the poured bed (one bed per seed, shared by its Gammas).
    cycles, transient : float
        Cycles of each run, and the first cycles (the start-up of the flow)
        left out of the rate.
    widths : sequence of float, optional
        Outlet widths W_e/d for Beverloo's fit D0 = C (W_e - k d)^(3/2): D0 at
        each, the hopper filled to ``head`` W_e (default: none).
    head : float
        The fill height h0/W_e of the Beverloo runs (default 2).
    beverloo_cycles, beverloo_transient : float, optional
        Their cycles (default ``cycles``) and transient (default ``transient``).
    beverloo_seeds : sequence of int, optional
        Their seeds (default ``seeds``).
    fit_gamma : float
        The Gamma at which the impact duration dphi of (8.5) is fitted (the
        thesis's 2); without it among ``gammas`` (or when no dphi reproduces
        it) dphi is fitted by least squares over all Gammas.
    samples_per_cycle : int
        Samples a cycle (the exit test runs at each; default 20).
    printed : bool
        Table 8.1's printed contact constants (its dashpot) instead of the
        formulas (a thesis preset only; default False: the scene as given).
    bins : int
        Phase bins of the rate per phase (fig 8.4; default 20).
    """

    kind = "hopper_discharge"

    def __init__(self, scene: Scene, *, gammas, frequencies=None, seeds=(0,), cycles: float = 30,
                 transient: float = 3, widths=(), head: float = 2.0,
                 beverloo_cycles: float | None = None, beverloo_transient: float | None = None,
                 beverloo_seeds=None, fit_gamma: float = 2.0,
                 samples_per_cycle: int = SAMPLES_PER_CYCLE, printed: bool = False,
                 bins: int = 20):
        check_hopper_scene(scene, closed=False)
        self.printed = check_bool("printed", printed)
        self.scene = with_constants(scene, True) if self.printed else scene
        self.gammas = [float(g) for g in check_gammas(gammas)]
        if min(self.gammas) <= 0.0:
            raise ValueError("gammas must all be > 0 (the zero-vibration D0 is always run), "
                             f"got {min(self.gammas)!r}")
        if len(set(self.gammas)) != len(self.gammas):
            raise ValueError(f"gammas must be distinct, got {self.gammas}")
        self.frequencies = ([float(scene.frequency)] if frequencies is None else
                            _floats("frequencies", frequencies, low=0.0))
        if len(set(self.frequencies)) != len(self.frequencies):
            raise ValueError(f"frequencies must be distinct, got {self.frequencies}")
        self.seeds = check_seeds(seeds)
        self.cycles = check_real("cycles", cycles, low=0.0, low_open=True, high=1e6)
        self.transient = check_real("transient", transient, low=0.0, high=self.cycles,
                                    high_open=True)
        self.samples_per_cycle = check_int("samples_per_cycle", samples_per_cycle, 1)
        self._check_window("cycles", self.cycles, self.transient)
        self.widths = [] if widths is None or (hasattr(widths, "__len__") and len(widths) == 0) \
            else _floats("widths", widths, low=0.0)
        if len(set(self.widths)) != len(self.widths):
            raise ValueError(f"widths must be distinct, got {self.widths}")
        self.head = check_real("head", head, low=0.0, low_open=True, high=1e3)
        self.beverloo_cycles = self.cycles if beverloo_cycles is None else check_real(
            "beverloo_cycles", beverloo_cycles, low=0.0, low_open=True, high=1e6)
        self.beverloo_transient = self.transient if beverloo_transient is None else check_real(
            "beverloo_transient", beverloo_transient, low=0.0, high=self.beverloo_cycles,
            high_open=True)
        if self.widths:
            self._check_window("beverloo_cycles", self.beverloo_cycles, self.beverloo_transient)
        self.beverloo_seeds = self.seeds if beverloo_seeds is None else check_seeds(
            beverloo_seeds, "beverloo_seeds")
        self.fit_gamma = check_real("fit_gamma", fit_gamma, low=1.0, low_open=True, high=100.0)
        self.bins = check_int("bins", bins, 1)
        if self.bins > 1000:
            raise ValueError(f"bins must be <= 1000, got {self.bins}")

    def _check_window(self, name: str, cycles: float, transient: float) -> None:
        window = round(cycles * self.samples_per_cycle) / self.samples_per_cycle - transient
        if window < 2.0 - 1e-9:
            raise ValueError(f"{name} must leave at least 2 measured cycles after the transient "
                             f"(the rate's error needs two blocks of a cycle), got {cycles!r} "
                             f"with transient {transient!r}")

    def beverloo_scene(self, width_d: float) -> Scene:
        """The Beverloo run's hopper: the scene with exit width ``width_d`` d and
        the particles that fill it to ``head`` W_e (the rule of
        :meth:`dem.Scene.preset`'s ``h0_d``: :func:`dem.hopper.particles_for_fill`)."""
        from ..hopper import particles_for_fill
        sc = self.scene.replace(width=width_d * self.scene.d_mean, gamma=0.0)
        return sc.replace(n_particles=particles_for_fill(sc, self.head * sc.width))

    def plan(self, store=None) -> Plan:
        """The runs: per frequency and seed its D0 and every Gamma, then the
        Beverloo widths (points for :func:`dem.run_sweep`)."""
        runs, text = Runs(store), self.scene.to_toml()
        for f, s, g in self.grid(self.frequencies, self.seeds, [0.0] + self.gammas):
            runs.add({"scene": text, "role": "discharge", "gamma": g, "frequency": f,
                      "seed": s, "cycles": self.cycles, "transient": self.transient,
                      "samples_per_cycle": self.samples_per_cycle},
                     self.scene.replace(gamma=g, frequency=f, seed=s), self.cycles)
        for w in self.widths:
            sc = self.beverloo_scene(w)
            for s in self.beverloo_seeds:
                runs.add({"scene": sc.to_toml(), "role": "beverloo", "width_d": w, "gamma": 0.0,
                          "frequency": float(self.scene.frequency), "seed": s,
                          "cycles": self.beverloo_cycles, "transient": self.beverloo_transient,
                          "samples_per_cycle": self.samples_per_cycle},
                         sc.replace(seed=s), self.beverloo_cycles)
        return runs.plan(discharge_point, self.samples_per_cycle)

    rate = 4.0e6
    """Particle-steps per second of one thread for :meth:`estimate` without a
    store: the committed discharge runs took 2.5e6-1.25e7, the small beds
    slowest (pouring, recycling and sampling dominate 200 discs;
    ``figures/bench_estimate.json``)."""
    settings = ("frequencies", "cycles", "transient", "widths", "head", "beverloo_cycles",
                "beverloo_transient", "beverloo_seeds", "fit_gamma", "samples_per_cycle",
                "printed", "bins")

    def _params(self) -> dict:
        return {**super()._params(), "d_mean": self.scene.d_mean,
                "exit_width_d": self.scene.width / self.scene.d_mean}


def _sem(x) -> float:
    x = np.asarray(x, dtype=float)
    return float(np.std(x, ddof=1) / math.sqrt(len(x))) if len(x) > 1 else 0.0


def _records(df: pd.DataFrame) -> dict:
    return df.astype(object).where(pd.notna(df), None).to_dict(orient="list")


class HopperDischargeResult(StudyResult):
    """A discharge study: ``table`` (one row per run: ``role``, ``gamma``,
    ``frequency``, ``seed``, ``width_d``, ``rate``, ``rate_error``,
    ``exit_phases`` ...), :meth:`d0`, :meth:`seeds_table`, :meth:`ratios`,
    :meth:`model_fit`, :meth:`phase_rate`, :meth:`beverloo`, :meth:`summary`,
    :meth:`plot`."""

    kind = "hopper_discharge"

    @property
    def ok(self) -> pd.DataFrame:
        """The runs that finished without an error."""
        t = self.table
        return t[t["error"].isna()] if "error" in t else t

    def frequencies(self) -> list[float]:
        """The drive frequencies of the discharge runs [Hz]."""
        t = self.ok
        return sorted({float(f) for f in t.loc[t["role"] == "discharge", "frequency"]})

    def _runs(self, frequency) -> pd.DataFrame:
        t = self.ok
        t = t[t["role"] == "discharge"]
        if t.empty:
            raise ValueError("this study has no finished discharge run")
        freqs = self.frequencies()
        f = freqs[0] if frequency is None else check_real("frequency", frequency, low=0.0,
                                                          low_open=True)
        t = t[np.isclose(t["frequency"].astype(float), f)]
        if t.empty:
            raise ValueError(f"frequency must be one of the study's {freqs}, got {frequency!r}")
        return t

    def d0(self, frequency: float | None = None) -> dict:
        """The zero-vibration rate D0 at ``frequency`` [Hz] (default the first):
        the seeds' mean ``rate`` [1/s], ``error`` (their errors propagated),
        ``seed_scatter`` (their standard error), ``exits``, ``mass_rate``
        [kg/s], the fill height h0/W_e, ``seconds``, and ``per_seed`` lists."""
        t = self._runs(frequency)
        z = t[t["gamma"] == 0.0]
        if z.empty:
            raise ValueError("this study has no finished D0 run (Gamma = 0)")
        d0 = pd.DataFrame({"seed": z["seed"].astype(int).to_numpy(),
                           "rate": z["rate"].astype(float).to_numpy(),
                           "error": z["rate_error"].astype(float).to_numpy(),
                           "exits": z["exits"].astype(int).to_numpy(),
                           "mass_rate": z["mass_rate"].astype(float).to_numpy(),
                           "fill_height_over_we": z["fill_height_over_we"].astype(float)
                           .to_numpy(),
                           "seconds": z["seconds"].astype(float).to_numpy()})
        n = len(d0)
        return dict(rate=float(d0["rate"].mean()),
                    error=float(np.sqrt((d0["error"] ** 2).sum()) / n),
                    seed_scatter=_sem(d0["rate"]), exits=int(d0["exits"].sum()),
                    mass_rate=float(d0["mass_rate"].mean()),
                    fill_height_over_we=float(d0["fill_height_over_we"].mean()),
                    seconds=float(d0["seconds"].sum()), per_seed=d0.to_dict(orient="list"))

    def seeds_table(self, frequency: float | None = None) -> pd.DataFrame:
        """One row per seed and Gamma > 0: that bed's D and D/D0 (over the same
        bed's D0, :func:`dem.hopper.rate_ratio`) with their errors."""
        from ..analysis.discharge import Rate, rate_ratio
        t = self._runs(frequency)
        rows = []
        for seed in dict.fromkeys(int(s) for s in t["seed"]):
            mine = t[t["seed"] == seed]
            z = mine[mine["gamma"] == 0.0]
            if z.empty:
                continue
            r0 = Rate(float(z["rate"].iloc[0]), float(z["rate_error"].iloc[0]), None, None, 2,
                      1.0, int(z["exits"].iloc[0]))
            for _, r in mine[mine["gamma"] > 0.0].iterrows():
                rate = Rate(float(r["rate"]), float(r["rate_error"]), None, None, 2, 1.0,
                            int(r["exits"]))
                q, e = rate_ratio(rate, r0)
                rows.append(dict(seed=seed, gamma=float(r["gamma"]),
                                 velocity=float(r["velocity"]), rate=rate.rate,
                                 rate_error=rate.error, exits=rate.exits, ratio=q, error=e,
                                 dem_seconds=float(r["seconds"]), flags=int(r["flags"])))
        if not rows:
            raise ValueError("this study has no finished pair of a D0 and a vibrated run")
        return pd.DataFrame(rows)

    def by_frequency(self, method: str = "ratios") -> pd.DataFrame:
        """:meth:`ratios` (or ``method="seeds_table"``: :meth:`seeds_table`) of
        every frequency, stacked, with a ``frequency`` column [Hz]."""
        if method not in ("ratios", "seeds_table"):
            raise ValueError(f"method must be 'ratios' or 'seeds_table', got {method!r}")
        return pd.concat([getattr(self, method)(f).assign(frequency=f)
                          for f in self.frequencies()], ignore_index=True)

    def frequency_collapse(self) -> dict:
        """Figs 8.2 and 8.6 across drive frequencies
        (:func:`dem.analysis.discharge.frequency_collapse`): the spread of D/D0
        between frequencies at equal Gamma and at equal a w / sqrt(g d), paired
        by seed, over every Gamma (``all``), over Gamma >= 1 (``gamma_above_1``),
        for each pair of frequencies (``"10_20_Hz"`` ...), and of the seeds'
        mean curves (``seed_means``: every Gamma with a finished run, no seed
        pairing, no error). Needs two frequencies or more whose ranges overlap
        (``all``); a subset whose ranges do not overlap in two points or more
        (a study stopped part-way, or run at a few Gammas) is
        ``{"not_computed": <why>}``."""
        from ..analysis.discharge import frequency_collapse
        freqs = self.frequencies()
        if len(freqs) < 2:
            raise ValueError(f"the collapse needs two frequencies or more, this study ran "
                             f"{freqs}")
        seeds = self.by_frequency("seeds_table")

        def subset(table, **kw) -> dict:
            try:
                return frequency_collapse(table, **kw)
            except ValueError as exc:
                return {"not_computed": str(exc)}
        out = {"all": frequency_collapse(seeds),
               "gamma_above_1": subset(seeds, min_gamma=1.0)}
        # neighbouring frequencies first (10-20, 20-30 Hz), then the wider pairs (10-30)
        pairs = sorted(((i, j) for i in range(len(freqs)) for j in range(i + 1, len(freqs))),
                       key=lambda ij: (ij[1] - ij[0], ij[0]))
        for i, j in pairs:
            a, b = freqs[i], freqs[j]
            pair = seeds[seeds["frequency"].isin([a, b])]
            if pair["frequency"].nunique() == 2:
                out[f"{a:g}_{b:g}_Hz"] = subset(pair)
        out["seed_means"] = subset(self.by_frequency("ratios").assign(seed=0))
        return out

    def ratios(self, frequency: float | None = None) -> pd.DataFrame:
        """D/D0 per Gamma (figs 8.2, 8.6): the mean over seeds of each bed's
        D/D0, its ``error`` the larger of the propagated one and the seeds'
        standard error ``seed_scatter``; the rate D itself, the vibration
        velocity ``a w / sqrt(g d)``, and ``model_short_impact``, (8.5)-(8.6)
        with an instantaneous impact (dphi -> 0; NaN outside its range), with
        ``model`` and ``pull`` of :meth:`model_fit`'s dphi."""
        from bounceball.hopper import discharge_ratio
        seeds = self.seeds_table(frequency)
        rows = []
        for g, grp in seeds.groupby("gamma", sort=True):
            n = len(grp)
            mean = float(grp["ratio"].mean())
            prop = float(np.sqrt((grp["error"] ** 2).sum()) / n)
            sem = _sem(grp["ratio"])
            t_model = time.perf_counter()
            try:
                model0 = discharge_ratio(g, 1e-9)
            except ValueError:
                model0 = math.nan
            t_model = time.perf_counter() - t_model
            rows.append(dict(gamma=g, velocity=float(grp["velocity"].iloc[0]),
                             rate=float(grp["rate"].mean()),
                             rate_error=float(np.sqrt((grp["rate_error"] ** 2).sum()) / n),
                             exits=int(grp["exits"].sum()), ratio=mean, error=max(prop, sem),
                             seed_scatter=sem, seeds=n,
                             dem_seconds=float(grp["dem_seconds"].sum()),
                             model_short_impact=model0, model_seconds=t_model,
                             flags=int(grp["flags"].sum())))
        table = pd.DataFrame(rows)
        fit, res = self._fit(table)
        if res is not None:
            table["model"] = res["model"]
            table["pull"] = res["pull"]
        return table

    def _fit(self, table: pd.DataFrame):
        from bounceball.hopper import takeoff_landing

        from ..analysis.discharge import fit_impact_duration, model_residuals
        fg = float(self.params.get("fit_gamma", 2.0))
        fit: dict = dict(gamma=fg)
        at = table.loc[np.isclose(table["gamma"], fg), "ratio"]
        try:
            if at.empty:
                raise ValueError(f"fit_gamma = {fg:g} is not among the study's Gammas")
            dphi = fit_impact_duration(float(at.iloc[0]), fg)
            res = model_residuals(table["gamma"], table["ratio"], table["error"], dphi)
            fit.update(dphi=dphi, chi2=res.attrs["chi2"], dof=res.attrs["dof"],
                       rms=res.attrs["rms"])
            return fit, res
        except ValueError as exc:
            # no dphi reproduces D/D0 at fit_gamma ((8.5) spans only
            # [D/D0(dphi -> 0), D/D0(dphi = 2 pi - phi_1)] there): the least-squares
            # dphi over all Gammas inside the model's range instead
            fit.update(dphi=None, error=str(exc))
            hi = 2 * math.pi - takeoff_landing(max(fg, 1.0 + 1e-9))[1]
            best = None
            for d in np.linspace(1e-3, hi - 1e-6, 400):
                try:
                    res = model_residuals(table["gamma"], table["ratio"], table["error"], float(d))
                except ValueError:
                    continue
                if best is None or res.attrs["chi2"] < best[1].attrs["chi2"]:
                    best = (float(d), res)
            if best is None:
                return fit, None
            fit.update(lsq_dphi=best[0], lsq_chi2=best[1].attrs["chi2"],
                       lsq_dof=best[1].attrs["dof"], lsq_rms=best[1].attrs["rms"])
            return fit, best[1]

    def model_fit(self, frequency: float | None = None) -> dict:
        """Fig 8.6: the impact duration dphi of (8.5) fitted to the DEM's D/D0
        at ``fit_gamma`` (``dphi``, ``chi2``, ``dof``, ``rms`` over all Gammas),
        or, when no dphi reproduces it, ``error`` and the least-squares
        ``lsq_dphi``, ``lsq_chi2``, ``lsq_dof``, ``lsq_rms``."""
        table = self.ratios(frequency)
        return self._fit(table.drop(columns=[c for c in ("model", "pull") if c in table]))[0]

    def dphi(self, frequency: float | None = None) -> float | None:
        """The model's dphi of :meth:`model_fit` (fitted, else least squares)."""
        fit = self.model_fit(frequency)
        return fit.get("dphi") if fit.get("dphi") is not None else fit.get("lsq_dphi")

    def phase_rate(self, gamma: float, frequency: float | None = None) -> pd.DataFrame:
        """Fig 8.4: the rate per phase bin over D0 at ``gamma``, the exits of
        every seed's measured window pooled (:func:`dem.hopper.phase_rate`)."""
        from ..analysis.discharge import phase_rate
        t = self._runs(frequency)
        g = check_real("gamma", gamma, low=0.0, low_open=True)
        mine = t[np.isclose(t["gamma"], g)]
        if mine.empty:
            raise ValueError(f"gamma must be one of the study's {sorted(set(t['gamma']) - {0.0})},"
                             f" got {gamma!r}")
        phases = np.concatenate([np.asarray(json.loads(p), dtype=float)
                                 for p in mine["exit_phases"]])
        cycles = float(sum(float(c) - float(tr) for c, tr in
                           zip(mine["cycles"], mine["transient"], strict=True)))
        f = float(mine["frequency"].iloc[0])
        return phase_rate(phases, cycles, f, bins=int(self.params.get("bins", 20)),
                          rate0=self.d0(frequency)["rate"])

    def beverloo(self) -> dict:
        """Beverloo's law for the 2D hopper: D0 against the exit width W_e/d
        (``table``: per width the seeds' mean rate and error, h0/W_e,
        ``clogged`` when a cycle of some seed saw no exit), and the fit
        D0 = C (W_e - k d)^(3/2) over the unclogged widths (``C``, ``k``,
        ``k_error``, ``rms_relative``; None with fewer than 3 widths)."""
        from ..analysis.discharge import beverloo_fit
        t = self.ok
        t = t[t["role"] == "beverloo"]
        if t.empty:
            raise ValueError("this study has no finished Beverloo run (give widths=)")
        several = t["seed"].nunique() > 1
        rows = []
        for we, grp in t.groupby("width_d", sort=True):
            n = len(grp)
            rate = float(grp["rate"].mean())
            prop = float(np.sqrt((grp["rate_error"].astype(float) ** 2).sum()) / n)
            we = float(we)
            row = dict(we_d=int(we) if we == int(we) else we,
                       n_particles=int(grp["n_particles"].iloc[0]), rate=rate,
                       error=max(prop, _sem(grp["rate"])) if several else prop,
                       exits=int(grp["exits"].sum()),
                       h0_over_we=float(grp["fill_height_over_we"].mean()),
                       clogged=bool(grp["clogged"].astype(bool).any()),
                       flags=int(grp["flags"].sum()),
                       seconds=float(grp["total_seconds"].sum()))
            if several:
                row.update(seeds=n, seed_scatter=_sem(grp["rate"]))
            rows.append(row)
        df = pd.DataFrame(rows)
        ok = df[~df["clogged"]]
        d = float(self.params.get("d_mean", 1e-3))
        out: dict = dict(table=df.to_dict(orient="list"), fitted_widths=ok["we_d"].tolist())
        if len(ok) >= 3:
            fit = beverloo_fit(ok["we_d"] * d, ok["rate"], d,
                               errors=np.maximum(ok["error"], 1e-3 * ok["rate"]))
            out.update(C=fit.C, k=fit.k, k_error=fit.k_error, rms_relative=fit.rms_relative)
        else:
            out.update(C=None, k=None, k_error=None, rms_relative=None,
                       error="fewer than 3 unclogged widths")
        return out

    # ---------------------------------------------------------------- verdicts
    def summary(self) -> dict:
        """Per frequency: D0, D/D0 per Gamma, the model fit (8.5)/(8.6) and the
        rate per phase at each Gamma; Beverloo's fit; for the Table 8.1 hopper
        the DEM's D/D0 beside fig 8.2's experimental marks (interpolated in
        ``a w / sqrt(g d)``, with the difference in standard errors) and the
        thesis's simulated trend (a monotonic fall: ``decreases`` when a
        straight line's slope is negative by more than two standard errors,
        ``rise`` the largest rise between neighbouring Gammas in errors)."""
        out: dict = {"runs": int(len(self.table)),
                     "failed": int(len(self.table) - len(self.ok)), "by_frequency": {}}
        thesis = self.params.get("scene_name") == "table_8_1"
        has_discharge = (self.ok["role"] == "discharge").any()
        for f in (self.frequencies() if has_discharge else []):
            table = self.ratios(f)
            rec: dict = {"d0": self.d0(f), "table": _records(table),
                         "model_fit": self.model_fit(f),
                         "phase_rate": {f"{g:g}": _records(self.phase_rate(g, f))
                                        for g in table["gamma"]}}
            rec["trend"] = _trend(table)
            if thesis:
                rec["thesis_fig_8_2"] = _beside_experiment(table)
                rec["thesis_simulation"] = THESIS_SIMULATION
            out["by_frequency"][f"{f:g}"] = rec
        if (self.ok["role"] == "beverloo").any():
            out["beverloo"] = self.beverloo()
        return out

    def plot(self, ax=None, *, frequency: float | None = None):
        """Fig 8.2: D/D0 against ``a w / sqrt(g d)`` (with the thesis's
        experimental marks; :func:`dem.plot.plot_discharge_vs_velocity`)."""
        from ..plot import plot_discharge_vs_velocity
        return plot_discharge_vs_velocity(self.ratios(frequency), ax)


def _trend(table: pd.DataFrame) -> dict:
    x, y = table["velocity"].to_numpy(float), table["ratio"].to_numpy(float)
    e = np.maximum(table["error"].to_numpy(float), 1e-12)
    out: dict = {"slope": None, "slope_error": None, "verdict": "too few Gammas"}
    if len(x) >= 3:
        w = 1.0 / e ** 2
        A = np.vstack([np.ones_like(x), x]).T
        cov = np.linalg.inv(A.T @ (A * w[:, None]))
        b = cov @ (A.T @ (w * y))
        s, se = float(b[1]), float(math.sqrt(cov[1, 1]))
        out.update(slope=s, slope_error=se,
                   verdict="decreases" if s < -2 * se else "rises" if s > 2 * se else "flat")
    if len(x) >= 2:
        rise = np.diff(y) / np.hypot(e[1:], e[:-1])
        out["largest_rise_in_errors"] = float(rise.max())
        out["monotonic_within_2_errors"] = bool(rise.max() <= 2.0)
    return out


def _beside_experiment(table: pd.DataFrame) -> list:
    x, y, e = (table[c].to_numpy(float) for c in ("velocity", "ratio", "error"))
    rows: list[dict] = []
    for v, thesis in THESIS_FIG_8_2.items():
        if len(x) and x.min() <= v <= x.max():
            dem_v, err = float(np.interp(v, x, y)), float(np.interp(v, x, e))
            rows.append(dict(velocity=v, thesis=thesis, dem=dem_v, error=err,
                             difference_in_errors=(dem_v - thesis) / err if err > 0 else None))
        else:
            rows.append(dict(velocity=v, thesis=thesis, dem=None, error=None,
                             difference_in_errors=None, note="outside the velocities run"))
    return rows


HopperDischarge.result = HopperDischargeResult


# --------------------------------------------------------------------------- closed hopper
_FLOW_KEYS = ("up_wall", "up_left", "up_right", "centre_v")


def _mirrored(sim, samples_per_cycle: int, threads):
    """The settled bed of ``sim`` mirrored left-right about the hopper's centre
    line (positions, x velocities and spins), as a new simulation at t = 0."""
    from ..hopper import exit_centre
    from ..simulation import Simulation
    sc = sim.scene
    pos = np.array(sim.positions - sim.base_offset)
    vel = np.array(sim.velocities)
    pos[:, 0] = 2.0 * exit_centre(sc) - pos[:, 0]
    vel[:, 0] = -vel[:, 0]
    return Simulation.from_state(sc, pos, vel, -np.array(sim.omega), 2.0 * np.array(sim.radii),
                                 samples_per_cycle=samples_per_cycle, threads=threads)


def closed_point(scene: str, gamma: float, frequency: float, seed: int, cycles: int,
                 transient: int, period_cycles: int = 2, block_cycles: int | None = 5,
                 bins: int = 20, samples_per_cycle: int = SAMPLES_PER_CYCLE,
                 mirror: bool = False, constants: str = "formulas",
                 threads: int | None = None, series: str | None = None) -> dict:
    """One closed-hopper run (a :func:`dem.run_sweep` worker; figs 8.3, 8.5):
    the closed hopper ``scene`` (TOML text) at ``gamma``, ``frequency``,
    ``seed`` settled from its seeded grid (mirrored left-right with
    ``mirror``), then vibrated ``cycles`` cycles with a long-term velocity field
    (:class:`dem.fields.LongTermVelocity`: positions at phase 0
    ``period_cycles`` apart, after ``transient``; blocks of ``block_cycles``
    displacements for the errors). Returns the flow up each inclined wall and
    down the centre in d/cycle (:func:`dem.hopper.wall_and_centre_flow`) with
    block errors, per-block values (JSON), the walls' mean shear on the bed up
    the slope [N] (both and per wall), the shear by phase per wall (JSON
    records), the pair restitution and costs; the field and the shear go to
    ``series`` (netCDF) when given. ``constants`` labels the run."""
    from .. import fields as _fields
    from .. import hopper as H
    from ..analysis.convection import wall_shear_by_phase
    from ..simulation import Simulation
    sc = Scene.from_toml_text(scene).replace(gamma=gamma, frequency=frequency, seed=seed)
    sim = Simulation(sc, samples_per_cycle=samples_per_cycle, threads=threads)
    sim.settle()
    if mirror:
        sim = _mirrored(sim, samples_per_cycle, threads)
    grid = H.convection_grid(sim)
    ltv = _fields.LongTermVelocity(grid, phase=0.0, start_cycle=transient,
                                   period_cycles=period_cycles, block_cycles=block_cycles)
    t0 = time.perf_counter()
    res = sim.run(cycles, progress=False, observers=[ltv])
    field = ltv.dataset()
    flow = H.wall_and_centre_flow(field, sc)
    d = sc.d_mean
    per_block: dict[str, list] = {k: [] for k in _FLOW_KEYS}
    if block_cycles:
        blocks = ltv.blocks()
        for b in range(blocks.sizes["block"]):
            try:
                fb = H.wall_and_centre_flow(blocks.isel(block=b), sc)
            except ValueError:          # a block without enough occupied cells
                continue
            for key in _FLOW_KEYS:
                per_block[key].append(fb[key] / d)
    errors = {k: (float(np.std(v, ddof=1) / math.sqrt(len(v))) if len(v) > 1 else None)
              for k, v in per_block.items()}
    probes = res.probes[res.probes["cycle"] > transient]
    shear = wall_shear_by_phase(probes, 1.0, bins=bins, walls=sim.walls)        # in N
    shear["collisions"] = shear["left_collisions"] + shear["right_collisions"]
    left, right = float(probes["left_tangential"].mean()), float(probes["right_tangential"].mean())
    cols = [c for c in ("phase", "shear", "collisions", "left_shear", "right_shear",
                        "left_collisions", "right_collisions") if c in shear]
    out: dict = dict(restitution_pp=pair_restitution(sc), wall_cells=flow["wall_cells"],
               centre_cells=flow["centre_cells"],
               mean_shear_up_N=(left - right) / 2, left_shear_up_N=left, right_shear_up_N=-right,
               per_block=json.dumps(per_block),
               shear_by_phase=json.dumps(shear[cols].to_dict(orient="list")),
               flags=json.dumps(list(res.flags)), seconds=time.perf_counter() - t0)
    for k in _FLOW_KEYS:
        out[f"{k}_d_per_cycle"] = flow[k] / d
        out[f"{k}_error"] = errors[k]
    if series is not None:
        _write_closed(series, field, shear[cols], constants=constants, gamma=gamma,
                      frequency=frequency, seed=seed, mirror=mirror)
        out["series_written"] = True
    return out


def _write_closed(path, field, shear: pd.DataFrame, **attrs) -> None:
    import xarray as xr
    f = field.rename({v: f"field__{v}" for v in field.variables})
    f = f.rename({d: f"field__{d}" for d in f.dims if d not in f.variables})
    f.attrs = {}
    s = xr.Dataset({f"shear_{c}": ("shear_row", shear[c].to_numpy()) for c in shear.columns})
    merged = xr.merge([f, s], combine_attrs="drop")
    merged.attrs = {k: (json.dumps(v) if isinstance(v, (bool, list, dict)) else v)
                    for k, v in attrs.items()}
    merged.attrs["field_attrs"] = json.dumps(field.attrs, default=str)
    merged.to_netcdf(path)


class ClosedHopper(Study):
    """The plan of the closed hopper (thesis fig 8.3, Table 8.2): convection up
    the inclined walls and down the centre, and the walls' shear by phase.

    Parameters
    ----------
    scene : dem.Scene
        A closed wedge hopper (``Scene.preset("table_8_2", settle_time=0.3)``).
    gammas, frequencies : sequence of float, optional
        Gamma and drive frequency [Hz] values (default: the scene's, Table 8.2's
        Gamma = 2 at 5 Hz).
    seeds : sequence of int
        Seeds of the initial grid.
    cycles, transient : int
        Cycles of each run, and the first cycles left out of the field and the
        shear (defaults 120 and 20).
    period_cycles : int
        Cycles between the compared positions (default 2: the surface carries
        f/2 waves, and one-cycle displacements would show their alternation as flow).
    block_cycles : int or None
        Displacements per block of the flow's error (default 5; None: no error).
    printed : bool or sequence of bool
        Table 8.2's printed contact constants (True: its printed nu_pp, 10x the
        formula's, making e_pp = 0.33), the formulas (False), or both
        (``(False, True)``); a thesis preset only for True.
    mirror : bool or sequence of bool
        Mirror the settled bed left-right before the drive starts (True), not
        (False), or both: a left-right difference that follows the mirror is
        the seeded bed's bias; one that stays is the hopper's.
    bins : int
        Phase bins of the shear (default 20).
    samples_per_cycle : int
        Default 20.
    """

    kind = "closed_hopper"

    def __init__(self, scene: Scene, *, gammas=None, frequencies=None, seeds=(0,),
                 cycles: int = 120, transient: int = 20, period_cycles: int = 2,
                 block_cycles: int | None = 5, printed=False, mirror=False, bins: int = 20,
                 samples_per_cycle: int = SAMPLES_PER_CYCLE):
        check_hopper_scene(scene, closed=True)
        self.scene = scene
        self.gammas = [float(scene.gamma)] if gammas is None else \
            [float(g) for g in check_gammas(gammas)]
        self.frequencies = ([float(scene.frequency)] if frequencies is None else
                            _floats("frequencies", frequencies, low=0.0))
        self.seeds = check_seeds(seeds)
        self.cycles = check_int("cycles", cycles, 2)
        self.transient = check_int("transient", transient, 0)
        self.period_cycles = check_int("period_cycles", period_cycles, 1)
        if self.cycles - self.transient < 2 * self.period_cycles:
            raise ValueError(f"transient must leave at least two displacements of "
                             f"period_cycles = {self.period_cycles} in cycles = {self.cycles}, "
                             f"got {self.transient}")
        self.block_cycles = None if block_cycles is None else check_int("block_cycles",
                                                                        block_cycles, 1)
        self.printed = _printed_list(printed)
        if True in self.printed:
            with_constants(scene, True)             # refuses a scene of no thesis table
        self.mirror = [check_bool("mirror", m) for m in
                       ([mirror] if isinstance(mirror, (bool, np.bool_)) else
                        _sequence("mirror", mirror))]
        self.bins = check_int("bins", bins, 2)
        self.samples_per_cycle = check_int("samples_per_cycle", samples_per_cycle, 1)

    def scene_for(self, printed: bool) -> Scene:
        """The scene with the printed constants or the formulas (``printed``)."""
        if not printed and self.printed == [False]:
            return self.scene
        return with_constants(self.scene, printed)

    def plan(self, store=None) -> Plan:
        """The runs: per constants, Gamma, frequency, seed and mirror."""
        runs = Runs(store)
        for pr in self.printed:
            sc = self.scene_for(pr)
            text = sc.to_toml()
            for g, f, s, m in self.grid(self.gammas, self.frequencies, self.seeds, self.mirror):
                runs.add({"scene": text, "constants": "printed" if pr else "formulas",
                          "gamma": g, "frequency": f, "seed": s, "mirror": m,
                          "cycles": self.cycles, "transient": self.transient,
                          "period_cycles": self.period_cycles, "block_cycles": self.block_cycles,
                          "bins": self.bins, "samples_per_cycle": self.samples_per_cycle},
                         sc.replace(gamma=g, frequency=f, seed=s), self.cycles)
        return runs.plan(closed_point, self.samples_per_cycle)

    rate = 6.0e6
    """Particle-steps per second of one thread for :meth:`estimate` without a
    store: the committed closed Table 8.2 runs took 6.6e6, a dense
    bed in contact all cycle (``figures/bench_estimate.json``)."""
    settings = ("frequencies", "cycles", "transient", "period_cycles", "block_cycles", "printed",
                "mirror", "bins", "samples_per_cycle")


def _sequence(name: str, values) -> list:
    if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
        raise TypeError(f"{name} must be True, False or a sequence of them, got {values!r}")
    out = list(values)
    if not out or len(set(map(bool, out))) != len(out):
        raise ValueError(f"{name} must be a non-empty sequence of distinct booleans, got "
                         f"{values!r}")
    return out


class ClosedHopperResult(StudyResult):
    """A closed hopper: ``table`` (one row per run: ``constants``, ``gamma``,
    ``frequency``, ``seed``, ``mirror``, the flow up each wall and down the
    centre in d/cycle with block errors, the walls' shear), :meth:`record`,
    :meth:`shear`, :meth:`field`, :meth:`walls`, :meth:`asymmetry`, :meth:`summary`,
    :meth:`plot`."""

    kind = "closed_hopper"

    @property
    def ok(self) -> pd.DataFrame:
        """The runs that finished without an error."""
        t = self.table
        return t[t["error"].isna()] if "error" in t else t

    def _row(self, constants: str, seed, mirror: bool, gamma=None, frequency=None) -> pd.Series:
        t = self.ok
        if t.empty:
            raise ValueError("no run of this closed hopper finished without an error")
        sel = t["constants"] == constants
        if seed is not None:
            sel &= t["seed"] == seed
        sel &= t["mirror"].astype(bool) == bool(mirror)
        if gamma is not None:
            sel &= np.isclose(t["gamma"].astype(float), gamma)
        if frequency is not None:
            sel &= np.isclose(t["frequency"].astype(float), frequency)
        if not sel.any():
            raise ValueError(f"no finished run with constants = {constants!r}, seed = {seed!r}, "
                             f"mirror = {mirror!r}, gamma = {gamma!r}, frequency = {frequency!r} "
                             f"(constants run: {sorted(set(t['constants']))})")
        return t[sel].iloc[0]

    def record(self, constants: str = "formulas", *, seed=None, mirror: bool = False,
               gamma=None, frequency=None) -> dict:
        """One run as a plain record (fig 8.3's numbers): the flow up the walls
        (both, left, right) and down the centre in d/cycle from the run's whole
        field (:meth:`flows` gives the block means) with their block
        errors, per-block values, cell counts, the mean shear and the shear by phase."""
        r = self._row(constants, seed, mirror, gamma, frequency)
        out = dict(constants=str(r["constants"]), restitution_pp=float(r["restitution_pp"]),
                   cycles=int(r["cycles"]), transient=int(r["transient"]),
                   period_cycles=int(r["period_cycles"]))
        for k in _FLOW_KEYS:
            out[f"{k}_d_per_cycle"] = float(r[f"{k}_d_per_cycle"])
            e = r[f"{k}_error"]
            out[f"{k}_error"] = None if e is None or pd.isna(e) else float(e)
        out.update(per_block=json.loads(r["per_block"]), wall_cells=int(r["wall_cells"]),
                   centre_cells=int(r["centre_cells"]),
                   mean_shear_up_N=float(r["mean_shear_up_N"]),
                   shear_by_phase={k: v for k, v in json.loads(r["shear_by_phase"]).items()
                                   if k in ("phase", "shear", "collisions")},
                   flags=json.loads(r["flags"]), seconds=float(r["seconds"]))
        return out

    def shear(self, constants: str = "formulas", *, seed=None, mirror: bool = False,
              gamma=None, frequency=None) -> pd.DataFrame:
        """The walls' shear on the bed by phase [N] (``shear`` their mean,
        ``left_shear``, ``right_shear``, up the slope positive) with the wall
        collisions per sample, for :func:`dem.plot.plot_wall_shear`."""
        r = self._row(constants, seed, mirror, gamma, frequency)
        df = pd.DataFrame(json.loads(r["shear_by_phase"]))
        df.attrs["counts"] = [c for c in ("left_collisions", "right_collisions") if c in df]
        return df

    def field(self, constants: str = "formulas", *, seed=None, mirror: bool = False,
              gamma=None, frequency=None):
        """The run's long-term velocity field (from the store's series)."""
        r = self._row(constants, seed, mirror, gamma, frequency)
        path = r.get("series")
        if not isinstance(path, str):
            raise ValueError("the velocity field is kept only in a store: run the study with "
                             "store=")
        return read_hopper_series(path, "field")

    def scene(self, constants: str = "formulas") -> Scene:
        """The scene a run of ``constants`` ran (with its drive of the first run)."""
        r = self._row(constants, None, bool(self.ok["mirror"].astype(bool).iloc[0]))
        return Scene.from_toml_text(r["scene"]).replace(gamma=float(r["gamma"]),
                                                        frequency=float(r["frequency"]))

    def flows(self, estimate: str = "blocks") -> pd.DataFrame:
        """Per run (``constants``, ``gamma``, ``frequency``, ``seed``,
        ``mirror``): the flow up each wall and down the centre in d/cycle
        (``up_wall``, ``up_left``, ``up_right``, ``centre_v``) with its error
        (``<key>_error``), and ``<key>_whole`` / ``<key>_blocks``, both estimates.

        ``estimate="blocks"`` (default): the mean of the run's block values
        (``per_block``: the same measurement on each block of ``block_cycles``
        displacements) with their standard error, so value and error come
        from the same numbers. ``"whole"``: the field of the whole run, with
        the blocks' standard error. The two differ where a cell near a wall
        or the free surface is occupied in about half the cycles: it enters
        the whole run's field (occupied in at least half of all cycles) with
        displacements of the cycles in which no block counts it (a run of
        the formula constants, seed 2, gave -1.78 d/cycle up its right wall
        whole against +0.15 +- 0.27 over its blocks). A run without two
        block values keeps the whole-run value under either estimate."""
        if estimate not in ("blocks", "whole"):
            raise ValueError(f"estimate must be 'blocks' or 'whole', got {estimate!r}")
        t = self.ok
        if t.empty:
            raise ValueError("no run of this closed hopper finished without an error")
        rows = []
        for _, r in t.iterrows():
            row = {k: r[k] for k in ("constants", "gamma", "frequency", "seed") if k in r}
            row["mirror"] = bool(r["mirror"])
            blocks = json.loads(r["per_block"]) if isinstance(r.get("per_block"), str) else {}
            for k in _FLOW_KEYS:
                whole = float(r[f"{k}_d_per_cycle"]) if f"{k}_d_per_cycle" in r else math.nan
                e = r.get(f"{k}_error")
                err = math.nan if e is None or pd.isna(e) else float(e)
                b = [float(x) for x in blocks.get(k, [])]
                mean = float(np.mean(b)) if len(b) > 1 else math.nan
                row[f"{k}_whole"] = whole
                row[f"{k}_blocks"] = mean
                use_blocks = estimate == "blocks" and len(b) > 1
                row[k] = mean if use_blocks else whole
                row[f"{k}_error"] = _sem(b) if use_blocks else err
            rows.append(row)
        return pd.DataFrame(rows)

    def _with_flows(self, estimate: str) -> pd.DataFrame:
        """The finished runs with each flow column (``<key>_d_per_cycle``,
        ``<key>_error``) taken by ``estimate`` (:meth:`flows`)."""
        fl = self.flows(estimate)
        return self.ok.reset_index(drop=True).assign(**{
            f"{k}_{x}": fl[k if x == "d_per_cycle" else f"{k}_error"].to_numpy()
            for k in _FLOW_KEYS for x in ("d_per_cycle", "error")})

    def walls(self, estimate: str = "blocks") -> pd.DataFrame:
        """Per constants, Gamma, frequency and mirror: the seeds' mean flow up
        the walls (both, left, right), down the centre, the left-right
        difference, and the mean wall shear, each with the larger of the seeds'
        standard error and the propagated block errors; each run's flows by
        ``estimate`` (:meth:`flows`)."""
        t = self._with_flows(estimate)
        rows = []
        keys = ["constants", "gamma", "frequency", "mirror"]
        for key, grp in t.groupby(keys, sort=False):
            n = len(grp)
            row = dict(zip(keys, key, strict=True), seeds=n)
            row["mirror"] = bool(row["mirror"])
            for k in _FLOW_KEYS + ("left_minus_right",):
                if k == "left_minus_right":
                    v = (grp["up_left_d_per_cycle"] - grp["up_right_d_per_cycle"]).astype(float)
                    be = np.hypot(grp["up_left_error"].astype(float),
                                  grp["up_right_error"].astype(float))
                else:
                    v = grp[f"{k}_d_per_cycle"].astype(float)
                    be = grp[f"{k}_error"].astype(float)
                prop = float(np.sqrt(np.nansum(be.to_numpy() ** 2)) / n) \
                    if be.notna().any() else math.nan
                sem = _sem(v) if n > 1 else math.nan
                row[k] = float(v.mean())
                row[f"{k}_error"] = float(np.nanmax([prop, sem])) \
                    if not (math.isnan(prop) and math.isnan(sem)) else None
            row["mean_shear_up_N"] = float(grp["mean_shear_up_N"].astype(float).mean())
            rows.append(row)
        return pd.DataFrame(rows)

    def asymmetry(self, constants: str = "formulas", *, gamma=None, frequency=None,
                  estimate: str = "blocks") -> dict:
        """Whether the difference between the two walls' flows (left minus
        right, L - R, in d/cycle) is the seeded bed's or the hopper's: needs
        each seed run both as settled and mirrored (``mirror=(False, True)``).

        Mirroring a bed swaps its walls, so a difference carried by the bed
        changes sign with the mirror while one that belongs to the hopper (or
        the engine) keeps it. Per seed, ``bias`` = (L - R + (L - R)_mirrored) / 2
        and ``bed`` = (L - R - (L - R)_mirrored) / 2; returned per seed (with
        the block errors propagated) and as the seeds' means with errors (the
        larger of the seeds' standard error and the propagated one), the
        seeds whose ``bed`` (``bed_resolved_seeds``) or ``bias``
        (``bias_resolved_seeds``) exceeds two of its errors, and the verdict:
        ``"bias"`` when the seeds' mean bias exceeds two errors, ``"seeded
        bed"`` when instead some seed's bed part does (its asymmetry follows
        its bed through the mirror; the sign may differ between seeds),
        ``"both"`` or ``"neither resolved"``. Each run's flows by ``estimate``
        (:meth:`flows`).
        """
        t = self._with_flows(estimate)
        t = t[t["constants"] == constants]
        if gamma is not None:
            t = t[np.isclose(t["gamma"].astype(float), gamma)]
        if frequency is not None:
            t = t[np.isclose(t["frequency"].astype(float), frequency)]
        rows = []
        for seed, grp in t.groupby("seed", sort=True):
            m = grp["mirror"].astype(bool)
            if m.sum() != 1 or (~m).sum() != 1:
                continue
            a, b = grp[~m].iloc[0], grp[m].iloc[0]

            def lr(r):
                e = float(np.hypot(float(r["up_left_error"]), float(r["up_right_error"])))
                return float(r["up_left_d_per_cycle"] - r["up_right_d_per_cycle"]), e
            (x0, e0), (x1, e1) = lr(a), lr(b)
            rows.append(dict(seed=int(seed), left=float(a["up_left_d_per_cycle"]),
                             right=float(a["up_right_d_per_cycle"]),
                             left_mirrored=float(b["up_left_d_per_cycle"]),
                             right_mirrored=float(b["up_right_d_per_cycle"]),
                             left_minus_right=x0, left_minus_right_error=e0,
                             left_minus_right_mirrored=x1, left_minus_right_mirrored_error=e1,
                             bias=(x0 + x1) / 2, bed=(x0 - x1) / 2,
                             part_error=float(np.hypot(e0, e1)) / 2))
        if not rows:
            raise ValueError(f"asymmetry needs a seed run both with mirror=False and "
                             f"mirror=True with constants = {constants!r}")
        df = pd.DataFrame(rows)
        n = len(df)
        out: dict = dict(constants=constants, estimate=estimate, seeds=df["seed"].tolist(),
                         per_seed=df.to_dict(orient="list"))
        for k in ("bias", "bed", "left_minus_right", "left_minus_right_mirrored"):
            prop = float(np.sqrt((df["part_error" if k in ("bias", "bed") else
                                    f"{k}_error"] ** 2).sum()) / n)
            out[k] = float(df[k].mean())
            out[f"{k}_error"] = max(prop, _sem(df[k]))
        out["bed_resolved_seeds"] = int((df["bed"].abs() > 2 * df["part_error"]).sum())
        out["bias_resolved_seeds"] = int((df["bias"].abs() > 2 * df["part_error"]).sum())
        big = {"bias": abs(out["bias"]) > 2 * out["bias_error"],
               "bed": out["bed_resolved_seeds"] > 0}
        out["verdict"] = ("both" if all(big.values()) else "bias" if big["bias"] else
                          "seeded bed" if big["bed"] else "neither resolved")
        return out

    def summary(self, estimate: str = "blocks") -> dict:
        """Per constants, Gamma, frequency and mirror (:meth:`walls`): the flow
        up the walls and down the centre with errors, and a verdict against fig
        8.3 (``agrees``: up the walls and down the centre, each by more than two
        errors; ``disagrees``: the opposite signs beyond two errors; else
        ``inconclusive``), and the left-right difference in errors; each run's
        flows by ``estimate`` (:meth:`flows`)."""
        w = self.walls(estimate)
        groups = []
        for _, r in w.iterrows():
            rec = {k: (None if isinstance(v, float) and math.isnan(v) else v)
                   for k, v in r.items()}
            up, ue = r["up_wall"], r["up_wall_error"]
            cv, ce = r["centre_v"], r["centre_v_error"]
            if ue is None or ce is None:
                verdict = "no error (give block_cycles or more seeds)"
            elif up > 2 * ue and cv < -2 * ce:
                verdict = "agrees"
            elif up < -2 * ue and cv > 2 * ce:
                verdict = "disagrees"
            else:
                verdict = "inconclusive"
            rec["verdict_fig_8_3"] = verdict
            lr, le = r["left_minus_right"], r["left_minus_right_error"]
            rec["left_minus_right_in_errors"] = (lr / le) if le else None
            groups.append(rec)
        return {"runs": int(len(self.table)), "failed": int(len(self.table) - len(self.ok)),
                "estimate": estimate, "thesis": THESIS_FIG_8_3, "groups": groups}

    def plot(self, ax=None, *, constants: str = "formulas", seed=None, mirror: bool = False):
        """The inclined walls' shear on the bed by phase (:func:`dem.plot.plot_wall_shear`)."""
        from ..plot import plot_wall_shear
        return plot_wall_shear(self.shear(constants, seed=seed, mirror=mirror), ax)


ClosedHopper.result = ClosedHopperResult
