"""dem against LAMMPS from the same beds (issue 8): the same contact constants,
time step and sampling in both codes, through :mod:`dem.lammps`::

    study = dem.studies.LammpsCrossCheck(dem.Scene.preset("table_2_3"),
                                         gammas=[2.0, 3.0, 4.0, 4.5], seeds=(0, 1),
                                         cycles=[30, 30, 40, 40], precondition=[20, 20, 100, 100])
    print(study.estimate())
    result = study.run(store="runs/lammps", workers=2)
    result.summary()["flights"]["4"]      # per code: per bed, long and short flights, dem - LAMMPS
    result.plot()

The plan has three parts:

1. **Single contacts** (one run, ``code = "contacts"``): the restitution of
   disc-floor and head-on disc-disc impacts at seeded random speeds and entry
   phases against the scene's e (2.17); the floor force of the settled bed at
   rest against its weight; a disc stuck on the floor (mu = 10), whose
   tangential spring (2.6-2.7) oscillates undamped in both codes.
2. **Conditioning** (the required plan): each settled bed (seed) is vibrated
   at each Gamma for ``precondition`` cycles until its slow compaction is over
   (by dem for even seeds, by LAMMPS for odd ones, so neither code's steady
   state is favoured); its end state is kept in the store.
3. **Production**: from each conditioned bed every code of ``codes`` (LAMMPS,
   dem Verlet, dem leap-frog) runs ``cycles`` cycles with the floor force
   sampled every 20 steps (``samples_per_cycle = 980`` for the Table 2.3 bed);
   flights after ``transient`` cycles (:func:`dem.analysis.crosscheck.merged_flights`).

Where the ball's attractor (restitution 0, ch. 7.2) has period 2, each bed's
flights are split into long and short ones. The summary pairs the codes bed
by bed (dem - LAMMPS, with standard errors over beds).
"""
from __future__ import annotations

import json
import math
import pathlib
import time

import numpy as np
import pandas as pd

from bounceball.validation import check_int, check_real

from ..analysis import crosscheck as _cc
from ..scene import Scene
from .base import Plan, Runs, Study, StudyResult, series_path

__all__ = ["LammpsCrossCheck", "CrossCheckResult", "CompactionCrossCheck", "CompactionResult",
           "CODES", "attractor_period"]

CODES = ("lammps", "dem_verlet", "dem_leapfrog")
CONDITIONING_SAMPLES = 20        # samples a cycle of the conditioning runs
REST_CYCLES = 6                  # the bed at rest: 6 cycles, the last 4 averaged
IMPACTS = 16                     # seeded random impacts of each kind
IMPACT_SEED = 1


def attractor_period(gamma: float) -> int:
    """The period of the inelastic ball's attractor at ``gamma`` (1, or 2 and
    more beyond Gamma'_1 ~ 3.72): how many distinct flights a bed should show."""
    import bounceball as bb
    return max(1, len(bb.flight_times(gamma, 0.0).flight_times))


# ---------------------------------------------------------------- runs (workers)
def _lammps():
    from ..io import lammps
    return lammps


def _save_state(path, state, density: float) -> None:
    L = _lammps()
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    L.write_data(tmp, state, density, (-1.0, 1.0, -1.0, 1.0), title=path.stem)
    tmp.replace(path)


def settled_bed(scene: str, seed: int, samples_per_cycle: int, path):
    """The scene's bed of ``seed`` settled by dem (Verlet), kept as a LAMMPS
    data file at ``path`` (read back when there): the start of every run."""
    from ..simulation import Simulation
    L = _lammps()
    path = pathlib.Path(path)
    if not path.exists():
        sc = Scene.from_toml_text(scene).replace(integrator="verlet", seed=seed)
        sim = Simulation(sc, samples_per_cycle)
        sim.settle()
        _save_state(path, L.BedState.from_simulation(sim), sc.density)
    return L.read_data(path)


def _vibrated(scene: str, gamma: float, integrator: str = "verlet") -> Scene:
    return Scene.from_toml_text(scene).replace(gamma=gamma, integrator=integrator,
                                               settle_time=0.0)


