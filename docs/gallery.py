"""The gallery page: every figure script in figures/ with its docstring, the
make target that runs it and the PNGs it writes.

``write(path)`` is called by conf.py at each build; ``entries()`` is what
tests/docs/test_docs.py checks (every committed PNG appears, every image exists).
"""
from __future__ import annotations

import ast
import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[1]
FIGURES = ROOT / "figures"

# which make target (re)draws each script's figures
TARGETS = {
    "fig_4_6_trajectories.py": "make figures",
    "fig_4_7_separation.py": "make figures",
    "fig_7_3_inelastic_trajectories.py": "make figures",
    "fig_7_4_flight_time.py": "make figures",
    "fig_impact_phase.py": "make figures",
    "fig_8_6_hopper.py": "make figures",
    "bench_impact_solver.py": "make bench (make figures: figures/out/)",
    "bench_dem.py": "make bench-dem (make figures: --quick into figures/out/)",
    "bench_dem_sort.py": "make bench-dem-sort (~15 min, idle machine; --quick: 1 min)",
    "bench_dem_energy.py": "make bench-energy (make figures: figures/out/)",
    "bench_fields_cost.py": "python figures/bench_fields_cost.py",
    "bench_sweep_warm.py": "python figures/bench_sweep_warm.py --dask (cold caches: minutes; "
                           "writes figures/out/)",
    "bench_estimate.py": "make bench-estimate (seconds: reads the committed stores, runs nothing)",
    "dem_deep_sweep.py": "make figures-dem",
    "fig_dem_deep.py": "make figures-dem (redraw: make figures-dem-plot)",
    "fig_dem_shallow.py": "make figures-dem",
    "fig_dem_shallow_trends.py": "make figures-shallow-trends (~25 min from nothing, one core)",
    "fig_dem_speed_accuracy.py": "make figures-dem",
    "fig_dem_waves.py": "make figures-waves (hours; --plan three_seed: ~3 core-hours; --plan "
                        "one_seed: 1.5 core-hours; --quick: minutes; redraw: --plan three_seed "
                        "--summary-only)",
    "profile_dem_step.py": "make profile-dem",
    "profile_dem_chunks.py": "make profile-dem-chunks",
    "profile_dem_threads.py": "make profile-dem-threads",
    "fig_dem_hopper.py": "make figures-hopper (reduced bed, closed Table 8.2); make "
                         "figures-hopper-table (Table 8.1 bed); first look: --quick",
    "lammps_crosscheck.py": "make lammps-crosscheck (needs lmp; --investigate: the Gamma = 4.5 study)",
    "bench_frictionless_cpu.py": "python figures/bench_frictionless_cpu.py (writes figures/out/)",
    "bench_engine_ab.py": "python figures/bench_engine_ab.py --commit REV (writes figures/out/)",
    "engine_drift_ab.py": "python figures/engine_drift_ab.py --commit REV (a JSON; no PNG)",
    "bench_first_run.py": "make bench-first-run (a fresh numba cache: cold, then warm; 3-8 min)",
    "bench_compile_ab.py": "python figures/bench_compile_ab.py --commit REV (writes figures/out/)",
    "bench_instructions_ab.py": "python figures/bench_instructions_ab.py --commit REV (needs "
                                "valgrind; a JSON into figures/out/, no PNG)",
    "bench_compile_kernels.py": "python figures/bench_compile_kernels.py (writes figures/out/)",
    "bench_threading_setup.py": "python figures/bench_threading_setup.py (load it first: busy "
                                "loops are part of the measurement)",
    "fig_dem_hopper_freq.py": "make figures-hopper-freq (10, 20, 30 Hz; printed dashpot)",
    "fig_dem_hopper_walls.py": "make figures-hopper-walls (closed hopper, 3 seeds mirrored; "
                               "fig 8.5 snapshots)",
    "fig_dem_kinks.py": "make figures-kinks (Table 7.1 at Gamma 7, 6.5, 7.5, ~20 min; "
                        "make figures-kinks-walls: the same with side walls; "
                        "--quick into figures/out/)",
    "ch5_sweep.py": "make figures-ch5 (dem.studies.Convection into figures/data/ch5/full/)",
    "fig_dem_ch5.py": "make figures-ch5 (redraw from figures/data/ch5/: make figures-ch5-plot)",
}


def _pngs_written(source: str) -> list[str]:
    """PNG names a script passes to save(...) as string literals; f-string
    stems (bench_dem's ``f"{stem}.png"``) resolve to the script's own name."""
    names = re.findall(r"""save\(\s*\w+\s*,\s*["']([\w.-]+\.png)["']""", source)
    if re.search(r"""save\(\s*\w+\s*,\s*f["']\{stem\}\.png["']""", source):
        names.append("{stem}.png")
    return list(dict.fromkeys(names))


def entries() -> list[dict]:
    """One dict per figure script: name, title, text (docstring), target, pngs
    (the committed ones that exist in figures/)."""
    out = []
    for script in sorted(FIGURES.glob("*.py")):
        if script.name.startswith("_") or script.name == "make_all.py":
            continue
        src = script.read_text(encoding="utf-8")
        doc = ast.get_docstring(ast.parse(src)) or ""
        pngs = [p.replace("{stem}", script.stem) for p in _pngs_written(src)]
        pngs = [p for p in pngs if (FIGURES / p).exists()]
        title, _, rest = doc.partition("\n\n")
        out.append({"script": script.name, "title": " ".join(title.split()) or script.stem,
                    "text": rest.strip(), "target": TARGETS.get(script.name, ""),
                    "pngs": pngs})
    return out


def _rst_text(text: str) -> str:
    """A script docstring as reST: ``*``-bullets stay bullets; nothing else changes."""
    return "\n".join(line.rstrip() for line in text.splitlines())


def render() -> str:
    lines = ["Gallery", "=======", "",
             "Every figure script in ``figures/``, the command that regenerates it and",
             "the figures it writes. ``make figures`` rewrites the paper figures in place",
             "(byte-identical reruns); the benchmarks' committed results are written only",
             "by their own targets, and ``make figures`` puts fresh timings in the",
             "git-ignored ``figures/out/``.", ""]
    for e in entries():
        head = f"{e['script']}"
        lines += [head, "-" * len(head), "", f"**{e['title']}**", ""]
        if e["text"]:
            lines += [_rst_text(e["text"]), ""]
        if e["target"]:
            lines += [f"Regenerate: ``{e['target']}``", ""]
        for png in e["pngs"]:
            lines += [f".. figure:: /../figures/{png}", "   :width: 100%", "",
                      f"   ``figures/{png}``", ""]
        if not e["pngs"]:
            lines += ["(writes data only: no committed figure)", ""]
    return "\n".join(lines)


def write(path: pathlib.Path) -> pathlib.Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    text = render()
    if not path.exists() or path.read_text(encoding="utf-8") != text:
        path.write_text(text, encoding="utf-8")      # unchanged text: no rebuild
    return path
