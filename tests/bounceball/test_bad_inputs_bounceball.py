"""Bad-input catalogue for every public ``bounceball`` entry point (issue 12).

Data-driven: ``ENTRIES`` is a table of (function, valid keyword arguments,
parameter specs). From each spec the catalogue derives the bad values of its
kind -- NaN, +-inf, below/above the documented range, zero where excluded,
``True`` for a number, strings, ``None``, lists, empty and wrong-shape arrays,
complex numbers, huge values -- and the numpy scalars that must be accepted
(``np.float64``, ``np.float32`` when exact, ``np.int64``/``np.int32``) and give
the same result as the Python number. A new entry point joins by adding one
row; ``test_every_entry_point_has_a_row`` fails until it does, and
``test_every_parameter_has_a_spec`` fails when a parameter is added without
one.

Every case runs in one watched child process (``run_isolated``: a per-case
timeout, crash detection, restart after a hang or crash). Each case must end
as expected:

* ``raise``: a ``ValueError`` or ``TypeError`` whose message names the
  parameter (as a whole word, case-insensitive: ``Gamma`` names ``gamma``);
* ``same``: return, with the same result as the base call;
* ``ok``: return, with no NaN anywhere in the result;
* ``either``: ``ok``, or ``raise`` (edge values such as a range end or a huge
  number where the answer may legitimately be an error).

No case may crash the process, hang, raise anything else (``SystemError``,
``RuntimeError``, ``ZeroDivisionError``, ...) or return NaN.
"""
from __future__ import annotations

import hashlib
import inspect
import math
import pathlib
import re
import sys
from dataclasses import dataclass, fields, is_dataclass

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import bounceball as bb
from bounceball import hopper, units
from bounceball import plot as bbplot
from bounceball.validation import GAMMA_MAX, M_MAX, M_MAX_NUMERIC, MAX_FLIGHTS, TOL_MAX
from bounceball.flight import gap_far
_TESTS = pathlib.Path(__file__).resolve().parents[1]       # tests/: shared helpers; siblings
sys.path[:0] = [str(_TESTS), str(_TESTS / "bounceball"), str(_TESTS / "dem")]  # children load us by path
from _catalogue import (TIMEOUT, CliCase, Opt, _check_cli, _with, cli_values,  # noqa: E402,F401
                        drawn_with, new_axes, new_figure)

TWO_PI = 2 * math.pi
NAN, INF = float("nan"), float("inf")


# --- parameter kinds -------------------------------------------------------------

@dataclass(frozen=True)
class Real:
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    optional: bool = False      # None is a valid value


@dataclass(frozen=True)
class Int:
    low: int = 0
    high: int | None = None


@dataclass(frozen=True)
class Bool:
    pass


@dataclass(frozen=True)
class Choice:
    options: tuple
    numeric: bool = False       # options are numbers (numpy ints must work, bools not)


@dataclass(frozen=True)
class Gammas:
    optional: bool = False      # None is a valid value


@dataclass(frozen=True)
class Custom:
    """Hand-written (label, value, expectation) rows, for parameters that are
    not numbers (tables, Axes, colours, markers ...)."""
    rows: tuple


@dataclass(frozen=True)
class Make:
    """A value built in the child process just before the call (a fresh
    figure, a result object): ``Make(factory)``."""
    factory: object

    def __repr__(self):
        return f"Make({getattr(self.factory, '__name__', self.factory)})"


@dataclass(frozen=True)
class Pair:                     # (phase, velocity) guess
    optional: bool = True


def _bad_common(optional: bool):
    out = [("str", "1.0", "raise"), ("word", "abc", "raise"), ("complex", 1 + 1j, "raise"),
           ("dict", {"a": 1}, "raise")]
    out.append(("None", None, "either" if optional else "raise"))
    return out