def condition_point(scene: str, gamma: float, seed: int, cycles: float, samples_per_cycle: int,
                    settled: str, out: str) -> dict:
    """Vibrate the settled bed ``seed`` at ``gamma`` for ``cycles`` (dem for even
    seeds, LAMMPS for odd ones); its end state (phase 0) goes to ``out``."""
    L = _lammps()
    t0 = time.perf_counter()
    by = "lammps" if seed % 2 else "dem_verlet"
    if not pathlib.Path(out).exists():
        st = settled_bed(scene, seed, samples_per_cycle, settled)
        sc = _vibrated(scene, gamma)
        if by == "lammps":
            deck = L.write_deck(sc, pathlib.Path(out).with_suffix(".deck"), cycles=cycles,
                                state=st, samples_per_cycle=CONDITIONING_SAMPLES)
            end = L.run(deck).final
        else:
            sim = st.to_simulation(sc, CONDITIONING_SAMPLES)
            sim.run(cycles, progress=False)
            end = L.BedState.from_simulation(sim)
        _save_state(out, end, sc.density)
    return {"conditioned_by": by, "seconds": time.perf_counter() - t0}


def flight_point(scene: str, code: str, gamma: float, seed: int, cycles: float, start: str,
                 samples_per_cycle: int, threshold: float, max_gap_samples: int,
                 transient: float, series: str | None = None,
                 precondition: float | None = None) -> dict:
    """One production run of ``code`` from the conditioned bed ``start``: the
    floor force every sample (kept in ``series``, netCDF), its flights'
    statistics (:func:`dem.analysis.crosscheck.flight_statistics`) and cost.
    ``precondition`` (the cycles that made ``start``) names the run; unused."""
    import xarray as xr
    L = _lammps()
    st = L.read_data(start)
    sc = _vibrated(scene, gamma, "leapfrog" if code == "dem_leapfrog" else "verlet")
    t0 = time.perf_counter()
    if code == "lammps":
        deck = L.write_deck(sc, pathlib.Path(series or start).with_suffix(".deck"),
                            cycles=cycles, state=st, samples_per_cycle=samples_per_cycle,
                            write_final=False)
        r = L.run(deck)
        probes, weight, rate = r.probes, deck.weight, r.particle_steps_per_second
    else:
        sim = st.to_simulation(sc, samples_per_cycle)
        res = sim.run(cycles, progress=False)
        probes, weight = res.probes, float(sim.masses.sum() * sc.gravity)
        rate = res.particle_steps_per_second
    seconds = time.perf_counter() - t0
    if series is not None:
        xr.Dataset({"floor_normal": ("time", probes["floor_normal"].to_numpy())},
                   coords={"time": probes["time"].to_numpy()},
                   attrs={"weight": weight, "code": code, "gamma": gamma, "seed": seed}
                   ).to_netcdf(series)
    f = _cc.merged_flights(probes["time"], probes["floor_normal"], weight, sc.frequency,
                           threshold=threshold, max_gap_samples=max_gap_samples,
                           transient=transient)
    out = _cc.flight_statistics(f, attractor_period(gamma))
    for k in ("halves", "long_halves"):
        if k in out:
            out[k] = json.dumps(out[k])
    out.update(weight=weight, seconds=seconds, particle_steps_per_second=rate,
               preconditioned_by="lammps" if seed % 2 else "dem_verlet")
    return out


def contacts_point(scene: str, samples_per_cycle: int, settled: str, folder: str) -> dict:
    """The single-contact checks (part 1), as JSON text in column ``contacts``."""
    L = _lammps()
    base = Scene.from_toml_text(scene)
    d = base.d_mean
    folder_p = pathlib.Path(folder)
    out = {"restitution": _restitution(base, d, samples_per_cycle, folder_p / "restitution"),
           "rest": _rest_force(scene, samples_per_cycle, settled, folder_p / "rest"),
           "tangential_spring": _tangential(base, d, folder_p / "tangential")}
    out["lammps"] = L.find_lammps()
    return {"contacts": json.dumps(out)}


