"""Scenes: validated and immutable at construction, TOML round trips for every
field type (hypothesis), and presets whose drive is their table's."""
import dataclasses
import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dem
from dem.scene import PRESET_DRIVES

NAN, INF = float("nan"), float("inf")

# (field, bad value): each must be refused when the Scene is made, by name
INVALID = [
    ("n_particles", 0), ("n_particles", -5), ("n_particles", 2.5), ("n_particles", True),
    ("n_particles", "100"), ("n_particles", 10**9), ("d_min", -1e-3), ("d_min", 0.0),
    ("d_max", 0.5e-3), ("density", "2500"), ("density", NAN), ("width", INF),
    ("width", 1e-3), ("lateral", "wall"), ("lateral", None), ("lid", 0.0), ("lid", NAN),
    ("wall_height", -0.01), ("wall_height", NAN), ("frequency", 0.0), ("gamma", -1.0),
    ("gamma", INF), ("gamma_h", NAN), ("gravity", -9.81), ("tilt_deg", 95.0),
    ("e_pp", 0.0), ("e_pw", 1.5), ("mu_pp", -0.1), ("overlap", 0.6),
    ("impact_velocity", 0.0), ("ks_ratio_pp", -1.0), ("kn_pp", 0.0), ("nu_pw", -1.0),
    ("dt", 1e-3), ("dt", -1e-6), ("dt", NAN), ("dt_fraction", 0.0), ("dt_policy", "ignore"),
    ("integrator", "euler"), ("seed", -1), ("seed", 1.5), ("init_speed", -1.0),
    ("settle_time", INF), ("skin", 0.0), ("name", 123), ("source", "guessed"), ("extra", 5),
]


@pytest.mark.parametrize("name, value", INVALID, ids=[f"{n}={v!r}" for n, v in INVALID])
def test_invalid_scene_is_refused_at_construction(name, value):
    with pytest.raises(ValueError, match=name):
        dem.Scene(**{name: value})
    with pytest.raises(ValueError, match=name):
        dem.Scene.preset("table_4_1").replace(**{name: value})


def test_scene_is_frozen_so_a_running_simulation_cannot_be_changed_through_it():
    sc = dem.Scene.preset("table_4_1", n_particles=20, width=10e-3, settle_time=0.0)
    sim = dem.Simulation(sc)
    with pytest.raises(dataclasses.FrozenInstanceError):
        sim.scene.gamma = 5.0
    assert sim.drive[0] == pytest.approx(2.0 * 9.81 / (2 * math.pi * 20.0) ** 2)
    assert hash(sc) == hash(sc.replace()) and sc == sc.replace()
    # the caller's extra dict is copied, not shared
    meta = {"note": "x"}
    sc2 = dem.Scene(extra=meta)
    meta["note"] = "changed"
    assert sc2.extra == {"note": "x"}
    with pytest.raises(ValueError, match="unknown scene keys"):
        sc.replace(gama=2.0)


def test_numpy_scalars_are_stored_as_python_numbers_and_round_trip():
    sc = dem.Scene.preset("table_4_1", n_particles=np.int64(50), seed=np.int32(3),
                          gamma=np.float32(2.5), frequency=np.float64(15.0), width=np.int64(1))
    assert type(sc.n_particles) is int and type(sc.seed) is int
    assert type(sc.gamma) is float and type(sc.width) is float
    text = sc.to_toml()
    assert 'n_particles = 50\n' in text and 'seed = 3\n' in text and 'gamma = 2.5\n' in text
    back = dem.Scene.from_toml_text(text)
    assert back == sc and back.to_toml() == text


@pytest.mark.parametrize("name", ["C:\\temp", "C:\\temp\\u", 'say "hi"', "tab\there", "line\nbreak",
                                  "π ≈ 3.14", "nul\x00", "'single'", ""])
def test_names_with_escapes_round_trip(name):
    sc = dem.Scene(name=name)
    assert dem.Scene.from_toml_text(sc.to_toml()).name == name


def _num(strategy, kinds=(float, np.float64, np.float32)):
    """A number strategy drawn as a Python or numpy scalar."""
    return st.tuples(strategy, st.sampled_from(kinds)).map(lambda t: t[1](t[0]))


