"""Limits of double precision (issue 12): huge Gamma, velocities, counts and
tolerances are refused with a ValueError naming the parameter, and the bound
Gamma <= 1e6 (derived in bounceball.validation) is where the motion is still
resolved. Calls that used to crash or hang run in a watched subprocess.

The calls run through ``_catalogue.run_isolated``, the harness every
bad-input catalogue shares (a hang or crash is recorded, not suffered).
"""
import math

import numpy as np
import pytest

import bounceball as bb
from _catalogue import run_isolated
from bounceball.validation import GAMMA_MAX, MAX_FLIGHTS, TOL_MAX, VELOCITY_MAX

TWO_PI = 2 * math.pi

REPRODUCERS = [
    # (call, expected): "gamma" -> ValueError naming gamma; "ok" -> must return
    ("bb.orbit(1e20, 0.5, 10)", "gamma"),          # was: segmentation fault
    ("bb.orbit(1e9, 0.5, 10)", "gamma"),           # was: > 60 s
    ("bb.orbit(1e8, 0.0, 1)", "gamma"),            # was: 37 s
    ("bb.orbit(1e19, 0.0, 3, apex=False)", "gamma"),  # was: negative landing_cycle, 'ok'
    ("bb.orbit(1e300, 0.5, 3)", "gamma"),          # was: RuntimeError no convergence
    ("bb.bifurcation_diagram(np.linspace(1, 1e4, 200), 0.5)", "ok"),  # was: SystemError
    ("bb.orbit(1e6, 0.5, 10)", "ok"),               # at the bound
    ("bb.orbit(1e6, 0.0, 1)", "ok"),
    ("bb.orbit(1e6, 0.0, 3, apex=False)", "ok"),
    ("bb.orbit(1e4, 0.5, 10)", "ok"),               # was: RuntimeError (stall)
    ("bb.orbit(2.0, 0.5, 10**12)", "n_impacts"),   # was: MemoryError
    ("bb.orbit(2.0, 0.5, 20, tol=10.0)", "tol"),   # was: 'ok' with garbage flights
]

_PRELUDE_REPRO = f"""
import numpy as np, bounceball as bb
CALLS = {[c for c, _ in REPRODUCERS]!r}
def run(i):
    out = eval(CALLS[i])
    res = {{"type": type(out).__name__}}
    if hasattr(out, "attrs"):
        res["status_attr"] = out.attrs.get("status")
        res["rows"] = len(out)
        if "landing_cycle" in out:
            res["landing_cycles"] = [int(x) for x in out.landing_cycle]
            res["finite"] = bool(np.isfinite(out.select_dtypes("number").to_numpy()).all())
    return res
"""


@pytest.fixture(scope="module")
def reproducers():
    return run_isolated(_PRELUDE_REPRO, len(REPRODUCERS), timeout=60.0)


@pytest.mark.parametrize("k", range(len(REPRODUCERS)), ids=[c for c, _ in REPRODUCERS])
def test_huge_inputs_neither_crash_nor_hang(reproducers, k):
    call, expected = REPRODUCERS[k]
    r = reproducers[k]
    assert r["status"] in ("returned", "raised"), f"{call}: {r}"
    assert r["seconds"] < 20.0, f"{call} took {r['seconds']:.1f} s"
    if expected == "ok":
        assert r["status"] == "returned", f"{call}: {r}"
        if "landing_cycles" in r:
            cyc = r["landing_cycles"]
            assert r["status_attr"] == "ok" and r["finite"]
            assert all(c >= 0 for c in cyc) and cyc == sorted(cyc)
    else:
        assert r["status"] == "raised" and r["type"] == "ValueError", f"{call}: {r}"
        assert expected in r["message"]


def test_harness_reports_hangs_and_crashes():
    """The harness itself: a call that never returns is a 'hang', one that
    kills the process a 'crash', and the calls after them still run."""
    prelude = ("import os, signal, time\n"
               "def run(i):\n"
               "    if i == 1: time.sleep(60)\n"
               "    if i == 2: os.kill(os.getpid(), signal.SIGSEGV)\n"
               "    return {'value': i}\n")
    out = run_isolated(prelude, 4, timeout=1.0, startup=60.0)
    assert [r["status"] for r in out] == ["returned", "hang", "crash", "returned"]
    assert out[2]["returncode"] == -11 and out[3]["value"] == 3