def _restitution(base: Scene, d: float, samples: int, folder: pathlib.Path) -> dict:
    L = _lammps()
    rng = np.random.default_rng(IMPACT_SEED)
    speeds = rng.uniform(0.02, 0.5, IMPACTS)
    sc = base.replace(n_particles=2, width=10 * d, d_min=d, d_max=d, gamma=0.0, gravity=0.0,
                      integrator="verlet", settle_time=0.0)
    out: dict = {}
    r, x0, y0 = d / 2, 5 * d, 3 * d
    for kind in ("wall", "pair"):
        e: dict = {"lammps": [], "dem": []}
        for k, v0 in enumerate(speeds):
            gap = rng.uniform(0.05, 1.0) * v0 * 2.5e-6      # a random entry phase within a step
            if kind == "wall":
                s0 = L.BedState.from_arrays([[x0, r + gap]], [[0.0, -v0]], [0.0], [d])
            else:
                s0 = L.BedState.from_arrays([[x0 - d - gap / 2, y0], [x0 + gap / 2, y0]],
                                            [[v0 / 2, 0.0], [-v0 / 2, 0.0]], [0.0, 0.0], [d, d])
            deck = L.write_deck(sc, folder / f"{kind}{k}", cycles=0.01, state=s0,
                                samples_per_cycle=samples)
            vl = L.run(deck).final.velocities
            sim = s0.to_simulation(sc, samples)
            sim.run(0.01)
            vd = np.array(sim.velocities)
            for code, v in (("lammps", vl), ("dem", vd)):
                e[code].append(v[0, 1] / v0 if kind == "wall" else (v[1, 0] - v[0, 0]) / v0)
        out[kind] = {code: {"mean": float(np.mean(x)), "std": float(np.std(x, ddof=1)),
                            "sem": float(np.std(x, ddof=1) / math.sqrt(IMPACTS))}
                     for code, x in e.items()}
        out[kind]["exact"] = float(base.e_pw if kind == "wall" else base.e_pp)
    return out


def _rest_force(scene: str, samples: int, settled: str, folder: pathlib.Path) -> dict:
    L = _lammps()
    st = settled_bed(scene, 0, samples, settled)
    sc = _vibrated(scene, 0.0)
    deck = L.write_deck(sc, folder, cycles=REST_CYCLES, state=st, samples_per_cycle=20)
    pl = L.run(deck).probes
    pd_ = st.to_simulation(sc, 20).run(REST_CYCLES).probes
    out: dict = {"weight_N": deck.weight, "window_cycles": [2, REST_CYCLES]}
    for code, p in (("lammps", pl), ("dem", pd_)):
        late = p[p["cycle"] > 2]
        side = (late["left_tangential"] - late["right_tangential"]).mean()
        out[code] = {"floor_over_weight": float(late["floor_normal"].mean() / deck.weight),
                     "floor_std_over_weight": float(late["floor_normal"].std() / deck.weight),
                     "side_walls_over_weight": float(side / deck.weight)}
    return out


def _tangential(base: Scene, d: float, folder: pathlib.Path) -> dict:
    """A disc set rolling on the floor with mu = 10 sticks at once: its
    tangential spring oscillates at omega_t = sqrt(k_s (1/m + r^2/I))."""
    from ..parameters import particle_mass
    L = _lammps()
    sc = base.replace(n_particles=1, width=10 * d, d_min=d, d_max=d, gamma=0.0,
                      integrator="verlet", settle_time=0.0, mu_pw=10.0)
    c = sc.contacts()
    m = particle_mass(d, sc.density)
    rest = d / 2 - m * sc.gravity / c["kn_pw"]
    s0 = L.BedState.from_arrays([[5 * d, rest]], [[0.01, 0.0]], [0.0], [d])
    samples, cycles = 9800, 0.02                # a sample every 2 steps, 1 ms
    deck = L.write_deck(sc, folder, cycles=cycles, state=s0, samples_per_cycle=samples,
                        dump_every=2)
    r = L.run(deck)
    dl = r.dump[r.dump["step"] > 0]
    rows: list = []
    s0.to_simulation(sc, samples).run(cycles, observers=[
        lambda s: rows.append((s.time, s.velocities[0, 0]))])
    td, vd = np.array(rows).T
    tl, vl = dl["time"].to_numpy(), dl["vx"].to_numpy()
    w_t = math.sqrt(c["ks_pw"] * (1 / m + 2.5 / m))      # r^2 / I = 1 / (0.4 m)
    out: dict = {"omega_t": w_t, "omega_t_dt": w_t * deck.dt,
                 "predicted_dem_damping_ratio": w_t * deck.dt / 4, "dt": deck.dt}
    for code, t, v in (("lammps", tl, vl), ("dem", td, vd)):
        x = v - 5.0 / 7.0 * 0.01          # about the rolling velocity (2/7 goes to spin)
        amp = []
        edges = np.linspace(t[0], t[-1], 11)
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            sel = (t >= a) & (t < b)
            amp.append(float(0.5 * (x[sel].max() - x[sel].min())))
        tm = 0.5 * (edges[:-1] + edges[1:])
        good = np.array(amp) > 1e-12
        rate = -np.polyfit(tm[good], np.log(np.array(amp)[good]), 1)[0] if good.sum() > 2 \
            else float("nan")
        out[code] = {"amplitude_mps": amp, "window_mid_s": list(map(float, tm)),
                     "decay_rate_per_s": float(rate), "damping_ratio": float(rate / w_t)}
    return out


