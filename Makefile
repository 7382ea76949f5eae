# Two entry points, each self-contained on a fresh clone:
#   make figures   regenerate the paper figures in figures/ (the main job; benchmarks -> figures/out/)
#   make test      run the default test suite
# and for developers: make lint, make docs, make notebooks, make check-clean.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: warm bench-first-run figures figures-dem figures-dem-plot figures-waves figures-6-13 figures-6-13-plot figures-kinks figures-kinks-walls figures-hopper figures-hopper-table figures-hopper-freq figures-hopper-freq-table figures-hopper-walls figures-shallow-trends test test-slow lint docs \
        notebooks check-clean bench bench-dem bench-dem-sort bench-estimate bench-energy figures-ch5 figures-ch5-plot profile-dem profile-dem-chunks profile-dem-threads clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test,docs]'
	touch $(STAMP)

# paper figures rewritten in place (byte-identical reruns); timing benchmarks go to figures/out/
figures: $(STAMP)
	$(PY) figures/make_all.py

# compile the DEM's numba kernels ahead into numba's cache (a cold first run otherwise
# spends 1-5 min doing it, once per machine; see figures/bench_first_run.json)
warm: $(STAMP)
	$(PY) -m dem warm

# cold and warm time of the README's first DEM block (fresh numba cache), ~3-8 min
bench-first-run: $(STAMP)
	$(PY) figures/bench_first_run.py

# the suite over every core (pytest-xdist; a file's tests stay on one worker, so its
# module-scoped fixtures are built once); `pytest` alone runs it in one process
test: $(STAMP)
	$(PY) -m pytest -n auto --dist loadfile

test-slow: $(STAMP)
	$(PY) -m pytest -m slow

# ruff (pyflakes, pycodestyle, bugbear, numpy rules) over the code; mypy over both packages
lint: $(STAMP)
	$(PY) -m ruff check src tests figures notebooks docs
	$(PY) -m mypy

# HTML API reference and gallery in docs/_build/html (warnings are errors)
docs: $(STAMP)
	$(PY) -m sphinx -W --keep-going -q -b html docs docs/_build/html

# execute the example notebooks with their committed settings (< 1 min each) in a scratch copy;
# `make test` executes them too, with the smaller settings of tests/docs/test_notebooks.py
notebooks: $(STAMP)
	$(PY) -m pytest -q -m slow tests/docs/test_notebooks.py

# the hygiene rule: `make figures` modifies no tracked file and leaves no untracked file behind
# (git status and the diff of tracked files are the same before and after; on a fresh clone: empty)
check-clean: $(STAMP)
	@state() { git status --porcelain --untracked-files=all; git diff --binary | cksum; }; \
	before="$$(state)"; $(MAKE) --no-print-directory figures || exit 1; after="$$(state)"; \
	test "$$before" = "$$after" || \
	  { echo "make figures changed the work tree:"; git status --short; exit 1; }

# committed benchmark results that the README quotes (each rewrites its files in figures/)
bench: $(STAMP)
	$(PY) figures/bench_impact_solver.py

bench-dem: $(STAMP)
	cd figures && ../$(PY) bench_dem.py

bench-dem-sort: $(STAMP)
	cd figures && ../$(PY) bench_dem_sort.py

# the studies' cost estimates against their committed stores' runs (issue 26), seconds
bench-estimate: $(STAMP)
	cd figures && ../$(PY) bench_estimate.py

bench-energy: $(STAMP)
	$(PY) figures/bench_dem_energy.py

# DEM-vs-map figures (issue 4): long sweeps, about 2 h on 2 cores (2026-12-25: the deep
# sweep 71 min, speed-accuracy 36 min); resumable
figures-dem: $(STAMP)
	cd figures && ../$(PY) dem_deep_sweep.py --full-width && ../$(PY) fig_dem_deep.py \
	  && ../$(PY) fig_dem_shallow.py && ../$(PY) fig_dem_speed_accuracy.py

# Gamma_c of the Table 4.1 bed against depth, friction and restitution (issue 30, ch. 4.3):
# ~25 min on one busy core from nothing; the committed store is read back
figures-shallow-trends: $(STAMP)
	cd figures && ../$(PY) fig_dem_shallow_trends.py

# where a DEM step's time goes on 1 and 2 threads (issue 8), ~5 min on an idle machine
profile-dem: $(STAMP)
	$(PY) figures/profile_dem_step.py --out figures

# per-chunk cost of the force sweep (prints; needs an idle machine)
profile-dem-chunks: $(STAMP)
	$(PY) figures/profile_dem_chunks.py

# where a 2-thread step of the thesis's small beds loses time, against the machine's
# own limit for chunks of that size (issue 8): about a minute, needs an idle machine
profile-dem-threads: $(STAMP)
	cd figures && ../$(PY) profile_dem_threads.py

