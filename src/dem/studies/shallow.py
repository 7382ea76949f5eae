"""The shallow bed of thesis ch. 4 (Table 4.1): expansion against Gamma and the
sudden expansion at Gamma_c (fig 4.8), the granular temperature dissipated or
not within a cycle (fig 4.9), and the bed's effective restitution from a drop
test against the e the map infers from Gamma_c (ch. 4.4)::

    study = dem.studies.ShallowBed(dem.Scene.preset("table_4_1"),
                                   gammas=np.arange(1.0, 3.01, 0.1), seeds=(0, 1, 2))
    result = study.run(store="runs/shallow", workers=2)
    result.summary()["gamma_c"]          # beside the thesis's 1.7-1.8
    result.plot()                        # fig 4.8

Three kinds of run make the plan (the table's ``part``):

* ``expansion``: the bed at each Gamma and seed for ``cycles`` cycles; the
  mean dimensionless expansion (h_cm - h_cm,0) omega^2 / g over the cycles
  after ``transient`` (:func:`dem.measure.expansion`; the thesis: 5 s + 5 s);
* ``temperature``: at each of ``temperature_gammas``, ``temperature_cycles``
  cycles after the transient at 50 samples a cycle: the share of cycles whose
  granular temperature (4.15) is dissipated before the next
  (:func:`dem.measure.temperature_cycles`), and the bed's dilation at each
  impact; the temperature series is kept in the store;
* ``drop``: the drop test (:func:`dem.effective_restitution`) of the bed
  dilated by each of ``dilations``.

With ``depths``, ``friction`` or ``restitution`` the expansion runs are
repeated on each such bed (one factor at a time), and the summary gives
Gamma_c per seed and its trend against each factor (``gamma_c_trends``,
beside ch. 4.3's "the critical transition occurs for higher Gamma when h0/d
and mu increase and when e decreases"). Fig 4.9 is judged from the stored
temperature series by the least temperature between impacts
(:meth:`ShallowBedResult.dissipation`, ``dissipated_share_thesis``).

Gamma_c is where the mean expansion jumps most between neighbouring Gammas
below Gamma = 3 (the midpoint of that step); the map's e follows from it by
(4.12) (saddle-node) and (4.13) (period doubling).
"""
from __future__ import annotations

import json
from collections.abc import Callable

import numpy as np
import pandas as pd

from bounceball.validation import check_int, check_real

from ..scene import PRESETS, Scene
from .base import Plan, Runs, Study, StudyResult

__all__ = ["ShallowBed", "ShallowBedResult", "gamma_c_of", "gamma_c_trends", "dilation_at_e_eff",
           "THESIS",
           "THESIS_TRENDS"]

THESIS = {"gamma_c": "1.7-1.8", "e_eff_drop": 0.11, "e_from_gamma_c": 0.27,
          "temperature_dissipated": "at 1.7, not at 1.8"}
"""Ch. 4.3-4.4 on the Table 4.1 bed: the sudden expansion between Gamma 1.7 and
1.8 (fig 4.8), the drop test's e_eff = 0.11, and the map's e = 0.27 at Gamma_c."""
E_EFF_THESIS = 0.11
"""The drop test's effective restitution of the thesis's bed (ch. 4.4)."""
THESIS_TRENDS = {"depth": ">0", "friction": ">0", "restitution": "<0"}
"""Ch. 4.3 (fig 4.3): Gamma_c rises with the depth h0/d and the friction mu, and
as the restitution e falls (the sign of dGamma_c/dx expected for each factor)."""
FACTORS = ("depth", "friction", "restitution")
GAMMA_C_BELOW = 3.0
DILATIONS = (0.0, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0)


# ---------------------------------------------------------------- runs (workers)
def expansion_point(scene: str, gamma: float, seed: int, transient: float,
                    average: float) -> dict:
    """One expansion run: ``transient`` then ``average`` seconds (the thesis's
    units for this bed) at 20 samples a cycle."""
    from ..analysis.compare import rest_height
    from ..analysis.measure import expansion
    from ..simulation import Simulation
    sc = Scene.from_toml_text(scene).replace(gamma=gamma, seed=seed)
    h0 = rest_height(sc)
    res = Simulation(sc, samples_per_cycle=20).run((transient + average) * sc.frequency)
    e = expansion(res.probes, h0, gamma, sc.frequency, start_cycle=transient * sc.frequency)
    return {"expansion": e["expansion"], "cycle_std": e["cycle_std"], "h_cm0": h0}