def study_point(part: str, **kw) -> dict:
    """The plan's worker: ``part`` "contacts" or "flights"."""
    if part == "contacts":
        return contacts_point(**kw)
    return flight_point(**kw)


# ---------------------------------------------------------------- the study
def _per_gamma(name: str, value, gammas: list) -> list:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        vals = [value] * len(gammas)
    else:
        if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
            raise TypeError(f"{name} must be a number or one number per Gamma, got {value!r}")
        vals = list(value)
        if len(vals) != len(gammas):
            raise ValueError(f"{name} must be one number or one per Gamma ({len(gammas)}), "
                             f"got {len(vals)}")
    return [check_real(name, v, low=0.0, low_open=True, high=1e5) for v in vals]


class _InFiles(Study):
    """What the LAMMPS studies share: whether a plan calls LAMMPS, and runs that
    work through files (a temporary store when none is given)."""

    codes: list

    def needs_lammps(self) -> bool:
        """Whether a run of the plan calls LAMMPS: its code, the single contacts,
        or the conditioning of an odd seed."""
        return ("lammps" in " ".join(self.codes) or getattr(self, "contacts", False)
                or any(s % 2 for s in self.seeds) and hasattr(self, "precondition"))

    def run(self, store=None, **kw) -> StudyResult:
        """Run the plan; LAMMPS works through files, so without a ``store`` the
        runs go to a temporary folder that is removed afterwards."""
        from ..io.lammps import find_lammps
        if self.needs_lammps() and find_lammps() is None:
            raise RuntimeError("LAMMPS (lmp) is not on the PATH: this plan needs it "
                               "(Debian: apt-get install lammps); codes=('dem_verlet', "
                               "'dem_leapfrog'), even seeds and contacts=False run without")
        if store is not None:
            return super().run(store, **kw)
        import tempfile
        with tempfile.TemporaryDirectory() as tmp:
            return super().run(tmp, **kw)



def settled_path(where: str | None, scene: str, seed: int, samples_per_cycle: int) -> str | None:
    """Where the store ``where`` keeps the settled bed (a LAMMPS data file) of
    ``scene`` (TOML text) and ``seed`` that every code starts from; None in memory."""
    return series_path(where, {"bed": scene, "seed": seed,
                               "samples_per_cycle": samples_per_cycle}, ".data")


