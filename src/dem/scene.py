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
import numbers
import tomllib
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import tomli_w

from bounceball.validation import check_int, check_real

from .constants import G_STANDARD
from .parameters import contact_parameters, time_step
from .tables import table_names, thesis_table

__all__ = ["Scene", "PRESETS", "PRESET_DRIVES", "PRESET_VARIANTS"]

PRESETS = ("table_2_3", "table_3_1", "table_4_1", "table_5_1", "table_5_2", "table_6_1",
           "table_7_1", "table_8_1", "table_8_2")
HOPPERS = ("table_8_1", "table_8_2")

#: Drive of each preset: ``(frequency [Hz], Gamma, where it comes from)``. Where
#: the table prints ``f`` or ``Gamma`` the preset uses the printed value (the test
#: checks they agree); otherwise the thesis's text fixes it, or (Tables 3.1, 4.1,
#: 8.1, whose Gamma is the swept variable) a representative value is chosen.
PRESET_DRIVES = {
    "table_2_3": (20.0, 2.0, "Table 2.3 prints f = 20 Hz, Gamma = 2.0"),
    "table_3_1": (20.0, 2.0, "f = 20 Hz (Table 3.1); Gamma swept 0-7 (fig 3.8): 2.0 chosen"),
    "table_4_1": (20.0, 2.0, "f = 20 Hz (Table 4.1); Gamma varied (figs 4.8, 4.9): 2.0 chosen"),
    "table_5_1": (20.0, 1.5, "Table 5.1 prints f = 20 Hz, Gamma_v = 1.5 (and Gamma_h = 0.3)"),
    "table_5_2": (20.0, 1.6, "ch. 5: Gamma 1.2-2.0 at f = 20 Hz; figs 5.4 and 5.14 use "
                             "Gamma = 1.6, f = 20 Hz"),
    "table_6_1": (15.0, 3.0, "ch. 6: wavelengths for Gamma 1.6-3.6 at f = 15 Hz (fig 6.14) and for "
                             "f = 8-15 Hz at Gamma = 3.0 (fig 6.15); (15 Hz, 3.0) is in both"),
    "table_7_1": (25.0, 6.0, "Table 7.1 prints f = 25 Hz, Gamma = 6.0 (fig 7.5)"),
    "table_8_1": (20.0, 2.0, "f = 20 Hz (Table 8.1, fig 8.4); Gamma varied (fig 8.2): 2.0 chosen"),
    "table_8_2": (5.0, 2.0, "Table 8.2 prints f = 5 Hz, Gamma = 2.0 (fig 8.3)"),
}

#: Alternatives to a table's printed values that the thesis's own text gives,
#: ``{table: {variant: (changes, where the thesis gives them)}}``, taken by
#: ``Scene.preset(name, variant=...)``. Table 3.1 prints mu_pp = mu_pw = 0.1, but
#: Appendix II says most simulations use mu = 1.0, and the printed 0.1 gives no
#: side-wall convection and no mound at low Gamma (issue 29.1,
#: figures/data/low_gamma/), where fig 3.8 has both; mu_pp = 1.0 gives them.
PRESET_VARIANTS = {
    "table_3_1": {
        "appendix_ii": (dict(mu_pp=1.0, mu_pw=1.0),
                        "Appendix II: 'Most of the simulations use ... mu = 1.0'; with it the "
                        "Table 3.1 bed convects and mounds at low Gamma as fig 3.8 shows"),
    },
}

_INT_FIELDS = ("n_particles", "seed")
_STR_FIELDS = ("lateral", "dt_policy", "integrator", "name", "source")
_OPTIONAL_FIELDS = ("lid", "wall_height", "impact_velocity", "kn_pp", "nu_pp", "ks_pp", "kn_pw",
                    "nu_pw", "ks_pw", "dt", "hopper_angle_deg")
#: 2D random packing fraction used to estimate a hopper's fill height from N
#: (polydisperse discs poured and settled; measured by dem.hopper, about 0.82)
HOPPER_PACKING = 0.82



