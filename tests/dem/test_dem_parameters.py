"""Contact parameters from physics (eqs 2.14-2.21) against the thesis tables
and against a direct integration of the spring-dashpot collision."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import dem


def test_table_2_3_reproduced():
    t = dem.thesis_table("table_2_3")
    pp = dem.contact_parameters(0.8, overlap=0.01, diameter=1e-3, density=2500.0)
    pw = dem.contact_parameters(0.8, overlap=0.01, diameter=1e-3, density=2500.0, wall=True)
    assert pp.kn == pytest.approx(t["kn_pp"], rel=5e-4)       # 5.289e3
    assert pp.nu == pytest.approx(t["nu_pp"], rel=5e-4)       # 8.337e-3
    assert pw.kn == pytest.approx(t["kn_pw"], rel=5e-4)       # 1.058e4
    assert pw.nu == pytest.approx(t["nu_pw"], rel=5e-4)       # 1.667e-2
    assert dem.time_step(pp.kn, pp.ks, 1e-3, 2500.0) == pytest.approx(t["dt"], rel=5e-4)  # 2.552e-6
    # about 14 steps per contact at the default time step
    assert 13 < pp.duration / dem.time_step(pp.kn, pp.ks) < 15


@pytest.mark.parametrize("name, e", [("table_6_1", 0.5), ("table_7_1", 0.7), ("table_3_1", 0.8)])
def test_other_tables_springs_follow_the_formulas(name, e):
    t = dem.thesis_table(name)
    pp = dem.contact_parameters(e)
    pw = dem.contact_parameters(e, wall=True)
    assert pp.kn == pytest.approx(t["kn_pp"], rel=1e-3)
    assert pp.nu == pytest.approx(t["nu_pp"], rel=1e-3)
    assert pw.kn == pytest.approx(t["kn_pw"], rel=1e-3)
    assert pw.nu == pytest.approx(t["nu_pw"], rel=1e-3)


def test_printed_dashpot_slip_in_table_8_1_is_ten_times_the_formula():
    t = dem.thesis_table("table_8_1")
    assert "10x" in t["note"]
    assert t["nu_pp"] == pytest.approx(10 * dem.contact_parameters(0.8).nu, rel=1e-3)


@pytest.mark.parametrize("e", [0.3, 0.5, 0.8, 0.95])
@pytest.mark.parametrize("wall", [False, True])
def test_spring_dashpot_collision_gives_requested_restitution_and_overlap(e, wall):
    """Integrate m* x'' = -kn x - nu x' from first touch to separation: the
    rebound speed ratio is e (2.17) and the largest overlap is the allowed one (2.14)."""
    p = dem.contact_parameters(e, overlap=0.01, wall=wall)
    v0 = 1000 * 0.5e-3
    m = p.reduced_mass

    def rhs(t, y):
        return (y[1], (-p.kn * y[0] - p.nu * y[1]) / m)

    def sep(t, y):
        return y[0]
    sep.terminal = True
    sep.direction = -1
    sol = solve_ivp(rhs, (0, 10 * p.duration), (0.0, v0), events=sep, rtol=1e-11, atol=1e-16,
                    dense_output=True, first_step=p.duration * 1e-6)
    t_end = sol.t_events[0][0]
    v_end = sol.y_events[0][0][1]
    assert -v_end / v0 == pytest.approx(e, rel=1e-6)
    assert t_end == pytest.approx(p.duration, rel=1e-6)            # pi / omega_d
    tt = np.linspace(0, t_end, 20001)
    assert sol.sol(tt)[0].max() == pytest.approx(p.max_overlap, rel=1e-6)


def test_elastic_limit_and_bad_input():
    p = dem.contact_parameters(1.0)
    assert p.nu == 0.0 and p.kn > 0
    for kwargs in ({"restitution": 0.0}, {"restitution": 1.2}, {"restitution": 0.8, "overlap": 0},
                   {"restitution": 0.8, "diameter": -1e-3}, {"restitution": 0.8, "density": 0}):
        with pytest.raises(ValueError, match=next(k for k in kwargs if k != "restitution")
                           if len(kwargs) > 1 else "restitution"):
            dem.contact_parameters(**kwargs)
    with pytest.raises(ValueError, match="name"):
        dem.thesis_table("table_9_9")


def test_time_step_without_tangential_spring_uses_translational_period():
    p = dem.contact_parameters(0.5)
    m = dem.particle_mass(1e-3, 2500.0)
    assert dem.time_step(p.kn, 0.0) == pytest.approx(0.1 * 2 * math.pi * math.sqrt(m / (3 * p.kn)))
    assert dem.particle_inertia(1e-3, 2500.0) == pytest.approx(0.4 * m * 0.25e-6)
