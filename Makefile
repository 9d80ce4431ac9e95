# The two commands: `make reproduce` (every figure and the claims table at the
# paper's scale) and `make test`.  Both create .venv from requirements.txt.
# Also: `make readings` (every reading set of the full factorial over the paper's open
# choices, its answers and notebook 06; add SCHEDULER=tcp://host:8786 to run it on a Dask
# cluster), `make readings-100` (its best-fit and most-claims sets at 100 runs), `make premises` (C14, C15
# on other maps and K, committed to figures/premises/; `make premises-long`: the office
# at K = 50 000), `make report` (static HTML
# of the executed notebooks and the API reference), `make smoke`, `make bench`, `make profile`
# (where make reproduce's time goes, from a fresh clone and a warm one: docs/performance.md),
# `make parameters` (regenerate every notebook's parameters cell from prlib.paper.config).
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
PARAMS  ?= paper
export PYTHONHASHSEED := 0

.PHONY: reproduce beyond-structure readings readings-100 factorial premises premises-long heldout report smoke test bench profile venv clean-cache parameters

$(BIN)/.installed: requirements.txt pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/pip install --quiet --disable-pip-version-check -r requirements.txt
	$(BIN)/pip install --quiet --disable-pip-version-check --no-deps -e .
	$(BIN)/python -m ipykernel install --sys-prefix --name python3 >/dev/null
	touch $@

venv: $(BIN)/.installed

reproduce: venv
	$(BIN)/python -m prlib.paper.reproduce --params $(PARAMS)

# Notebook 08 (beyond the paper: structure on four maps, bandit rules, cost), too slow for
# reproduce's 90 s: its executed notebook, figures and claims are committed.
beyond-structure: venv
	$(BIN)/python -m prlib.paper.reproduce --params $(PARAMS) --only 08

# The full factorial over the readings (768 sets; add SCHEDULER=tcp://host:8786 to run it on
# a Dask cluster, unchanged), its answers and notebook 06.
readings: venv
	$(BIN)/python -m prlib.paper.reproduce --readings --params $(PARAMS) $(if $(SCHEDULER),--scheduler $(SCHEDULER),)

factorial: readings

# The factorial's best-fit and most-claims sets at 100 repetitions (after make readings).
readings-100: venv
	$(BIN)/python -m prlib.paper.reproduce --readings-100

premises: venv
	$(BIN)/python -m prlib.paper.reproduce --premises

premises-long: venv
	$(BIN)/python -m prlib.paper.reproduce --premises-long

# The held-out implementation (heldout/, docs/heldout.md) against prlib's key numbers under
# the default, wall=endpoint, noise=along and noise=after: figures/readings/heldout.json.
heldout: venv
	$(BIN)/python -m heldout.compare

report: venv
	$(BIN)/python -m prlib.paper.report

smoke: venv
	$(BIN)/python -m prlib.paper.reproduce --params smoke

test: venv
	$(BIN)/python -m pytest -q

parameters: venv
	$(BIN)/python -m prlib.paper.parameters

bench: venv
	$(BIN)/python benchmarks/bench_reference.py

profile: venv
	$(BIN)/python benchmarks/profile_reproduce.py

clean-cache:
	rm -rf cache