# the vibrated wedge hopper in the DEM (issue 11, figs 8.2-8.6): figures-hopper runs a
# reduced bed (200 discs, springs for 5 % overlap; ~3 min, and ~15 min for the closed Table
# 8.2 hopper, on one core; the committed store figures/data/hopper/ is read back), figures-hopper-table
# Table 8.1's own bed (5000 discs, 1 % overlap; 25 runs, 3.7 h of run time on a busy machine;
# the committed store figures/data/hopper/table/ is read back);
# `python figures/fig_dem_hopper.py --quick` (~10 min, into figures/out/) for a first look
figures-hopper: $(STAMP)
	cd figures && ../$(PY) fig_dem_hopper.py

figures-hopper-table: $(STAMP)
	cd figures && ../$(PY) fig_dem_hopper.py --table

# issue 30, ch. 8: the reduced bed at 10, 20, 30 Hz (figs 8.2/8.6 collapse, ~12 min on one
# busy core) and with Table 8.1's printed dashpot (~15 min); the closed Table 8.2 hopper,
# 3 seeds as settled and mirrored (~35 min) and fig 8.5's snapshots (~2 min). Each reads
# the committed store figures/data/hopper/ back (figures-hopper's runs among them)
figures-hopper-freq: $(STAMP)
	cd figures && ../$(PY) fig_dem_hopper_freq.py

# issue 30, ch. 8: the same three frequencies on Table 8.1's own bed (5000 discs, 1 % overlap;
# its 20 Hz runs are figures-hopper-table's; 10 and 30 Hz: 42 runs, 70 min on 2 cores, 2026-12-25)
figures-hopper-freq-table: $(STAMP)
	cd figures && ../$(PY) fig_dem_hopper_freq.py --table --workers 2

figures-hopper-walls: $(STAMP)
	cd figures && ../$(PY) fig_dem_hopper_walls.py

# redraw the deep-bed DEM figures (7.4 overlay, phase map) from the stored sweeps, seconds
figures-dem-plot: $(STAMP)
	cd figures && ../$(PY) fig_dem_deep.py

# standing waves, kinks and the deep-bed phase map (issue 10; fig 3.8, 6.14-6.15, 7.5-7.7):
# hours (`python figures/fig_dem_waves.py --estimate`); resumable; --quick: a few minutes
figures-waves: $(STAMP)
	cd figures && nice -n 19 ../$(PY) fig_dem_waves.py

# fig 6.13 (issue 29.6): round and cusped f/2 waves, Gamma 2, W/d 200, h0/d 40, 25 and 10 Hz,
# seed 0 (~0.3 core-hours; the shapes from the store); the plot redraws from shapes.json
figures-6-13: $(STAMP)
	nice -n 10 $(PY) figures/data/fig_6_13/run.py --seeds 0
	$(PY) figures/data/fig_6_13/run.py --plot

figures-6-13-plot: $(STAMP)
	$(PY) figures/data/fig_6_13/run.py --plot

# kinks in the Table 7.1 bed (figs 7.5-7.7, kink spacing at Gamma 6.5, 7, 7.5): ~20 min, 1 core
figures-kinks: $(STAMP)
	cd figures && ../$(PY) fig_dem_kinks.py --gammas 7 6.5 7.5

# the same bed with side walls (mu_pw = 1): which convection wins near a wall (ch. 7.3);
# 9 runs, ~25 min on 2 threads
figures-kinks-walls: $(STAMP)
	cd figures && ../$(PY) fig_dem_kinks.py --walls 1.0 --gammas 7 6.5 7.5 --seeds 0 1 2 --threads 2

# dem against LAMMPS from the same beds (issue 8): about 20 min on 2 cores, skipped without
# lmp; `python figures/lammps_crosscheck.py --full` for the long version
lammps-crosscheck: $(STAMP)
	cd figures && ../$(PY) lammps_crosscheck.py

# Chapter 5 (issue 9): side-wall convection sweeps, figures and numbers; resumable.
# `make figures-ch5 CH5=--quick` runs the tiny beds (~6 min); see figures/ch5_sweep.py
figures-ch5: $(STAMP)
	cd figures && ../$(PY) ch5_sweep.py $(CH5) && ../$(PY) fig_dem_ch5.py $(CH5)

# redraw the chapter-5 figures and dem_ch5.json from the committed store figures/data/ch5/full/ (no run), seconds
figures-ch5-plot: $(STAMP)
	cd figures && ../$(PY) fig_dem_ch5.py $(CH5)

clean:
	rm -rf $(VENV) build src/*.egg-info docs/_build docs/api/generated figures/out
