"""Validation pages, generated: for every thesis model or simulation figure and
table, the thesis's value with its section (docs/validation/thesis_values.toml),
ours with its uncertainty and seeds (read from the committed result files in
figures/, never retyped), the verdict and the command that regenerates it.

    python docs/make_validation.py           # rewrite docs/validation/chapter_*.rst
                                             # and the README's headline table
    python docs/make_validation.py --check   # exit 1 if any of them is out of date

docs/conf.py runs ``write_all()`` at every build; tests/docs/test_validation_pages.py
runs ``--check``, so a result file that changes without its pages fails the tests.
The map's values (chapters 4 and 7) are computed here with :mod:`bounceball`.
"""
from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys
import tomllib

ROOT = pathlib.Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
FIG = ROOT / "figures"
OUT = DOCS / "validation"
README = ROOT / "README.md"
THESIS = OUT / "thesis_values.toml"
HEAD_START, HEAD_END = "<!-- headline:start -->", "<!-- headline:end -->"

CHAPTERS = {
    2: "Chapter 2: the model, its cost and LAMMPS",
    3: "Chapter 3: the phase map",
    4: "Chapter 4: shallow beds",
    5: "Chapter 5: side-wall convection",
    6: "Chapter 6: standing surface waves",
    7: "Chapter 7: kinks and kink convection",
    8: "Chapter 8: vibrating hopper flows",
}


# ------------------------------------------------------------------ helpers
_cache: dict[str, object] = {}


def load(rel: str):
    """A committed result file of figures/ (JSON), read once."""
    if rel not in _cache:
        _cache[rel] = json.loads((FIG / rel).read_text(encoding="utf-8"))
    return _cache[rel]


def g(x: float | None, digits: int = 3) -> str:
    """A number with ``digits`` significant digits (no exponent for the usual range)."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    x = float(x)
    if x == 0:
        return "0"
    mag = math.floor(math.log10(abs(x)))
    if mag < -4 or mag > 6:
        return f"{x:.{digits - 1}e}"
    dec = max(digits - 1 - mag, 0)
    return f"{x:.{dec}f}"


def pm(x: float, err: float | None, digits: int = 2) -> str:
    """``x ± err`` with ``err`` to ``digits`` significant digits and x to match."""
    if err is None or (isinstance(err, float) and math.isnan(err)):
        return g(x, 3)
    if err == 0 or abs(err) < 1e-9 * max(abs(x), 1e-300):     # a spread of rounding noise
        return f"{g(x, 3)} ± 0"
    dec = max(digits - 1 - math.floor(math.log10(abs(err))), 0)
    return f"{x:.{dec}f} ± {err:.{dec}f}"


def rng(lo, hi) -> str:
    if lo is None:
        return "none"
    return g(lo, 2) if hi is None or hi == lo else f"{g(lo, 2)}–{g(hi, 2)}"


PRETTY = [("Gamma'_1", "Γ'₁"), ("Gamma*_1", "Γ*₁"), ("Gamma_1", "Γ₁"), ("Gamma", "Γ"),
          ("mu_pw", "μ_pw"), ("mu_pp", "μ_pp"), ("lambda0", "λ0"), ("lambda", "λ"),
          ("Delta phi", "Δφ"), ("sqrt(pi^2 + 1)", "√(π² + 1)"), ("sqrt(pi^2 + 4)", "√(π² + 4)"),
          ("a w / sqrt(g d)", "a ω/√(g d)"), ("phi/2pi", "φ/2π"), ("m/s^2", "m/s²")]


def pretty(text: str) -> str:
    """The data file's ASCII names as symbols (Gamma'_1 -> Γ'₁, mu_pw -> μ_pw, ...)."""
    for a, b in PRETTY:
        text = text.replace(a, b)
    return text


def _sec(it: dict) -> str:
    return f" ({it['section']})" if it.get("section") else ""


class Ours:
    """Our value of one item: the text, the seeds it pools and its source file."""

    def __init__(self, text: str, seeds: str, source: str):
        self.text, self.seeds, self.source = text, seeds, source


# ------------------------------------------------------------------ chapter 2
def table_2_2():
    b = load("bench_dem.json")["table_2_3_run"]
    thesis_s = 8.1 * 3600
    th = f"{b['threads']} thread{'s' if b['threads'] != 1 else ''}"
    return Ours(f"{g(b['seconds'], 2)} s on {th} for the {g(b['cycles'], 2)} cycles "
                f"({g(thesis_s / b['seconds'], 2)}× less than the thesis's 8.1 h)",
                "one run", "figures/bench_dem.json")


def lammps_flight():
    f = load("lammps/lammps_crosscheck.json")["flights"]
    parts = []
    for gam in ("2", "3"):
        lm, dv = f[gam]["lammps"]["mean"], f[gam]["dem_verlet"]["mean"]
        parts.append(f"Γ = {gam}: LAMMPS {pm(lm['mean'], lm['sem'])} T, dem {pm(dv['mean'], dv['sem'])} T")
    n = f["2"]["lammps"]["mean"]["n"]
    return Ours("; ".join(parts), f"{n} beds (paired)", "figures/lammps/lammps_crosscheck.json")


def lammps_restitution():
    r = load("lammps/lammps_crosscheck.json")["restitution"]
    txt = "; ".join(f"{k}: LAMMPS {pm(r[k]['lammps']['mean'], r[k]['lammps']['sem'])}, "
                    f"dem {pm(r[k]['dem']['mean'], r[k]['dem']['sem'])}" for k in ("wall", "pair"))
    return Ours(txt, "16 impact timings", "figures/lammps/lammps_crosscheck.json")


# ------------------------------------------------------------------ chapter 3
def _phase(name: str):
    pm_ = load("fig_dem_waves.json")["phase_map"]
    per = pm_["seeds"]["per_seed"]
    spread = pm_["seeds"]["spread"][name]
    seeds = sorted(per)
    per_txt = " / ".join(rng(per[s][name]["onset"], per[s][name]["end"]) for s in seeds)
    onset = ("none" if spread["onset"] is None else
             pm(spread["onset"]["mean"], spread["onset"]["std"]))
    return Ours(f"onset {onset} (mean ± sd over seeds); per seed {per_txt}",
                f"{len(seeds)} seeds, ΔΓ = 0.2, 60 cycles", "figures/fig_dem_waves.json")


def gamma_prime_h10():
    """Gamma'_1 at h0/d = 10 (W/d = 100) over the three seeds of
    summary_depth_h10.json (the onset of the flights' period doubling)."""
    rel = "data/standing_f2/summary_depth_h10.json"
    d = load(rel)["f2_signals"]
    per, st = d["per_seed"]["seeds"], d["per_seed"]["stats"]["gamma1_prime"]
    return Ours(f"Γ'₁ {pm(st['mean'], st['sd'])} (per seed {_each(per, 'gamma1_prime')}; "
                f"mean ± sd)", f"{len(per)} seeds, Γ 2.0–6.8 (ΔΓ = 0.4; 0.2 over 4.0-5.2), "
                "W/d = 100, 60 cycles",
                f"figures/{rel}")


def _each(rows: list, key: str) -> str:
    return " / ".join(g(r[key], 2) if r[key] is not None else "–" for r in rows)


def f2_h10():
    """Fig 3.7's f/2 range at h0/d = 10 (W/d = 100) over the three seeds of
    summary_depth_h10.json: the standing wave and the spectral line per seed."""
    rel = "data/standing_f2/summary_depth_h10.json"
    d = load(rel)["f2_signals"]
    per, st = d["per_seed"]["seeds"], d["per_seed"]["stats"]
    sp = d["spectral"]
    second = [gm for gm, sh in zip(sp["gammas"], sp["share"], strict=True) if gm > 4.2 and sh >= 0.5]
    text = (f"standing f/2 wave from {pm(st['standing_onset']['mean'], st['standing_onset']['sd'])}"
            f" to {pm(st['standing_end']['mean'], st['standing_end']['sd'])} (per seed "
            f"{_each(per, 'standing_onset')} to {_each(per, 'standing_end')}; mean ± sd), none "
            f"above 3.6; the spectral f/2 line from {g(sp['onset'], 2)} in every seed and again at "
            f"Γ {', '.join(g(x, 2) for x in second) or 'none'} above 4.2 (at least half the seeds)")
    return Ours(text, f"{len(per)} seeds, Γ 2.0–6.8 (ΔΓ = 0.4; 0.2 over 4.0-5.2), W/d = 100, "
                "60 cycles", f"figures/{rel}")


def f4_h10():
    """Fig 3.7's f/4 onset at h0/d = 10 and 40 (W/d = 100): the standing f/4 wave
    (the calibrated detector at f/4) against the flight's bifurcations
    (f4_signals of summary_depth_h10.json and summary_depth_h40.json)."""
    parts, files, seeds = [], [], []
    for depth in (10, 40):
        rel = f"data/standing_f2/summary_depth_h{depth}.json"
        d = load(rel)["f4_signals"]
        per = d["per_seed"]["seeds"]
        at = d["at_standing_onset"]
        gams = d["standing"]["gammas"]
        n_at = d["n_peaks"].get(f"{at['gamma']:g}")
        star = (f"Γ*₁ (the single long flight) {g(d['gamma1_star'], 2)}" if d["gamma1_star"]
                else f"no seed reaches Γ*₁ (the single long flight) up to {g(max(gams), 2)}")
        parts.append(
            f"h0/d {depth}: standing f/4 wave from {g(d['standing']['onset'], 2)} (at least half "
            f"the seeds; first detection per seed {_each(per, 'standing_onset')}; spectral f/4 "
            f"from {g(d['spectral']['onset'], 2)}), "
            f"Γ'₁ {_each(per, 'gamma1_prime')}, {star}; at the onset (Γ {g(at['gamma'], 2)}) "
            f"{g(100 * at['period_doubling_share'], 2)} % of the runs fly period-doubled and "
            f"{g(100 * at['long_flight_share'], 2)} % with the long flight, mean flight "
            f"{g(at['mean_flight'], 2)} T, n = W/λ {g(n_at, 2)}")
        files.append(f"figures/{rel}")
        seeds.append(f"{len(per)} at h0/d {depth} (Γ {g(min(gams), 2)}–{g(max(gams), 2)})")
    return Ours("; ".join(parts), f"seeds: {', '.join(seeds)}; ΔΓ = 0.4 (0.2 over 4.0-5.2 at "
                f"h0/d 10), W/d = 100, 60 cycles", ", ".join(files))


