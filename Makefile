# The two commands of README.md: `make reproduce` and `make test`
# (`make bench` runs the benchmarks).  Each first installs whatever is
# missing (tools/bootstrap.sh), then runs.
PYTHON ?= python3
VENV ?= .venv
BIN := $(abspath $(VENV))/bin
STAMP := $(VENV)/.pyfric-installed
export PATH := $(BIN):$(PATH)
# Figures land here; `make reproduce OUT=elsewhere` to change.
OUT ?= out/figures

.PHONY: setup reproduce test bench clean

setup: $(STAMP)

$(STAMP): pyproject.toml tools/bootstrap.sh
	bash tools/bootstrap.sh $(PYTHON) $(VENV)
	touch $@

reproduce: $(STAMP)
	pyfric reproduce --out $(OUT)

test: $(STAMP)
	python -m pytest -q tests reproduce --nbval --nbval-current-env \
	    --nbval-sanitize-with reproduce/sanitize.cfg -p no:cacheprovider

bench: $(STAMP)
	python benchmarks/run.py

# The documentation site into docs/_build/html (open index.html there),
# warnings as errors.
.PHONY: docs
docs: $(STAMP)
	python -m sphinx -W --keep-going -b html docs docs/_build/html

clean:
	rm -rf build $(VENV) out