def test_the_gamma_bound_is_where_the_landing_phase_is_still_resolved():
    """The derivation in bounceball.validation: the landing phase is within a
    few units of the spacing of tau ~ 2 V (eps Gamma scale) of the 50-digit
    root, so at Gamma = 1e6 with take-off velocities up to 3 Gamma it is
    resolved to 1e-9 rad; the error grows linearly with Gamma (1e3 too)."""
    import mpmath as mp
    from bounceball.flight import first_landing
    rng = np.random.default_rng(3)
    for gamma in (1e3, GAMMA_MAX):
        worst = 0.0
        for _ in range(12):
            theta0 = rng.uniform(0, TWO_PI)
            u = rng.uniform(0.5, 2.0) * gamma
            tau, w, steps = first_landing(theta0, u, gamma, 1e-13)
            assert 0 < steps < 100
            with mp.workdps(50):
                th, uu, gg = mp.mpf(theta0), mp.mpf(u), mp.mpf(gamma)
                def f(t):
                    return uu * t - t * t / 2 - gg * (  # noqa: B023 (called within this iteration)
                        mp.sin(th + t) - mp.sin(th) - t * mp.cos(th))  # noqa: B023 (called within this iteration)
                root = mp.findroot(f, mp.mpf(tau), verify=False)
                assert abs(f(root)) <= 1e-6 * np.spacing(tau) * abs(w)
                err = abs(float(root) - tau)
            assert err <= 4 * np.spacing(tau) + 1e-13, (gamma, tau, err)
            worst = max(worst, err)
        assert worst <= 1e-15 * gamma + 1e-13, (gamma, worst)
    # at the bound the landing cycles of a long run stay exact integers
    df = bb.orbit(GAMMA_MAX, 0.9, 200, apex=False)
    assert df.attrs["status"] == "ok"
    assert (np.diff(df.landing_cycle) >= 0).all() and (df.landing_cycle > 0).all()


@pytest.mark.parametrize("call, name", [
    (lambda: bb.orbit(GAMMA_MAX * 1.01, 0.5, 3), "gamma"),
    (lambda: bb.orbit(2.0, 0.5, 3, 0.0, VELOCITY_MAX * 1.01), "velocity0"),
    (lambda: bb.orbit(2.0, 0.5, 3, 2e6), "phase0"),
    (lambda: bb.orbit(2.0, 0.5, MAX_FLIGHTS + 1), "n_impacts"),
    (lambda: bb.orbit(2.0, 0.5, 3, tol=TOL_MAX * 2), "tol"),
    (lambda: bb.orbit(2.0, 0.5, 3, chatter_tol=1.0), "chatter_tol"),
    (lambda: bb.flight_times(2e6, 0.5), "gamma"),
    (lambda: bb.bifurcation_diagram([1.0, 2e6], 0.5), "gammas"),
    (lambda: bb.fixed_points(2e6, 0.5), "gamma"),
    (lambda: bb.thresholds(0.5, m=10**6), "m"),
    (lambda: bb.gamma_star(10**6), "m"),
    (lambda: bb.lyapunov_exponent(2.0, 0.5, n_record=10**8), "n_record"),
    (lambda: bb.trajectory(2.0, 0.5, 1e7), "points_per_cycle"),
    (lambda: bb.two_ball(2.0, transient_cycles=10**9), "transient_cycles"),
])
def test_beyond_the_bounds_is_a_value_error_naming_the_parameter(call, name):
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        call()


def test_bound_values_themselves_work():
    assert bb.orbit(GAMMA_MAX, 0.5, 3).attrs["status"] == "ok"
    assert bb.orbit(2.0, 0.5, 3, 0.0, VELOCITY_MAX).attrs["status"] == "ok"
    assert bb.orbit(2.0, 0.5, 3, tol=TOL_MAX).attrs["status"] == "ok"
    # a tolerance far below the spacing of doubles still ends (stopping rule on s)
    df = bb.orbit(3.0, 1.0, 2000, tol=1e-300)
    assert df.attrs["status"] == "ok" and (df.solver_steps < 400).all()