def values_for(spec, base):
    """(label, value, expectation) for one parameter."""
    out = []
    if isinstance(spec, Real):
        out += _bad_common(spec.optional)
        out += [("nan", NAN, "raise"), ("inf", INF, "raise"), ("-inf", -INF, "raise"),
                ("bool", True, "raise"), ("list", [base], "raise"),
                ("array2", np.array([base, base]), "raise"), ("empty", np.array([]), "raise"),
                ("array0d", np.array(base), "either"), ("np.nan", np.float64(NAN), "raise")]
        out.append(("np.float64", np.float64(base), "same"))
        if float(np.float32(base)) == base:
            out.append(("np.float32", np.float32(base), "same"))
        if float(base).is_integer() and abs(base) < 2 ** 31:
            out += [("int", int(base), "same"), ("np.int64", np.int64(int(base)), "same")]
        if spec.low is not None:
            below = spec.low - max(1.0, abs(spec.low))
            out.append(("below", below, "raise"))
            out.append(("low", spec.low, "raise" if spec.low_open else "either"))
            if spec.low == 0:
                out.append(("-tiny", -1e-300, "raise"))
        else:
            out.append(("-huge", -1e300, "either"))
        if spec.high is not None:
            out.append(("above", spec.high + max(1.0, abs(spec.high)), "raise"))
            out.append(("high", spec.high, "raise" if spec.high_open else "either"))
            out.append(("huge", 1e300, "raise"))
        else:
            out.append(("huge", 1e300, "either"))
        if spec.low is None or spec.low < 0 < (spec.high if spec.high is not None else INF):
            out.append(("zero", 0.0, "either"))
        out.append(("negative", -1.0, "either" if spec.low is None or spec.low <= -1 else "raise"))
    elif isinstance(spec, Int):
        out += _bad_common(False)
        out += [("float", 2.5, "raise"), ("float_int", float(base), "raise"),
                ("nan", NAN, "raise"), ("inf", INF, "raise"), ("bool", True, "raise"),
                ("False", False, "raise"), ("list", [base], "raise"),
                ("array2", np.array([base, base]), "raise"), ("empty", np.array([], int), "raise"),
                ("np.float64", np.float64(base), "raise"),
                ("np.int64", np.int64(base), "same"), ("np.int32", np.int32(base), "same"),
                ("below", spec.low - 1, "raise"), ("low", spec.low, "either"),
                ("very_negative", -10 ** 30, "raise")]
        if spec.high is not None:
            out += [("above", spec.high + 1, "raise"), ("huge", 10 ** 30, "raise"),
                    ("giant", 10 ** 400, "raise")]
        else:
            out += [("huge", 10 ** 30, "either")]
    elif isinstance(spec, Bool):
        out += _bad_common(False)
        out += [("int1", 1, "raise"), ("int0", 0, "raise"), ("float", 1.0, "raise"),
                ("nan", NAN, "raise"), ("list", [base], "raise"),
                ("np.bool_", np.bool_(base), "same"), ("other", not base, "ok")]
    elif isinstance(spec, Choice):
        out += [("unknown", "colour", "raise"), ("int", 5, "raise"), ("None", None, "raise"),
                ("list", [base], "raise"), ("nan", NAN, "raise"), ("empty", "", "raise")]
        for opt in spec.options:
            out.append((f"option={opt}", opt, "ok"))
        if spec.numeric:
            out += [("bool", True, "raise"), ("np.int64", np.int64(base), "same"),
                    ("float", float(base), "raise")]
    elif isinstance(spec, Gammas):
        out += [("empty", [], "raise"), ("empty_array", np.array([]), "raise"),
                ("2d", [[1.5, 2.0], [2.5, 3.0]], "raise"), ("str", "2.0", "raise"),
                ("strings", ["a"], "raise"), ("nan", [1.5, NAN], "raise"),
                ("inf", [INF], "raise"), ("negative", [-1.0, 2.0], "raise"),
                ("huge", [1e300], "raise"), ("above", [GAMMA_MAX * 2], "raise"),
                ("bools", [True, False], "raise"),
                ("None", None, "either" if spec.optional else "raise"),
                ("ragged", [[1.0], [2.0, 3.0]], "raise"), ("complex", [1 + 1j], "raise"),
                ("dict", {"a": 1.0}, "raise"),
                ("tuple", tuple(base), "same"), ("array", np.array(base), "same"),
                ("float32", np.array(base, dtype=np.float32), "same"),
                ("np.float64 items", [np.float64(x) for x in base], "same"),
                ("scalar", base[0], "ok"), ("np scalar", np.float64(base[0]), "ok")]
        if all(float(x).is_integer() for x in base):
            out.append(("ints", np.array(base, dtype=np.int64), "same"))
    elif isinstance(spec, Pair):
        out += [("nan", (NAN, NAN), "raise"), ("short", (1.0,), "raise"),
                ("long", (1.0, 2.0, 3.0), "raise"), ("str", "ab", "raise"),
                ("2d", ((1.0, 2.0), (3.0, 4.0)), "raise"), ("inf", (INF, 3.0), "raise"),
                ("huge", (1.0, 1e300), "raise"), ("None", None, "either"),
                ("array", np.array(base), "same"),
                ("np items", (np.float64(base[0]), np.float64(base[1])), "same")]
    elif isinstance(spec, Custom):
        out += list(spec.rows)
    else:  # pragma: no cover
        raise TypeError(spec)
    return out


# --- entry points ---------------------------------------------------------------

_CACHE: dict = {}


def attractor_signature(decimals=4):
    """``Attractor.signature`` of one fixed attractor."""
    if "att" not in _CACHE:
        _CACHE["att"] = bb.flight_times(2.5, 0.5, n_transient=200, n_record=60)
    return _CACHE["att"].signature(decimals)


def lyapunov_positive(z=3.0):
    """``LyapunovExponent.positive`` of one fixed estimate."""
    if "lam" not in _CACHE:
        _CACHE["lam"] = bb.lyapunov_exponent(1.6, 0.5, n_transient=100, n_record=400, n_blocks=4)
    return _CACHE["lam"].positive(z)


def trajectory_to_frame():
    """``Trajectory.to_frame`` of one fixed trajectory."""
    return bb.trajectory(2.5, 0.5, 1.0, points_per_cycle=20).to_frame()


def symbolic_derive():
    return bb.symbolic.derive()


# --- bounceball.plot: every drawing call runs on a fresh figure (Agg) and
# returns what it drew (line data, images, texts, limits), so "same" compares
# pictures and "ok" means nothing non-finite was drawn where a number is
def _drawn_summary(out):
    from matplotlib.axes import Axes
    if isinstance(out, Axes):
        items = []
        for ln in out.get_lines():
            items.append(("line", np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float),
                          ln.get_marker(), float(ln.get_markersize()), repr(ln.get_color()),
                          ln.get_label()))
        for im in out.get_images():
            items.append(("image", np.asarray(im.get_array()), tuple(im.get_extent())))
        for leg in [out.get_legend(), *[a for a in out.artists if type(a).__name__ == "Legend"]]:
            if leg is not None:
                items.append(("legend", tuple(t.get_text() for t in leg.get_texts())))
        items.append(("text", out.get_xlabel(), out.get_ylabel(), out.get_title()))
        items.append(("limits", tuple(out.get_xlim()), tuple(out.get_ylim())))
        return items
    if isinstance(out, pathlib.Path):
        return (out.name, out.stat().st_size > 0)
    return out


drawn = drawn_with(_drawn_summary)   # plot entry -> what it drew


def scratch(name):
    """A path in the child's scratch folder (its working directory)."""
    def make():
        return pathlib.Path.cwd() / name
    make.__name__ = f"scratch({name})"
    return make


def small_diagram():
    if "diagram" not in _CACHE:
        _CACHE["diagram"] = bb.bifurcation_diagram([2.0, 2.5, 3.0], 0.5, n_transient=50,
                                                   n_record=8)
    return _CACHE["diagram"].copy()


def small_lyapunov():
    return bb.lyapunov_sweep([1.5, 2.0, 4.0], 0.0, n_transient=20, n_record=40, n_blocks=4)


def small_trajectory():
    return bb.trajectory(2.5, 0.5, 1.0, points_per_cycle=20)


def small_basins():
    if "basins" not in _CACHE:
        _CACHE["basins"] = bbplot.basin_map(2.0, 0.5, 3, 2, n_transient=50, n_record=20)
    return _CACHE["basins"]


