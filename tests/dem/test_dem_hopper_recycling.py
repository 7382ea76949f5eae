"""Particles are conserved by the hopper's recycling in a real DEM run (issue
11: "no particle lost or duplicated over 10^4 exits").

A :class:`Ledger` watches a :class:`dem.hopper.Discharge` counter from both
sides (an observer just before it and one just after it, at every sample)
and checks the whole bed each time: the particle count never changes; the
particles counted at a sample are exactly those found more than W_e below
the exit, each counted once; exactly they were moved (every other particle
bitwise untouched), by exactly one ``relocate`` call each; each lands above
the exit plane, inside the wedge, at rest, overlapping nobody (no particle
duplicated onto another); nobody is left more than W_e below the exit, and
nobody has leaked through a wall; in draining mode no particle is both
parked and in the run. The exit table agrees with the counts at the end.

The bed is the cheapest that discharges fast: W_e = 8 d and 60 particles
(the bed is thin, so columns empty and recycled particles land in the open
exit on top of falling ones: the case that once overlapped them), springs
for a 7 % overlap (dt 7x Table 8.1's; the bookkeeping, not the physics, is
tested). The default test counts hundreds of exits, the slow one >= 10^4.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import dem
from dem import hopper as H


def fast_scene(**kw):
    base = dict(n_particles=60, width=8e-3, overlap=0.07, settle_time=0.08, gamma=2.0)
    base.update(kw)
    return dem.Scene.preset("table_8_1", **base)


class Ledger:
    """Checks the bed around a Discharge counter at every sample (see the module)."""

    def __init__(self, sim: dem.Simulation, counter: H.Discharge):
        self.counter = counter
        self.sc = sim.scene
        self.n = sim.scene.n_particles
        self.samples = 0
        self.relocated = 0             # particles moved through sim.relocate
        self.max_new_overlap = 0.0     # of a re-placed particle with any other [radii]
        self.max_wall_penetration = 0.0
        self._relocate = sim.relocate
        sim.relocate = self._counting_relocate       # the counter's only way to move particles

    def _counting_relocate(self, idx, *args, **kw):
        self.relocated += len(idx)
        return self._relocate(idx, *args, **kw)

    def _y(self, sim):
        return sim.positions[:, 1] - sim.base_offset[1]

    def before(self, sim):
        assert sim.positions.shape == (self.n, 2)
        self.pos0 = np.array(sim.positions)
        self.vel0 = np.array(sim.velocities)
        self.y0 = self._y(sim)
        c = self.counter
        self.count0 = c.exit_count.copy() if c.exit_count.size else np.zeros(self.n, np.int64)
        self.parked0 = c._parked.copy() if c._parked.size else np.zeros(self.n, bool)
        self.relocated0 = self.relocated

    def after(self, sim):
        c, sc = self.counter, self.sc
        self.samples += 1
        pos, vel, r = sim.positions, sim.velocities, sim.radii
        assert pos.shape == (self.n, 2) and np.all(np.isfinite(pos)) and np.all(np.isfinite(vel))
        due = np.flatnonzero((self.y0 < -sc.width) & ~self.parked0)
        step = c.exit_count - self.count0
        assert set(np.unique(step)) <= {0, 1}                       # counted at most once
        assert np.array_equal(np.flatnonzero(step), due)            # exactly the due ones
        moved = np.flatnonzero(np.any(pos != self.pos0, axis=1) | np.any(vel != self.vel0, axis=1))
        parked = c._parked
        if c.recycle:
            assert np.array_equal(moved, due)                       # nobody else touched
            assert self.relocated - self.relocated0 == due.size     # one relocation each
            assert not parked.any()
        else:
            # parking: the newly parked and the parked held in place (re-relocated each sample)
            assert np.all(np.isin(moved, np.flatnonzero(parked)))
            assert np.array_equal(np.flatnonzero(parked & ~self.parked0), due)
            assert self.relocated - self.relocated0 == int(parked.sum())
        y = self._y(sim)
        live = ~parked
        assert not np.any(y[live] < -sc.width)                      # nobody left below
        if parked.any():                                            # parked: out of the run,
            assert np.all(y[parked] < -2.0 * sc.width)              # far below every live one
            assert np.all(vel[parked] == 0.0)
        if c.recycle and due.size:
            p = pos - sim.base_offset
            assert np.all(y[due] > 0.0) and np.all(vel[due] == 0.0)
            for i in due:                                           # nobody duplicated onto
                d = np.hypot(p[:, 0] - p[i, 0], p[:, 1] - p[i, 1]) - (r + r[i])
                d[i] = np.inf
                d[parked] = np.inf
                self.max_new_overlap = max(self.max_new_overlap, float(-d.min() / r[i]))
        # inside the wedge: above the exit plane no centre beyond a wall (a leak)
        p = pos - sim.base_offset
        th = math.radians(sc.hopper_angle_deg)
        above = live & (y > 0.0)
        beyond = (np.abs(p[above, 0] - H.exit_centre(sc)) - 0.5 * sc.width
                  - y[above] * math.tan(th)) * math.cos(th)        # > 0: centre past the wall
        pen = (beyond + r[above]) / r[above]                         # wall penetration [radii]
        if pen.size:
            self.max_wall_penetration = max(self.max_wall_penetration, float(pen.max()))
        assert np.all(beyond < 0.0)
        inv = c._inv[-1]
        assert inv[1] + inv[2] + inv[3] == self.n and inv[3] == int(parked.sum())


def run_ledger(sc, cycles, recycle=True):
    bed = H.pour(sc, threads=1)
    sim = H.fill_hopper(sc, bed=bed, threads=1)
    counter = H.Discharge(recycle=recycle, seed=11)
    ledger = Ledger(sim, counter)
    res = sim.run(cycles, progress=False, observers=[ledger.before, counter, ledger.after])
    ex = counter.exits
    # the exit table against the per-particle counts and the relocations
    assert len(ex) == int(counter.exit_count.sum())
    counts = np.bincount(ex["particle"].to_numpy(), minlength=sc.n_particles)
    np.testing.assert_array_equal(counts, counter.exit_count)
    if recycle:
        assert ledger.relocated == len(ex)
    for _, grp in ex.groupby("particle"):                  # one particle's exits in order
        assert np.all(np.diff(grp["time"].to_numpy()) > 0)
    assert np.all(ex["time"] <= ex["sample_time"])
    assert ledger.samples == len(counter.inventory) == len(res.probes)
    assert ledger.max_new_overlap <= 0.0                    # re-placed clear of everybody
    # pending crossings (crossed, not yet counted): live particles falling through the exit
    pend = counter.pending(sim)
    y = sim.positions[:, 1] - sim.base_offset[1]
    i = pend["particle"].to_numpy()
    assert np.all((y[i] < 0.0) & (y[i] >= -sc.width)) and not counter._parked[i].any()
    assert np.all(pend["time"] <= sim.time)
    assert not res.flags
    return ex, counter, ledger, res


@pytest.mark.parametrize("gamma", [0.0, 2.0])
def test_recycling_conserves_particles_over_hundreds_of_real_exits(gamma):
    sc = fast_scene(gamma=gamma)
    ex, counter, ledger, _ = run_ledger(sc, cycles=20)
    assert len(ex) >= 500
    assert ledger.samples == 400
    assert ledger.max_wall_penetration < 0.5


def test_draining_parks_each_particle_once_out_of_the_run():
    sc = fast_scene()
    ex, counter, ledger, _ = run_ledger(sc, cycles=6, recycle=False)
    inv = counter.inventory
    assert inv["parked"].iloc[-1] == len(ex) > 40
    assert np.all(np.diff(inv["parked"].to_numpy()) >= 0)      # parked stay parked
    assert counter.exit_count.max() == 1                         # never counted twice


@pytest.mark.slow
def test_recycling_conserves_particles_over_ten_thousand_real_exits():
    sc = fast_scene()
    ex, counter, ledger, res = run_ledger(sc, cycles=420)
    assert len(ex) >= 10_000
    assert ledger.max_wall_penetration < 0.5
    print(f"{len(ex)} exits in {res.seconds:.0f} s, {ledger.samples} samples checked; "
          f"max wall penetration {ledger.max_wall_penetration:.3f} r")
