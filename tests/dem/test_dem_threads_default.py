"""The threads default and the load fallback (issue 28, item 5):
``Simulation(threads=None)`` is one chunk below ``THREADS_PAY_FROM``
particles and numba's thread count above, from the bed size alone; each step
runs its chunks on fewer OS threads when other processes keep the cores busy
(``os_threads``), which changes the speed, never the bits. The speed itself
is measured in ``figures/bench_dem.py`` (its ``loaded`` case), not here."""
import numba
import numpy as np
import pytest

import dem
import dem.simulation as S


def test_default_threads_depends_on_the_bed_size_only():
    assert S.default_threads(1) == 1
    assert S.default_threads(S.THREADS_PAY_FROM - 1) == 1
    assert S.default_threads(S.THREADS_PAY_FROM) == numba.get_num_threads()
    small = dem.Simulation(dem.Scene.preset("table_2_3", n_particles=100, width=0.02,
                                            settle_time=0.0))
    assert small.threads == 1
    assert dem.Simulation(dem.Scene.preset("table_3_1")).threads == 1    # 2000 discs
    base = dem.Scene.preset("table_3_1", settle_time=0.0)
    big = dem.Simulation(base.replace(n_particles=2 * base.n_particles, width=2 * base.width))
    assert big.scene.n_particles >= S.THREADS_PAY_FROM
    assert big.threads == numba.get_num_threads()
    assert dem.Simulation(small.scene, threads=3).threads == 3     # explicit: as given


def test_os_threads_falls_back_when_cores_are_busy(monkeypatch):
    pool = numba.config.NUMBA_NUM_THREADS
    monkeypatch.setattr(S, "busy_elsewhere", lambda: 0)
    assert S.os_threads(1) == 1
    assert S.os_threads(2) == min(2, pool, len(S.os.sched_getaffinity(0)))
    monkeypatch.setattr(S, "busy_elsewhere", lambda: 10 ** 6)
    assert S.os_threads(2) == 1 and S.os_threads(8) == 1
    monkeypatch.setattr(S, "ADAPT_TO_LOAD", False)
    assert S.os_threads(2) == min(2, pool)


def test_busy_elsewhere_is_a_cached_count(monkeypatch):
    monkeypatch.setattr(S, "_probe_cache", {"t": -float("inf"), "looks": []})
    n = S.busy_elsewhere()
    assert isinstance(n, int) and n >= 0
    stamp = S._probe_cache["t"]
    assert S.busy_elsewhere() == n and S._probe_cache["t"] == stamp   # within the second
    monkeypatch.setattr(S, "_probe_cache", {"t": -float("inf"), "looks": [0, 5, 7]})
    S._probe_cache["t"] = S.time.monotonic()
    assert S.busy_elsewhere() == 5                                    # median of 3 looks


@pytest.mark.parametrize("integrator", ["leapfrog", "verlet"])
def test_fallback_changes_speed_not_bits(monkeypatch, integrator):
    """Two chunks on one OS thread (busy machine) or on two (idle): the same bits."""
    sc = dem.Scene.preset("table_2_3", n_particles=300, width=0.02, settle_time=0.02,
                          integrator=integrator)
    out = []
    for busy in (0, 10 ** 6):
        monkeypatch.setattr(S, "busy_elsewhere", lambda busy=busy: busy)
        sim = dem.Simulation(sc, samples_per_cycle=10, threads=2)
        sim.run(0.2, progress=False)
        out.append((sim.positions.copy(), sim.velocities.copy(), sim.spins.copy()))
    for a, b in zip(*out):
        assert np.array_equal(a, b)
