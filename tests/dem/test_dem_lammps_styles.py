"""The second LAMMPS contact style of the bridge (issue 28): ``write_deck(...,
style="hooke/history")`` writes ``pair_style gran/hooke/history`` and ``fix
wall/gran hooke/history`` with the scene's constants and the mass-scaled
dashpot ``gamma_n = nu / m*``; the default deck is unchanged; bad styles are
refused naming the parameter; with ``lmp`` on the PATH, a single disc
rebounds from the floor alike in both styles (one mass: the dashpots agree)."""
import json

import numpy as np
import pytest

import dem
from dem import lammps as L
from dem.parameters import particle_mass

HAVE_LMP = L.find_lammps() is not None
needs_lmp = pytest.mark.skipif(not HAVE_LMP, reason="LAMMPS (lmp) not on the PATH")


def commands(text):
    """Commands of a deck (comments dropped) as lists of words."""
    out = []
    for line in text.splitlines():
        line = line.split("#")[0].strip()
        if line:
            out.append(line.split())
    return out


def one_disc(y=0.5e-3 + 2e-6, vy=-0.2):
    return L.BedState.from_arrays([[0.005, y]], [[0.0, vy]], [0.0], [1e-3])


def disc_scene(**kw):
    base = dict(n_particles=1, width=0.01, d_min=1e-3, d_max=1e-3, settle_time=0.0,
                integrator="verlet", gamma=0.0, gravity=0.0)
    base.update(kw)
    return dem.Scene(**base).validate()


def test_hooke_history_deck_has_the_scenes_constants(tmp_path):
    sc = dem.Scene.preset("table_2_3", integrator="verlet")
    sim = dem.Simulation(sc, samples_per_cycle=20, threads=1)
    deck = L.write_deck(sc, tmp_path, cycles=1, state=sim, style="hooke/history")
    assert deck.style == "hooke/history"
    cmds = commands(deck.input.read_text())
    c = sc.contacts()
    m_bar = float(np.mean([particle_mass(d, sc.density) for d in 2 * sim.radii]))
    styles = [w[1:] for w in cmds if w[0] == "pair_style"]
    assert len(styles) == 1
    s = styles[0]
    assert s[0] == "gran/hooke/history"
    assert float(s[1]) == c["kn_pp"] and float(s[2]) == c["ks_pp"]
    assert float(s[3]) == pytest.approx(c["nu_pp"] / (0.5 * m_bar), rel=1e-12)
    assert float(s[4]) == 0.0 and float(s[5]) == sc.mu_pp and s[6] == "0"
    assert [w for w in cmds if w[0] == "pair_coeff"] == [["pair_coeff", "*", "*"]]
    walls = [w for w in cmds if w[0] == "fix" and w[1].startswith("w_")]
    assert {w[1] for w in walls} == {"w_floor", "w_left", "w_right"}
    for w in walls:
        assert w[3:5] == ["wall/gran", "hooke/history"]
        assert float(w[5]) == c["kn_pw"] and float(w[6]) == c["ks_pw"]
        assert float(w[7]) == pytest.approx(c["nu_pw"] / m_bar, rel=1e-12)
        assert float(w[8]) == 0.0 and float(w[9]) == sc.mu_pw and w[10] == "0"
    assert "granular" not in deck.input.read_text().replace("GRANULAR", "")
    meta = json.loads((tmp_path / "deck.json").read_text())
    assert meta["style"] == "hooke/history"
    assert L.Deck.load(tmp_path).style == "hooke/history"


def test_default_deck_is_the_granular_style_and_its_json_has_no_style(tmp_path):
    sc = dem.Scene.preset("table_4_1")
    a = L.write_deck(sc, tmp_path / "a", cycles=1)
    b = L.write_deck(sc, tmp_path / "b", cycles=1, style="granular")
    assert a.input.read_text() == b.input.read_text()
    assert "pair_style      granular" in a.input.read_text()
    assert "gran/hooke/history" not in a.input.read_text()
    assert "style" not in json.loads((tmp_path / "a" / "deck.json").read_text())
    assert L.Deck.load(tmp_path / "a").style == "granular"
    lines, wall = L.contact_commands(sc)
    assert lines[0] == "pair_style      granular" and wall.startswith("granular hooke ")


@pytest.mark.parametrize("style", ["hooke", "gran/hooke/history", "", "GRANULAR"])
def test_unknown_style_names_the_parameter(tmp_path, style):
    with pytest.raises(ValueError, match="style"):
        L.write_deck(dem.Scene.preset("table_4_1"), tmp_path, cycles=1, style=style)
    with pytest.raises(ValueError, match="style"):
        L.contact_commands(dem.Scene.preset("table_4_1"), style)


def test_style_type_and_masses_are_checked(tmp_path):
    with pytest.raises(TypeError, match="style"):
        L.write_deck(dem.Scene.preset("table_4_1"), tmp_path, cycles=1, style=1)
    with pytest.raises(ValueError, match="masses"):
        L.contact_commands(dem.Scene.preset("table_4_1"), "hooke/history")
    with pytest.raises(ValueError, match="masses"):
        L.contact_commands(dem.Scene.preset("table_4_1"), "hooke/history", [0.0, -1.0])


@needs_lmp
def test_single_disc_rebounds_alike_in_both_styles(tmp_path):
    """One disc on the fixed floor: m* = m for the wall, so gamma_n m* = nu and
    the two styles' normal laws are the same; the rebound speeds agree to
    rounding (1e-9) and are the dashpot's e_pw = 0.8 to LAMMPS's 2.5 %."""
    sc = disc_scene()
    out = {}
    for style in L.STYLES:
        deck = L.write_deck(sc, tmp_path / style.replace("/", "_"), cycles=0.01,
                            state=one_disc(), samples_per_cycle=980, style=style)
        r = L.run(deck)
        out[style] = r.final.velocities[0, 1] / 0.2
    assert out["granular"] == pytest.approx(0.8, rel=2.5e-2)
    assert out["hooke/history"] == pytest.approx(out["granular"], rel=1e-9)