def basin_map_to_frame():
    """``BasinMap.to_frame`` of one fixed basin map."""
    return small_basins().to_frame()


def hopper_curve():
    return hopper.discharge_curve([1.5, 2.0, 2.5], 0.2)


def _frame_rows(make_base, columns, what):
    """Bad tables: not a table, missing a column, empty, text in a number column."""
    def missing(col):
        def make():
            return make_base().drop(columns=[col])
        make.__name__ = f"{what} without {col}"
        return make

    def emptied():
        return make_base().iloc[:0]

    def words():
        df = make_base()
        df[columns[0]] = "abc"
        return df
    rows = [("base table", Make(make_base), "same"), ("None", None, "raise"),
            ("str", "table", "raise"), ("int", 3, "raise"), ("dict", {"a": 1}, "raise"),
            ("list", [1.0, 2.0], "raise"), ("empty", Make(emptied), "raise"),
            ("text column", Make(words), "raise")]
    rows += [(f"no {c}", Make(missing(c)), "raise") for c in columns]
    return Custom(tuple(rows))


AXES = Custom((("None", None, "ok"), ("axes", Make(new_axes), "ok"), ("str", "ax", "raise"),
               ("int", 1, "raise"), ("figure", Make(new_figure), "raise")))
AXES_REQUIRED = Custom((("axes", Make(new_axes), "ok"), ("None", None, "raise"),
                        ("str", "ax", "raise"), ("figure", Make(new_figure), "raise")))
COLOR = Custom((("name", "red", "ok"), ("cycle", "C2", "ok"), ("rgb", (0.1, 0.2, 0.3), "ok"),
                ("grey", "0.5", "ok"), ("unknown", "colour", "raise"), ("int", 5, "raise"),
                ("nan", NAN, "raise"), ("short tuple", (0.1, 0.2), "raise"),
                ("out of range", (2.0, 0.0, 0.0), "raise"), ("dict", {"a": 1}, "raise")))
TEXT = Custom((("text", "a label", "ok"), ("empty", "", "ok"), ("int", 3, "raise"),
               ("nan", NAN, "raise"), ("list", ["a"], "raise"), ("None", None, "raise")))
TEXT_OPTIONAL = Custom(TEXT.rows[:-1] + (("None", None, "ok"),))


@dataclass(frozen=True)
class Entry:
    name: str
    func: object
    kwargs: dict
    specs: dict


GAMMA = Real(0.0, GAMMA_MAX)
HOPPER_GAMMA = Real(0.0, hopper.MODEL_GAMMA_MAX)   # the hopper model ends at Gamma'_2 (7.5)
E = Real(0.0, 1.0)
PHASE = Real(-1e6, 1e6)
VEL = Real(-1e6, 1e6, optional=True)
TOL = Real(0.0, TOL_MAX, low_open=True)
FREQ = Real(0.0, low_open=True)
G = Real(0.0, low_open=True)
FAST = dict(tol=1e-13, chatter_tol=1e-13)