def standing_f2(bed: str):
    """The standing f/2 wave's range against each seed's Gamma'_1 and the
    spectral f/2 line's end (figures/data/standing_f2/summary_<bed>.json)."""
    rel = f"data/standing_f2/summary_{bed}.json"
    d = load(rel)["f2_signals"]
    per, st = d["per_seed"]["seeds"], d["per_seed"]["stats"]

    def each(key):
        return " / ".join(g(r[key], 2) if r[key] is not None else "–" for r in per)
    step = load(rel)["gamma_step"]
    gap = st["standing_end_minus_gamma1_prime"]
    text = (f"standing wave {rng(d['standing']['onset'], d['standing']['end'])} "
            f"(at least half the seeds); per seed it ends at {each('standing_end')}, "
            f"Γ'₁ {each('gamma1_prime')}: end − Γ'₁ = "
            f"{pm(gap['mean'], gap['sd'])} "
            f"(mean ± sd over seeds); the spectral f/2 line ends at {each('spectral_end')}")
    gammas = d["standing"]["gammas"]
    return Ours(text, f"{len(per)} seeds, Γ {g(min(gammas), 2)}–{g(max(gammas), 2)} "
                f"(ΔΓ ≤ {g(step, 2)}), 60 cycles", f"figures/{rel}")


def depth_w100():
    """Issue 29.3: the Table 3.1 bed at W/d = 100 against depth, 3 seeds at h0/d
    = 10 (summary_depth_h10.json) and the thesis's bed h0/d = 20
    (summary_thesis.json, 2 seeds): Gamma'_1, the standing f/2 wave, f/4 and
    kinks, mean +- sd over seeds."""
    parts, files, seeds = [], [], []
    for depth, bed in ((10, "depth_h10"), (20, "thesis"), (40, "depth_h40")):
        rel = f"data/standing_f2/summary_{bed}.json"
        if not (FIG / rel).exists():
            continue
        d = load(rel)
        sig, ph = d["f2_signals"], d["phenomena"]
        if "per_seed" in sig:              # several seeds: mean +- sd over them
            st = sig["per_seed"]["stats"]
        else:                              # one seed: its values, no spread
            st = {"gamma1_prime": {"mean": sig["gamma1_prime"], "sd": None,
                                   "seeds_with_value": int(sig["gamma1_prime"] is not None)},
                  "standing_onset": {"mean": sig["standing"]["onset"], "sd": None},
                  "standing_end": {"mean": sig["standing"]["end"], "sd": None}}
        if depth == 20 and (FIG / "data/standing_f2/summary_depth_h20.json").exists():
            # the same bed run as depth_h20 with more seeds (Gamma 2.8-4.8): pool each seed's
            # Gamma'_1 and standing end with the thesis bed's seeds
            extra = load("data/standing_f2/summary_depth_h20.json")
            files.append("figures/data/standing_f2/summary_depth_h20.json")
            st = {**st, **{k: _pool_seeds(sig, extra["f2_signals"], k)
                           for k in ("gamma1_prime", "standing_end")}}
        gp = st["gamma1_prime"]
        gams = sig["standing"]["gammas"]
        stand = (f"{pm(st['standing_onset']['mean'], st['standing_onset']['sd'])} to "
                 f"{pm(st['standing_end']['mean'], st['standing_end']['sd'])}"
                 if st["standing_onset"]["mean"] is not None else
                 f"none at Γ {g(min(gams), 2)}-{g(max(gams), 2)}")
        parts.append(
            f"h0/d {depth}: Γ'₁ {pm(gp['mean'], gp['sd'])}, standing f/2 {stand}, f/4 from "
            f"{g(ph['f4_waves']['onset'], 2)}, kinks from {g(ph['kinks']['onset'], 2)}"
            + (f" (run at Γ {g(min(gams), 2)}-{g(max(gams), 2)} only)"
               if min(gams) > 2.0 or max(gams) < 6.8 else ""))
        files.append(f"figures/{rel}")
        seeds.append(f"{gp['seeds_with_value']} at h0/d {depth}")
    return Ours("; ".join(parts) + " (ranges: where at least half the seeds show it)",
                f"seeds: {', '.join(seeds)}; ΔΓ = 0.4 (0.2 over 4.0-5.2 at h0/d 10), 60 cycles",
                ", ".join(files))


def _seed_values(sig: dict, key: str) -> dict:
    """{seed: value} of one f2_signals block (per_seed, or its one seed as seed 0's)."""
    if "per_seed" in sig:
        return {r["seed"]: r[key] for r in sig["per_seed"]["seeds"]}
    one = sig["gamma1_prime"] if key == "gamma1_prime" else sig["standing"]["end"]
    return {None: one}


def _pool_seeds(a: dict, b: dict, key: str) -> dict:
    """Mean +- sd over the seeds of two summaries of the same bed (b's one seed is
    the one a does not hold)."""
    va = _seed_values(a, key)
    vb = _seed_values(b, key)
    vals = [v for v in list(va.values()) + list(vb.values()) if v is not None]
    n = len(vals)
    mean = sum(vals) / n if n else None
    sd = math.sqrt(sum((v - mean) ** 2 for v in vals) / (n - 1)) if n > 1 else None
    return {"mean": mean, "sd": sd, "seeds_with_value": n}


def _low_gamma_parts(d: dict) -> list[str]:
    """Each mu_pw's convection and mound by Gamma from a low_gamma summary (the
    seeds at each Gamma, Delta y_w over seeds) [1e-3 d a cycle]."""
    d_mean = 1e-3 * 1e-3                         # Table 3.1's mean diameter [m], in 1e-3
    parts = []
    for mu, block in d["by_mu_pw"].items():
        rows = block.get("by_gamma") or [
            {"gamma": r["gamma"], "seeds": [r["seed"]], "convection": int(bool(r["convection"])),
             "mound": int(bool(r["mound"])), "dy_w_mean": r["ev_dy_w"],
             "dy_w_error": r["ev_dy_w_error"]} for r in block["runs"]]
        rows = sorted(rows, key=lambda r: r["gamma"])
        each = ", ".join(
            f"Γ {g(r['gamma'], 2)}: {pm(r['dy_w_mean'] / d_mean, r['dy_w_error'] / d_mean)}"
            f" ({r['convection']}/{len(r['seeds'])} conv., {r['mound']}/{len(r['seeds'])} "
            f"mound)" for r in rows)
        parts.append(f"μ_pw = {mu}: Δy_w [10⁻³ d a cycle] {each}")
    return parts


def _low_gamma_seeds(d: dict) -> str:
    rows = [r for b in d["by_mu_pw"].values() for r in (b.get("by_gamma") or [])]
    most = max((len(r["seeds"]) for r in rows), default=1)
    at = sorted({g(r["gamma"], 2) for r in rows if len(r["seeds"]) == most})
    return (f"{most} seeds at Γ {', '.join(at)}, else 1" if most > 1 else "seed 0")


def low_gamma():
    """Fig 3.8's low-Gamma column with mu_pw = 0.1 and 1.0 over 400 cycles (issue
    29.1, figures/data/low_gamma/summary_small.json)."""
    rel = "data/low_gamma/summary_small.json"
    d = load(rel)
    gammas = sorted({r["gamma"] for b in d["by_mu_pw"].values() for r in b["runs"]})
    return Ours("; ".join(_low_gamma_parts(d)) + " (convection needs Δy_w < 0 by 2 errors and "
                "1 × 10⁻³ d a cycle)",
                f"{_low_gamma_seeds(d)}; {g(d['cycles'], 3)} cycles ({g(d['transient'], 2)} "
                f"transient), Table 3.1 at W/d 40, h0/d 10, Γ {g(gammas[0], 2)}-{g(gammas[-1], 2)}",
                f"figures/{rel}")


LOW_GAMMA_VARIANTS = {"table_5_2": "Table 5.2's μ_pp = 1 and ks_pw = kn_pw/10",
                      "mu_pp1": "μ_pp = 1 only", "ks_pw": "ks_pw = kn_pw/10 only"}


def low_gamma_cause():
    """Why Table 3.1 does not convect at low Gamma: the same small bed with
    Table 5.2's particle friction, wall spring or both, mu_pw = 1 (issue 29.1,
    figures/data/low_gamma/summary_small_<variant>.json)."""
    parts, files = [], []
    for variant, label in LOW_GAMMA_VARIANTS.items():
        rel = f"data/low_gamma/summary_small_{variant}.json"
        if not (FIG / rel).exists():
            continue
        files.append(f"figures/{rel}")
        parts.append(f"{label}: " + "; ".join(_low_gamma_parts(load(rel))))
    base = load("data/low_gamma/summary_small.json")["by_mu_pw"].get("1")
    if base is not None:
        parts.insert(0, "Table 3.1 itself: " + "; ".join(_low_gamma_parts(
            {"by_mu_pw": {"1": base}})))
    seeds = [f"{label.split(':')[0]}: {_low_gamma_seeds(load(f.removeprefix('figures/')))}"
             for label, f in zip([LOW_GAMMA_VARIANTS[v] for v in LOW_GAMMA_VARIANTS
                                  if (FIG / f"data/low_gamma/summary_small_{v}.json").exists()],
                                 files, strict=True)]
    return Ours(". ".join(parts), "; ".join(seeds) + "; Table 3.1 itself as its row; 400 cycles, "
                "W/d 40, h0/d 10, μ_pw = 1", ", ".join(files))