class LammpsCrossCheck(_InFiles):
    """The plan: the single contacts, then each (Gamma, seed) bed conditioned for
    ``precondition`` cycles, then every code of ``codes`` for ``cycles`` cycles
    from it (flights after ``transient``).

    Parameters
    ----------
    scene : dem.Scene
        The bed (the thesis's Table 2.3 bed: ``dem.Scene.preset("table_2_3")``).
    gammas : sequence of float
        Gamma values.
    seeds : sequence of int
        Initial beds (even: conditioned by dem, odd: by LAMMPS).
    cycles, precondition : float or sequence of float
        Production and conditioning cycles: one value, or one per Gamma.
    transient : float
        Production cycles left out of the flights.
    codes : sequence of str
        Of ``"lammps"``, ``"dem_verlet"``, ``"dem_leapfrog"``.
    samples_per_cycle : int
        Floor-force samples a cycle (980: every 20 steps of the Table 2.3 bed).
    threshold, max_gap_samples : float, int
        Flight detection (:func:`dem.analysis.crosscheck.merged_flights`).
    contacts : bool
        Also run the single-contact checks.
    """

    kind = "lammps_crosscheck"

    def __init__(self, scene: Scene, *, gammas, seeds=(0, 1), cycles=30, precondition=20,
                 transient: float = 5, codes=CODES, samples_per_cycle: int = 980,
                 threshold: float = 0.01, max_gap_samples: int = 3, contacts: bool = True):
        self._check_sweep(scene, gammas, seeds)
        self.cycles = _per_gamma("cycles", cycles, self.gammas)
        self.precondition = _per_gamma("precondition", precondition, self.gammas)
        self.transient = check_real("transient", transient, low=0.0, high=min(self.cycles),
                                    high_open=True)
        if isinstance(codes, str) or not set(codes) <= set(CODES) or not codes:
            raise ValueError(f"codes must be a non-empty sequence of {', '.join(CODES)}, "
                             f"got {codes!r}")
        self.codes = [c for c in CODES if c in set(codes)]
        self.samples_per_cycle = check_int("samples_per_cycle", samples_per_cycle, 20)
        self.threshold = check_real("threshold", threshold, low=0.0, high=1.0, low_open=True,
                                    high_open=True)
        self.max_gap_samples = check_int("max_gap_samples", max_gap_samples, 0)
        if not isinstance(contacts, (bool, np.bool_)):
            raise TypeError(f"contacts must be True or False, got {contacts!r}")
        self.contacts = bool(contacts)


    def plan(self, store=None) -> Plan:
        """The production runs (and the single contacts), requiring the conditioning."""
        runs, pre = Runs(store), Runs(store)
        text, spc = self.scene.to_toml(), self.samples_per_cycle
        if self.contacts:
            runs.add({"part": "contacts", "scene": text,
                      "samples_per_cycle": self.samples_per_cycle,
                      "settled": settled_path(runs.where, text, 0, spc)},
                     self.scene.replace(n_particles=2), REST_CYCLES, file="folder",
                     suffix=".lammps")
        for g, n, n_pre in zip(self.gammas, self.cycles, self.precondition, strict=True):
            for s in self.seeds:
                start = pre.add({"scene": text, "gamma": g, "seed": s, "cycles": n_pre,
                                 "samples_per_cycle": self.samples_per_cycle,
                                 "settled": settled_path(runs.where, text, s, spc)},
                                self.scene.replace(gamma=g, seed=s), n_pre, file="out",
                                suffix=".data")["out"]
                for c in self.codes:
                    runs.add({"part": "flights", "scene": text, "code": c, "gamma": g, "seed": s,
                              "cycles": n, "precondition": n_pre, "start": start,
                              "samples_per_cycle": self.samples_per_cycle,
                              "threshold": self.threshold,
                              "max_gap_samples": self.max_gap_samples,
                              "transient": self.transient},
                             self.scene.replace(gamma=g, seed=s), n)
        return runs.plan(study_point, self.samples_per_cycle,
                         requires=pre.plan(condition_point, CONDITIONING_SAMPLES),
                         requires_table="conditioning.parquet")

    settings = ("cycles", "precondition", "transient", "codes", "samples_per_cycle", "threshold",
                "max_gap_samples", "contacts")