ENTRIES = [
    Entry("orbit", bb.orbit,
          dict(gamma=2.5, restitution=0.5, n_impacts=20, phase0=0.25, velocity0=3.0, apex=True,
               **FAST),
          dict(gamma=GAMMA, restitution=E, n_impacts=Int(1, MAX_FLIGHTS), phase0=PHASE,
               velocity0=VEL, tol=TOL, chatter_tol=TOL, apex=Bool())),
    Entry("trajectory", bb.trajectory,
          dict(gamma=2.5, restitution=0.5, n_cycles=2.0, phase0=0.25, velocity0=3.0,
               points_per_cycle=50, skip_cycles=1.0),
          dict(gamma=GAMMA, restitution=E, n_cycles=Real(0.0, low_open=True), phase0=PHASE,
               velocity0=VEL, points_per_cycle=Int(2), skip_cycles=Real(0.0))),
    Entry("flight_times", bb.flight_times,
          dict(gamma=2.5, restitution=0.5, phase0=0.25, velocity0=3.0, n_transient=200,
               n_record=60, max_period=16, period_tol=1e-7, max_transient=400,
               min_flight_time=0.01, n_lyapunov=200, seed=0, max_kicks=1, **FAST),
          dict(gamma=GAMMA, restitution=E, phase0=PHASE, velocity0=VEL,
               n_transient=Int(0, MAX_FLIGHTS), n_record=Int(3, MAX_FLIGHTS),
               max_period=Int(1, MAX_FLIGHTS), period_tol=Real(0.0, 1e-2, low_open=True),
               max_transient=Int(0, MAX_FLIGHTS), min_flight_time=Real(0.0),
               n_lyapunov=Int(2, MAX_FLIGHTS), seed=Int(0), max_kicks=Int(0, 100),
               tol=TOL, chatter_tol=TOL)),
    Entry("attractors", bb.attractors,
          dict(gamma=2.5, restitution=0.5, n_starts=3, seed=0, max_relative_velocity=4.0,
               n_transient=200, n_record=60, max_transient=400, n_lyapunov=200),
          dict(gamma=GAMMA, restitution=E, n_starts=Int(1, 100_000), seed=Int(0),
               max_relative_velocity=Real(0.0, low_open=True, optional=True))),
    Entry("lyapunov_exponent", bb.lyapunov_exponent,
          dict(gamma=1.6, restitution=0.5, phase0=0.25, velocity0=3.0, n_transient=100,
               n_record=400, n_blocks=4, **FAST),
          dict(gamma=GAMMA, restitution=E, phase0=PHASE, velocity0=VEL,
               n_transient=Int(0, MAX_FLIGHTS), n_record=Int(4, MAX_FLIGHTS),
               n_blocks=Int(2, 10_000), tol=TOL, chatter_tol=TOL)),
    Entry("fixed_points", bb.fixed_points, dict(gamma=2.5, restitution=0.5, m=1),
          dict(gamma=GAMMA, restitution=E, m=Int(1, M_MAX))),
    Entry("jacobian", bb.jacobian, dict(gamma=2.5, restitution=0.5, m=1, branch=1),
          dict(gamma=GAMMA, restitution=E, m=Int(1, M_MAX), branch=Choice((1, -1), True))),
    Entry("map_jacobian", bb.map_jacobian,
          dict(phase=0.5, velocity=3.5, gamma=2.5, restitution=0.5, m=1, h=1e-6),
          dict(phase=PHASE, velocity=Real(-1e6, 1e6), gamma=GAMMA, restitution=E,
               m=Int(1, M_MAX_NUMERIC), h=Real(1e-10, 1e-2))),
    Entry("find_fixed_point", bb.find_fixed_point,
          dict(gamma=2.5, restitution=0.5, m=1, guess=(1.15, 3.15)),
          dict(gamma=GAMMA, restitution=E, m=Int(1, M_MAX_NUMERIC), guess=Pair())),
    Entry("thresholds", bb.thresholds, dict(restitution=0.5, m=1),
          dict(restitution=E, m=Int(1, M_MAX))),
    Entry("stability_boundary", bb.stability_boundary, dict(restitution=0.5, m=1, xtol=1e-6),
          dict(restitution=E, m=Int(1, M_MAX_NUMERIC), xtol=Real(1e-15, 1e-2))),
    Entry("restitution_from_threshold", bb.restitution_from_threshold,
          dict(gamma_c=1.75, kind="saddle-node", m=1),
          dict(gamma_c=Real(0.0, math.pi, low_open=True),
               kind=Choice(("saddle-node", "period-doubling")), m=Int(1, M_MAX))),
    Entry("bifurcation_diagram", bb.bifurcation_diagram,
          dict(gammas=[2.0, 2.5], restitution=0.5, quantity="flight_time", mode="restart",
               n_transient=50, n_record=10, phase0=0.25, velocity0=3.0, n_starts=2, seed=0,
               min_flight_time=0.0, **FAST),
          dict(gammas=Gammas(), restitution=E, quantity=Choice(tuple(bb.QUANTITIES)),
               mode=Choice(tuple(bb.MODES)), n_transient=Int(0, MAX_FLIGHTS),
               n_record=Int(1, MAX_FLIGHTS), phase0=PHASE, velocity0=VEL,
               n_starts=Int(1, 1000), seed=Int(0), min_flight_time=Real(0.0), tol=TOL,
               chatter_tol=TOL)),
    Entry("lyapunov_sweep", bb.lyapunov_sweep,
          dict(gammas=[1.5, 2.0], restitution=0.5, n_transient=50, n_record=100, n_blocks=4,
               phase0=0.25, velocity0=3.0, **FAST),
          dict(gammas=Gammas(), restitution=E, n_transient=Int(0, MAX_FLIGHTS),
               n_record=Int(4, MAX_FLIGHTS), n_blocks=Int(2, 10_000), phase0=PHASE,
               velocity0=VEL, tol=TOL, chatter_tol=TOL)),
    Entry("gamma_flight_reaches_period", bb.gamma_flight_reaches_period, dict(m=1),
          dict(m=Int(1, M_MAX))),
    Entry("gamma_star", bb.gamma_star, dict(m=1), dict(m=Int(1, M_MAX - 1))),
    Entry("two_ball", bb.two_ball,
          dict(gamma=4.0, start_a=0.0, start_b=TWO_PI, restitution=0.0, transient_cycles=20,
               n_cycles=2, points_per_cycle=50),
          dict(gamma=GAMMA, start_a=PHASE, start_b=PHASE, restitution=E,
               transient_cycles=Int(0, 1_000_000), n_cycles=Int(1, 10_000_000),
               points_per_cycle=Int(2))),
    Entry("kink_possible", bb.kink_possible, dict(gamma=4.0, restitution=0.0),
          dict(gamma=GAMMA, restitution=E)),
    Entry("hopper.takeoff_landing", hopper.takeoff_landing, dict(gamma=2.0),
          dict(gamma=Real(1.0, GAMMA_MAX, low_open=True))),
    Entry("hopper.discharge_ratio", hopper.discharge_ratio, dict(gamma=2.0, dphi=0.125),
          dict(gamma=HOPPER_GAMMA, dphi=Real(0.0, TWO_PI, low_open=True, high_open=True))),
    Entry("hopper.bed_cycle", hopper.bed_cycle, dict(gamma=2.0),
          dict(gamma=Real(1.0, hopper.MODEL_GAMMA_MAX, low_open=True))),
    Entry("hopper.discharge_rate", hopper.discharge_rate,
          dict(gamma=2.0, dphi=0.125, bulk_density=1500.0, outlet_diameter=0.01,
               particle_diameter=1e-3, g=9.81, c=0.58, k=1.4),
          dict(gamma=HOPPER_GAMMA, dphi=Real(0.0, TWO_PI, low_open=True, high_open=True),
               bulk_density=Real(0.0, low_open=True), outlet_diameter=Real(0.0, low_open=True),
               particle_diameter=Real(0.0), g=G, c=Real(0.0, low_open=True), k=Real(0.0))),
    Entry("hopper.discharge_curve", hopper.discharge_curve, dict(gammas=[1.5, 2.0], dphi=0.125),
          dict(gammas=Gammas(), dphi=Real(0.0, TWO_PI, low_open=True, high_open=True))),
    Entry("hopper.validity_limit", hopper.validity_limit, dict(dphi=0.125),
          dict(dphi=Real(0.0, TWO_PI, high_open=True))),
    Entry("units.omega", units.omega, dict(frequency=20.0), dict(frequency=FREQ)),
    Entry("units.gamma_from_amplitude", units.gamma_from_amplitude,
          dict(amplitude=1e-3, frequency=20.0, g=9.81),
          dict(amplitude=Real(0.0), frequency=FREQ, g=G)),
    Entry("units.amplitude_from_gamma", units.amplitude_from_gamma,
          dict(gamma=2.0, frequency=20.0, g=9.81), dict(gamma=Real(0.0), frequency=FREQ, g=G)),
    Entry("units.length_scale", units.length_scale, dict(frequency=20.0, g=9.81),
          dict(frequency=FREQ, g=G)),
    Entry("units.velocity_scale", units.velocity_scale, dict(frequency=20.0, g=9.81),
          dict(frequency=FREQ, g=G)),
    Entry("units.to_dimensionless", units.to_dimensionless,
          dict(height=0.01, velocity=0.25, time=0.05, frequency=20.0, g=9.81),
          dict(height=Real(optional=True), velocity=Real(optional=True),
               time=Real(optional=True), frequency=FREQ, g=G)),
    Entry("units.to_si", units.to_si, dict(P=0.5, V=0.25, phi=1.5, frequency=20.0, g=9.81),
          dict(P=Real(optional=True), V=Real(optional=True), phi=Real(optional=True),
               frequency=FREQ, g=G)),
    Entry("symbolic.derive", symbolic_derive, {}, {}),
    Entry("Attractor.signature", attractor_signature, dict(decimals=4),
          dict(decimals=Int(0, 15))),
    Entry("LyapunovExponent.positive", lyapunov_positive, dict(z=3.0),
          dict(z=Real(0.0, 100.0))),
    Entry("Trajectory.to_frame", trajectory_to_frame, {}, {}),
    # bounceball.plot
    Entry("plot.save_figure", drawn(bbplot.save_figure),
          dict(fig=Make(new_figure), path=Make(scratch("f.png")), dpi=50.0),
          dict(fig=Custom((("figure", Make(new_figure), "ok"), ("None", None, "raise"),
                           ("str", "fig", "raise"), ("axes", Make(new_axes), "raise"))),
               path=Custom((("png", Make(scratch("f.png")), "ok"), ("pdf", "f.pdf", "ok"),
                            ("svg", "f.svg", "ok"), ("str", "f.png", "same"),
                            ("no folder", "/no/such/folder/f.png", "raise"),
                            ("suffix", "f.xyz", "raise"), ("no suffix", "f", "raise"),
                            ("int", 5, "raise"), ("None", None, "raise"),
                            ("list", ["f.png"], "raise"))),
               dpi=Real(0.0, 2400.0, low_open=True, optional=True))),
    Entry("plot.threshold_marks", bbplot.threshold_marks,
          dict(restitution=0.0, gamma_max=8.0, gamma_min=1.0),
          dict(restitution=E, gamma_max=GAMMA,
               gamma_min=Real(0.0, GAMMA_MAX))),
    Entry("plot.mark_thresholds", drawn(bbplot.mark_thresholds),
          dict(ax=Make(new_axes), marks={"a": 0.3, "b": (0.6, "second")}, legend=True,
               top_labels=True, colors=None, legend_kw=None, group=None),
          dict(ax=AXES_REQUIRED,
               marks=Custom((("dict", {"a": 0.5}, "ok"), ("empty", {}, "ok"),
                             ("described", {"a": (0.5, "text")}, "ok"),
                             ("nan", {"a": NAN}, "raise"), ("inf", {"a": INF}, "raise"),
                             ("text value", {"a": "x"}, "raise"), ("bool", {"a": True}, "raise"),
                             ("long tuple", {"a": (0.5, "t", 3)}, "raise"),
                             ("list", [0.5], "raise"), ("None", None, "raise"),
                             ("str", "a", "raise"))),
               legend=Bool(), top_labels=Bool(),
               colors=Custom((("None", None, "ok"), ("list", ["r", "b"], "ok"),
                              ("short", ["r"], "raise"), ("unknown", ["colour", "r"], "raise"),
                              ("str", "rb", "raise"), ("int", 3, "raise"))),
               legend_kw=Custom((("None", None, "ok"), ("empty", {}, "ok"),
                                 ("fontsize", {"fontsize": 9}, "ok"),
                                 ("unknown key", {"colour": 1}, "raise"),
                                 ("str", "x", "raise"), ("list", [1], "raise"))),
               group=TEXT_OPTIONAL)),
    Entry("plot.plot_bifurcation", drawn(bbplot.plot_bifurcation),
          dict(diagram=Make(small_diagram), ax=None, thresholds="auto", hue=None, color="k",
               marker=",", markersize=1.0, label=None),
          dict(diagram=_frame_rows(small_diagram, ("gamma", "value"), "diagram"), ax=AXES,
               thresholds=Custom((("auto", "auto", "ok"), ("None", None, "ok"), ("empty", {}, "ok"),
                                  ("dict", {"x": 2.2}, "ok"), ("unknown", "colour", "raise"),
                                  ("int", 5, "raise"), ("nan", {"x": NAN}, "raise"),
                                  ("list", [2.2], "raise"))),
               hue=Custom((("None", None, "ok"), ("column", "quantity", "ok"),
                           ("unknown", "colour", "raise"), ("int", 5, "raise"),
                           ("list", ["gamma"], "raise"))),
               color=COLOR,
               marker=Custom(((",", ",", "ok"), ("dot", ".", "ok"), ("circle", "o", "ok"),
                              ("unknown", "colour", "raise"), ("None", None, "raise"),
                              ("nan", NAN, "raise"), ("list", ["o"], "raise"))),
               markersize=Real(0.0, 1000.0), label=TEXT_OPTIONAL)),
    Entry("plot.plot_lyapunov", drawn(bbplot.plot_lyapunov),
          dict(lyapunov=Make(small_lyapunov), ax=None, color="C3"),
          dict(lyapunov=_frame_rows(small_lyapunov, ("gamma", "lyapunov"), "lyapunov"), ax=AXES,
               color=COLOR)),
    Entry("plot.plot_trajectory", drawn(bbplot.plot_trajectory),
          dict(trajectory=Make(small_trajectory), ax=None, ball_label="ball", plate_label="plate",
               color="C3"),
          dict(trajectory=Custom(_frame_rows(lambda: small_trajectory().to_frame(),
                                             ("phase", "ball", "plate"), "trajectory").rows
                                 + (("Trajectory", Make(small_trajectory), "same"),)),
               ax=AXES, ball_label=TEXT, plate_label=TEXT, color=COLOR)),
    Entry("plot.basin_map", bbplot.basin_map,
          dict(gamma=2.0, restitution=0.5, n_phase=3, n_velocity=2, max_relative_velocity=4.0,
               jitter=True, seed=0),
          dict(gamma=GAMMA, restitution=E, n_phase=Int(2, 1024), n_velocity=Int(2, 1024),
               max_relative_velocity=Real(0.0, 1e6, low_open=True, optional=True),
               jitter=Bool(), seed=Int(0))),
    Entry("plot.plot_basins", drawn(bbplot.plot_basins),
          dict(basins=Make(small_basins), ax=None, fixed_points=True, cmap="tab10"),
          dict(basins=Custom((("BasinMap", Make(small_basins), "same"), ("None", None, "raise"),
                              ("frame", Make(basin_map_to_frame), "raise"),
                              ("str", "basins", "raise"))),
               ax=AXES, fixed_points=Bool(),
               cmap=Custom((("tab10", "tab10", "ok"), ("viridis", "viridis", "ok"),
                            ("unknown", "colour", "raise"), ("int", 5, "raise"),
                            ("None", None, "raise"), ("list", ["r"], "raise"))))),
    Entry("plot.plot_hopper", drawn(bbplot.plot_hopper),
          dict(dphi=(0.05, 0.2), gammas=[1.0, 1.5, 2.0, 2.5], ax=None),
          dict(dphi=Custom((("one", 0.2, "ok"), ("list", [0.05, 0.2], "same"),
                            ("array", np.array([0.05, 0.2]), "same"),
                            ("curve", Make(hopper_curve), "ok"), ("empty", (), "raise"),
                            ("nan", NAN, "raise"), ("zero", 0.0, "raise"),
                            ("negative", (-0.1,), "raise"), ("2 pi", TWO_PI, "raise"),
                            ("str", "0.2", "raise"), ("None", None, "raise"),
                            ("bool", True, "raise"), ("inf in list", (0.1, INF), "raise"))),
               gammas=Gammas(optional=True), ax=AXES)),
    Entry("BasinMap.to_frame", basin_map_to_frame, {}, {}),
]
BY_NAME = {e.name: e for e in ENTRIES}