def low_gamma_thesis():
    """Fig 3.8's low-Gamma column on the Table 3.1 bed itself (W/d 100, h0/d 20),
    issue 29.1: with Appendix II's mu_pp = 1 and as printed (mu_pp = 0.1), both
    with mu_pw = 1 (figures/data/low_gamma/summary_thesis[_mu_pp1].json)."""
    parts, files, seeds = [], [], []
    for tag, label in (("thesis_mu_pp1", "μ_pp = 1 (Appendix II)"),
                       ("thesis", "μ_pp = 0.1 (Table 3.1 as printed)")):
        rel = f"data/low_gamma/summary_{tag}.json"
        if not (FIG / rel).exists():
            continue
        d = load(rel)
        files.append(f"figures/{rel}")
        parts.append(f"{label}: " + "; ".join(_low_gamma_parts(d)))
        seeds.append(f"{label.split(' (')[0]}: {_low_gamma_seeds(d)}, {g(d['cycles'], 3)} cycles")
    return Ours(". ".join(parts), "; ".join(seeds) + "; Table 3.1 (W/d 100, h0/d 20)",
                ", ".join(files))


def thresholds_flights():
    d = load("data/deep_thresholds.json")["dem"]
    parts = []
    for key, label in (("20_w100", "h0/d 20, W/d 100"), ("20", "h0/d 20, W/d 40"),
                       ("10", "h0/d 10, W/d 40"), ("40", "h0/d 40, W/d 40")):
        e = d[key]
        star = g(e["gamma_star"], 3) if e["gamma_star"] is not None else "not reached"
        part = f"{label}: pooled Γ'₁ {g(e['gamma_prime'], 3)}, Γ*₁ {star}"
        if "seeds" in e:   # each seed located alone
            part += " (" + ", ".join(_seed_spread(e["seeds"], k, name) for k, name in
                                      (("gamma_prime", "Γ'₁"), ("gamma_star", "Γ*₁"))) + ")"
        parts.append(part)
    return Ours("; ".join(parts), "3 seeds, pooled and each seed alone; ΔΓ = 0.2, 20 cycles",
                "figures/data/deep_thresholds.json")


def _seed_spread(s: dict, key: str, name: str) -> str:
    """'Γ'₁ per seed 3.85 / 3.86 / 3.90: 3.87 ± 0.02' from seed_thresholds()."""
    vals = " / ".join("–" if b[key] is None else f"{b[key]:.2f}" for b in s["by_seed"])
    st = s[key]
    if not st["crossed"]:
        return f"{name} per seed: none crosses"
    sd = f" ± {st['std']:.2f}" if st["std"] is not None else ""
    return f"{name} per seed {vals}: {st['mean']:.2f}{sd}"


# ------------------------------------------------------------------ chapter 4
def _bb():
    import bounceball
    return bounceball


def thresholds_e025():
    bb = _bb()
    a, b = bb.thresholds(0.25)
    return Ours(f"{a:.3f}, {b:.3f}", "exact", "bounceball.thresholds(0.25)")


def higher_e025():
    bb = _bb()
    return Ours(f"{bb.thresholds(0.25, 2)[0]:.3f}, {bb.thresholds(0.25, 3)[0]:.3f}", "exact",
                "bounceball.thresholds(0.25, m)")


def separation():
    bb = _bb()
    return Ours(f"model curve; jump at Γ₁ = {bb.thresholds(0.25)[0]:.3f} on the fixed-point branch",
                "exact", "figures/fig_4_7_separation.png")


def expansion():
    s = load("data/shallow.json")
    ex = {round(e["gamma"], 2): e for e in s["expansion"]}
    top = max(ex)
    return Ours(f"Γ_c = {g(s['gamma_c'], 3)}: expansion {pm(ex[1.7]['mean'], ex[1.7]['std'])} at 1.7, "
                f"{pm(ex[1.8]['mean'], ex[1.8]['std'])} at 1.8 (ω²/g units); smooth up to "
                f"{g(top, 2)} ({g(ex[top]['mean'], 3)})",
                f"{s['seeds']} seeds (± seed sd)", "figures/data/shallow.json")


def temperature():
    s = load("data/shallow.json")
    th = s["dissipated_share_thesis"]
    t17, t18 = th["per_gamma"]["1.7"], th["per_gamma"]["1.8"]
    per = lambda d, k="share": " / ".join(f"{100 * x:.0f} %" for x in d[k])  # noqa: E731
    dec = lambda d: " / ".join(f"{x:.2f}" for x in d["decades_median"])  # noqa: E731
    old = s["dissipated_share"]
    return Ours(f"least temperature between impacts <= {100 * th['fraction']:.0f} % of the peak: "
                f"at 1.7 in {per(t17)} of the cycles (seeds 0 / 1 / 2), at 1.8 in {per(t18)}; "
                f"median fall {dec(t17)} decades at 1.7, {dec(t18)} at 1.8 (at 1 %: {per(t17, 'share_1pc')} "
                f"at 1.7; at 10 %: {per(t18, 'share_10pc')} at 1.8); the old end-of-cycle test "
                f"(< 5 %): {100 * old['1.7']['mean']:.0f} ± {100 * old['1.7']['std']:.0f} % at 1.7",
                "3 seeds x 20 cycles", "figures/data/shallow.json")


def e_eff():
    s = load("data/shallow.json")
    dil = {round(e["dilation"], 2): e for e in s["e_eff_vs_dilation"]}
    land = s["dilation_at_impact"]["1.7"]
    at = s["dilation_at_thesis_e_eff"]
    per = " / ".join("none" if x is None else f"{x:.2f}" for x in at["per_seed"])
    return Ours(f"settled bed {pm(s['e_eff_drop_mean'], s['e_eff_drop_std'])}; dilated 10 % "
                f"{pm(dil[0.1]['mean'], dil[0.1]['std'])}, 20 % {pm(dil[0.2]['mean'], dil[0.2]['std'])}; "
                f"e_eff = 0.11 at dilation {pm(at['mean'], at['std'])} (per seed {per}); "
                f"the vibrated bed's dilation at landing (Γ = 1.7): {pm(land['mean'], land['std'])}",
                f"{s['seeds']} seeds (± seed sd)", "figures/data/shallow.json")


def gamma_c_trends():
    t = load("data/shallow_trends.json")["gamma_c_trends"]
    name = {"depth": "h0/d", "friction": "μ", "restitution": "e"}
    parts = []
    for k in ("depth", "friction", "restitution"):
        if k not in t:
            continue
        vals = ", ".join(f"{g(v['value'], 3)}: {pm(v['gamma_c_mean'], v['gamma_c_std'])}"
                         for v in t[k]["values"])
        parts.append(f"Γ_c at {name[k]} = {vals}; slope {pm(t[k]['slope'], t[k]['slope_err'])} "
                     f"({t[k]['verdict']})")
    return Ours("; ".join(parts), "3 seeds (± seed sd; slope ± standard error)",
                "figures/data/shallow_trends.json")


def e_from_gc():
    bb = _bb()
    s = load("data/shallow.json")
    sn = bb.restitution_from_threshold(1.8)
    pd_ = bb.restitution_from_threshold(1.8, "period-doubling")
    return Ours(f"(4.12): {sn:.3f}; (4.13): {pd_:.3f}; from the DEM's Γ_c = {g(s['gamma_c'], 3)} "
                f"by (4.12): {s['e_from_gamma_c_saddle_node']:.2f}", "exact",
                "bounceball.restitution_from_threshold")


# ------------------------------------------------------------------ chapter 6
def shapes():
    """Fig 6.13: the f/2 waves' shapes by dem.waves.wave_shape (issue 29.6,
    figures/data/fig_6_13/shapes.json; the threshold's calibration in
    calibration.json)."""
    d = load("data/fig_6_13/shapes.json")
    cal = load("data/fig_6_13/calibration.json")["by_shape"]
    runs = {(r["frequency"], r["seed"]): r for r in d["shapes"]}
    parts = []
    for f, v in d["by_frequency"].items():
        per = []
        for s, lab, ci, er in zip(v["seeds"], v["labels"], v["cusp_index"],
                                  v["cusp_index_error"], strict=True):
            r = runs[(float(f), s)]
            n = (f", n = {g(r['n_peaks'], 2)} (λ/d {g(r['wavelength_over_d'], 3)}), "
                 f"a_n {g(r['amplitude_over_d'], 2)} d" if r.get("n_peaks") else "")
            why = f" ({r['reason']})" if lab == "none" and r.get("reason") else ""
            old = (f"; harmonic_wave's skewness {g(r['skewness'], 2)}: {r['skewness_shape']}"
                   if r.get("skewness_shape") else "")
            per.append(f"seed {s} {lab}{why}, cusp index {pm(ci, er)}, a_2n/a_n "
                       f"{pm(r['asymmetry'], r['asymmetry_error'])}{n}{old}")
        parts.append(f"{f} Hz: " + "; ".join(per))
    thr = d["calibration"]["threshold"]
    text = (" | ".join(parts) + f" (cusped above {g(thr, 2)}, by 2 errors; synthetic "
            f"calibration: sines {g(cal['round']['cusp_index_min'], 2)} to "
            f"{g(cal['round']['cusp_index_max'], 2)}, 1 − 2|sin| cusps "
            f"{g(cal['cusp']['cusp_index_min'], 2)} to {g(cal['cusp']['cusp_index_max'], 2)})")
    seeds = sorted({r["seed"] for r in d["shapes"]})
    cyc = load("data/fig_6_13/fig_6_13.json")["params"]
    return Ours(text, f"seeds {', '.join(map(str, seeds))}; {cyc['cycles']} cycles, the last "
                f"{cyc['cycles'] - cyc['transient']} recorded; Table 6.1 contact model",
                "figures/data/fig_6_13/shapes.json")


def wavelength_gamma():
    w = [x for x in load("fig_dem_waves.json")["wavelengths"]
         if x["frequency"] == 15.0 and x["seed"] == 0]
    seen: dict[float, float] = {}
    for x in w:
        if x["subharmonic"] == "f/2":
            seen.setdefault(x["gamma"], x["wavelength_over_d"])
    none = sorted({x["gamma"] for x in w if x["gamma"] not in seen})
    txt = ", ".join(f"{g(k, 2)}: {g(v, 2)}" for k, v in sorted(seen.items()))
    return Ours(f"λ/d at Γ {txt}; no f/2 surface wave at Γ = {', '.join(g(x, 2) for x in none)}",
                "seed 0, 60 cycles", "figures/fig_dem_waves.json")


