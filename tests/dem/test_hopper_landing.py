"""Fig 8.5's landing order (dem.hopper.landing_order, landing_summary,
dem.plot.plot_landing_order): a synthetic table with known leads, and one
short run of the closed Table 8.2 hopper checked for consistency."""
from __future__ import annotations

import math

import matplotlib
import numpy as np
import pandas as pd
import pytest

import dem
from dem.studies.hopper import with_constants

matplotlib.use("Agg")


def landing_table(leads_by_seed: dict, resolution: float = 0.001) -> pd.DataFrame:
    """Rows in landing_order's layout: the walls land at 0.80 (left) and
    0.81 (right), the exit at 0.80 + lead."""
    rows = []
    for seed, leads in leads_by_seed.items():
        for c, lead in enumerate(leads):
            rows.append({"seed": seed, "cycle": 10 + c, "land_left": 0.80, "land_right": 0.81,
                         "land_exit": 0.80 + lead, "touch_left": 0.79, "touch_right": 0.80,
                         "touch_exit": 0.80 + lead - 0.001, "airborne": True, "lead": lead})
    t = pd.DataFrame(rows)
    t.attrs.update(base_wall="exit", inclined_walls=["left", "right"], resolution=resolution,
                   level=0.5)
    return t


def test_summary_gives_the_mean_lead_its_error_and_the_order_counts():
    t = landing_table({0: [0.02, 0.04, 0.0], 1: [0.01, 0.03, -0.01]})
    s = dem.hopper.landing_summary(t)
    x = np.array([0.02, 0.04, 0.0, 0.01, 0.03, -0.01])
    assert s["land"]["lead"] == pytest.approx(x.mean())
    se = x.std(ddof=1) / math.sqrt(6)
    seed_se = np.std([0.02, 0.01], ddof=1) / math.sqrt(2)
    assert s["land"]["lead_err"] == pytest.approx(max(se, seed_se))
    assert s["land"]["per_seed"] == pytest.approx({0: 0.02, 1: 0.01})
    assert (s["land"]["walls_first"], s["land"]["base_first"], s["land"]["together"]) == (4, 1, 1)
    # first discs: the exit's first disc minus the left wall's first disc
    assert s["touch"]["lead"] == pytest.approx(x.mean() + 0.01 - 0.001)
    assert s["cycles"] == s["airborne_cycles"] == 6 and s["seeds"] == [0, 1]
    # by 0.80 the left wall's first disc (0.79) has come; the exit's at 0.80 + lead - 0.001
    at = dem.hopper.landing_summary(t, at_phase=0.80)["at_phase"]
    assert (at["walls_only"], at["both"], at["base_only"], at["none"]) == (4, 2, 0, 0)


def test_summary_orders_only_airborne_cycles_and_refuses_a_foreign_table():
    t = landing_table({0: [0.02, 0.5]})
    t.loc[1, "airborne"] = False
    s = dem.hopper.landing_summary(t)
    assert s["airborne_cycles"] == 1 and s["land"]["lead"] == pytest.approx(0.02)
    with pytest.raises(TypeError, match="order"):
        dem.hopper.landing_summary(t.to_dict())
    with pytest.raises(ValueError, match="attrs"):
        dem.hopper.landing_summary(pd.DataFrame(t))
    with pytest.raises(ValueError, match="order"):
        dem.hopper.landing_summary(t.iloc[:0])


def test_plot_draws_each_wall_and_the_thesis_phase():
    t = landing_table({0: [0.02, 0.04], 1: [0.01]})
    ax = dem.plot.plot_landing_order(t)
    assert len(ax.lines) >= 6 + 1                          # 3 walls x (lands, first disc), 0.80
    assert "+0.0233" in ax.get_title()


def test_a_short_run_of_the_closed_hopper_is_consistent():
    """Table 8.2 (closed, printed constants) after 3 cycles: in flight at 0.70,
    every wall touched before it is landed on, the lead from the landings."""
    sc = with_constants(dem.Scene.preset("table_8_2", settle_time=0.3), True)
    t = dem.hopper.landing_order(sc, cycles=3, record_cycles=1, window=(0.70, 0.95),
                                 resolution=0.005, threads=1)
    assert list(t.seed) == [int(sc.seed)] and t.attrs["base_wall"] == "exit"
    r = t.iloc[0]
    assert bool(r.airborne)
    for w in ("left", "right", "exit"):
        assert r[f"max_{w}"] > 0 and r[f"touch_{w}"] <= r[f"land_{w}"]
    assert r.lead == pytest.approx(r.land_exit - min(r.land_left, r.land_right))
    assert 0.75 < r.land_exit < 0.9                      # the bed lands near 0.8 (fig 8.5)