@dataclass(frozen=True)
class Case:
    entry: str
    param: str | None       # None: the base call / an unknown keyword
    label: str
    value: object
    expect: str


def build_cases() -> list[Case]:
    cases = []
    for e in ENTRIES:
        cases.append(Case(e.name, None, "base", None, "ok"))
        if e.specs:
            cases.append(Case(e.name, "colour", "unknown keyword", 1, "raise"))
        for p, spec in e.specs.items():
            for label, value, expect in values_for(spec, e.kwargs[p]):
                cases.append(Case(e.name, p, label, value, expect))
    return cases


CASES = build_cases()


# --- running one case (in the child process) -----------------------------------

def _digest(obj, h=None):
    """Canonical hash of a result (timings in ``attrs['seconds']`` ignored)."""
    top = h is None
    h = h or hashlib.sha256()
    if isinstance(obj, pd.DataFrame):
        h.update(repr(list(obj.columns)).encode())
        for c in obj.columns:
            col = obj[c]
            if col.dtype.kind in "biufc":
                h.update(np.ascontiguousarray(col.to_numpy()).tobytes())
            else:
                h.update(repr(list(col.astype(object))).encode())
        _digest({k: v for k, v in obj.attrs.items() if k != "seconds"}, h)
    elif isinstance(obj, np.ndarray):
        h.update(str(obj.dtype).encode() + repr(obj.shape).encode())
        h.update(np.ascontiguousarray(obj).tobytes() if obj.dtype.kind != "O"
                 else repr(obj.tolist()).encode())
    elif is_dataclass(obj):
        for f in fields(obj):
            _digest(getattr(obj, f.name), h)
    elif isinstance(obj, dict):
        for k in sorted(obj, key=repr):
            h.update(repr(k).encode())
            _digest(obj[k], h)
    elif isinstance(obj, (list, tuple)):
        h.update(b"(")
        for x in obj:
            _digest(x, h)
        h.update(b")")
    elif isinstance(obj, (float, np.floating)):
        h.update(float(obj).hex().encode())
    else:
        h.update(repr(obj).encode())
    return h.hexdigest() if top else None