def dispersion():
    d = load("fig_dem_waves.json")["dispersion_fit"]
    per = "; ".join(f"{g(p['frequency'], 2)} Hz: "
                    f"{pm(p['wavelength_over_d_mean'], p['wavelength_over_d_sd'] or None)}"
                    f" (thesis fit {g(p['thesis_fit_over_d'], 3)})" for p in d["per_frequency"])
    return Ours(f"λ0/d = {pm(d['lambda0_over_d'], d['lambda0_over_d_error'])}, g_eff = "
                f"{pm(d['g_eff_m_s2'], d['g_eff_m_s2_error'])} m/s² over {d['runs']} runs at "
                f"{d['frequencies']} frequencies with surface waves; λ/d {per}",
                "3 seeds, 60 cycles (fit errors from the residuals)", "figures/fig_dem_waves.json")


def dispersion_quantised():
    """Fig 6.15 with the calibrated detector at 8-10 Hz and the fit in n = W/lambda
    (issue 29.5, figures/data/dispersion/summary.json)."""
    d = load("data/dispersion/summary.json")
    runs = sorted(d["runs_8_10_hz"], key=lambda r: r["frequency"])
    by_f: dict[float, list] = {}
    for r in sorted(runs, key=lambda r: (r["frequency"], r["seed"])):
        by_f.setdefault(r["frequency"], []).append(r)
    seen = ", ".join(f"{g(f, 2)} Hz n = " + "/".join(g(r["harmonic_f2_n_peaks"], 1) for r in rr)
                     for f, rr in by_f.items())
    law = ", ".join(f"{g(f, 2)} Hz {g(rr[0]['n_law'], 1)}" for f, rr in by_f.items()
                    if rr[0].get("n_law") is not None)
    both = d["fits"]["c_new_8_10_with_committed_11_15"]
    q, pl = both["quantised"], both["plain"]
    text = (f"the calibrated detector (waves.harmonic_wave) finds a cusped f/2 wave at {seen}"
            + (f" (the thesis's law: {law})" if law else "") +
            f"; with the committed 11-15 Hz runs, fitted in n: λ0/d = "
            f"{pm(q['lambda0_over_d'], q['lambda0_over_d_error'])}, g_eff = "
            f"{pm(q['g_eff_m_s2'], q['g_eff_m_s2_error'])} m/s² (plain fit "
            f"{pm(pl['lambda0_over_d'], pl['lambda0_over_d_error'])}, "
            f"{pm(pl['g_eff_m_s2'], pl['g_eff_m_s2_error'])} m/s²) over {q['runs']} runs "
            f"(seeds in order 0/1/2 at 8-10 Hz); "
            f"{round(100 * both['agree_share'])} % of runs on the law's n")
    seeds = sorted({int(r["seed"]) for r in runs})
    return Ours(text, f"8-10 Hz seeds {', '.join(map(str, seeds))}, {runs[0]['cycles']} cycles; "
                "11-15 Hz 3 seeds, 60 cycles", "figures/data/dispersion/summary.json")


def f4_dispersion():
    """The f/4 waves against frequency at fig 6.12's Gamma 6.8 and h0/d 18 (issue
    29.5, figures/data/dispersion/f4_sweep.json, ``run.py --plan f4``)."""
    d = load("data/dispersion/f4_sweep.json")
    by_f: dict[float, list] = {}
    for r in sorted(d["runs"], key=lambda r: (r["frequency"], r["seed"])):
        by_f.setdefault(r["frequency"], []).append(r)
    each = ", ".join(
        f"{g(f, 2)} Hz n = " + "/".join(g(r["harmonic_f4_n_peaks"], 1) if r["harmonic_f4"]
                                        else "–" for r in rr) + f" (law {g(rr[0]['n_law'], 1)})"
        for f, rr in by_f.items())
    fit = d["fit"]
    if fit is None:
        tail = "no fit (f/4 waves at fewer than two frequencies)"
    else:
        q, pl = fit["quantised"], fit["plain"]
        tail = (f"fitted in n: λ0/d = {pm(q['lambda0_over_d'], q['lambda0_over_d_error'])}, "
                f"g_eff = {pm(q['g_eff_m_s2'], q['g_eff_m_s2_error'])} m/s² (plain fit "
                f"{pm(pl['lambda0_over_d'], pl['lambda0_over_d_error'])}, "
                f"{pm(pl['g_eff_m_s2'], pl['g_eff_m_s2_error'])} m/s²) over {q['runs']} runs; "
                f"{round(100 * fit['agree_share'])} % of them on the law's n")
    seeds = sorted({int(r["seed"]) for r in d["runs"]})
    bed = d["bed"]
    return Ours(f"f/4 waves (waves.harmonic_wave at f/4; seeds in order) at {each}; {tail}",
                f"seeds {', '.join(map(str, seeds))}, {d['runs'][0]['cycles']} cycles; Table 6.1 "
                f"contacts, W/d {bed['W_over_d']} periodic, h0/d {bed['h0_over_d']}, Γ "
                f"{g(bed['gamma'], 2)}", "figures/data/dispersion/f4_sweep.json")


def f2_friction():
    d = load("fig_dem_waves.json")["f2_range_table_6_1"]
    return Ours(f"μ_pp = 0: {rng(d['mu_pp_0']['onset'], d['mu_pp_0']['end'])}; μ_pp = 1: "
                f"{rng(d['mu_pp_1']['onset'], d['mu_pp_1']['end'])} (last Γ run: "
                f"{g(max(d['mu_pp_1']['gammas']), 2)})",
                f"seed 0, {d['mu_pp_0']['runs']} + {d['mu_pp_1']['runs']} runs, 60 cycles",
                "figures/fig_dem_waves.json")


# ------------------------------------------------------------------ chapter 7
def inelastic_thresholds():
    bb = _bb()
    a, b = bb.thresholds(0.0)
    return Ours(f"Γ₁ = {a:.3f}, Γ'₁ = {b:.3f}, Γ₂ = {bb.thresholds(0.0, 2)[0]:.3f}", "exact",
                "bounceball.thresholds(0)")


def flight_t():
    bb = _bb()
    lo, hi = math.pi, math.sqrt(math.pi ** 2 + 1)
    below = bb.flight_times(0.5 * (lo + hi), 0.0)
    above = bb.flight_times(hi + 0.05, 0.0)
    return Ours(f"flight T only from √(π²+1) = {hi:.3f}; at Γ = {0.5 * (lo + hi):.2f}: "
                f"{below.flight_times[0]:.3f} T, at {hi + 0.05:.2f}: {above.flight_times[0]:.3f} T",
                "exact", "bounceball.flight_times")


def gamma_star():
    return Ours(f"{_bb().gamma_star():.3f}", "exact", "bounceball.gamma_star()")


def kinks_71():
    k = load("fig_dem_waves.json")["kinks"]
    by: dict[float, list] = {}
    for r in k:
        by.setdefault(r["gamma"], []).append(r)
    parts = []
    for gam in sorted(by):
        rs = sorted(by[gam], key=lambda r: r["seed"])
        ns = "/".join(str(int(r["n"])) for r in rs)
        sp = {r["spacing_over_d"] for r in rs if r["spacing_over_d"]}
        parts.append(f"Γ {g(gam, 2)}: {ns}" + (f" (spacing {', '.join(g(s, 3) for s in sorted(sp))} d)"
                                                  if sp else ""))
    seeds = sorted({r["seed"] for r in k})
    return Ours("kinks per seed at " + "; ".join(parts),
                f"seeds {', '.join(map(str, seeds))}, 60 cycles", "figures/fig_dem_waves.json")


def kink_flow():
    runs = load("fig_dem_kinks.json")["runs"]
    parts = []
    for r in sorted(runs, key=lambda r: r["gamma"]):
        v = ", ".join(g(f["v_at_kink_d_per_cycle"], 3) for f in r["kink_flow"])
        parts.append(f"Γ {g(r['gamma'], 2)}: {v} d/cycle at the kinks (bed mean "
                     f"{g(r['kink_flow'][0]['v_mean_d_per_cycle'], 2)})")
    return Ours("; ".join(parts), f"seed {runs[0]['seed']}, {runs[0]['cycles']} cycles",
                "figures/fig_dem_kinks.json")


def swap():
    runs = load("fig_dem_kinks.json")["runs"]
    txt = ", ".join(f"{g(r['phase0_swap_correlation'], 2)} at Γ {g(r['gamma'], 2)}"
                    for r in sorted(runs, key=lambda r: r["gamma"]))
    return Ours(f"correlation {txt}", f"seed {runs[0]['seed']}, {runs[0]['cycles']} cycles",
                "figures/fig_dem_kinks.json")


def spacing():
    d = load("data/kink_spacing/ramp_w400_h10_s16.json")
    s = d["summary"]
    ev = [e for b in s["beds"].values() for e in b["events"]]
    f, fm = s["fit"], s["fit_mean_spacing"]
    seeds = sorted({r["seed"] for r in d["table"]})
    many = len(seeds) > 1
    txt = "; ".join((f"seed {e['seed']} " if many else "") +
                    f"Γ {g(e['gamma_before'], 2)} → {g(e['gamma'], 2)}: {e['n_before']} → "
                    f"{e['n_after']} kinks, smallest gap {g(e['l_min'], 3)} d, mean "
                    f"{g(e['l_mean'], 3)} d" for e in ev)
    un = s["unstable_at_seeding"]
    seeded = (f"; the seeded l = {g(un[0]['l_seeded'], 3)} d (h0/l {g(un[0]['h0_over_l'], 2)}) did "
              f"not last at Γ {g(un[0]['gamma'], 2)} ({un[0]['seeded_kinks']} → "
              f"{un[0]['n_kinks_first']})" if un else "")
    r = d["table"][0]
    ramps = f"{len(seeds)} seeded ramps" if many else "one seeded ramp"
    return Ours(f"{ramps} 7.0 → 4.0 (W/d 400, h0/d 10, 30 Hz): {txt}; h0/l against Γ "
                f"with the smallest gap: slope {pm(f['slope'], f['slope_se'])}, zero at "
                f"{pm(f['gamma_at_zero'], f['gamma_at_zero_se'])}; with the mean gap: slope "
                f"{pm(fm['slope'], fm['slope_se'])}, zero at "
                f"{pm(fm['gamma_at_zero'], fm['gamma_at_zero_se'])}{seeded}",
                f"seed{'s' if many else ''} {', '.join(str(x) for x in seeds)}, "
                f"{r['sections']} sections, {r['cycles']} cycles a step",
                "figures/data/kink_spacing/ramp_w400_h10_s16.json")