def temperature_point(scene: str, gamma: float, seed: int, transient: float, cycles: float,
                      samples_per_cycle: int, series: str | None = None) -> dict:
    """``cycles`` cycles after ``transient`` seconds: the share of cycles whose
    granular temperature is dissipated, the dilation of the bed at each impact
    (centre-of-mass height above the lowest centres over that of the bed at
    rest, minus 1), and the temperature series (to ``series``)."""
    from ..analysis.compare import rest_height
    from ..analysis.measure import detect_flights, temperature_cycles
    from ..simulation import Simulation
    base_scene = Scene.from_toml_text(scene)
    sc = base_scene.replace(gamma=gamma, seed=seed)
    h0 = rest_height(base_scene)
    base = base_scene.d_max / 2
    sim = Simulation(sc, samples_per_cycle=samples_per_cycle)
    skip = transient * sc.frequency
    res = sim.run(skip + cycles)
    # the samples after the transient: half a sample's spacing of slack, so a sample that
    # falls on the transient's end by rounding (cycle 4.0000000001) is not counted in
    p = res.probes[res.probes.cycle > skip + 0.5 / samples_per_cycle]
    share = float(temperature_cycles(p).dissipated.mean())
    fl = detect_flights(p.time, p.floor_normal, sim.mass.sum() * sc.gravity, sc.frequency)
    idx = np.searchsorted(p.time.to_numpy(), fl.impact.to_numpy()) - 1
    hc = p.com_height.to_numpy()[idx[idx >= 0]]
    dilations = list(map(float, (hc - base) / (h0 - base) - 1))
    if series is not None:
        import xarray as xr
        xr.Dataset({"temperature": ("time", p.temperature.to_numpy())},
                   coords={"time": p.time.to_numpy()},
                   attrs={"gamma": gamma, "seed": seed, "units": "m^2/s^2"}).to_netcdf(series)
    return {"dissipated_share": share, "impact_dilations": json.dumps(dilations)}


def drop_point(scene: str, seed: int, dilation: float) -> dict:
    """The drop test of the bed dilated by ``dilation``."""
    from ..analysis.compare import effective_restitution
    sc = Scene.from_toml_text(scene).replace(seed=seed)
    return {"e_eff": effective_restitution(sc, dilation=dilation)["e_eff"]}


_PARTS: dict[str, Callable[..., dict]] = {"expansion": expansion_point,
                                          "temperature": temperature_point, "drop": drop_point}


def shallow_point(part: str, **kw) -> dict:
    """The plan's worker: ``part`` is ``expansion``, ``temperature`` or ``drop``."""
    return _PARTS[part](**kw)


def gamma_c_of(expansion: pd.DataFrame, below: float = GAMMA_C_BELOW) -> float:
    """Gamma_c: the midpoint of the largest rise of the mean expansion between
    neighbouring Gammas both at most ``below`` (``expansion``: columns ``gamma``,
    ``mean``)."""
    e = expansion.sort_values("gamma")
    n = int(np.searchsorted(e["gamma"].to_numpy(), below, side="right")) - 1   # the rises
    if n < 1:
        raise ValueError(f"gamma_c needs at least two Gammas at most {below:g}, got {n + 1}")
    k = int(np.argmax(np.diff(e["mean"].to_numpy())[:n]))
    return float(0.5 * (e["gamma"].iloc[k] + e["gamma"].iloc[k + 1]))