def _has_nan(obj) -> bool:
    if isinstance(obj, pd.DataFrame):
        return any(_has_nan(obj[c].to_numpy()) for c in obj.columns) or _has_nan(dict(obj.attrs))
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind in "fc":
            return bool(np.isnan(obj).any())
        if obj.dtype.kind == "O":
            return any(_has_nan(x) for x in obj.ravel())
        return False
    if is_dataclass(obj):
        return any(_has_nan(getattr(obj, f.name)) for f in fields(obj))
    if isinstance(obj, dict):
        return any(_has_nan(v) for v in obj.values())
    if isinstance(obj, (list, tuple)):
        return any(_has_nan(x) for x in obj)
    if isinstance(obj, (float, complex, np.floating, np.complexfloating)):
        return bool(np.isnan(obj))
    return False


def run_case(i: int) -> dict:
    case = CASES[i]
    entry = BY_NAME[case.entry]
    kwargs = dict(entry.kwargs)
    if case.param is not None:
        kwargs[case.param] = case.value
    kwargs = {k: (v.factory() if isinstance(v, Make) else v) for k, v in kwargs.items()}
    out = entry.func(**kwargs)
    return {"has_nan": _has_nan(out), "digest": _digest(out)}


# --- the tests ------------------------------------------------------------------

@pytest.fixture(scope="module")
def results():
    from _catalogue import module_prelude, run_isolated
    prelude = module_prelude(
        __file__, "catalogue", "import bounceball as bb",
        "bb.orbit(2.0, 0.5, 3); bb.flight_times(2.0, 0.5, n_transient=10, n_record=9)",
        "bb.bifurcation_diagram([2.0], 0.5, n_transient=1, n_record=1)",
        "bb.bifurcation_diagram([2.0], 0.5, mode='continuation', n_transient=1, n_record=1)",
        "bb.lyapunov_exponent(2.0, 0.5, n_record=4, n_blocks=2)", "run = mod.run_case")
    res = run_isolated(prelude, len(CASES), timeout=TIMEOUT)
    summary = pd.Series([r["status"] for r in res]).value_counts().to_dict()
    print(f"\nbounceball bad-input catalogue: {len(CASES)} cases over {len(ENTRIES)} entry "
          f"points; outcomes {summary}")
    return res