def spacing_depths():
    """Fig 7.2 over three depths (issue 29.4): the ramps of h0/d 10, 20 and 40
    joined (figures/data/kink_spacing/depths.json, run.py --plan depths)."""
    rel = "data/kink_spacing/depths.json"
    d = load(rel)
    s = d["summary"]
    parts = []
    for b in sorted(s["beds"].values(), key=lambda v: v["h0_over_d"]):
        h = b["h0_over_d"]
        f = s["fit_by_depth"].get(f"{h:g}", {"n": len(b["events"]), "slope": None})
        last = [min((float(gm) for gm, per in b["kinks_by_gamma"].items() if per.get(tag)),
                    default=None) for tag in sorted({t for per in b["kinks_by_gamma"].values()
                                                     for t in per})]
        fit = (f"slope {pm(f['slope'], f['slope_se'])}, zero at "
               f"{pm(f['gamma_at_zero'], f['gamma_at_zero_se'])}" if f.get("slope") is not None
               else "no fit")
        parts.append(f"h0/d {g(h, 2)} ({b['ramps']} ramps, {len(b['events'])} transitions): {fit}; "
                     f"lowest Γ with kinks {', '.join(g(x, 2) for x in last)}")
    f = s["fit"]
    res = []                # each depth's mean distance from the one line through all depths
    for b in sorted(s["beds"].values(), key=lambda v: v["h0_over_d"]):
        r = [e["h0_over_l"] - (f["intercept"] + f["slope"] * e["gamma"]) for e in b["events"]]
        if r:
            mean = sum(r) / len(r)
            se = (math.sqrt(sum((x - mean) ** 2 for x in r) / (len(r) - 1) / len(r))
                  if len(r) > 1 else None)
            res.append(f"{g(b['h0_over_d'], 2)}: {mean:+.2f}"
                       + (f" ± {se:.2f}" if se is not None else ""))
    by = {}
    for r in d["table"]:
        by.setdefault(float(r["h0_d"]), set()).add(int(r["seed"]))
    seeds = "; ".join(f"h0/d {h:g}: seeds {', '.join(map(str, sorted(v)))}"
                      for h, v in sorted(by.items()))
    return Ours("; ".join(parts) + f". All depths on one line (smallest gap, {f['n']} "
                f"transitions): slope {pm(f['slope'], f['slope_se'])}, zero at "
                f"{pm(f['gamma_at_zero'], f['gamma_at_zero_se'])}; mean residual from that line "
                f"by h0/d {', '.join(res)}",
                f"{seeds}; W/d 400, 30 Hz, seeded l = 2.5 h0, "
                f"Γ 7.0 → 4.0 in 0.2, 20 cycles a step", f"figures/{rel}")


def kinks_seeded():
    from dem.analysis.kinks import kink_gaps
    d = load("data/kink_spacing/table_7_1.json")
    rows = sorted(d["table"], key=lambda r: r["seed"])
    parts = []
    for r in rows:
        st = json.loads(r["steps"])[0]
        gaps = kink_gaps(st["positions_over_d"], r["width_d"], bool(r["periodic"]))
        parts.append(f"seed {r['seed']}: {st['n_kinks']} "
                     f"(gaps {', '.join(g(x, 3) for x in gaps)} d)")
    r0 = rows[0]
    return Ours("Γ 6.0 from two seeded sections a cycle apart: " + "; ".join(parts),
                f"seeds {', '.join(str(r['seed']) for r in rows)}; {r0['seed_cycles']} cycles to "
                f"seed, then {r0['cycles']}, kinks over the last {r0['record']}",
                "figures/data/kink_spacing/table_7_1.json")


def walls():
    d = load("fig_dem_kinks_walls.json")
    s = d["wall_summary"]
    n, f = s["near"], s["far"]
    return Ours(f"walls with a kink within {g(s['near_kink_d'], 2)} d: "
                f"{pm(n['mean_d_per_cycle'], n['stderr_d_per_cycle'])} "
                f"d/cycle (up/down/neither {n['up']}/{n['down']}/{n['still']} of {n['walls']}); "
                f"without: {pm(f['mean_d_per_cycle'], f['stderr_d_per_cycle'])} "
                f"({f['up']}/{f['down']}/{f['still']} of {f['walls']})",
                f"{len(d['runs'])} runs (3 seeds × 3 Γ), {d['params']['cycles']} cycles",
                "figures/fig_dem_kinks_walls.json")


def two_ball():
    d = load("fig_dem_waves.json")
    rows = d["two_ball_check"] + d["two_ball_check_table_7_1"]
    with_k = [r for r in rows if r["kinks_detected_in_runs"]]
    bad = [r for r in with_k if not r["kink_possible"]]
    first = min(r["gamma"] for r in d["two_ball_check"] if r["kink_possible"])
    return Ours(f"kinks in {sum(r['kinks_detected_in_runs'] for r in with_k)} runs, "
                f"{len(bad)} of them where kink_possible is false (it is true from Γ = {g(first, 2)})",
                f"{sum(r['runs'] for r in rows)} runs", "figures/fig_dem_waves.json")


# ------------------------------------------------------------------ chapter 8
def discharge():
    d = load("fig_dem_hopper_table.json")
    t = d["table"]
    pts = "; ".join(f"{g(v, 2)}: {pm(r, e)}"
                    for v, r, e in zip(t["velocity"], t["ratio"], t["error"], strict=True))
    return Ours(f"D/D0 at a ω/√(g d) = {pts}", f"{t['seeds'][0]} beds, {d['params']['cycles']} cycles, "
                f"{g(d['scene']['frequency'], 2)} Hz only", "figures/fig_dem_hopper_table.json")


def closed():
    d = load("fig_dem_hopper_closed.json")["runs"]
    parts = []
    for key, label in (("formulas", "formula constants"), ("printed", "printed constants")):
        r = d[key]
        parts.append(f"{label} (e_pp {g(r['restitution_pp'], 2)}): up the left wall "
                     f"{pm(r['up_left_d_per_cycle'], r['up_left_error'])}, right "
                     f"{pm(r['up_right_d_per_cycle'], r['up_right_error'])}, centre "
                     f"{pm(r['centre_v_d_per_cycle'], r['centre_v_error'])} d/cycle")
    return Ours("; ".join(parts), f"one seed, {d['formulas']['cycles']} cycles",
                "figures/fig_dem_hopper_closed.json")


def phase_rate():
    p = load("fig_dem_hopper_table.json")["phase_rate"]
    lo = min(range(len(p["ratio"])), key=lambda i: p["ratio"][i])
    hi = max(range(len(p["ratio"])), key=lambda i: p["ratio"][i])
    return Ours(f"lowest {pm(p['ratio'][lo], p['ratio_error'][lo])} D0 at φ/2π = "
                f"{p['phase'][lo] / (2 * math.pi):.2f}, highest "
                f"{pm(p['ratio'][hi], p['ratio_error'][hi])} D0 "
                f"at {p['phase'][hi] / (2 * math.pi):.2f}", "3 beds pooled, Γ = 2",
                "figures/fig_dem_hopper_table.json")


def model():
    d = load("fig_dem_hopper_table.json")
    f = d["dphi_fit"]
    t = d["table"]
    i = t["gamma"].index(f["gamma"])
    pulls = ", ".join(g(x, 2) for x in t["pull"] if x is not None and not math.isnan(x))
    return Ours(f"DEM D/D0 = {g(t['ratio'][i], 3)} at Γ = {g(f['gamma'], 2)} lies outside what "
                f"(8.5) can give "
                f"for any Δφ; least-squares Δφ = {g(f['lsq_dphi'], 3)} (the largest allowed), "
                f"χ² = {g(f['lsq_chi2'], 4)} on {f['lsq_dof']} dof (pulls {pulls})",
                "3 beds", "figures/fig_dem_hopper_table.json")


def beverloo():
    d = load("fig_dem_hopper_table.json")
    b, d0 = d["beverloo"], d["d0"]
    return Ours(f"D0 = {pm(d0['rate'], d0['error'])} particles/s; "
                f"k = {pm(b['k'], b['k_error'])} "
                f"(rms {100 * b['rms_relative']:.1f} %)",
                f"3 beds (D0); {len(b['fitted_widths'])} exit widths, "
                f"{d['params']['beverloo_cycles']} cycles each (k)",
                "figures/fig_dem_hopper_table.json")


def frequencies(stem: str = "fig_dem_hopper_freq", bed: str = "W_e = 6 d, 200 discs"):
    """Figs 8.2/8.6 across 10, 20, 30 Hz: the collapse against a w/sqrt(g d)
    and against Gamma, and each frequency's top-Gamma run (``stem``'s JSON)."""
    d = load(f"{stem}.json")
    c = d["collapse"]
    parts = []
    for key, label in (("all", "all Γ"), ("gamma_above_1", "Γ ≥ 1")):
        x = c[key]
        if "not_computed" in x:
            parts.append(f"{label}: not computed ({x['not_computed']})")
            continue
        parts.append(f"{label}: spread of D/D0 across 10/20/30 Hz at equal a ω/√(g d) "
                     f"{pm(x['velocity']['spread'], x['velocity']['spread_error'], 1)} "
                     f"(a ω/√(g d) {g(x['velocity']['low'], 2)}-{g(x['velocity']['high'], 2)}), "
                     f"at equal Γ {pm(x['gamma']['spread'], x['gamma']['spread_error'], 1)} "
                     f"(Γ {g(x['gamma']['low'], 2)}-{g(x['gamma']['high'], 2)}); velocity - Γ "
                     f"{pm(x['velocity_minus_gamma'], x['velocity_minus_gamma_error'], 1)} "
                     f"(noise {g(x['velocity']['noise'], 2)}): {x['verdict']}")
    t = d["table"]
    top = {f: max((gm, v, r, e) for gm, v, r, e, ff in zip(
        t["gamma"], t["velocity"], t["ratio"], t["error"], t["frequency"], strict=True)
        if ff == f) for f in d["frequencies"]}
    parts.append("at each frequency's highest Γ: " + ", ".join(
        f"{g(f, 2)} Hz Γ {g(gm, 2)} {pm(r, e)} (a ω/√(g d) {g(v, 2)})"
        for f, (gm, v, r, e) in top.items()))
    return Ours("; ".join(parts), f"seeds {', '.join(map(str, d['params']['seeds']))} paired, "
                f"{d['params']['cycles']:g} cycles, {bed}", f"figures/{stem}.json")