def gamma_c_trends(expansion_rows: pd.DataFrame, beds, below: float = GAMMA_C_BELOW) -> dict:
    """Gamma_c against depth, friction and restitution (ch. 4.3, fig 4.3).

    Parameters
    ----------
    expansion_rows : DataFrame
        The expansion runs (columns ``scene``, ``gamma``, ``seed``, ``expansion``).
    beds : sequence of (factor, value, scene TOML text)
        Each bed of the trends (:meth:`ShallowBed.variants`).
    below : float
        Gamma_c is sought at Gammas at most this (:func:`gamma_c_of`).

    Returns
    -------
    dict
        Per factor: ``values`` (per value: Gamma_c of each seed, their mean and
        standard deviation, ``at_edge`` when a seed's Gamma_c is in the sweep's
        last step, so that it may lie beyond it), the least-squares ``slope``
        dGamma_c/dx over the seeds' Gamma_c with its standard error
        (:func:`dem.analysis.trends.slope`), the thesis's expected sign and the
        verdict (:func:`dem.analysis.trends.verdict`: beyond two errors), and
        the ``missing`` values (beds with no run yet: left out; a factor with
        none run is left out).
    """
    from ..analysis.trends import slope, verdict
    out: dict = {}
    for factor in FACTORS:
        mine = [(v, t) for f, v, t in beds if f == factor]
        if not mine:
            continue
        values, xs, ys, missing = [], [], [], []
        for v, text in sorted(mine):
            rows = expansion_rows[expansion_rows["scene"] == text]
            if rows.empty:                  # not run (yet): a study collected part-way
                missing.append(float(v))
                continue
            gs = np.unique(rows["gamma"][rows["gamma"] <= below].to_numpy())
            last = 0.5 * (gs[-2] + gs[-1]) if gs.size > 1 else np.nan
            per_seed, seeds, edge = [], [], False
            for seed, g in rows.groupby("seed"):
                gc = gamma_c_of(g.rename(columns={"expansion": "mean"})[["gamma", "mean"]],
                                below)
                per_seed.append(gc)
                seeds.append(int(seed))
                edge |= bool(abs(gc - last) < 1e-9)
                xs.append(float(v))
                ys.append(gc)
            values.append({"value": float(v), "gamma_c_per_seed": per_seed, "seeds": seeds,
                           "gamma_c_mean": float(np.mean(per_seed)),
                           "gamma_c_std": float(np.std(per_seed, ddof=1))
                           if len(per_seed) > 1 else float("nan"), "at_edge": bool(edge)})
        if not values:
            continue
        b, err = slope(xs, ys)
        expect = THESIS_TRENDS[factor]
        out[factor] = {"values": values, "slope": b, "slope_err": err, "thesis": expect,
                       "verdict": verdict(b, err, expect), "missing": missing}
    return out


def dilation_at_e_eff(drops: pd.DataFrame, level: float) -> dict:
    """The dilation at which the drop test's e_eff first falls to ``level`` (the
    thesis's 0.11, ch. 4.4), per seed by linear interpolation between the
    tested dilations (:func:`dem.measure.first_crossing`), with the mean and
    standard deviation over the seeds that cross (``None`` for a seed whose
    e_eff never falls to ``level``)."""
    from ..analysis.measure import first_crossing
    per_seed, seeds = [], []
    for seed, g in drops.sort_values("dilation").groupby("seed"):
        x, _ = first_crossing(g["dilation"].to_numpy(float), g["e_eff"].to_numpy(float),
                              level, rising=False)
        per_seed.append(x)
        seeds.append(int(seed))
    ok = [x for x in per_seed if x is not None]
    return {"level": float(level), "seeds": seeds, "per_seed": per_seed,
            "mean": float(np.mean(ok)) if ok else float("nan"),
            "std": float(np.std(ok, ddof=1)) if len(ok) > 1 else float("nan")}