POS = st.floats(1e-3, 1e3)
FIELDS = dict(
    n_particles=_num(st.integers(1, 200), (int, np.int64, np.int32)),
    d_min=_num(st.floats(0.5e-3, 1e-3)),
    density=_num(st.floats(100.0, 1e4)),
    lateral=st.sampled_from(["walls", "periodic"]),
    lid=st.none() | _num(st.floats(0.5, 2.0)),
    wall_height=st.none() | _num(st.floats(0.5, 2.0)),
    frequency=_num(st.floats(1.0, 100.0)),
    gamma=_num(st.floats(0.0, 10.0)),
    gamma_h=_num(st.floats(0.0, 1.0)),
    gravity=_num(st.floats(0.1, 20.0)),   # 0 only without a drive (refused with gamma > 0)
    tilt_deg=_num(st.floats(-90.0, 90.0)),
    e_pp=_num(st.floats(0.05, 1.0)),
    e_pw=_num(st.floats(0.05, 1.0)),
    mu_pp=_num(st.floats(0.0, 2.0)),
    mu_pw=_num(st.floats(0.0, 2.0)),
    overlap=_num(st.floats(0.001, 0.5)),
    impact_velocity=st.none() | _num(st.floats(0.01, 10.0)),
    ks_ratio_pp=_num(st.floats(0.0, 2.0)),
    ks_ratio_pw=_num(st.floats(0.0, 2.0)),
    kn_pp=st.none() | _num(st.floats(1e2, 1e5)),
    nu_pp=st.none() | _num(st.floats(0.0, 1.0)),
    ks_pp=st.none() | _num(st.floats(0.0, 1e5)),
    kn_pw=st.none() | _num(st.floats(1e2, 1e5)),
    nu_pw=st.none() | _num(st.floats(0.0, 1.0)),
    ks_pw=st.none() | _num(st.floats(0.0, 1e5)),
    dt=st.none() | _num(st.floats(1e-8, 1e-6)),
    dt_fraction=_num(st.floats(0.01, 1.0)),
    integrator=st.sampled_from(["leapfrog", "verlet"]),
    seed=_num(st.integers(0, 2**62), (int, np.int64)),
    init_speed=_num(st.floats(0.0, 1.0)),
    settle_time=_num(st.floats(0.0, 1.0)),
    skin=_num(st.floats(0.01, 2.0)),
    name=st.text(max_size=30),
    source=st.sampled_from(["formulas", "printed"]),
)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.fixed_dictionaries({}, optional=FIELDS), st.floats(1.0, 1.5), st.floats(10.0, 100.0))
def test_toml_round_trip_of_every_field_type(fields, d_ratio, width_d):
    d_min = float(fields.get("d_min", 0.9e-3))
    fields["d_max"] = d_min * d_ratio          # d_max >= d_min
    fields["width"] = width_d * d_min * d_ratio  # room for the grid
    fields["dt_policy"] = "warn"                # any dt is a valid scene (it warns)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        sc = dem.Scene(**fields)
        text = sc.to_toml()
        back = dem.Scene.from_toml_text(text)
    assert back == sc
    assert back.to_toml() == text
    for f in dataclasses.fields(sc):
        v = getattr(back, f.name)
        assert type(v) is type(getattr(sc, f.name))
        assert not isinstance(v, np.generic)


def test_preset_drives_are_their_tables():
    """Each preset's frequency and Gamma: the table's printed values where it
    prints them, else the thesis text's (PRESET_DRIVES, with its source)."""
    for name in dem.PRESETS:
        t = dem.thesis_table(name)
        sc = dem.Scene.preset(name)
        f, g, source = PRESET_DRIVES[name]
        assert (sc.frequency, sc.gamma) == (f, g), name
        assert sc.frequency == t.get("f", f)
        assert sc.gamma == t.get("Gamma", t.get("Gamma_v", g))
        assert sc.gamma_h == t.get("Gamma_h", 0.0)
        assert source
    # ch. 6: Gamma 1.6-3.6 at 15 Hz (fig 6.14) and 8-15 Hz at Gamma = 3.0 (fig 6.15)
    assert (dem.Scene.preset("table_6_1").frequency, dem.Scene.preset("table_6_1").gamma) == (15.0, 3.0)
    # ch. 5: Gamma 1.2-2.0 at 20 Hz; figs 5.4 and 5.14 at Gamma = 1.6
    assert dem.Scene.preset("table_5_2").gamma == 1.6
    assert dem.Scene.preset("table_7_1").frequency == 25.0
    assert dem.Scene.preset("table_8_2").frequency == 5.0
    assert dem.Scene.preset("table_6_1", frequency=8.0).frequency == 8.0