def printed_discharge():
    top = load("fig_dem_hopper_printed.json")
    d = top["runs"]
    parts = []
    for key, label in (("formulas", "formula dashpot"), ("printed", "printed dashpot")):
        r = d[key]
        t, tr = r["table"], r["trend"]
        exp = "; ".join(f"at {g(x['velocity'], 2)} {pm(x['dem'], x['error'])} vs {g(x['thesis'], 3)}"
                        for x in r["thesis_fig_8_2"] if x["dem"] is not None)
        # fig 8.2's 0.75 at 2.8 beside the top velocity run (2.76 at Gamma 3.5, 20 Hz)
        hi, hi_e = t["ratio"][-1], t["error"][-1]
        exp += (f"; at {g(t['velocity'][-1], 3)} {pm(hi, hi_e)} vs 0.75 at 2.8 "
                f"({(hi - 0.75) / hi_e:+.1f} errors)")
        parts.append(f"{label} (e_pp {g(r['restitution_pp'], 2)}): D/D0 "
                     + ", ".join(g(x, 3) for x in t["ratio"])
                     + f" at a ω/√(g d) {g(t['velocity'][0], 2)}-{g(t['velocity'][-1], 2)}, slope "
                     f"{pm(tr['slope'], tr['slope_error'])} ({tr['verdict']}), largest rise "
                     f"{g(tr['largest_rise_in_errors'], 2)} errors, lowest velocity "
                     f"{g(r['low_velocity_rise_in_errors'], 2)} errors from 1; experiment {exp}")
    return Ours("; ".join(parts), f"seeds {', '.join(map(str, top['seeds']))}, 30 cycles, "
                "20 Hz, W_e = 6 d, 200 discs, "
                "Table 8.1 springs (1 % overlap)", "figures/fig_dem_hopper_printed.json")


def walls_asymmetry(constants: str = "printed"):
    """Fig 8.3 over seeds, each bed as settled and mirrored (figures/fig_dem_hopper_walls.json):
    each run's flows as the mean of its blocks (ClosedHopperResult.flows)."""
    d = load("fig_dem_hopper_walls.json")
    a = d[constants]["asymmetry"]
    groups = [x for x in d["summary"]["groups"] if x["constants"] == constants]
    parts = [f"{'mirrored' if x['mirror'] else 'as settled'}: up the walls "
             f"{pm(x['up_wall'], x['up_wall_error'])} (left {pm(x['up_left'], x['up_left_error'])}"
             f", right {pm(x['up_right'], x['up_right_error'])}), centre "
             f"{pm(x['centre_v'], x['centre_v_error'])} d/cycle"
             for x in sorted(groups, key=lambda x: x["mirror"])]
    per = ", ".join(f"{s}: {pm(x, e)}" for s, x, e in zip(
        a["per_seed"]["seed"], a["per_seed"]["left_minus_right"],
        a["per_seed"]["left_minus_right_error"], strict=True))
    perm = ", ".join(f"{s}: {pm(x, e)}" for s, x, e in zip(
        a["per_seed"]["seed"], a["per_seed"]["left_minus_right_mirrored"],
        a["per_seed"]["left_minus_right_mirrored_error"], strict=True))
    parts.append(f"L - R per seed {per}; mirrored {perm}; bias (keeps its sign) "
                 f"{pm(a['bias'], a['bias_error'])}, bed part (flips) {pm(a['bed'], a['bed_error'])}"
                 f" ({a['bed_resolved_seeds']} of {len(a['seeds'])} seeds resolved): {a['verdict']}")
    label = "printed constants" if constants == "printed" else "formula constants"
    return Ours("; ".join(parts), f"seeds {', '.join(map(str, a['seeds']))}, each as settled and "
                f"mirrored, {d['params']['cycles']} cycles, {label}; each run's value the mean "
                f"of its blocks of {d['params']['block_cycles']} displacements",
                "figures/fig_dem_hopper_walls.json")


def snapshots_8_5():
    d = load("fig_dem_hopper_8_5.json")
    parts = [f"{s['phase']:.3g}: " + "/".join(str(v) for v in s["contact_counts"].values())
             for s in d["snapshots"]]
    names = "/".join(d["snapshots"][0]["contact_counts"])
    return Ours(f"discs touching the {names} walls at φ/2π = " + "; ".join(parts),
                f"seed {d['seed']}, after {d['cycles']} cycles, printed constants",
                "figures/fig_dem_hopper_8_5.json")


def landing_8_5():
    d = load("fig_dem_hopper_landing.json")
    parts = []
    for key in ("printed", "formulas"):
        s = d[key]["summary"]
        t, la, at = s["touch"], s["land"], s["at_phase"]
        parts.append(
            f"{key} constants: the first disc on an inclined wall {t['lead']:.3f} ± "
            f"{t['lead_err']:.3f} of a cycle before the first on the base ({t['walls_first']} of "
            f"{t['cycles_measured']} cycles walls first); at {at['phase']:g} an inclined wall "
            f"touched and the base not in {at['walls_only']} of {s['airborne_cycles']} cycles "
            f"(both {at['both']}, neither {at['none']}); the bulk (half the largest count) on "
            f"the base {la['lead']:+.4f} ± {la['lead_err']:.4f} after the walls ({la['walls_first']}"
            f" walls first, {la['base_first']} base first, {la['together']} within a step)")
    s = d["printed"]["summary"]
    return Ours("; ".join(parts), f"seeds {', '.join(map(str, s['seeds']))}, "
                f"{s['cycles'] // len(s['seeds'])} cycles each after 10, every "
                f"{s['resolution']:g} of a cycle", "figures/fig_dem_hopper_landing.json")


OURS = {
    "table_2_2": table_2_2, "lammps_flight": lammps_flight, "lammps_restitution": lammps_restitution,
    "3.8_convection": lambda: _phase("convection"), "3.8_mound": lambda: _phase("mound"),
    "3.8_f2_waves": lambda: _phase("f2_waves"),
    "3.8_period_doubling": lambda: _phase("period_doubling"),
    "3.8_kinks": lambda: _phase("kinks"), "3.8_long_flight": lambda: _phase("long_flight"),
    "3.8_f4_waves": lambda: _phase("f4_waves"), "3.8_thresholds_flights": thresholds_flights,
    "3.8_f2_standing": lambda: standing_f2("thesis"),
    "3.8_low_gamma_mu_pw": low_gamma,
    "3.8_low_gamma_cause": low_gamma_cause, "3.8_low_gamma_thesis_bed": low_gamma_thesis,
    "3.7_depth_w100": depth_w100,
    "3.8_f2_standing_small": lambda: standing_f2("small"),
    "3.7_gamma_prime_h10": gamma_prime_h10, "3.7_f2_h10": f2_h10, "3.7_f4_h10": f4_h10,
    "4.6_thresholds": thresholds_e025, "4.2_higher": higher_e025, "4.7_separation": separation,
    "4.8_expansion": expansion, "4.9_temperature": temperature, "4.4_e_eff": e_eff,
    "4.4_e_from_gc": e_from_gc, "4.3_gamma_c_trends": gamma_c_trends,
    "6.13_shapes": shapes, "6.14_wavelength_gamma": wavelength_gamma, "6.15_dispersion": dispersion,
    "6.12_f4_dispersion": f4_dispersion,
    "6.15_dispersion_quantised": dispersion_quantised,
    "6.2_f2_friction": f2_friction,
    "7.3_thresholds": inelastic_thresholds, "7.2_flight_T": flight_t, "7.4_gamma_star": gamma_star,
    "7.5_kinks": kinks_71, "7.5_seeded": kinks_seeded, "7.6_kink_flow": kink_flow, "7.7_swap": swap,
    "7.2_spacing": spacing, "7.2_spacing_depths": spacing_depths,
    "7.3_walls": walls, "7.2_two_ball": two_ball,
    "8.2_discharge": discharge, "8.3_closed": closed, "8.4_phase_rate": phase_rate,
    "8.6_model": model, "8.1_beverloo": beverloo,
    "8.2_frequencies": frequencies,
    "8.2_frequencies_table": lambda: frequencies(
        "fig_dem_hopper_freq_table", "Table 8.1's bed: W_e = 10 d, 5000 discs, 1 % overlap"),
    "8.1_printed": printed_discharge,
    "8.3_walls": walls_asymmetry, "8.3_walls_formulas": lambda: walls_asymmetry("formulas"),
    "8.5_snapshots": snapshots_8_5, "8.5_landing": landing_8_5,
}


# ------------------------------------------------------------------ rendering
def thesis_values() -> dict:
    return tomllib.loads(THESIS.read_text(encoding="utf-8"))


def _cell(text: str) -> str:
    """Text for one list-table cell (escape what RST would read as markup)."""
    text = str(text).replace("\\", "\\\\").replace("*", "\\*").replace("|", "\\|")
    text = text.replace("`", "'").replace("_", "\\_")
    return text or "–"


def _table(header: list[str], rows: list[list[str]], widths: list[int]) -> list[str]:
    out = [".. list-table::", "   :header-rows: 1", "   :class: longtable",
           f"   :widths: {' '.join(map(str, widths))}", ""]
    for row in [header] + rows:
        for k, c in enumerate(row):
            lines = _cell(c).splitlines() or ["–"]
            out.append(("   * - " if k == 0 else "     - ") + lines[0])
            out.extend("       " + ln for ln in lines[1:])
    out.append("")
    return out


def _title(text: str, ch: str = "=") -> list[str]:
    return [text, ch * len(text), ""]


def _items(tv: dict, chapter: int) -> list[dict]:
    return [it for it in tv["item"] if it["chapter"] == chapter]