# ---------------------------------------------------------------- the study
class ShallowBed(Study):
    """The plan: expansion runs at every Gamma and seed, temperature runs at
    ``temperature_gammas``, drop tests at ``dilations``.

    Parameters
    ----------
    scene : dem.Scene
        The bed (``dem.Scene.preset("table_4_1")``).
    gammas : sequence of float
        Gammas of the expansion sweep (fig 4.8).
    seeds : sequence of int
    cycles, transient : float
        Cycles of an expansion run and the first ones left out (the thesis's
        5 s + 5 s: 200 and 100 at 20 Hz).
    temperature_gammas : sequence of float
        Gammas of fig 4.9 (empty: none).
    temperature_cycles : int
        Cycles recorded after the transient at each of them.
    dilations : sequence of float
        Dilations of the drop test (empty: none).
    depths, friction, restitution : sequence of float
        The Gamma_c trends of ch. 4.3, one factor at a time around ``scene``:
        expansion runs at every Gamma and seed on the bed of each depth h0/d
        (sized by ``Scene.preset(scene.name, h0_d=...)``: a preset scene is
        needed), each friction mu_pp = mu_pw in [0, 10] and each restitution
        e_pp = e_pw in (0, 1]; a bed equal to ``scene`` is run once (empty:
        none; see :meth:`ShallowBedResult.trends`).
    """

    kind = "shallow_bed"

    def __init__(self, scene: Scene, *, gammas, seeds=(0, 1, 2), cycles: float = 200,
                 transient: float = 100, temperature_gammas=(1.7, 1.8),
                 temperature_cycles: int = 20, dilations=DILATIONS, depths=(),
                 friction=(), restitution=()):
        from bounceball.validation import check_gammas
        self._check_sweep(scene, gammas, seeds)
        self.cycles = check_real("cycles", cycles, low=0.0, low_open=True, high=1e6)
        self.transient = check_real("transient", transient, low=0.0, high=self.cycles,
                                    high_open=True)
        self.temperature_gammas = [float(g) for g in check_gammas(temperature_gammas)] \
            if len(temperature_gammas) else []
        self.temperature_cycles = check_int("temperature_cycles", temperature_cycles, 2)
        if isinstance(dilations, (str, bytes)) or not hasattr(dilations, "__iter__"):
            raise TypeError(f"dilations must be a sequence of numbers >= 0, got {dilations!r}")
        self.dilations = [check_real("dilations", d, low=0.0, high=10.0) for d in dilations]
        self.depths = self._values("depths", depths, 0.0, 1e3, low_open=True)
        self.friction = self._values("friction", friction, 0.0, 10.0)
        self.restitution = self._values("restitution", restitution, 0.0, 1.0, low_open=True)
        if self.depths and self.scene.name not in PRESETS:
            raise ValueError(f"depths needs a preset scene (dem.Scene.preset) to size each bed, "
                             f"got a scene named {self.scene.name!r}")

    @staticmethod
    def _values(name, values, low, high, low_open=False) -> list[float]:
        if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
            raise TypeError(f"{name} must be a sequence of numbers in [{low:g}, {high:g}], "
                            f"got {values!r}")
        return [check_real(name, v, low=low, high=high, low_open=low_open) for v in values]

    def variants(self) -> list[tuple[str, float, Scene]]:
        """The beds of the Gamma_c trends (ch. 4.3, fig 4.3), one factor at a time
        around the study's scene: ``(factor, value, scene)`` for each of
        ``depths`` (each bed sized by ``Scene.preset(name, h0_d=...)``),
        ``friction`` (mu_pp = mu_pw) and ``restitution`` (e_pp = e_pw)."""
        import dataclasses
        sc = self.scene
        keep = {f.name: getattr(sc, f.name) for f in dataclasses.fields(sc)
                if f.name not in ("n_particles", "name")}
        out = [("depth", h, Scene.preset(sc.name, h0_d=h, **keep)) for h in self.depths]
        out += [("friction", m, sc.replace(mu_pp=m, mu_pw=m)) for m in self.friction]
        out += [("restitution", e, sc.replace(e_pp=e, e_pw=e)) for e in self.restitution]
        return out

    def plan(self, store=None) -> Plan:
        runs = Runs(store)
        text, f = self.scene.to_toml(), self.scene.frequency
        tr, av = self.transient / f, (self.cycles - self.transient) / f      # seconds
        beds = [self.scene] + [v[2] for v in self.variants()]
        texts: list[str] = []
        for bed in beds:                       # the study's bed first, each other bed once
            if bed.to_toml() not in texts:
                texts.append(bed.to_toml())
        for t in texts:
            bed = Scene.from_toml_text(t)
            for g, s in self.grid(self.gammas, self.seeds):
                runs.add({"part": "expansion", "scene": t, "gamma": g, "seed": s,
                          "transient": tr, "average": av},
                         bed.replace(gamma=g, seed=s), self.cycles, file=None)
        for g, s in self.grid(self.temperature_gammas, self.seeds):
            runs.add({"part": "temperature", "scene": text, "gamma": g, "seed": s,
                      "transient": tr, "cycles": self.temperature_cycles,
                      "samples_per_cycle": 50},
                     self.scene.replace(gamma=g, seed=s), self.transient + self.temperature_cycles)
        for d, s in self.grid(self.dilations, self.seeds):
            runs.add({"part": "drop", "scene": text, "seed": s, "dilation": d},
                     self.scene.replace(seed=s), 1.0, file=None)
        return runs.plan(shallow_point, 20)

    settings = ("cycles", "transient", "temperature_gammas", "temperature_cycles", "dilations")

    def _params(self) -> dict:
        variants = ({"depths": self.depths, "friction": self.friction,
                     "restitution": self.restitution}
                    if self.depths or self.friction or self.restitution else {})
        return {**super()._params(), **variants}


