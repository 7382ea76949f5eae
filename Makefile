# Two entry points, each self-contained on a fresh clone:
#   make figures   regenerate every figure in figures/ (the main job)
#   make test      run the default test suite
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: figures figures-dem test test-slow bench bench-dem clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

figures: $(STAMP)
	$(PY) figures/make_all.py

test: $(STAMP)
	$(PY) -m pytest

test-slow: $(STAMP)
	$(PY) -m pytest -m slow

bench: $(STAMP)
	$(PY) figures/bench_impact_solver.py

# DEM-vs-map figures (issue 4): long sweeps, about 1.5 h on 2 cores; resumable
figures-dem: $(STAMP)
	cd figures && ../$(PY) dem_deep_sweep.py --full-width && ../$(PY) fig_dem_deep.py \
	  && ../$(PY) fig_dem_shallow.py && ../$(PY) fig_dem_speed_accuracy.py

bench-dem: $(STAMP)
	cd figures && ../$(PY) bench_dem.py

# dem against LAMMPS from the same beds (issue 8): about 20 min on 2 cores, skipped without
# lmp; `python figures/lammps_crosscheck.py --full` for the long version
lammps-crosscheck: $(STAMP)
	cd figures && ../$(PY) lammps_crosscheck.py

clean:
	rm -rf $(VENV) build src/*.egg-info