def _unknown_keys(unknown, names) -> str:
    """The message for scene keys that do not exist: each with the closest
    existing key (difflib), then the keys there are."""
    import difflib
    parts = []
    for key in sorted(map(str, unknown)):
        close = difflib.get_close_matches(key, sorted(names), n=1, cutoff=0.6)
        parts.append(f"{key!r}" + (f" (did you mean {close[0]!r}?)" if close else ""))
    return f"unknown scene keys {', '.join(parts)}; allowed: {sorted(names)}"

@dataclass(frozen=True)
class Scene:
    """A vibrated bed. Defaults: the benchmark bed of Table 2.3.

    A scene is immutable and validated when it is made: a bad field raises
    ``ValueError`` naming it (and its allowed range) at construction. Change
    fields with :meth:`replace`, which validates the new scene. numpy scalars
    are accepted and stored as Python ``int``/``float`` (so :meth:`to_toml`
    writes plain TOML numbers).

    All attributes are in SI units.

    Attributes
    ----------
    n_particles, d_min, d_max, density : particles (diameters uniform in [d_min, d_max])
    width : container width [m]
    lateral : ``"walls"`` or ``"periodic"``
    lid : lid height above the floor [m] or None
    wall_height : side-wall height [m] (None: 1000 mean diameters)
    frequency, gamma, gamma_h : drive ``y = a sin(w t)`` with ``Gamma = a w^2/g``; ``gamma_h`` horizontal
    gravity, tilt_deg : magnitude of g [m/s^2] and tilt of gravity from -y (degrees)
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
    name, source : labels (preset name; ``"formulas"`` or ``"printed"`` contact constants)
    hopper_angle_deg : wedge hopper (thesis ch. 8): wall inclination theta_w from the
        vertical centre line [deg], in [0, 80]; None (default) for a box. Then
        ``width`` is the exit width W_e, ``wall_height`` the walls' height above
        the exit plane (None: 1.5 x the estimated fill height plus 2 W_e) and the
        geometry is :func:`dem.geometry.hopper_walls`
    exit_closed : a hopper's exit closed by a floor segment (Table 8.2); None or
        False: open (Table 8.1; particles leave and are handled by :mod:`dem.hopper`)
    extra : free-form metadata (not written by :meth:`to_toml`, not compared or hashed)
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
    gravity: float = G_STANDARD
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
    hopper_angle_deg: float | None = None
    exit_closed: bool | None = None
    extra: dict = field(default_factory=dict, compare=False)

    def __post_init__(self):
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, _normalise(f.name, getattr(self, f.name)))
        self.validate(_stacklevel=4)

    # ------------------------------------------------------------ validation
    def validate(self, *, _stacklevel: int = 2) -> "Scene":
        """Raise ``ValueError`` naming the first bad parameter (run at construction;
        ``dt_policy="warn"`` warns here when dt exceeds the stability limit)."""
        check_int("n_particles", self.n_particles, 1)
        check_real("d_min", self.d_min, low=0.0, low_open=True)
        check_real("d_max", self.d_max, low=0.0, low_open=True)
        if self.d_max < self.d_min:
            raise ValueError(f"d_max must be >= d_min = {self.d_min!r}, got {self.d_max!r}")
        check_real("density", self.density, low=0.0, low_open=True)
        check_real("width", self.width, low=0.0, low_open=True)
        if not self.width > 2 * self.d_max:
            raise ValueError(f"width must be > 2 d_max = {2 * self.d_max!r} m, got {self.width!r}")
        _check_choice("lateral", self.lateral, ("walls", "periodic"))
        if self.lid is not None:
            check_real("lid", self.lid, low=self.d_max, low_open=True)
        if self.wall_height is not None:
            check_real("wall_height", self.wall_height, low=self.d_max, low_open=True)
        check_real("frequency", self.frequency, low=0.0, low_open=True)
        check_real("gamma", self.gamma, low=0.0)
        check_real("gamma_h", self.gamma_h, low=0.0)
        check_real("gravity", self.gravity, low=0.0)
        if self.gravity == 0 and (self.gamma > 0 or self.gamma_h > 0):
            k = "gamma" if self.gamma > 0 else "gamma_h"
            raise ValueError(f"gravity must be > 0 when {k} > 0: the drive amplitude is "
                             f"{k} g / w^2, so gravity = 0 with {k} = {getattr(self, k)!r} "
                             f"means no drive (set {k} = 0 for an undriven bed)")
        for k, v in (("gamma", self.amplitude), ("gamma_h", self.amplitude_h)):
            if not math.isfinite(v):
                raise ValueError(f"{k} gives a drive amplitude that is not finite ({v})")
        check_real("tilt_deg", self.tilt_deg, low=-90.0, high=90.0)
        for k in ("e_pp", "e_pw"):
            check_real(k, getattr(self, k), low=0.0, high=1.0, low_open=True)
        for k in ("mu_pp", "mu_pw"):
            check_real(k, getattr(self, k), low=0.0)
        check_real("overlap", self.overlap, low=0.0, high=0.5, low_open=True)
        if self.impact_velocity is not None:
            check_real("impact_velocity", self.impact_velocity, low=0.0, low_open=True)
        for k in ("ks_ratio_pp", "ks_ratio_pw"):
            check_real(k, getattr(self, k), low=0.0)
        for k in ("kn_pp", "kn_pw"):
            if getattr(self, k) is not None:
                check_real(k, getattr(self, k), low=0.0, low_open=True)
        for k in ("nu_pp", "nu_pw", "ks_pp", "ks_pw"):
            if getattr(self, k) is not None:
                check_real(k, getattr(self, k), low=0.0)
        check_real("dt_fraction", self.dt_fraction, low=0.0, high=1.0, low_open=True)
        _check_choice("integrator", self.integrator, ("leapfrog", "verlet"))
        check_int("seed", self.seed, 0)
        check_real("init_speed", self.init_speed, low=0.0)
        check_real("settle_time", self.settle_time, low=0.0)
        check_real("skin", self.skin, low=0.0, low_open=True, high=2.0)
        _check_choice("dt_policy", self.dt_policy, ("raise", "warn"))
        for k in ("name", "source"):
            if not isinstance(getattr(self, k), str):
                raise ValueError(f"{k} must be a string, got {getattr(self, k)!r}")
        _check_choice("source", self.source, ("formulas", "printed"))
        if not isinstance(self.extra, dict):
            raise ValueError(f"extra must be a dict, got {self.extra!r}")
        self._check_hopper()
        self._check_fit()
        if self.dt is not None:
            check_real("dt", self.dt, low=0.0, low_open=True)
        try:
            dt_lim = self.stability_dt()
            dt = self.time_step()
        except ValueError as exc:
            raise ValueError(f"the contact constants give no usable time step ({exc}): check "
                             "kn_pp, kn_pw, ks_pp, ks_pw, ks_ratio_pp, ks_ratio_pw, overlap, "
                             "impact_velocity, density and dt") from None
        if self.frequency * dt > 1.0:
            raise ValueError(f"frequency must be <= 1/dt = {1 / dt:.4g} Hz (at least one time "
                             f"step per drive period), got {self.frequency!r}")
        if dt > dt_lim:
            digits = 4                  # enough digits that the limit and dt read differently
            while digits < 17 and f"{dt_lim:.{digits}g}" == f"{dt:.{digits}g}":
                digits += 1
            msg = (f"dt must be <= {dt_lim:.{digits}g} s, the stability limit (period / pi) of "
                   f"the stiffest caged particle (2.20)-(2.21) with the lightest particle and the "
                   f"stiffer of the pair and wall springs; got {dt:.{digits}g} s (lower "
                   "dt_fraction or set dt)")
            if self.dt_policy == "raise":
                raise ValueError(msg)
            warnings.warn(msg, RuntimeWarning, stacklevel=_stacklevel)
        return self

    def _check_hopper(self) -> None:
        """Wedge-hopper geometry (thesis ch. 8): angle range, walls only, the exit
        wider than a particle, the estimated fill below the top of the walls."""
        if self.exit_closed is not None and not isinstance(self.exit_closed, (bool, np.bool_)):
            raise ValueError(f"exit_closed must be True, False or None, got {self.exit_closed!r}")
        if self.hopper_angle_deg is None:
            if self.exit_closed is not None:
                raise ValueError("exit_closed is only for hoppers: set hopper_angle_deg too "
                                 f"(got exit_closed={self.exit_closed!r}, hopper_angle_deg=None)")
            return
        check_real("hopper_angle_deg", self.hopper_angle_deg, low=0.0, high=80.0)
        if self.periodic:
            raise ValueError("lateral must be 'walls' for a hopper (hopper_angle_deg is set), "
                             "got 'periodic'")
        if self.lid is not None:
            raise ValueError("lid must be None for a hopper (hopper_angle_deg is set)")
        if self.tilt_deg != 0.0 or self.gamma_h != 0.0:
            raise ValueError("tilt_deg and gamma_h must be 0 for a hopper (the wedge is symmetric "
                             "about the vertical)")
        h0 = self.hopper_fill_height()
        if self.wall_height is not None and not h0 + self.d_max < self.wall_height:
            raise ValueError(f"wall_height must exceed the fill height: n_particles = "
                             f"{self.n_particles} fill the wedge to about {h0:.4g} m above the "
                             f"exit (packing {HOPPER_PACKING}), got wall_height = "
                             f"{self.wall_height:.4g} m")

    def hopper_fill_height(self) -> float:
        """Estimated free-surface height h0 [m] above the exit plane of the
        scene's particles settled in the wedge at packing fraction
        :data:`HOPPER_PACKING`: ``W_e h + h^2 tan(theta_w) = N <pi d^2/4> / phi``."""
        if self.hopper_angle_deg is None:
            raise ValueError("hopper_fill_height needs a hopper scene (hopper_angle_deg set)")
        d2 = (self.d_max ** 3 - self.d_min ** 3) / (3 * (self.d_max - self.d_min)) \
            if self.d_max > self.d_min else self.d_min ** 2
        area = self.n_particles * math.pi * d2 / 4.0 / HOPPER_PACKING
        t = math.tan(math.radians(self.hopper_angle_deg))
        if t < 1e-12:
            return area / self.width
        return (-self.width + math.sqrt(self.width ** 2 + 4 * t * area)) / (2 * t)

    @property
    def hopper_height(self) -> float:
        """Height [m] of a hopper's walls above the exit plane: ``wall_height``,
        or 1.5 x the fill height + 2 W_e + the apex of a particle leaving at
        four times the drive's peak speed (so that splashed particles stay
        inside: at twice, a Table 8.1 bed at Gamma = 3.5 threw a disc over the
        wall top, about 2.8 times the peak speed up)."""
        if self.wall_height is not None:
            return float(self.wall_height)
        v = 4.0 * self.amplitude * 2.0 * math.pi * self.frequency
        apex = v * v / (2.0 * self.gravity) if self.gravity > 0 else 0.0
        return 1.5 * self.hopper_fill_height() + 2.0 * self.width + apex

    def _check_fit(self) -> None:
        """The initial grid (spacing 1.1 d_max, as :class:`dem.Simulation` places
        it) must fit below the lid, the side walls, or the default wall height
        of 1000 mean diameters: refused here before any memory is allocated."""
        if self.hopper_angle_deg is not None:
            return                  # checked by _check_hopper (the grid fills the wedge)
        spacing = 1.1 * self.d_max
        n_cols = int((self.width - (0.0 if self.periodic else 0.1 * self.d_max)) / spacing)
        if n_cols < 1:
            raise ValueError(f"width must hold at least one particle of d_max = {self.d_max:g} m, "
                             f"got {self.width:g} m")
        n_rows = math.ceil(self.n_particles / n_cols)
        top = (n_rows + 0.5) * spacing
        for name, limit in (("lid", self.lid), ("wall_height", self.wall_height),
                            ("the default wall height (1000 mean diameters)",
                             1000 * self.d_mean if self.wall_height is None else None)):
            if limit is not None and top > limit:
                raise ValueError(f"n_particles = {self.n_particles} do not fit: {n_rows} rows of "
                                 f"{n_cols} (grid spacing 1.1 d_max) need {top:.4g} m, above "
                                 f"{name} = {limit:.4g} m")

    # -------------------------------------------------------------- derived
    @property
    def d_mean(self) -> float:
        return 0.5 * (self.d_min + self.d_max)

    @property
    def periodic(self) -> bool:
        return self.lateral == "periodic"

    @property
    def amplitude(self) -> float:
        """Vertical drive amplitude ``a = Gamma g / w^2`` [m]."""
        w = 2 * math.pi * self.frequency
        return self.gamma * self.gravity / (w * w)

    @property
    def amplitude_h(self) -> float:
        """Horizontal drive amplitude ``Gamma_h g / w^2`` [m]."""
        w = 2 * math.pi * self.frequency
        return self.gamma_h * self.gravity / (w * w)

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
        kw: dict[str, Any] = dict(overlap=self.overlap, impact_velocity=self.impact_velocity,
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
    def from_dict(cls, data: Mapping) -> "Scene":
        """A scene from a mapping of field names to values (unknown keys refused)."""
        if not isinstance(data, Mapping):
            raise TypeError(f"data must be a mapping of scene fields, got {type(data).__name__}")
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = set(data) - names
        if unknown:
            raise ValueError(_unknown_keys(unknown, names))
        return cls(**data)

    @classmethod
    def from_toml(cls, path) -> "Scene":
        """Load a scene written by :meth:`to_toml` (or edited by hand)."""
        with open(path, "rb") as fh:
            try:
                data = tomllib.load(fh)
            except tomllib.TOMLDecodeError as exc:
                raise ValueError(f"path {str(path)!r} is not valid TOML: {exc}") from exc
            except UnicodeDecodeError as exc:
                raise ValueError(f"path {str(path)!r} is not a TOML text file (not UTF-8: "
                                 f"{exc.reason} at byte {exc.start})") from None
        try:
            table = _scene_table(data)
        except ValueError as exc:
            raise ValueError(f"path {str(path)!r}: {exc}") from None
        return cls.from_dict(table)

    @classmethod
    def from_toml_text(cls, text: str) -> "Scene":
        """A scene from TOML text (as :meth:`to_toml` returns it)."""
        if not isinstance(text, str):
            raise TypeError(f"text must be a str of TOML, got {type(text).__name__}")
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ValueError(f"text is not valid TOML: {exc}") from exc
        return cls.from_dict(_scene_table(data))

    def to_toml(self, path=None) -> str:
        """TOML text of the scene under ``[scene]`` (``None`` values and ``extra``
        are left out), written with tomli-w; also written to ``path`` if given.
        :meth:`from_toml_text` of it gives back an equal scene (but ``extra``)."""
        data = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if f.name != "extra" and getattr(self, f.name) is not None}
        text = tomli_w.dumps({"scene": data})
        if path is not None:
            with open(path, "w") as fh:
                fh.write(text)
        return text

    def replace(self, **changes) -> "Scene":
        """A copy with ``changes`` applied, validated (unknown fields refused)."""
        names = {f.name for f in dataclasses.fields(self)}
        unknown = set(changes) - names
        if unknown:
            raise ValueError(_unknown_keys(unknown, names))
        return dataclasses.replace(self, **changes)

    @classmethod
    def preset(cls, name: str, *, width_d: float | None = None, h0_d: float | None = None,
               printed: bool = False, variant: str | None = None, **overrides) -> "Scene":
        """The scene of one thesis simulation table (the names in :data:`PRESETS`:
        ``table_2_3`` ... ``table_8_2``; :func:`dem.table_names` also lists
        ``experiments_2_1``, the bead and lid masses of the experiments, which is
        not a scene), optionally resized.

        Sizing (in mean diameters ``d = (d_min + d_max) / 2``): ``width_d`` sets
        the container width ``W = width_d d`` (a hopper's exit width W_e), and
        ``h0_d`` the bed depth at rest, from which the particle count is derived:
        ``N = round(W/d h0/d)`` (the thesis's own rule: Table 3.1's 100 x 20 =
        2000 discs); for a hopper, the discs that fill its wedge to ``h0``
        (:func:`dem.hopper.particles_for_fill`). ``width_d`` alone keeps the
        table's N; ``h0_d`` alone keeps its width. Giving ``width_d`` with
        ``width=``, or ``h0_d`` with ``n_particles=``, is refused.

        Geometry comes from ``W_over_d`` and ``N``. The drive is the table's
        own (:data:`PRESET_DRIVES`: the printed ``f`` and ``Gamma`` where the
        table has them, else the thesis text's, e.g. 15 Hz and Gamma = 3 for
        Table 6.1); override it with ``frequency=`` and ``gamma=``.
        ``printed=True`` uses the printed springs, dashpots and time step instead
        of the formulas. ``variant`` takes one of the thesis's alternatives to a
        table's printed values (:data:`PRESET_VARIANTS`: ``table_3_1`` with
        ``"appendix_ii"``, mu_pp = mu_pw = 1.0); the scene keeps the table's name
        (so the studies still compare it with the thesis) and records the
        variant in ``extra["variant"]``; ``overrides`` apply after it.
        The hopper tables (8.1, 8.2) set ``hopper_angle_deg``
        (theta_w) and, for the closed Table 8.2, ``exit_closed=True``; ``width``
        is then the exit width W_e (see :mod:`dem.hopper`).
        """
        if not isinstance(name, str) or name not in PRESETS:
            hint = ""
            if isinstance(name, str) and name in table_names():
                hint = f" ({name!r} is a table of the thesis but not a simulated bed)"
            raise ValueError(f"name must be one of {list(PRESETS)}, got {name!r}{hint}")
        if not isinstance(printed, (bool, np.bool_)):
            raise ValueError(f"printed must be True or False, got {printed!r}")
        variants = PRESET_VARIANTS.get(name, {})
        if variant is not None and (not isinstance(variant, str) or variant not in variants):
            raise ValueError(f"variant of {name!r} must be None or one of {list(variants)}, got "
                             f"{variant!r}")
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = set(overrides) - names
        if unknown:
            raise ValueError(_unknown_keys(unknown, names))
        t = thesis_table(name)
        frequency, gamma, _ = PRESET_DRIVES[name]
        d_mean = 0.5 * (t["d_min"] + t["d_max"])
        e_pp = t["e_pp"]
        e_pw = t.get("e_pw", e_pp)
        kn_pp_f = contact_parameters(e_pp, diameter=d_mean, density=t["rho"]).kn
        kn_pw_f = contact_parameters(e_pw, diameter=d_mean, density=t["rho"], wall=True).kn
        data = dict(
            n_particles=int(t["N"]), d_min=t["d_min"], d_max=t["d_max"], density=t["rho"],
            width=t.get("W_over_d", t.get("We_over_d", 10)) * d_mean,
            lateral=t.get("lateral", "walls"), frequency=t.get("f", frequency),
            gamma=t.get("Gamma", t.get("Gamma_v", gamma)), gamma_h=t.get("Gamma_h", 0.0),
            e_pp=e_pp, e_pw=e_pw, mu_pp=t["mu_pp"], mu_pw=t["mu_pw"],
            # tangential/normal ratios as printed (e.g. Table 2.3 prints ks_pw = kn_pw / 10)
            ks_ratio_pp=t["ks_pp"] / t["kn_pp"], ks_ratio_pw=t["ks_pw"] / t["kn_pw"],
            name=name, source="printed" if printed else "formulas",
            extra={"table": t, "formula_kn_pp": kn_pp_f, "formula_kn_pw": kn_pw_f},
        )
        if name in HOPPERS:
            data["hopper_angle_deg"] = float(t["theta_w_deg"])
            if name == "table_8_2":
                data["exit_closed"] = True
        if printed:
            data.update(kn_pp=t["kn_pp"], nu_pp=t["nu_pp"], ks_pp=t["ks_pp"],
                        kn_pw=t["kn_pw"], nu_pw=t["nu_pw"], ks_pw=t["ks_pw"])
            if "dt" in t:
                data["dt"] = t["dt"]
        if variant is not None:
            changes, _why = variants[variant]
            data.update(changes)
            data["extra"] = {**data["extra"], "variant": variant}
        data.update(overrides)
        d_mean = 0.5 * (data["d_min"] + data["d_max"])
        if width_d is not None:
            if "width" in overrides:
                raise ValueError("give width_d (in diameters) or width (in metres), not both")
            width_d = check_real("width_d", width_d, low=0.0, low_open=True, high=1e6)
            data["width"] = width_d * d_mean
        if h0_d is not None:
            if "n_particles" in overrides:
                raise ValueError("give h0_d (depth in diameters) or n_particles, not both")
            h0_d = check_real("h0_d", h0_d, low=0.0, low_open=True, high=1e6)
            if name in HOPPERS:
                from .hopper import particles_for_fill
                data["n_particles"] = particles_for_fill(cls(**data), h0_d * d_mean)
            else:
                n = int(round(data["width"] / d_mean * h0_d))
                if n < 1:
                    raise ValueError(f"h0_d = {h0_d:g} in a bed {data['width'] / d_mean:g} d wide "
                                     "holds no particle: give a deeper or wider bed")
                data["n_particles"] = n
        return cls(**data)

    @property
    def is_hopper(self) -> bool:
        """A wedge hopper (``hopper_angle_deg`` set; thesis ch. 8)."""
        return self.hopper_angle_deg is not None


def _scene_table(data: dict) -> dict:
    """The scene's table of a TOML document: ``[scene]`` (nothing else beside
    it) or, without it, the document's own keys (refused when empty: an empty
    file is not a scene)."""
    if not data:
        raise ValueError("the TOML holds no [scene] table and no scene keys (an empty file "
                         "would silently be the default bed): write a [scene] table")
    if "scene" not in data:
        return data
    other = sorted(k for k in data if k != "scene")
    if other:
        raise ValueError(f"unknown top-level table(s) or keys {other} beside [scene]: a scene "
                         f"file holds only the [scene] table")
    table = data["scene"]
    if not isinstance(table, dict):
        raise ValueError(f"scene must be a TOML table, got {table!r}")
    return table


def _check_choice(name: str, value, allowed: tuple) -> None:
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"{name} must be one of {list(allowed)}, got {value!r}")


def _normalise(name: str, value):
    """numpy scalars to Python ones; whole numbers in float fields to float
    (so that equal scenes write equal TOML). Wrong types are left for
    :meth:`Scene.validate` to refuse by name."""
    if name == "extra":
        return dict(value) if isinstance(value, Mapping) else value
    if name == "exit_closed" and isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.str_):
        return str(value)
    if name in _STR_FIELDS or value is None or isinstance(value, (bool, np.bool_)):
        return value
    if name in _INT_FIELDS:
        return int(value) if isinstance(value, np.integer) else value
    if isinstance(value, (numbers.Real, np.floating, np.integer)):
        try:
            return float(value)
        except OverflowError:
            raise ValueError(f"{name} must be finite, got {value!r}") from None
    return value


assert set(PRESETS) <= set(table_names())
assert set(PRESET_DRIVES) == set(PRESETS)