def render_items(tv: dict, chapter: int) -> tuple[list[str], list[str]]:
    rows, quotes = [], []
    for it in _items(tv, chapter):
        o = OURS[it["id"]]()
        rows.append([f"{it['item']}: {pretty(it['what'])}", pretty(it["thesis"]) + _sec(it),
                     f"{o.text} [{o.seeds}; {o.source}]", f"{it['verdict']}: {pretty(it['why'])}",
                     it["command"]])
        if it.get("quote"):
            quotes.append(f"* **{_cell(it['item'])}** ({_cell(it['section'])}): "
                          f"\"{_cell(it['quote'])}\"")
    return rows, quotes


def render_ch5(tv: dict) -> tuple[list[str], list[str], list[str]]:
    d = load("dem_ch5.json")
    meta = {c["item"]: c for c in tv["ch5"]}
    over = {(o["item"], o["quantity"]): o for o in tv.get("ch5_override", [])}
    rows, quotes, notes = [], [], []
    for n in d["numbers"]:
        m = meta[n["item"]]
        o = over.get((n["item"], n["quantity"]))
        thesis = (o or {}).get("thesis", n["thesis"]) or "(no number)"
        verdict = (o["verdict"] + ": " + pretty(o["why"])) if o else (n["verdict"] or "(a measurement)")
        seeds = ", ".join(map(str, n["seeds"]))
        cyc = f", {n['n_cycles']} cycles" if n.get("n_cycles") else ""
        unit = "" if n["unit"] in ("1", "") else " " + n["unit"]
        note = f" ({n['note']})" if n.get("note") else ""
        rows.append([f"{n['item']}: {n['quantity']}", f"{thesis} ({pretty(m['section'])})",
                     f"{pm(n['dem'], n['uncertainty'])}{unit}{note} [seed {seeds}{cyc}]",
                     verdict, m["command"]])
    for m in tv["ch5"]:
        if m.get("quote"):
            quotes.append(f"* **{_cell(m['item'])}** ({_cell(pretty(m['section']))}): "
                          f"\"{_cell(m['quote'])}\"")
        if m.get("note"):
            notes.append(f"* **{_cell(m['item'])}**: {_cell(pretty(m['note']))}")
    return rows, quotes, notes


INTRO = {
    2: "The thesis's contact model (§2.2) and its benchmark cost (Table 2.2), and the "
       "cross-check of ``dem`` against LAMMPS on the same beds.",
    3: "The deep-bed phase map of fig 3.8 (simulations, §3.2) on the Table 3.1 bed, and the "
       "experimental map of fig 3.7 at h0/d = 10 (§3.3, §6.1), which the DEM is also held to.",
    4: "The reduced model of §4.2 (``bounceball``) and the shallow Table 4.1 bed of §4.3-4.4 "
       "(``dem``).",
    5: "Every number of the chapter-5 studies in ``figures/dem_ch5.json`` (written by "
       "``figures/fig_dem_ch5.py``), with the uncertainty stated there: "
       "{uncertainty}. {runs} runs; code version {code}.",
    6: "Standing waves on the Table 6.1 bed (W/d = 200, h0/d = 15, frictionless, periodic sides).",
    7: "The two-ball model of §7.2 (``bounceball``) and the kinks of the Table 7.1 bed (§7.3).",
    8: "The vibrated wedge hopper: Table 8.1 (open, discharging) and Table 8.2 (closed).",
}


def page(tv: dict, chapter: int) -> str:
    lines = [".. This page is generated by docs/make_validation.py from figures/ and",
             "   docs/validation/thesis_values.toml: edit those, not this file.", ""]
    lines += _title(CHAPTERS[chapter])
    intro = INTRO[chapter]
    notes: list[str] = []
    if chapter == 5:
        meta = load("dem_ch5.json")["meta"]
        intro = intro.format(uncertainty=meta["uncertainty"], runs=meta["runs"],
                             code=", ".join(meta["code_versions"]))
        rows, quotes, notes = render_ch5(tv)
    else:
        rows, quotes = render_items(tv, chapter)
    lines += [intro, ""]
    lines += _table(["thesis item", "thesis (section)", "ours [seeds; source]", "verdict", "command"],
                    rows, [18, 20, 30, 22, 10])
    if notes:
        lines += _title("What the thesis says here", "-") + notes + [""]
    if quotes:
        lines += _title("The thesis's words", "-") + quotes + [""]
    return "\n".join(lines).rstrip() + "\n"


def headline(tv: dict) -> str:
    rows = ["| thesis item | thesis | ours | verdict | detail |", "|---|---|---|---|---|"]
    for it in tv["item"]:
        if not it.get("headline"):
            continue
        o = OURS[it["id"]]()
        text = o.text.split("; per seed")[0]
        cells = [f"{it['item']}: {pretty(it.get('short', it['what']))}",
                 pretty(it["thesis"]) + _sec(it), text, it["verdict"]]
        cells = [c.replace("*", "\\*").replace("|", "\\|") for c in cells]
        rows.append("| " + " | ".join(cells) + f" | [chapter {it['chapter']}]"
                    f"(docs/validation/chapter_{it['chapter']}.rst) |")
    return "\n".join(rows)


BENCH_INC = DOCS / "guide" / "bench_dem_table.inc"


def bench_table() -> str:
    """The DEM benchmark's tables (performance page) from figures/bench_dem.json."""
    b = load("bench_dem.json")
    beds = [("Table_2_3", "N = 1000 (Table 2.3)"), ("Table_3_1", "N = 2000 (Table 3.1)"),
            ("10_x_Table_3_1", "N = 20000 (10 × Table 3.1)")]
    r = [b[f"ratios_{k}"] for k, _ in beds]
    m = [x["median_particle_steps_per_s"] for x in r]

    def row(label, cells):
        return [label] + cells

    M = 1e6
    rows = [
        row("dem 1 thread [1e6 particle-steps/s]", [g(x["dem_1"] / M, 3) for x in m]),
        row("dem 2 threads", [g(x["dem_2"] / M, 3) for x in m]),
        row("speed-up at 2 threads (target ≥ 1.7×)", [f"{x['thread_speedup_2']:.2f}×" for x in r]),
        row("two independent 1-thread runs, aggregate (the machine's ceiling)",
            [f"{g(x['dem_2_runs_2'] / M, 3)} ({y['two_runs_speedup']:.2f}×)"
             for x, y in zip(m, r, strict=True)]),
        row("dem sorted, 1 / 2 threads", [f"{g(x['dem_sorted_1'] / M, 3)} / {g(x['dem_sorted_2'] / M, 3)}"
                                          for x in m]),
        row("LAMMPS granular, 1 / 2 MPI ranks (same state and steps)",
            [f"{g(x['lammps_granular_1'] / M, 3)} / {g(x['lammps_granular_2'] / M, 3)}" for x in m]),
        row("LAMMPS gran/hooke/history, 1 / 2 MPI ranks",
            [f"{g(x['lammps_hooke_history_1'] / M, 3)} / {g(x['lammps_hooke_history_2'] / M, 3)}"
             for x in m]),
        row("dem 1 thread / the faster LAMMPS style on 1 rank (sorted)",
            [f"{x['dem_1_thread_vs_lammps_best_1_rank']:.2f}× "
             f"({x['dem_sorted_1_thread_vs_lammps_best_1_rank']:.2f}×)" for x in r]),
        row("dem 2 threads / the faster LAMMPS style on 2 ranks (sorted; target ≥ 2×)",
            [f"{x['dem_2_threads_vs_lammps_best_2_ranks']:.2f}× "
             f"({x['dem_sorted_2_threads_vs_lammps_best_2_ranks']:.2f}×)" for x in r]),
    ]
    mach = b.get("machine", {})
    out = [".. This table is generated by docs/make_validation.py from figures/bench_dem.json.", "",
           f"The committed run's load average (1, 5, 15 min) was {mach.get('load_average_at_start')} "
           f"at its start and {mach.get('load_average_at_end')} at its end, on "
           f"{mach.get('cpus')} cores: the absolute rates are those of that machine's state; the "
           "ratios, timed interleaved, are the numbers to trust.", ""]
    out += _table(["median of the committed run"] + [lab for _, lab in beds], rows, [34, 22, 22, 22])
    sc = b["scaling"]
    ns = sorted({x["n_particles"] for x in sc})
    srows = []
    for n in ns:
        cell = {(x["code"], x["threads"]): x for x in sc if x["n_particles"] == n}

        def lammps_best(ranks, cell=cell):   # LAMMPS's faster style (older runs: one)
            v = [cell[(c, ranks)]["ns_per_particle_step"] for c in
                 ("lammps", "lammps_granular", "lammps_hooke_history") if (c, ranks) in cell]
            return g(min(v), 3) if v else "--"
        srows.append([f"{n}"] + [g(cell[("dem", t)]["ns_per_particle_step"], 3) for t in (1, 2)]
                     + [lammps_best(1), lammps_best(2)]
                     + [g(cell[("dem", 1)]["state_bytes_per_particle"], 3)])
    out += ["Scaling (tiled Table 2.3 beds, ns per particle-step; LAMMPS: its faster style):", ""]
    out += _table(["N", "dem 1 thread", "dem 2 threads", "LAMMPS 1 rank", "LAMMPS 2 ranks",
                   "dem state [B/particle]"], srows, [14, 14, 14, 14, 14, 16])
    t, sw, c = b["table_2_3_run"], b["sweep_2_runs"], b["compile"]
    out += [f"The thesis's whole Table 2.3 run ({g(t['cycles'], 2)} cycles) takes {g(t['seconds'], 2)} s "
            f"on {t['threads']} thread{'s' if t['threads'] != 1 else ''} (Table 2.2: 8.1 CPU h "
            f"on a 50 MHz Sparc 20). Two independent "
            f"Table 2.3 runs at once (sweep mode): {g(sw['aggregate_particle_steps_per_s'] / M, 3)}e6 "
            f"particle-steps/s in aggregate. Compile from an empty numba cache "
            f"{g(c['cold_compile_s'], 3)} s ({g(c.get('cold_compile_cpu_s', c['cold_compile_s']), 3)} s "
            f"of CPU), load from the cache {g(c['cached_load_s'], 2)} s.", ""]
    runs = b.get("parts_runs", [b["parts_run"]] if "parts_run" in b else [])
    if runs:
        said = []
        for pr in runs:
            la = pr["machine"]["load_average_at_start"]
            cmd = ("--loaded-only" if pr["parts"] == ["loaded"]
                   else f"--parts {','.join(pr['parts'])}")
            said.append(f"the {', '.join(pr['parts'])} figures from "
                        f"``python figures/bench_dem.py {cmd}`` (load {g(la[0], 2)} at its start)")
        out += ["Later runs of their own replaced parts of it: " + "; ".join(said)
                + ". Every other figure here is from the whole benchmark run.", ""]
    return "\n".join(out)