class ShallowBedResult(StudyResult):
    """The shallow bed: ``table`` (one row per run, ``part`` naming its kind),
    :meth:`expansion`, :meth:`summary`, :meth:`temperature_series`, :meth:`plot`."""

    kind = "shallow_bed"

    def _part(self, part: str) -> pd.DataFrame:
        t = self.table
        rows = t[t["part"] == part]
        if "error" in rows and rows["error"].notna().any():
            raise ValueError(f"a {part} run failed: {rows['error'].dropna().iloc[0]}")
        return rows

    def expansion(self) -> pd.DataFrame:
        """Fig 4.8: per Gamma the mean expansion and its standard deviation over seeds."""
        rows = self._part("expansion")
        if "scene" in self.params and "scene" in rows:          # the study's own bed
            rows = rows[rows["scene"] == self.params["scene"]]
        if rows.empty:
            raise ValueError("this study has no expansion runs")
        return rows.groupby("gamma").expansion.agg(["mean", "std"]).reset_index()

    def study(self) -> "ShallowBed":
        """The study these runs came from (rebuilt from :attr:`params`)."""
        p = self.params
        keys = ("cycles", "transient", "temperature_gammas", "temperature_cycles", "dilations",
                "depths", "friction", "restitution")
        return ShallowBed(Scene.from_toml_text(p["scene"]), gammas=p["gammas"],
                          seeds=p["seeds"], **{k: p[k] for k in keys if k in p})

    def trends(self) -> dict:
        """Gamma_c per depth, friction and restitution with its seed spread and
        the slope of each beside the thesis's direction (:func:`gamma_c_trends`;
        empty when the study swept none)."""
        beds = [(f, v, sc.to_toml()) for f, v, sc in self.study().variants()]
        return gamma_c_trends(self._part("expansion"), beds) if beds else {}

    def summary(self) -> dict:
        """Gamma_c and the map's e from it ((4.12), (4.13)); the dissipated share
        and the dilation at impact per temperature Gamma; the drop test's e_eff
        against dilation; the thesis's values beside them with verdicts: Gamma_c
        agrees when it lies in the thesis's 1.7-1.8 (within one Gamma step), the
        drop test when 0.11 lies within two seed deviations of e_eff."""
        import bounceball as bb
        p = self.params
        f = float(Scene.from_toml_text(p["scene"]).frequency) if "scene" in p else 20.0
        summ = self.expansion()
        gamma_c = gamma_c_of(summ)
        step = float(np.min(np.diff(summ["gamma"].to_numpy()))) if len(summ) > 1 else 0.0
        out: dict = {"gamma_c": gamma_c, "transient_s": float(p.get("transient", 100)) / f,
                     "average_s": (float(p.get("cycles", 200)) - float(p.get("transient", 100)))
                     / f, "seeds": len(p.get("seeds", [])),
                     "e_from_gamma_c_saddle_node": bb.restitution_from_threshold(gamma_c,
                                                                                  "saddle-node"),
                     "e_from_gamma_c_period_doubling": bb.restitution_from_threshold(
                         max(gamma_c, 1.0), "period-doubling")}
        drops = self._part("drop")
        if not drops.empty:
            de = drops.groupby("dilation").e_eff.agg(["mean", "std"]).reset_index()
            compact = drops[drops.dilation == 0].e_eff
            out.update(e_eff_drop_mean=float(compact.mean()),
                       e_eff_drop_std=float(compact.std(ddof=1)),
                       e_eff_vs_dilation=de.to_dict(orient="records"),
                       dilation_at_thesis_e_eff=dilation_at_e_eff(drops, E_EFF_THESIS))
        temp = self._part("temperature")
        if not temp.empty:
            diss, dil = {}, {}
            for g, rows in temp.sort_values("seed").groupby("gamma"):
                shares = rows["dissipated_share"].astype(float).tolist()
                diss[f"{g:g}"] = {"mean": float(np.mean(shares)),
                                  "std": float(np.std(shares, ddof=1)), "per_seed": shares}
                d = [x for v in rows["impact_dilations"] for x in json.loads(v)]
                dil[f"{g:g}"] = {"mean": float(np.mean(d)), "std": float(np.std(d, ddof=1)),
                                 "n_impacts": len(d)}
            out.update(dilation_at_impact=dil, dissipated_share=diss)
            thesis_diss = self.dissipation()
            if thesis_diss:
                out["dissipated_share_thesis"] = thesis_diss
        out["thesis"] = dict(THESIS)
        if p.get("scene_name") == "table_4_1":
            out["verdicts"] = {
                "gamma_c": "agrees" if 1.7 - step - 1e-9 <= gamma_c <= 1.8 + step + 1e-9
                else "disagrees"}
            td = out.get("dissipated_share_thesis", {}).get("per_gamma", {})
            if "1.7" in td and "1.8" in td:
                # fig 4.9: dissipated at 1.7 (>= 90 % of the cycles in every seed), not
                # at 1.8 (<= 10 % in every seed)
                out["verdicts"]["temperature_dissipated"] = (
                    "agrees" if min(td["1.7"]["share"]) >= 0.9 and max(td["1.8"]["share"]) <= 0.1
                    else "disagrees")
            if "e_eff_drop_mean" in out:
                out["verdicts"]["e_eff_drop"] = (
                    "agrees" if abs(out["e_eff_drop_mean"] - THESIS["e_eff_drop"])
                    <= 2 * out["e_eff_drop_std"] else "disagrees")
        trends = self.trends() if any(p.get(k) for k in ("depths", "friction",
                                                             "restitution")) else {}
        if trends:
            out["gamma_c_trends"] = trends
            out["thesis"]["gamma_c_trends"] = dict(THESIS_TRENDS)
            out.setdefault("verdicts", {}).update(
                {f"gamma_c_vs_{k}": v["verdict"] for k, v in trends.items()})
        out["expansion"] = summ.to_dict(orient="records")
        return out

    def dissipation(self, fraction: float | None = None, criterion: str = "floor") -> dict:
        """Fig 4.9 from the stored temperature series: per temperature Gamma, the
        share of cycles dissipated in each seed under ``criterion`` and
        ``fraction`` (default: the thesis's "completely dissipated",
        :data:`dem.measure.THESIS_FLOOR_FRACTION` of the peak reached between
        impacts), its mean and seed deviation, the decades the temperature
        falls between impacts (log10 peak / floor: per seed median, least and
        most), and the shares at 1 % and 10 % beside it. Empty when the study
        has no temperature runs or their series are not on disk."""
        import pathlib

        from ..analysis.measure import THESIS_FLOOR_FRACTION, temperature_cycles
        fraction = THESIS_FLOOR_FRACTION if fraction is None else fraction
        temp = self._part("temperature")
        if temp.empty or not all(isinstance(x, str) and pathlib.Path(x).exists()
                                 for x in temp.get("series", [None])):
            return {}
        f = float(Scene.from_toml_text(self.params["scene"]).frequency) \
            if "scene" in self.params else 20.0
        out: dict = {}
        for g, rows in temp.sort_values("seed").groupby("gamma"):
            per: dict = {"seeds": [], "share": [], "share_1pc": [], "share_10pc": [],
                         "decades_median": [], "decades_min": [], "decades_max": [],
                         "n_cycles": []}
            for _, r in rows.iterrows():
                ds = self.temperature_series(float(g), int(r["seed"]))
                probes = pd.DataFrame({"cycle": ds["time"].to_numpy() * f,
                                       "temperature": ds["temperature"].to_numpy()})
                tc = temperature_cycles(probes, fraction, criterion=criterion)
                per["seeds"].append(int(r["seed"]))
                per["share"].append(float(tc.dissipated.mean()))
                for key, q in (("share_1pc", 0.01), ("share_10pc", 0.1)):
                    per[key].append(float(temperature_cycles(
                        probes, q, criterion=criterion).dissipated.mean()))
                per["decades_median"].append(float(tc.decades.median()))
                per["decades_min"].append(float(tc.decades.min()))
                per["decades_max"].append(float(tc.decades.max()))
                per["n_cycles"].append(len(tc))
            sh = per["share"]
            out[f"{g:g}"] = {**per, "mean": float(np.mean(sh)),
                             "std": float(np.std(sh, ddof=1)) if len(sh) > 1 else float("nan")}
        return {"criterion": criterion, "fraction": float(fraction), "per_gamma": out}

    def temperature_series(self, gamma: float, seed: int = 0):
        """The stored granular temperature of the temperature run at (``gamma``,
        ``seed``) as an xarray Dataset (needs the store the study ran in)."""
        import xarray as xr
        t = self._part("temperature")
        rows = t[np.isclose(t["gamma"], gamma) & (t["seed"] == seed)]
        if rows.empty or not isinstance(rows["series"].iloc[0], str):
            raise ValueError(f"no stored temperature run at gamma = {gamma:g}, seed = {seed}")
        with xr.open_dataset(rows["series"].iloc[0]) as ds:
            return ds.load()

    def plot(self, ax=None):
        """Fig 4.8: expansion against Gamma with Gamma_c (:func:`dem.plot.plot_expansion`)."""
        from ..plot import plot_expansion
        return plot_expansion(self, ax)


ShallowBed.result = ShallowBedResult