class CrossCheckResult(StudyResult):
    """The cross-check: ``table`` (one row per run: the contacts, then one per
    code, Gamma and bed), :meth:`summary`, :meth:`plot`."""

    kind = "lammps_crosscheck"

    def _flights(self) -> pd.DataFrame:
        t = self.table
        t = t[t["part"] == "flights"] if "part" in t else t
        if "error" in t and t["error"].notna().any():
            bad = t[t["error"].notna()]
            raise ValueError(f"{len(bad)} run(s) of this cross-check failed; the first "
                             f"({bad['code'].iloc[0]}, Gamma {bad['gamma'].iloc[0]}, seed "
                             f"{bad['seed'].iloc[0]}): {bad['error'].iloc[0]}")
        return t

    def contacts(self) -> dict | None:
        """The single-contact checks (restitution, bed at rest, tangential spring)."""
        t = self.table
        rows = t[t["part"] == "contacts"] if "part" in t else t.iloc[:0]
        if rows.empty:
            return None
        return json.loads(rows["contacts"].iloc[0])

    def summary(self) -> dict:
        """Per Gamma (key ``f"{gamma:g}"``) and code: each bed's flight statistics,
        the mean and standard error over beds of the mean flight (period 1) or
        of the long and short flights (period 2), and for each dem code its
        difference from LAMMPS paired bed by bed; the inelastic ball's flights
        beside them. The single contacts under ``restitution``, ``rest`` and
        ``tangential_spring``."""
        import bounceball as bb
        f = self._flights()
        out: dict = {}
        c = self.contacts()
        if c is not None:
            out.update({k: c[k] for k in ("restitution", "rest", "tangential_spring")})
        codes = [x for x in CODES if x in set(f["code"])]
        flights: dict = {}
        for g in sorted(set(f["gamma"])):
            keys = ("long", "short") if attractor_period(g) >= 2 else ("mean",)
            per = {}
            for code in codes:
                rows = f[(f["code"] == code) & (f["gamma"] == g)].sort_values("seed")
                per[code] = [_bed_record(r) for r in rows.to_dict(orient="records")]
            gres: dict = {code: {"per_seed": per[code],
                                 **{k: _cc.combine([s.get(k, np.nan) for s in per[code]])
                                    for k in keys}} for code in codes}
            if "lammps" in per:
                for code in ("dem_verlet", "dem_leapfrog"):
                    if code in per:
                        gres[f"{code}_minus_lammps"] = {
                            k: _cc.paired([s.get(k, np.nan) for s in per[code]],
                                          [s.get(k, np.nan) for s in per["lammps"]])
                            for k in keys}
            gres["inelastic_ball"] = list(map(float, bb.flight_times(g, 0.0).flight_times))
            flights[f"{g:g}"] = gres
        out["flights"] = flights
        return out

    def plot(self, ax=None):
        """Flight times against Gamma for every code, with the inelastic ball's
        (:func:`dem.plot.plot_crosscheck_flights`)."""
        from ..plot import plot_crosscheck_flights
        return plot_crosscheck_flights(self.summary(), ax)


_BED_KEYS = ("n_flights", "mean", "long", "short", "long_sem", "short_sem", "alternation",
             "long_halves", "sem", "halves", "seed", "seconds", "particle_steps_per_second",
             "preconditioned_by")


def _bed_record(row: dict) -> dict:
    """One bed's statistics as the committed JSON keeps them (the keys of its period)."""
    out = {}
    for k in _BED_KEYS:
        v = row.get(k)
        if v is None or (isinstance(v, float) and math.isnan(v) and k not in ("mean", "sem")):
            continue
        if k in ("halves", "long_halves") and isinstance(v, str):
            v = json.loads(v)
        out[k] = int(v) if k in ("n_flights", "seed") else v
    return out


LammpsCrossCheck.result = CrossCheckResult


# ---------------------------------------------------------------- the Gamma = 4.5 case
COMPACTION_CODES = ("lammps", "dem_verlet", "lammps_tdamp")