DEEP_INC = DOCS / "guide" / "deep_bed_table.inc"
DEEP_BEDS = (("20_w100", "h0/d = 20, W/d = 100", "deep_h20_w100"),
             ("20", "h0/d = 20, W/d = 40", "deep_h20"), ("10", "h0/d = 10, W/d = 40", "deep_h10"),
             ("40", "h0/d = 40, W/d = 40", "deep_h40"))


def deep_table() -> str:
    """The deep-bed sweep's numbers (DEM guide, fig 7.4 and the phase map) from
    figures/data/deep_thresholds.json, the deep_h*_summary.csv tables and, when
    the sweep was rerun against an older store, deep_shift.json."""
    import csv
    d = load("data/deep_thresholds.json")
    summ = {}
    for key, _, stem in DEEP_BEDS:
        path = FIG / "data" / f"{stem}_summary.csv"
        if path.exists():
            with path.open() as f:
                summ[key] = {round(float(r["gamma"]), 2): r for r in csv.DictReader(f)}

    def num(r, k):
        return float(r[k]) if r.get(k) not in (None, "") else None

    out = [".. This file is generated by docs/make_validation.py from figures/data/deep_thresholds.json,",
           "   the deep_h*_summary.csv tables and deep_shift.json.", ""]
    main = summ.get("20_w100") or summ.get("20")
    if main:
        r2, r4 = main.get(2.0), main.get(4.0)
        lines = []
        if r2:
            fl = pm(num(r2, 'dem_flight_1'), num(r2, 'dem_seed_std_1'), 1)
            lines.append(f"- At Γ = 2 the bed flies {fl} T "
                         f"(mean ± seed sd) against the inelastic ball's {g(num(r2, 'map_flight_1'), 3)} T.")
        if r4 and num(r4, "dem_flight_2") is not None:
            lines.append(f"- At Γ = 4.0 the flights alternate {g(num(r4, 'dem_flight_1'), 2)} / "
                         f"{g(num(r4, 'dem_flight_2'), 2)} T (the map: {g(num(r4, 'map_flight_1'), 2)} / "
                         f"{g(num(r4, 'map_flight_2'), 2)} T).")
        out += ["Numbers of the main curve (h0/d = 20, W/d = 100 where run):", ""] + lines + [""]
    rows = [["map, e = 0", g(d["map"]["gamma_prime"], 3), g(d["map"]["gamma_star"], 3)],
            ["thesis simulation (§3.2)", f"≈ {d['thesis_simulation']['gamma_prime']}",
             f"≈ {d['thesis_simulation']['gamma_star']}"]]
    for key, label, _ in DEEP_BEDS:
        if key not in d["dem"]:
            continue
        e = d["dem"][key]
        cells = []
        for k in ("gamma_prime", "gamma_star"):
            c = g(e[k], 3) if e[k] is not None else "not reached"
            if k == "gamma_star" and e[k] is None and e.get("fewest_flights_above_gamma_prime"):
                fw = e["fewest_flights_above_gamma_prime"]
                c += f" (fewest {g(fw['flights_per_cycle'], 2)} flights per cycle at Γ = {g(fw['gamma'], 2)})"
            if "seeds" in e:
                c += ";" + _seed_spread(e["seeds"], k, "")
            cells.append(c)
        cl = e.get("clear_doubling")
        cells.append("–" if cl is None else g(cl["gamma_prime"], 3) + ";"
                     + _seed_spread(cl["seeds"], "gamma_prime", ""))
        rows.append([f"DEM {label}"] + cells)
    exp = d["thesis_experiment_gamma_prime"]
    rows.append(["thesis experiments (§3.3)", f"{exp['10']} (h0/d = 10) … {exp['40']} (h0/d = 40)",
                 "..", ".."])
    rows[0].append("..")
    rows[1].append("..")
    out += ["Located thresholds (pooled: the seeds' mean alternation and flight rate; per seed: "
            "each seed located alone, its alternation above 0.1 T at two successive Γ so that "
            "one irregular run is not its onset, mean ± sd; "
            ":func:`dem.analysis.measure.seed_thresholds`):", ""]
    clear = next((e["clear_doubling"]["alternation_level"] for e in d["dem"].values()
                  if "clear_doubling" in e), 0.3)
    out += _table(["..", "Γ'₁ (alternation first > 0.1 T)",
                   "Γ*₁ (flights per cycle first < 0.75 above Γ'₁)",
                   f"clear doubling (alternation first > {g(clear, 1)} T)"], rows, [16, 30, 30, 24])
    if (FIG / "data" / "deep_shift.json").exists():
        sh = load("data/deep_shift.json")
        srows = []
        for _, label, stem in DEEP_BEDS:
            if stem not in sh:
                continue
            x = sh[stem]
            th = x["thresholds"]
            srows.append([label, f"{x['tests']}", f"{x['below_alpha']} ({g(x['expected_by_chance'], 2)})",
                          ", ".join(g(v, 2) for v in x["kind_changed"]) or "none",
                          f"{g(th['before']['gamma_prime'], 3)} → {g(th['after']['gamma_prime'], 3)}",
                          f"{g(th['before']['gamma_star'], 3)} → {g(th['after']['gamma_star'], 3)}"])
        alpha = next(sh[k]["alpha"] for _, _, k in DEEP_BEDS if k in sh)
        out += [f"What moved against the earlier store (``{pathlib.Path(sh['before']).name}``): "
                "Welch tests on the seed means of every flight quantity at every Γ "
                f"(:meth:`dem.studies.FlightsResult.shift_from`, α = {alpha}):", ""]
        out += _table(["bed", "tests", "p < α (by chance)", "kind changed at Γ", "pooled Γ'₁",
                       "pooled Γ*₁"], srows, [20, 8, 14, 16, 16, 16])
    return "\n".join(out)


SPEED_INC = DOCS / "guide" / "speed_accuracy_table.inc"


def speed_table() -> str:
    """The speed-accuracy study's table (DEM guide) from figures/data/speed_accuracy.csv
    and, when the study was rerun against older runs, speed_accuracy_shift.csv."""
    import csv

    def rows_of(name):
        path = FIG / "data" / name
        if not path.exists():
            return None
        with path.open() as f:
            return list(csv.DictReader(f))

    def num(r, k):
        v = r.get(k)
        return float(v) if v not in (None, "", "nan", "NaN") else None

    def label(r):
        if r["varied"] == "overlap":
            return f"overlap {100 * float(r['overlap']):g} %"
        forced = " (forced)" if r.get("forced") == "True" else ""
        default = (" (default)" if float(r["steps_per_contact"]) == 14
                   and r["integrator"] == "leapfrog" else "")
        return f"dt = τ/{float(r['steps_per_contact']):g}{forced}, {r['integrator']}{default}"

    def key(r):
        return (r["varied"], float(r["steps_per_contact"]), float(r["overlap"]), r["integrator"])

    sa, shift = rows_of("speed_accuracy.csv"), rows_of("speed_accuracy_shift.csv")
    moved = {key(r): r for r in shift or []}
    out = [".. This file is generated by docs/make_validation.py from figures/data/speed_accuracy.csv",
           "   and speed_accuracy_shift.csv.", ""]
    rows = []
    for r in sa:
        m = moved.get(key(r))
        cells = [label(r), r["status"], f"{100 * num(r, 'restitution_error'):+.2f} %",
                 pm(num(r, "bed_flight"), num(r, "bed_flight_seed_std"), 1),
                 pm(num(r, "gamma_prime"), num(r, "gamma_prime_seed_std")),
                 g(num(r, "seconds_per_run"), 2), g(100 * num(r, "max_overlap"), 2)]
        if shift is not None:
            cells.append("–" if m is None else
                         f"{g(num(m, 'bed_flight_before'), 3)} / {g(num(m, 'gamma_prime_before'), 3)}; "
                         f"{m['below_alpha']} of {m['tests']} tests p < 0.05")
        rows.append(cells)
    head = ["setting", "status", "(a) restitution error", "(b) flight at Γ = 2 [T] (± seed sd)",
            "(c) Γ'₁ (± seed sd)", "seconds per run", "largest overlap [% r]"]
    widths = [22, 12, 10, 14, 12, 8, 8]
    if shift is not None:
        head.append("before the rerun: (b) / (c); Welch tests")
        widths.append(18)
    out += _table(head, rows, widths)
    return "\n".join(out)


def outputs() -> dict[pathlib.Path, str]:
    """Every generated file and its text (the README with its headline table replaced)."""
    tv = thesis_values()
    out = {OUT / f"chapter_{c}.rst": page(tv, c) for c in CHAPTERS}
    out[BENCH_INC] = bench_table()
    out[DEEP_INC] = deep_table()
    out[SPEED_INC] = speed_table()
    text = README.read_text(encoding="utf-8")
    a, b = text.index(HEAD_START) + len(HEAD_START), text.index(HEAD_END)
    out[README] = text[:a] + "\n" + headline(tv) + "\n" + text[b:]
    return out


def write_all() -> list[pathlib.Path]:
    """Write the files that changed; returns them."""
    changed = []
    for path, text in outputs().items():
        if not path.exists() or path.read_text(encoding="utf-8") != text:
            path.write_text(text, encoding="utf-8")
            changed.append(path)
    return changed


def stale() -> list[pathlib.Path]:
    return [p for p, t in outputs().items()
            if not p.exists() or p.read_text(encoding="utf-8") != t]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="exit 1 if a generated file is out of date")
    args = ap.parse_args(argv)
    if args.check:
        bad = stale()
        for p in bad:
            print(f"out of date: {p.relative_to(ROOT)} (run python docs/make_validation.py)")
        return 1 if bad else 0
    for p in write_all():
        print(f"wrote {p.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT / "src"))
    raise SystemExit(main())