def test_preset_variants_are_the_thesis_text_alternatives():
    """Table 3.1 with Appendix II's mu = 1.0 (issue 29.1): only the frictions
    change, the name stays (studies compare it with the thesis), the variant is
    recorded, overrides apply after it, and a resized bed keeps it."""
    from dem.scene import PRESET_VARIANTS
    base = dem.Scene.preset("table_3_1")
    var = dem.Scene.preset("table_3_1", variant="appendix_ii")
    assert (base.mu_pp, base.mu_pw) == (0.1, 0.1)          # as Table 3.1 prints
    assert (var.mu_pp, var.mu_pw) == (1.0, 1.0)
    assert var.name == "table_3_1" and var.extra["variant"] == "appendix_ii"
    changed = {f.name for f in dataclasses.fields(var) if f.name != "extra"
               and getattr(var, f.name) != getattr(base, f.name)}
    assert changed == {"mu_pp", "mu_pw"} == set(PRESET_VARIANTS["table_3_1"]["appendix_ii"][0])
    assert dem.Scene.preset("table_3_1", variant="appendix_ii", mu_pw=0.1).mu_pw == 0.1
    small = dem.Scene.preset("table_3_1", variant="appendix_ii", width_d=40, h0_d=10)
    assert (small.n_particles, small.mu_pp) == (400, 1.0)
    from dem.studies.waves import sized
    assert sized(small, width_d=20).mu_pp == 1.0
    with pytest.raises(ValueError, match="variant"):
        dem.Scene.preset("table_5_2", variant="appendix_ii")


def test_table_names_and_presets_are_consistent():
    names = dem.table_names()
    sims = [n for n in names if "N" in dem.thesis_table(n)]     # tables of simulated beds
    assert sorted(dem.PRESETS) == sims
    for n in set(names) - set(dem.PRESETS):
        with pytest.raises(ValueError, match="not a simulated bed"):
            dem.Scene.preset(n)
    with pytest.raises(ValueError, match="name"):
        dem.Scene.preset(["table_4_1"])
    with pytest.raises(ValueError, match="printed"):
        dem.Scene.preset("table_4_1", printed="yes")
    with pytest.raises(ValueError, match="unknown scene keys"):
        dem.Scene.preset("table_4_1", colour="red")


def test_toml_errors_name_the_input(tmp_path):
    with pytest.raises(ValueError, match="text is not valid TOML"):
        dem.Scene.from_toml_text("[scene]\nn_particles = \n")
    with pytest.raises(TypeError, match="text"):
        dem.Scene.from_toml_text(b"[scene]\n")
    bad = tmp_path / "bad.toml"
    bad.write_text("[scene\n")
    with pytest.raises(ValueError, match="bad.toml"):
        dem.Scene.from_toml(bad)
    with pytest.raises(ValueError, match="scene must be a TOML table"):
        dem.Scene.from_toml_text("scene = 5\n")
    with pytest.raises(TypeError, match="data"):
        dem.Scene.from_dict([("gamma", 2.0)])


# ---------------------------------------------------------------- sizing a preset (issue 26)
def test_preset_sizes_a_bed_in_diameters():
    base = dem.Scene.preset("table_3_1")
    d = base.d_mean
    assert base.n_particles == 2000 and base.width == pytest.approx(100 * d)   # the table: 100 x 20
    s = dem.Scene.preset("table_3_1", width_d=40, h0_d=10)
    assert s.n_particles == 400 and s.width == pytest.approx(40 * d, rel=1e-15)
    assert dem.Scene.preset("table_3_1", h0_d=40).n_particles == 4000          # the table's width
    wide = dem.Scene.preset("table_3_1", width_d=200)                            # the table's N
    assert wide.n_particles == 2000 and wide.width == pytest.approx(200 * d)
    # everything else is the table's, and overrides still apply
    assert s.replace(n_particles=2000, width=base.width) == base
    assert dem.Scene.preset("table_3_1", width_d=40, h0_d=10, gamma=3.5).gamma == 3.5


def test_preset_sizes_a_hopper_by_its_fill_height():
    sc = dem.Scene.preset("table_8_1", width_d=12, h0_d=30)
    d = sc.d_mean
    assert sc.width == pytest.approx(12 * d)
    assert sc.hopper_fill_height() / d == pytest.approx(30, rel=0.02)     # N rounded to an integer
    assert sc.n_particles == dem.hopper.particles_for_fill(sc, 30 * d)


@pytest.mark.parametrize("kw, match", [
    (dict(width_d=0.0), "width_d"), (dict(width_d=-5), "width_d"), (dict(width_d=float("nan")), "width_d"),
    (dict(width_d="40"), "width_d"), (dict(h0_d=0), "h0_d"), (dict(h0_d=float("inf")), "h0_d"),
    (dict(width_d=40, width=0.1), "not both"), (dict(h0_d=10, n_particles=10), "not both"),
    (dict(width_d=1, h0_d=0.1), "holds no particle"),
])
def test_preset_sizing_refuses_bad_sizes(kw, match):
    with pytest.raises(ValueError, match=match):
        dem.Scene.preset("table_3_1", **kw)