def compaction_point(scene: str, code: str, gamma: float, seed: int, cycles: float,
                     samples_per_cycle: int, settled: str, series: str | None = None) -> dict:
    """A run of ``code`` from the settled bed ``seed``: the floor force every
    sample (``series``) and the bed's coordination once a cycle at phase 0
    (:func:`dem.analysis.crosscheck.coordination`). ``lammps_tdamp`` is LAMMPS
    with the tangential dashpot k_s dt / 2 that dem's spring increment implied
    before the mid-step fix (2026-12-15)."""
    import xarray as xr
    L = _lammps()
    st = settled_bed(scene, seed, samples_per_cycle, settled)
    sc = _vibrated(scene, gamma)
    t0 = time.perf_counter()
    z: list = []
    if code.startswith("lammps"):
        per_cycle = L.chunking(sc, samples_per_cycle)[0] * samples_per_cycle
        deck = L.write_deck(sc, pathlib.Path(series or settled).with_suffix(".deck"),
                            cycles=cycles, state=st, samples_per_cycle=samples_per_cycle,
                            dump_every=per_cycle, write_final=False)
        if code == "lammps_tdamp":
            c = sc.contacts()
            txt = deck.input.read_text()
            for ks, nu in ((c["ks_pp"], c["nu_pp"]), (c["ks_pw"], c["nu_pw"])):
                old = f"linear_history {ks!r} 0.0 "
                if old not in txt:
                    raise RuntimeError(f"the deck has no tangential term {old!r} to damp")
                txt = txt.replace(old, f"linear_history {ks!r} {ks * deck.dt / 2 / nu!r} ")
            deck.input.write_text(txt)
        r = L.run(deck)
        for step, g in r.dump.groupby("step"):
            if step > 0:
                z.append(_cc.coordination(g[["x", "y"]].to_numpy(), g["diameter"].to_numpy()))
        probes, weight = r.probes, deck.weight
    else:
        sim = st.to_simulation(sc, samples_per_cycle)
        per_cycle = sim.steps_per_sample * samples_per_cycle

        def observe(s):
            if s.step_count % per_cycle == 0:
                z.append(_cc.coordination(s.positions, 2 * s.radii))
        res = sim.run(cycles, progress=False, observers=[observe])
        probes, weight = res.probes, float(sim.masses.sum() * sc.gravity)
    if series is not None:
        xr.Dataset({"floor_normal": ("time", probes["floor_normal"].to_numpy())},
                   coords={"time": probes["time"].to_numpy()},
                   attrs={"weight": weight, "code": code, "gamma": gamma, "seed": seed}
                   ).to_netcdf(series)
    f = _cc.merged_flights(probes["time"], probes["floor_normal"], weight, sc.frequency)
    return {"coordination": json.dumps(z), "weight": weight,
            "flights": json.dumps(f[["cycle", "flight_time"]].values.tolist()),
            "seconds": time.perf_counter() - t0}


class CompactionCrossCheck(_InFiles):
    """Issue 8's Gamma = 4.5 gap between the codes: the long flight of period
    doubling against the bed's compaction, from settled beds, per block of
    ``block_cycles`` cycles, in LAMMPS, dem and LAMMPS with dem's former implicit
    tangential dashpot; one straight line long flight (coordination) through
    every block of every run, and each run's residual from it."""

    kind = "lammps_compaction"

    def __init__(self, scene: Scene, *, gammas=(4.5,), seeds=(0, 1), cycles: float = 120,
                 codes=COMPACTION_CODES, samples_per_cycle: int = 980,
                 block_cycles: int = 10, split: float = 0.7, late=(40, 80)):
        self._check_sweep(scene, gammas, seeds)
        self.cycles = check_real("cycles", cycles, low=0.0, low_open=True, high=1e5)
        if isinstance(codes, str) or not codes or not set(codes) <= set(COMPACTION_CODES):
            raise ValueError(f"codes must be a non-empty sequence of "
                             f"{', '.join(COMPACTION_CODES)}, got {codes!r}")
        self.codes = [c for c in COMPACTION_CODES if c in set(codes)]
        self.samples_per_cycle = check_int("samples_per_cycle", samples_per_cycle, 20)
        self.block_cycles = check_int("block_cycles", block_cycles, 1)
        if self.block_cycles > self.cycles:
            raise ValueError(f"block_cycles must be at most cycles = {self.cycles:g}, got "
                             f"{self.block_cycles}")
        self.split = check_real("split", split, low=0.0, low_open=True, high=2.0)
        if isinstance(late, (str, bytes)) or len(late) != 2:
            raise ValueError(f"late must be two cycles (start, stop), got {late!r}")
        a, b = (check_real("late", x, low=0.0, high=self.cycles) for x in late)
        if b <= a:
            raise ValueError(f"late must be (start, stop) with start < stop, got {late!r}")
        self.late = [a, b]

    def plan(self, store=None) -> Plan:
        runs, text = Runs(store), self.scene.to_toml()
        for g, s in self.grid(self.gammas, self.seeds):
            settled = settled_path(runs.where, text, s, self.samples_per_cycle)
            for c in self.codes:
                runs.add({"scene": text, "code": c, "gamma": g, "seed": s, "cycles": self.cycles,
                          "samples_per_cycle": self.samples_per_cycle, "settled": settled},
                         self.scene.replace(gamma=g, seed=s), self.cycles)
        return runs.plan(compaction_point, self.samples_per_cycle)

    settings = ("cycles", "codes", "samples_per_cycle", "block_cycles", "split", "late")