def _check(case: Case, r: dict, base: dict) -> str | None:
    """None if the case ended as expected, else a description of the problem."""
    if r["status"] in ("hang", "crash"):
        return f"{r['status']} {r}"
    if r["status"] == "raised":
        if case.expect in ("same", "ok"):
            return f"raised {r['type']}: {r['message']}"
        if r["type"] not in ("ValueError", "TypeError"):
            return f"raised {r['type']} (not ValueError/TypeError): {r['message']}"
        # the parameter as a whole word (Gamma for gamma: the physics spelling)
        if case.param and not re.search(rf"\b{re.escape(case.param)}\b", r["message"], re.I):
            return f"message does not name {case.param!r}: {r['message']}"
        return None
    if case.expect == "raise":
        return "returned instead of raising"
    if r["has_nan"]:
        return "returned NaN"
    if case.expect == "same" and r["digest"] != base["digest"]:
        return "result differs from the same call with a Python number"
    if r["seconds"] > 10.0:
        return f"took {r['seconds']:.1f} s"
    return None


@pytest.mark.parametrize("name", list(BY_NAME))
def test_bad_input_catalogue(results, name):
    idx = [i for i, c in enumerate(CASES) if c.entry == name]
    base = results[idx[0]]
    assert CASES[idx[0]].label == "base" and base["status"] == "returned", base
    problems = []
    for i in idx:
        msg = _check(CASES[i], results[i], base)
        if msg:
            c = CASES[i]
            problems.append(f"{name}({c.param}={c.value!r}) [{c.label}, expect {c.expect}]: {msg}")
    assert not problems, "\n".join(problems)


def test_catalogue_size(results):
    """Count the cases (reported in the README's reliability section)."""
    n = len(CASES)
    assert n == len(results) >= 1000
    outcomes = pd.Series([r["status"] for r in results]).value_counts()
    assert set(outcomes.index) <= {"returned", "raised"}


def test_every_entry_point_has_a_row():
    """A new public function must join the catalogue."""
    names = {n for n in bb.__all__ if callable(getattr(bb, n)) and inspect.isfunction(getattr(bb, n))}
    names |= {f"hopper.{n}" for n in hopper.__all__ if callable(getattr(hopper, n))}
    names |= {f"units.{n}" for n in units.__all__ if inspect.isfunction(getattr(units, n))}
    names |= {f"symbolic.{n}" for n in bb.symbolic.__all__ if inspect.isfunction(getattr(bb.symbolic, n))}
    # public methods of the public result types
    for cls_name in ("Attractor", "LyapunovExponent"):
        cls = getattr(bb, cls_name)
        names |= {f"{cls_name}.{m}" for m, f in vars(cls).items()
                  if inspect.isfunction(f) and not m.startswith("_")}
    names |= {f"Trajectory.{m}" for m, f in vars(bb.orbit.__globals__["Trajectory"]).items()
              if inspect.isfunction(f) and not m.startswith("_")}
    names |= {f"plot.{n}" for n in bbplot.__all__ if inspect.isfunction(getattr(bbplot, n))}
    names |= {f"BasinMap.{m}" for m, f in vars(bbplot.BasinMap).items()
              if inspect.isfunction(f) and not m.startswith("_")}
    missing = names - set(BY_NAME)
    assert not missing, f"entry points without a catalogue row: {sorted(missing)}"


@pytest.mark.parametrize("name", list(BY_NAME))
def test_every_parameter_has_a_spec(name):
    e = BY_NAME[name]
    sig = inspect.signature(e.func)
    params = {p for p, v in sig.parameters.items() if v.kind is not inspect.Parameter.VAR_KEYWORD}
    assert params == set(e.specs), f"{name}: parameters {sorted(params)} vs specs {sorted(e.specs)}"


# --- property-based: the solver and the input checks ---------------------------

PROP = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@PROP
@given(gamma=st.floats(1.05, 10.0), e=st.floats(0.0, 1.0), phase0=st.floats(0.0, TWO_PI),
       rel=st.floats(0.0, 20.0))
def test_every_impact_is_on_the_plate_and_the_ball_never_below_it(gamma, e, phase0, rel):
    """For random Gamma, e and start: each landing lies on the plate (the
    ball's parabola meets Gamma sin phi there) and between impacts the ball
    is never below the plate (dense sampling of the gap)."""
    df = bb.orbit(gamma, e, 40, phase0, gamma * math.cos(phase0) + rel, apex=False)
    for row in df.itertuples():
        theta0 = row.takeoff_phase - TWO_PI * row.takeoff_cycle
        u = row.velocity_takeoff - gamma * math.cos(theta0)
        assert u >= -1e-12
        tau = row.flight_time * TWO_PI
        s0, c0 = math.sin(theta0), math.cos(theta0)
        scale = 1e-9 * (1 + gamma * tau + u * u)
        # the landing is on the plate: ball height (4.3) = plate height
        ball = gamma * s0 + row.velocity_takeoff * tau - 0.5 * tau * tau
        plate = gamma * math.sin(row.landing_phase - TWO_PI * row.landing_cycle)
        assert abs(ball - plate) < scale
        assert row.relative_impact_velocity <= 0
        t = np.linspace(0.0, tau, 400)[1:-1]
        g = np.array([gap_far(x, s0, c0, u, gamma)[0] for x in t])
        assert (g > -scale).all()


@PROP
@given(gamma=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10, 10),
                       st.booleans(), st.text(max_size=3)),
       e=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.booleans()),
       n=st.one_of(st.integers(-5, 50), st.floats(), st.booleans()))
def test_orbit_arguments_either_work_or_name_the_parameter(gamma, e, n):
    """Random arguments of any type: orbit either returns finite flights or
    raises ValueError/TypeError naming a parameter it was given wrongly."""
    try:
        df = bb.orbit(gamma, e, n, apex=False)
    except (ValueError, TypeError) as exc:
        assert re.search(r"\b(gamma|restitution|n_impacts)\b", str(exc)), str(exc)
        return
    assert np.isfinite(df.select_dtypes("number").to_numpy()).all()
    assert len(df) <= n


