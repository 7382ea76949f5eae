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

from ..analysis.compare import Comparison, _flight_point, summarize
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

    def plot(self, ax=None):
        """DEM flight times beside the map's (:func:`dem.plot.plot_comparison`)."""
        from ..plot import plot_comparison
        return plot_comparison(self.comparison(), ax,
                               restitution=float(self.params.get("restitution", 0.0)))


FlightsAgainstMap.result = FlightsResult
