"""Scenes: everything that defines a simulated bed (particles, container,
drive, contact laws, integration), loadable from TOML and preset for every
parameter table of the thesis.

SI units throughout. A scene's contact constants default to the thesis's
formulas (2.14)-(2.21) from the restitutions; the printed table values stay
reachable with ``Scene.preset(name, printed=True)`` (see the ``note`` keys of
the tables for where they disagree).
"""
from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field

from bounceball._checks import check_int, check_real

from .parameters import contact_parameters, time_step
from .tables import table_names, thesis_table

__all__ = ["Scene", "PRESETS"]

G = 9.81
PRESETS = ("table_2_3", "table_3_1", "table_4_1", "table_5_1", "table_5_2", "table_6_1",
           "table_7_1", "table_8_1", "table_8_2")
HOPPERS = ("table_8_1", "table_8_2")


@dataclass
class Scene:
    """A vibrated bed. Defaults: the benchmark bed of Table 2.3.

    Attributes (SI)
    ---------------
    n_particles, d_min, d_max, density : particles (diameters uniform in [d_min, d_max])
    width : container width [m]
    lateral : ``"walls"`` or ``"periodic"``
    lid : lid height above the floor [m] or None
    wall_height : side-wall height [m] (None: 1000 mean diameters)
    frequency, gamma, gamma_h : drive ``y = a sin(w t)`` with ``Gamma = a w^2/g``; ``gamma_h`` horizontal
    gravity, tilt_deg : |g| and tilt of gravity from -y (degrees)
    e_pp, e_pw, mu_pp, mu_pw : restitutions and friction coefficients
    overlap, impact_velocity : allowed overlap (fraction of mean radius) at the
        reference impact velocity (None: 1000 mean radii/s) for (2.14)-(2.18)
    ks_ratio_pp, ks_ratio_pw : k_s / k_n
    kn_pp, nu_pp, ks_pp, kn_pw, nu_pw, ks_pw, dt : explicit overrides (None: from formulas)
    dt_fraction : dt as a fraction of the shortest caged-particle period (thesis: 0.1)
    dt_policy : ``"raise"`` (default) or ``"warn"`` when dt exceeds the stability limit
    integrator : ``"leapfrog"`` (2.13) or ``"verlet"``
    seed, init_speed : grid placement with velocity components uniform in +-init_speed [m/s]
    settle_time : time settled without vibration before the run [s]
    skin : Verlet-list skin as a fraction of the mean diameter
    name, source : labels (preset name, printed-values flag)
    """

    n_particles: int = 1000
    d_min: float = 0.9e-3
    d_max: float = 1.1e-3
    density: float = 2500.0
    width: float = 0.1
    lateral: str = "walls"
    lid: float | None = None
    wall_height: float | None = None
    frequency: float = 20.0
    gamma: float = 2.0
    gamma_h: float = 0.0
    gravity: float = G
    tilt_deg: float = 0.0
    e_pp: float = 0.8
    e_pw: float = 0.8
    mu_pp: float = 0.1
    mu_pw: float = 0.1
    overlap: float = 0.01
    impact_velocity: float | None = None
    ks_ratio_pp: float = 1.0
    ks_ratio_pw: float = 1.0
    kn_pp: float | None = None
    nu_pp: float | None = None
    ks_pp: float | None = None
    kn_pw: float | None = None
    nu_pw: float | None = None
    ks_pw: float | None = None
    dt: float | None = None
    dt_fraction: float = 0.1
    dt_policy: str = "raise"
    integrator: str = "leapfrog"
    seed: int = 0
    init_speed: float = 0.05
    settle_time: float = 0.3
    skin: float = 0.3
    name: str = "custom"
    source: str = "formulas"
    extra: dict = field(default_factory=dict)

    # ------------------------------------------------------------ validation
    def validate(self) -> "Scene":
        """Raise ``ValueError`` naming the first bad parameter."""
        check_int("n_particles", self.n_particles, 1)
        check_real("d_min", self.d_min, low=0.0, low_open=True)
        check_real("d_max", self.d_max, low=self.d_min)
        check_real("density", self.density, low=0.0, low_open=True)
        check_real("width", self.width, low=2 * self.d_max, low_open=True)
        if self.lateral not in ("walls", "periodic"):
            raise ValueError(f"lateral must be 'walls' or 'periodic', got {self.lateral!r}")
        if self.lid is not None:
            check_real("lid", self.lid, low=self.d_max, low_open=True)
        check_real("frequency", self.frequency, low=0.0, low_open=True)
        check_real("gamma", self.gamma, low=0.0)
        check_real("gamma_h", self.gamma_h, low=0.0)
        check_real("gravity", self.gravity, low=0.0)
        check_real("tilt_deg", self.tilt_deg, low=-90.0, high=90.0)
        for k in ("e_pp", "e_pw"):
            check_real(k, getattr(self, k), low=0.0, high=1.0, low_open=True)
        for k in ("mu_pp", "mu_pw"):
            check_real(k, getattr(self, k), low=0.0)
        check_real("overlap", self.overlap, low=0.0, high=0.5, low_open=True)
        for k in ("ks_ratio_pp", "ks_ratio_pw"):
            check_real(k, getattr(self, k), low=0.0)
        for k in ("kn_pp", "kn_pw"):
            if getattr(self, k) is not None:
                check_real(k, getattr(self, k), low=0.0, low_open=True)
        for k in ("nu_pp", "nu_pw", "ks_pp", "ks_pw"):
            if getattr(self, k) is not None:
                check_real(k, getattr(self, k), low=0.0)
        check_real("dt_fraction", self.dt_fraction, low=0.0, high=1.0, low_open=True)
        if self.integrator not in ("leapfrog", "verlet"):
            raise ValueError(f"integrator must be 'leapfrog' or 'verlet', got {self.integrator!r}")
        check_int("seed", self.seed, 0)
        check_real("init_speed", self.init_speed, low=0.0)
        check_real("settle_time", self.settle_time, low=0.0)
        check_real("skin", self.skin, low=0.0, low_open=True, high=2.0)
        if self.dt_policy not in ("raise", "warn"):
            raise ValueError(f"dt_policy must be 'raise' or 'warn', got {self.dt_policy!r}")
        dt_lim = self.stability_dt()
        if self.dt is not None:
            check_real("dt", self.dt, low=0.0, low_open=True)
        dt = self.time_step()
        if dt > dt_lim:
            msg = (f"dt must be <= {dt_lim:.4g} s, the stability limit (period / pi) of the "
                   f"stiffest caged particle (2.20)-(2.21) with the lightest particle and the "
                   f"stiffer of the pair and wall springs; got {dt:.4g} s")
            if self.dt_policy == "raise":
                raise ValueError(msg)
            import warnings
            warnings.warn(msg, RuntimeWarning, stacklevel=2)
        return self

    # -------------------------------------------------------------- derived
    @property
    def d_mean(self) -> float:
        return 0.5 * (self.d_min + self.d_max)

    @property
    def periodic(self) -> bool:
        return self.lateral == "periodic"

    @property
    def amplitude(self) -> float:
        return self.gamma * self.gravity / (2 * math.pi * self.frequency) ** 2

    @property
    def amplitude_h(self) -> float:
        return self.gamma_h * self.gravity / (2 * math.pi * self.frequency) ** 2

    @property
    def frictional(self) -> bool:
        """False when both friction coefficients or both tangential springs
        vanish: the scene then runs the normal-force-only kernel."""
        c = self.contacts()
        no_friction = self.mu_pp == 0 and self.mu_pw == 0
        no_springs = c["ks_pp"] == 0 and c["ks_pw"] == 0
        return not (no_friction or no_springs)

    def contacts(self) -> dict:
        """kn, nu, ks for pairs and walls: overrides where given, else (2.14)-(2.18)."""
        kw = dict(overlap=self.overlap, impact_velocity=self.impact_velocity,
                  diameter=self.d_mean, density=self.density)
        pp = contact_parameters(self.e_pp, ks_ratio=self.ks_ratio_pp, **kw)
        pw = contact_parameters(self.e_pw, wall=True, ks_ratio=self.ks_ratio_pw, **kw)
        out = {"kn_pp": pp.kn, "nu_pp": pp.nu, "ks_pp": pp.ks,
               "kn_pw": pw.kn, "nu_pw": pw.nu, "ks_pw": pw.ks}
        for k in out:
            if getattr(self, k) is not None:
                out[k] = float(getattr(self, k))
        if self.ks_pp is None and self.kn_pp is not None:
            out["ks_pp"] = self.ks_ratio_pp * out["kn_pp"]
        if self.ks_pw is None and self.kn_pw is not None:
            out["ks_pw"] = self.ks_ratio_pw * out["kn_pw"]
        return out

    def time_step(self) -> float:
        """``dt`` (explicit, else ``dt_fraction`` of the caged-particle period, 2.20-2.21)."""
        if self.dt is not None:
            return float(self.dt)
        c = self.contacts()
        return time_step(c["kn_pp"], c["ks_pp"], self.d_mean, self.density, self.dt_fraction)

    def stability_dt(self) -> float:
        """Largest stable step: ``1/pi`` of the shortest period (2.20)-(2.21) of
        the lightest particle caged by the stiffer springs (leap-frog is stable
        for ``dt < 2/omega = period/pi``)."""
        c = self.contacts()
        return time_step(max(c["kn_pp"], c["kn_pw"]), max(c["ks_pp"], c["ks_pw"]), self.d_min,
                         self.density, 1.0 / math.pi)

    # -------------------------------------------------------------- I/O
    @classmethod
    def from_dict(cls, data: dict) -> "Scene":
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = set(data) - names
        if unknown:
            raise ValueError(f"unknown scene keys {sorted(unknown)}; allowed: {sorted(names)}")
        return cls(**data).validate()

    @classmethod
    def from_toml(cls, path) -> "Scene":
        """Load a scene written by :meth:`to_toml` (or edited by hand)."""
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
        return cls.from_dict(data.get("scene", data))

    @classmethod
    def from_toml_text(cls, text: str) -> "Scene":
        """A scene from TOML text (as :meth:`to_toml` returns it)."""
        data = tomllib.loads(text)
        return cls.from_dict(data.get("scene", data))

    def to_toml(self, path=None) -> str:
        """TOML text of the scene (``None`` values are left out); written to ``path`` if given."""
        lines = ["[scene]"]
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if v is None or f.name == "extra":
                continue
            lines.append(f"{f.name} = {_toml_value(v)}")
        text = "\n".join(lines) + "\n"
        if path is not None:
            with open(path, "w") as fh:
                fh.write(text)
        return text

    def replace(self, **changes) -> "Scene":
        return dataclasses.replace(self, **changes).validate()

    @classmethod
    def preset(cls, name: str, *, printed: bool = False, **overrides) -> "Scene":
        """The scene of one thesis table (``table_2_3`` ... ``table_8_2``).

        Geometry comes from ``W_over_d`` and ``N``; ``Gamma`` from the table if
        it fixes one (else 2.0, set it with ``gamma=``). ``printed=True`` uses
        the printed springs, dashpots and time step instead of the formulas.
        The hopper tables (8.1, 8.2) load, but :class:`dem.Simulation` refuses
        them until the wedge hopper geometry exists.
        """
        if name not in PRESETS:
            raise ValueError(f"name must be one of {list(PRESETS)}, got {name!r}")
        t = thesis_table(name)
        d_mean = 0.5 * (t["d_min"] + t["d_max"])
        e_pp = t["e_pp"]
        e_pw = t.get("e_pw", e_pp)
        kn_pp_f = contact_parameters(e_pp, diameter=d_mean, density=t["rho"]).kn
        kn_pw_f = contact_parameters(e_pw, diameter=d_mean, density=t["rho"], wall=True).kn
        data = dict(
            n_particles=int(t["N"]), d_min=t["d_min"], d_max=t["d_max"], density=t["rho"],
            width=t.get("W_over_d", t.get("We_over_d", 10)) * d_mean,
            lateral=t.get("lateral", "walls"), frequency=t.get("f", 20.0),
            gamma=t.get("Gamma", t.get("Gamma_v", 2.0)), gamma_h=t.get("Gamma_h", 0.0),
            e_pp=e_pp, e_pw=e_pw, mu_pp=t["mu_pp"], mu_pw=t["mu_pw"],
            # tangential/normal ratios as printed (e.g. Table 2.3 prints ks_pw = kn_pw / 10)
            ks_ratio_pp=t["ks_pp"] / t["kn_pp"], ks_ratio_pw=t["ks_pw"] / t["kn_pw"],
            name=name, source="printed" if printed else "formulas",
            extra={"table": t, "formula_kn_pp": kn_pp_f, "formula_kn_pw": kn_pw_f},
        )
        if printed:
            data.update(kn_pp=t["kn_pp"], nu_pp=t["nu_pp"], ks_pp=t["ks_pp"],
                        kn_pw=t["kn_pw"], nu_pw=t["nu_pw"], ks_pw=t["ks_pw"])
            if "dt" in t:
                data["dt"] = t["dt"]
        data.update(overrides)
        return cls(**data).validate()

    @property
    def is_hopper(self) -> bool:
        return self.name in HOPPERS


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    return '"' + str(v).replace('"', '\\"') + '"'


assert set(PRESETS) <= set(table_names())