# --- the command line: every option of every command ------------------------------
# Each row runs ``python -m bounceball`` in process (in the watched child, in a
# scratch folder) with the base arguments of one command and one option
# changed. Bad input must end with exit code 2 and one line on stderr that
# names the option, with no traceback; "ok" must exit 0; "either" may do both.



E_OPT = Opt("number", 0.0, 1.0, required=True)
GAMMA_OPT = Opt("number", 0.0, required=True)
CLI = {
    "diagram": (["--restitution", "0.5", "--gamma", "2:3:3", "--transient", "5", "--record", "5",
                 "--min-flight-time", "0", "--csv", "d.csv"],     # images only in --output rows
                {"--restitution": E_OPT, "--gamma": Opt("gammas", required=True),
                 "--quantity": Opt("choice", choices=("impact_phase", "separation")),
                 "--mode": Opt("choice", choices=("continuation", "multistart")),
                 "--start": Opt("choice", choices=("fixed-point",)),
                 "--starts": Opt("count", 1, 1000), "--seed": Opt("count", 0),
                 "--transient": Opt("count", 0, MAX_FLIGHTS),
                 "--record": Opt("count", 1, MAX_FLIGHTS), "--min-flight-time": Opt("number", 0.0),
                 "--no-thresholds": Opt("flag"), "--output": Opt("image"), "--csv": Opt("csv")}),
    "thresholds": (["--restitution", "0.5", "--m", "2"],
                   {"--restitution": E_OPT, "--m": Opt("count", 1)}),
    "attractors": (["--gamma", "2", "--restitution", "0.25", "--starts", "3", "--seed", "0"],
                   {"--gamma": GAMMA_OPT, "--restitution": E_OPT, "--starts": Opt("count", 1, 100_000),
                    "--seed": Opt("count", 0)}),
    "basins": (["--gamma", "2", "--restitution", "0.25", "--n-phase", "2", "--n-velocity", "2",
                "--seed", "0", "--csv", "b.csv"],
               {"--gamma": GAMMA_OPT, "--restitution": E_OPT, "--n-phase": Opt("count", 2),
                "--n-velocity": Opt("count", 2), "--seed": Opt("count", 0),
                "--output": Opt("image"), "--csv": Opt("csv")}),
    "trajectory": (["--gamma", "2.5", "--restitution", "0.25", "--cycles", "1", "--skip", "0",
                    "--phase0", "0", "--velocity0", "3", "-o", "t.png"],
                   {"--gamma": GAMMA_OPT, "--restitution": E_OPT,
                    "--cycles": Opt("number", 0.0, 50_000.0, low_open=True, try_high=False),
                    "--skip": Opt("number", 0.0, 1e6, try_high=False),
                    "--phase0": Opt("number"), "--velocity0": Opt("number"),
                    "--output": Opt("image", required=True)}),
    "hopper": (["--dphi", "0.2", "--gamma-max", "3", "-o", "h.png"],
               {"--dphi": Opt("list", 0.0, low_open=True),
                "--gamma-max": Opt("number", 0.0, 1e6, low_open=True),
                "--output": Opt("image", required=True)}),
}








def build_cli_cases() -> list[CliCase]:
    cases = []
    for cmd, (base, opts) in CLI.items():
        cases.append(CliCase(cmd, "", "base", tuple([cmd, *base]), "ok"))
        cases.append(CliCase(cmd, "--colour", "unknown option", tuple([cmd, *base, "--colour", "1"]),
                             "raise"))
        for option, opt in opts.items():
            if opt.kind == "flag":
                cases.append(CliCase(cmd, option, "given", tuple([cmd, *_with(base, option, True)]),
                                     "ok"))
                cases.append(CliCase(cmd, option, "with a value",
                                     tuple([cmd, *base, f"{option}=1"]), "raise"))
                continue
            cases.append(CliCase(cmd, option, "no value", tuple([cmd, *base, option]), "raise"))
            if opt.required:
                cases.append(CliCase(cmd, option, "left out",
                                     tuple([cmd, *_with(base, option, None)]), "raise"))
            for label, text, expect in cli_values(opt):
                cases.append(CliCase(cmd, option, label, tuple([cmd, *_with(base, option, text)]),
                                     expect))
    cases.append(CliCase("", "COMMAND", "no command", (), "raise"))
    cases.append(CliCase("", "COMMAND", "unknown command", ("colour",), "raise"))
    return cases


CLI_CASES = build_cli_cases()


def run_cli(i: int) -> dict:
    import contextlib
    import io

    from bounceball import cli
    case = CLI_CASES[i]
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(list(case.argv))
    return {"code": code, "stderr": err.getvalue(), "stdout_lines": len(out.getvalue().splitlines())}


@pytest.fixture(scope="module")
def cli_results():
    from _catalogue import module_prelude, run_isolated
    prelude = module_prelude(__file__, "catalogue", "run = mod.run_cli")
    res = run_isolated(prelude, len(CLI_CASES), timeout=TIMEOUT)
    print(f"\nbounceball command-line catalogue: {len(CLI_CASES)} cases over {len(CLI)} commands")
    return res




@pytest.mark.parametrize("command", [*CLI, ""])
def test_command_line_catalogue(cli_results, command):
    problems = []
    for i, case in enumerate(CLI_CASES):
        if case.command != command:
            continue
        msg = _check_cli(case, cli_results[i])
        if msg:
            problems.append(f"bounceball {' '.join(case.argv)} [{case.label}, expect "
                            f"{case.expect}]: {msg}")
    assert not problems, "\n".join(problems)


def test_every_option_has_a_row():
    """A new command or option of ``python -m bounceball`` must join the catalogue."""
    from _catalogue import assert_rows_cover

    from bounceball import cli
    found = assert_rows_cover(cli.build_parser(), {c: (v[1], ()) for c, v in CLI.items()})
    for cmd, (_, _, required) in found.items():
        assert required <= {o for o, spec in CLI[cmd][1].items() if spec.required}, cmd