class CompactionResult(StudyResult):
    """The compaction runs: ``table`` (one row per run), :meth:`summary`, :meth:`plot`."""

    kind = "lammps_compaction"

    def summary(self) -> dict:
        """Per run its blocks (mean coordination, long and short flight), the long
        flight and coordination over the ``late`` window, and its residual from
        one straight line long flight (coordination) fitted to every block."""
        t = self.table
        if "error" in t and t["error"].notna().any():
            raise ValueError(f"a run of this study failed: {t['error'].dropna().iloc[0]}")
        p = self.params
        bc, split = int(p.get("block_cycles", 10)), float(p.get("split", 0.7))
        a, b = p.get("late", [40, 80])
        cycles = float(p.get("cycles", 120))
        out: dict = {"gamma": float(t["gamma"].iloc[0]) if len(t) else None,
                     "cycles": cycles, "seeds": sorted({int(s) for s in t["seed"]}),
                     "block_cycles": bc, "runs": []}
        for row in t.sort_values(["seed"], kind="stable").to_dict(orient="records"):
            fl = np.array(json.loads(row["flights"]), dtype=float).reshape(-1, 2)
            cyc, ft = fl[:, 0], fl[:, 1]
            z = np.array(json.loads(row["coordination"]))
            blocks = []
            for k in range(int(cycles // bc)):
                inb = (cyc >= bc * k) & (cyc < bc * k + bc)
                blocks.append({"cycle": bc * k + bc / 2 if bc % 2 else bc * k + bc // 2,
                               "coordination": float(z[bc * k:bc * k + bc].mean()),
                               "long_flight": _mean(ft[inb & (ft > split)]),
                               "short_flight": _mean(ft[inb & (ft <= split)])})
            late = (cyc >= a) & (cyc < b)
            out["runs"].append({"code": row["code"], "seed": int(row["seed"]), "blocks": blocks,
                                "long_late": _mean(ft[late & (ft > split)]),
                                "coordination_late": float(z[int(a):int(b)].mean())
                                if z.size >= b else float("nan"),
                                "seconds": float(row["seconds"])})
        pts = np.array([(bl["coordination"], bl["long_flight"]) for r in out["runs"]
                        for bl in r["blocks"] if np.isfinite(bl["long_flight"])])
        if len(pts) < 2:
            raise ValueError("fewer than two blocks with long flights: nothing to fit")
        coef = np.polyfit(pts[:, 0], pts[:, 1], 1)
        out["fit_long_vs_coordination"] = {"slope": float(coef[0]), "intercept": float(coef[1])}
        for r in out["runs"]:
            res = [bl["long_flight"] - np.polyval(coef, bl["coordination"]) for bl in r["blocks"]
                   if np.isfinite(bl["long_flight"])]
            r["fit_residual_mean"] = float(np.mean(res))
            r["fit_residual_rms"] = float(np.sqrt(np.mean(np.square(res))))
        return out

    def plot(self, ax=None):
        """The long flight against the coordination (the right panel of
        :func:`dem.plot.plot_compaction`; both panels when ``ax`` is None)."""
        from ..plot import plot_compaction
        if ax is None:
            return plot_compaction(self.summary())[1]
        import matplotlib.pyplot as plt
        spare = plt.figure()
        try:
            return plot_compaction(self.summary(), [spare.add_subplot(), ax])[1]
        finally:
            plt.close(spare)


def _mean(v: np.ndarray) -> float:
    return float(v.mean()) if v.size else float("nan")


CompactionCrossCheck.result = CompactionResult
