"""Flight times of a bed against the bouncing-ball map (thesis ch. 3.2, 4.3-4.4,
7.2, fig 7.4): the DEM's flights at each Gamma and seed beside the flight times
of the ball's attractor::

    study = dem.studies.FlightsAgainstMap(scene, gammas=[2.0, 3.0, 4.0], seeds=(0, 1, 2))
    print(study.estimate())
    result = study.run(store="runs/flights", workers=2)
    result.summary()            # per Gamma: DEM flights, their spread, the map's, the difference
    result.plot()

Each run is :func:`dem.compare`'s (one (Gamma, seed) point: the flights from the
floor force after ``transient`` cycles, their kind of motion, mean and median);
the summary is :func:`dem.analysis.compare.summarize` over the stored runs, so a
study with a store is the resumable form of :func:`dem.compare`.
"""
from __future__ import annotations

import pandas as pd

from bounceball.validation import check_int, check_real, check_restitution

from ..analysis.compare import SHIFT_QUANTITIES, Comparison, _flight_point, summarize, sweep_shift
from ..analysis.measure import flight_thresholds
from ..scene import Scene
from .base import Plan, Runs, Study, StudyResult

__all__ = ["FlightsAgainstMap", "FlightsResult"]


class FlightsAgainstMap(Study):
    """The plan: ``scene`` at every Gamma of ``gammas`` and seed of ``seeds``,
    ``cycles`` cycles each (flights counted after ``transient``), beside the map's
    ball of restitution ``restitution`` (0: the inelastic ball of ch. 7.2)."""

    kind = "flights"

    def __init__(self, scene: Scene, *, gammas, seeds=(0, 1, 2), cycles: float = 20,
                 transient: float = 6, samples_per_cycle: int = 200, restitution: float = 0.0,
                 threshold: float = 0.02, min_flight: float = 0.05):
        self._check_sweep(scene, gammas, seeds)
        self.cycles = check_real("cycles", cycles, low=0.0, low_open=True, high=1e6)
        self.transient = check_real("transient", transient, low=0.0, high=self.cycles,
                                    high_open=True)
        self.samples_per_cycle = check_int("samples_per_cycle", samples_per_cycle, 1)
        self.restitution = check_restitution(restitution)
        self.threshold = check_real("threshold", threshold, low=0.0, high=1.0, low_open=True,
                                    high_open=True)
        self.min_flight = check_real("min_flight", min_flight, low=0.0, high=1e3)

    settings = ("cycles", "transient", "samples_per_cycle", "restitution", "threshold",
                "min_flight")

    def plan(self, store=None) -> Plan:
        """The runs (the points of :func:`dem.compare`; no series files)."""
        runs, text = Runs(store), self.scene.to_toml()
        for g, s in self.grid(self.gammas, self.seeds):
            runs.add({"scene": text, "gamma": g, "seed": s, "cycles": self.cycles,
                      "transient_cycles": self.transient,
                      "samples_per_cycle": self.samples_per_cycle,
                      "threshold": self.threshold, "min_flight": self.min_flight},
                     self.scene.replace(gamma=g, seed=s), self.cycles, file=None)
        return runs.plan(_flight_point, self.samples_per_cycle)


class FlightsResult(StudyResult):
    """Flights against the map: ``table`` (one row per run, as
    :attr:`dem.Comparison.flights`), :meth:`comparison`, :meth:`summary`, :meth:`plot`."""

    kind = "flights"

    def comparison(self) -> Comparison:
        """The :class:`dem.Comparison` of the stored runs (per-Gamma summary)."""
        t = self.table
        if "error" in t and t["error"].notna().all():
            raise ValueError(f"every run of this study failed; the first: {t['error'].iloc[0]}")
        e = float(self.params.get("restitution", 0.0))
        return Comparison(summary=summarize(t, self.params.get("gammas"), restitution=e),
                          flights=t, restitution=e)

    def summary(self) -> dict:
        """Per Gamma: the DEM's kind of motion, mean and median flight and their
        spread, the distinct flight times with their seed spread, the map's, and
        the differences (:func:`dem.analysis.compare.summarize`), as records."""
        s = self.comparison().summary
        return {"restitution": float(self.params.get("restitution", 0.0)),
                "runs": int(len(self.table)),
                "failed": int(self.table["error"].notna().sum()) if "error" in self.table else 0,
                "by_gamma": pd.DataFrame(s).astype(object).where(pd.notna(s), None)
                .to_dict(orient="records")}

    def shift_from(self, before: "FlightsResult", *, alpha: float = 0.05) -> dict:
        """What moved from ``before`` (the same plan run by another version of
        the engine) to this result: :func:`dem.analysis.compare.sweep_shift`'s
        table, how many of its tests have Welch's p below ``alpha`` against
        how many chance alone gives, the Gammas whose kind of motion changed,
        and the bed's Gamma'_1 and Gamma*_1 (:func:`flight_thresholds`) on
        each side.

        Returns
        -------
        dict with ``table`` (DataFrame), ``tests``, ``below_alpha``,
        ``expected_by_chance``, ``by_quantity`` (tests and moves per quantity),
        ``kind_changed`` (list of Gamma), ``thresholds`` (``before``, ``after``).
        """
        if not isinstance(before, FlightsResult):
            raise TypeError(f"before must be a FlightsResult, got {type(before).__name__}")
        t = sweep_shift(before.comparison(), self.comparison(), alpha=alpha)
        by_q: dict[str, dict] = {}
        tests = below = 0
        for q in SHIFT_QUANTITIES:
            p = t[f"{q}_p"].dropna()
            by_q[q] = {"tests": int(len(p)), "below_alpha": int((p < alpha).sum()),
                       "gammas": [float(g) for g in t.gamma[t[f"{q}_p"] < alpha]]}
            tests, below = tests + by_q[q]["tests"], below + by_q[q]["below_alpha"]

        def thresholds(r):
            c = r.comparison()
            d = flight_thresholds(c.summary, c.flights)
            return {"gamma_prime": d["gamma_prime"], "gamma_star": d["gamma_star"]}
        return {"table": t, "alpha": float(alpha), "tests": tests, "below_alpha": below,
                "expected_by_chance": float(alpha) * tests, "by_quantity": by_q,
                "kind_changed": [float(g) for g in t.gamma[t.kind_before != t.kind_after]],
                "thresholds": {"before": thresholds(before), "after": thresholds(self)}}

    def plot(self, ax=None):
        """DEM flight times beside the map's (:func:`dem.plot.plot_comparison`)."""
        from ..plot import plot_comparison
        return plot_comparison(self.comparison(), ax,
                               restitution=float(self.params.get("restitution", 0.0)))


FlightsAgainstMap.result = FlightsResult
