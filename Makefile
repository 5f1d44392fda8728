# ams: two commands do all the set-up on a fresh machine: `make book` and `make test`.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
MATHJAX_VERSION := 3.2.2
MATHJAX := book/_static/mathjax/tex-chtml.js

.PHONY: all venv book test lint reproduce bench scorecard clean

all: test book

# The virtual environment: pinned requirements, then the package itself (editable).
$(STAMP): requirements.txt pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	$(PY) -m ipykernel install --sys-prefix --name python3 >/dev/null
	touch $(STAMP)

venv: $(STAMP)

# A local copy of MathJax (from the npm registry), so the book renders equations offline.
$(MATHJAX):
	rm -rf .cache/mathjax && mkdir -p .cache/mathjax book/_static/mathjax
	cd .cache/mathjax && npm pack --silent mathjax@$(MATHJAX_VERSION) >/dev/null
	tar -xzf .cache/mathjax/mathjax-$(MATHJAX_VERSION).tgz -C .cache/mathjax
	cp -r .cache/mathjax/package/es5/* book/_static/mathjax/

book: $(STAMP) $(MATHJAX)
	$(VENV)/bin/jupyter-book build book -W -n --keep-going
	@echo "Book: book/_build/html/index.html"

test: $(STAMP)
	$(PY) -m ruff check ams tests bench
	$(PY) -m pytest

lint: $(STAMP)
	$(PY) -m ruff check ams tests bench

# Recompute every cached result in data/results from scratch (with progress bars).
reproduce: $(STAMP)
	$(PY) -m ams reproduce

scorecard: $(STAMP)
	$(PY) -m ams scorecard

# Speed checks: scripts that print ratios against the goals of the issues.
bench: $(STAMP)
	@for f in bench/bench_*.py; do echo "== $$f"; $(PY) $$f || exit 1; done

clean:
	rm -rf book/_build .cache .pytest_cache .ruff_cache .hypothesis
	find . -name __pycache__ -prune -exec rm -rf {} +
