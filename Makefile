# hybrid: set-up, demo, tests. Each target installs what is missing, then does its job.
# Debian 12 as root (or with sudo). The numerical stack is Debian's; the venv sees it.
SHELL := /bin/bash
PY_SYS := /usr/bin/python3
VENV := .venv
PY := $(VENV)/bin/python
DEB_PKGS := python3-dolfinx python3-petsc4py python3-mpi4py python3-numba python3-gmsh \
            python3-meshio python3-pytest python3-matplotlib python3-tqdm python3-h5py \
            openmpi-bin python3-venv python3-pip python3-setuptools make gcc
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
MPIRUN := mpirun --allow-run-as-root --oversubscribe -n 2 -x NUMBA_NUM_THREADS=1 -x OMP_NUM_THREADS=1 \
          -x OMPI_MCA_rmaps_base_oversubscribe=1
export OMPI_ALLOW_RUN_AS_ROOT := 1
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM := 1
export PYTHONDONTWRITEBYTECODE := 1

.PHONY: deps venv demo test test-serial test-mpi validate bench figures showcase clean reference reference-env

# Debian packages: install only those that dpkg does not report as installed.
deps:
	@missing=$$(for p in $(DEB_PKGS); do dpkg-query -W -f='$${Status}' $$p 2>/dev/null \
	    | grep -q "ok installed" || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	    echo "installing Debian packages: $$missing"; \
	    $(SUDO) apt-get update -qq && \
	    DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	else echo "Debian packages: all present"; fi

$(PY): | deps
	$(PY_SYS) -m venv --system-site-packages $(VENV)

# editable install of the project, no dependencies pulled from elsewhere
$(VENV)/.installed: pyproject.toml | $(PY)
	$(PY) -m pip install -q --no-deps --no-build-isolation -e .
	@touch $@

venv: deps $(VENV)/.installed

demo: venv
	$(PY) workflows/kelvin_helmholtz.py --out results/demo --resolution 48 --cell-over-dx 1

test: venv
	$(PY) -m pytest -q -m "not slow" tests
	$(MPIRUN) $(PY) -m pytest -q -m "mpi and not slow" -p no:cacheprovider tests; \
	rc=$$?; [ $$rc -eq 0 ] || [ $$rc -eq 5 ] || exit $$rc

# every validation case writes its page (docs/validation/; the Kelvin–Helmholtz page
# comes from its workflow), then the slow tests run; a failed check or test fails the
# target after all have run
validate: venv
	$(PY) workflows/validate.py; rc=$$?; \
	$(PY) workflows/kelvin_helmholtz.py --out results/validate/kelvin_helmholtz --resolution 120 \
	    --initial solenoidal --band-half-width 0.3 --page || rc=1; \
	$(PY) -m pytest -q -m slow tests || rc=1; exit $$rc

# the method pages' figures: the Kelvin–Helmholtz run-time ladder (hours on 2 cores; every
# run cached and checkpointed, so a rerun resumes) and the seed's Fig. 2, 3 at L/120, L/240
# drawn from its runs, and multi-rate against single-rate coupled stepping at L/120, into
# docs/figures
TVE := results/time_vs_error
figures: venv
	$(PY) workflows/time_vs_error.py --out $(TVE) --figures-at 120 240
	cp $(TVE)/time_vs_error.png $(TVE)/time_vs_error.csv $(TVE)/time_vs_error.md docs/figures/
	for f in fig_L240 fig_L240_band_0.25 fig_L120 fig_L120_band_0.25; do \
	    n=$$(echo $$f | tr L l | sed 's/^fig_/kh_/'); \
	    cp $(TVE)/$$f/fig2_fluid_distribution.png docs/figures/$${n}_fig2.png; \
	    cp $(TVE)/$$f/fig3_mode_amplitude.png docs/figures/$${n}_fig3.png; \
	    cp $(TVE)/$$f/report.md docs/figures/$${n}_report.md; done
	$(PY) workflows/multirate.py --resolution 120 --out results/multirate
	cp results/multirate/multirate.png docs/figures/multirate_l120.png

# the liquid sheet atomizing in a gas co-flow: coupled, VoF-only and SPH-only runs (each
# checkpointed; a rerun resumes or reuses them), its page and figures in docs/showcase
showcase: venv
	$(PY) workflows/liquid_sheet.py --out results/liquid_sheet --page

# hybrid bench sph|vof|coupled in fresh processes, written to docs/benchmarks.md
# (THREADS=N sets NUMBA_NUM_THREADS and OMP_NUM_THREADS of every run; default all cores)
bench: venv
	$(PY) -m hybrid.io.bench_page $(if $(THREADS),--threads $(THREADS))

# Optional: the Kelvin–Helmholtz reference (Dedalus, in its own venv; make test does not
# need it). Dedalus is built against Debian's numpy, mpi4py and FFTW with Cython 3.
REF_VENV := .venv-reference
REF_DEB := libfftw3-dev libfftw3-mpi-dev libopenmpi-dev
reference-env: deps
	@missing=$$(for p in $(REF_DEB); do dpkg-query -W -f='$${Status}' $$p 2>/dev/null \
	    | grep -q "ok installed" || echo $$p; done); \
	if [ -n "$$missing" ]; then $(SUDO) apt-get update -qq && \
	    DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; fi
	@[ -x $(REF_VENV)/bin/python ] || $(PY_SYS) -m venv --system-site-packages $(REF_VENV)
	@OMP_NUM_THREADS=1 $(REF_VENV)/bin/python -c "import dedalus.public" 2>/dev/null || ( \
	    $(REF_VENV)/bin/pip install -q "cython>=3,<3.2" "setuptools<75" wheel && \
	    FFTW_PATH=/usr MPI_PATH=/usr/lib/x86_64-linux-gnu/openmpi $(REF_VENV)/bin/pip install -q \
	    --no-cache-dir --no-build-isolation -c workflows/reference-constraints.txt dedalus==3.0.5 )

reference: venv reference-env
	OMP_NUM_THREADS=1 $(REF_VENV)/bin/python workflows/kh_reference.py --nx 128 192

clean:
	rm -rf $(VENV) $(REF_VENV) results .pytest_cache
