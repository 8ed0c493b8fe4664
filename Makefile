# mfcbench: `make run` and `make test` set up .venv themselves on a fresh machine.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
STUDIES := paper-study noise-draws fair-verdict airframe-gallery rotor-failure monte-carlo plugin-se3
DEFAULT_STUDY := paper-study
REFERENCE ?= PID
TABLE_METRICS := $(foreach m,pos3d.ise pos3d.iae pos3d.itae pos3d.rmse pos3d.maxabs psi.rmse run.energy_j run.peak_power_w run.saturation_fraction u_phi.chattering u_z.chattering,--metrics $(m))

# CONSTRAINTS=constraints.txt installs the exact versions of the lock file (nightly, CI workflow)
CONSTRAINTS ?=

.PHONY: run study tune test lint bench nightly baseline lock clean clean-cache

$(STAMP): pyproject.toml examples/mfcbench-se3/pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[dev,rotorpy]" $(if $(CONSTRAINTS),-c $(CONSTRAINTS))
	# the controller plug-in example (flown by scenarios/plugin-se3.yaml, tested)
	$(BIN)/python -m pip install --quiet --no-deps -e examples/mfcbench-se3
	touch $(STAMP)

# Refresh constraints.txt from the installed .venv (after a reviewed dependency upgrade).
lock: $(STAMP)
	{ echo "# Exact versions the nightly job and the test workflow install (pip install -c constraints.txt)."; \
	  echo "# Refresh after a reviewed upgrade: make lock (pip freeze of .venv, mfcbench itself left out)."; \
	  $(BIN)/python -m pip freeze --exclude-editable | grep -v -i '^mfcbench'; } > constraints.txt

# The default study: simulate, write reports/<study>/report.{html,pdf} and table.md, print them.
run: $(STAMP)
	@$(MAKE) --no-print-directory study STUDY=$(DEFAULT_STUDY)
	@echo "reports: reports/$(DEFAULT_STUDY)/report.html, reports/$(DEFAULT_STUDY)/report.pdf"

# A study's tuned scenario (scenarios/<study>-tuned.yaml, written by `make tune`) when it exists.
study: $(STAMP)
	rm -rf results/$(STUDY)
	$(BIN)/mfcbench run $(or $(wildcard scenarios/$(STUDY)-tuned.yaml),scenarios/$(STUDY).yaml) \
	  --out results/$(STUDY)
	mkdir -p reports/$(STUDY)
	$(BIN)/mfcbench report results/$(STUDY) --format html -o reports/$(STUDY)/report.html
	$(BIN)/mfcbench report results/$(STUDY) --format pdf -o reports/$(STUDY)/report.pdf
	$(BIN)/mfcbench table results/$(STUDY) --format md $(TABLE_METRICS) > reports/$(STUDY)/table.md
	$(BIN)/mfcbench table results/$(STUDY) --format md --against $(REFERENCE) > reports/$(STUDY)/paired.md
	$(BIN)/mfcbench findings results/$(STUDY) --against $(REFERENCE) -o reports/$(STUDY)/findings.md

# One tuning procedure for every controller of a study (its tuning: block, docs/tuning.md):
# writes scenarios/<study>-tuned.yaml and scenarios/<study>-tuning.json (commit both).
tune: $(STAMP)
	$(BIN)/mfcbench tune scenarios/$(STUDY).yaml

test: $(STAMP)
	$(BIN)/python -m pytest -q

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/mypy

bench: $(STAMP)
	$(BIN)/python benchmarks/run.py

# Every shipped study, its reports and tables, compared with the committed baselines
# (reports/<study>/baseline): exit 1 on a regression beyond 5 % (mfcbench compare).
nightly: $(STAMP)
	@status=0; for s in $(STUDIES); do \
	  $(MAKE) --no-print-directory study STUDY=$$s || exit 2; \
	  $(BIN)/mfcbench compare reports/$$s/baseline results/$$s --rtol 0.05 \
	    > reports/$$s/compare.md; rc=$$?; \
	  echo "$$s: compare exit $$rc"; if [ $$rc -gt $$status ]; then status=$$rc; fi; \
	done; exit $$status

# Accept the current results as the new baselines (after a reviewed change): the manifest and
# the mean of every metric over the samples, gzip-compressed (`mfcbench baseline`: what
# mfcbench compare reads of a baseline, exactly; with one sample, the metrics table itself).
baseline: $(STAMP)
	for s in $(STUDIES); do $(BIN)/mfcbench baseline results/$$s --out reports/$$s/baseline || exit 1; done

# numba's on-disk cache does not see edits in a kernel's callees in other modules: clear it
clean-cache:
	find src -name "*.nbi" -delete -o -name "*.nbc" -delete

clean: clean-cache
	rm -rf $(VENV) .pytest_cache .mypy_cache results
