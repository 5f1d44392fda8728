# ams: two commands do all the set-up on a fresh machine: `make book` and `make test`.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
MATHJAX_VERSION := 3.2.2
BOOK_STATIC := .cache/book_static
MATHJAX := $(BOOK_STATIC)/mathjax/tex-chtml.js

.PHONY: all venv book check-stale check-book test lint reproduce reproduce-all bench scorecard clean lab mutate \
	notebooks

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
# Only the bundle the book loads (tex-chtml.js) and its fonts are served.
$(MATHJAX):
	rm -rf .cache/mathjax $(BOOK_STATIC)/mathjax && mkdir -p .cache/mathjax $(BOOK_STATIC)/mathjax/output/chtml/fonts
	cd .cache/mathjax && npm pack --silent mathjax@$(MATHJAX_VERSION) >/dev/null
	tar -xzf .cache/mathjax/mathjax-$(MATHJAX_VERSION).tgz -C .cache/mathjax
	cp .cache/mathjax/package/es5/tex-chtml.js $(BOOK_STATIC)/mathjax/
	cp -r .cache/mathjax/package/es5/output/chtml/fonts/woff-v2 $(BOOK_STATIC)/mathjax/output/chtml/fonts/

# Every chapter as a plain notebook (.ipynb, not executed), offered for download in the book.
CHAPTERS := $(filter-out book/api.md book/exec_stats.md,$(wildcard book/*.md))
NOTEBOOKS := $(patsubst book/%.md,.cache/ipynb/%.ipynb,$(CHAPTERS))
.cache/ipynb/%.ipynb: book/%.md $(STAMP)
	@mkdir -p .cache/ipynb
	$(PY) -c "import jupytext, sys; jupytext.write(jupytext.read(sys.argv[1]), sys.argv[2])" $< $@

notebooks: $(NOTEBOOKS)


# The built book in headless Chromium (Debian's package; installed here if missing):
# console errors, MathJax, tables, overflow, images, links, error outputs; screenshots.
# Then the same check on the design report of `python -m ams design` (the shipped press,
# from its cached run).
check-book: $(STAMP)
	command -v chromium >/dev/null || (apt-get update -qq && apt-get install -y -qq chromium)
	$(PY) book/check_pages.py book/_build/html
	$(PY) -c "import sys; from pathlib import Path; from ams.design import report; \
	from ams.results import your_machine as ym; \
	report.write_report(ym.machine(), ym.press(), Path(sys.argv[1]))" book/_build/design_report
	$(PY) book/check_pages.py book/_build/design_report/report.html

# The chapters as notebooks in JupyterLab (jupytext opens the MyST files; the venv's kernel).
# A double click opens a chapter as a notebook: jupytext's default-viewer setting, written
# into the venv's JupyterLab settings (overrides.json of its application directory).
LAB_SETTINGS := $(VENV)/share/jupyter/lab/settings/overrides.json
$(LAB_SETTINGS): $(STAMP)
	@mkdir -p $(dir $@)
	$(VENV)/bin/jupytext-config --settings-file $@ set-default-viewer markdown myst

lab: $(STAMP) $(LAB_SETTINGS)
	$(VENV)/bin/jupyter lab --notebook-dir=book $$( [ "$$(id -u)" = 0 ] && echo --allow-root )

# The book's execution cache (jupyter-cache) is keyed on a chapter's code cells only, so
# it would show old numbers after a change of a model or a data file. A stamp of every
# file of book/, ams/ and data/ guards it: when the stamp differs from that of the last
# successful build, the whole build (and its cache) is thrown away and every chapter runs.
BOOK_STAMP  := book/_build/.inputs.sha256
BOOK_INPUTS := find book ams data pyproject.toml \( -path book/_build -o -path book/_static/mathjax \
	-o -name __pycache__ -o -name .ipynb_checkpoints \) -prune -o -type f -print0 \
	| LC_ALL=C sort -z | xargs -0 sha256sum | sha256sum | cut -d" " -f1

book: $(STAMP) $(MATHJAX) notebooks
	@stamp=$$($(BOOK_INPUTS)); \
	if [ "$$stamp" != "$$(cat $(BOOK_STAMP) 2>/dev/null)" ] && [ -d book/_build ]; then \
		echo "book: chapters, code or data changed since the last build; rebuilding all"; \
		rm -rf book/_build; \
	fi; \
	AMS_CACHE_LOAD_ONLY=1 $(VENV)/bin/jupyter-book build book -W -n --keep-going \
		&& echo "$$stamp" > $(BOOK_STAMP)
	@echo "Book: book/_build/html/index.html"

# Check that the book cannot show a stale number (run by .ci/run after `make book`).
check-stale: $(STAMP) $(MATHJAX)
	.ci/book_staleness

# The tests, on two workers (pytest-xdist), in one session (one collection): those that
# need no committed result are ordered first (tests/conftest.py), then the rest.
TEST_WORKERS ?= 2
test: $(STAMP)
	$(PY) -m ruff check ams tests bench tools
	$(PY) -m pytest -n $(TEST_WORKERS)

# Style, the import layers of pyproject.toml ([tool.importlinter]) and the types.
lint: $(STAMP)
	$(PY) -m ruff check ams tests bench
	$(VENV)/bin/lint-imports
	$(PY) -m mypy ams

# Compute the cached results in data/results that are missing or stale (with progress
# bars); reproduce-all recomputes every one from scratch (a result whose numbers did not
# change keeps its files).
reproduce: $(STAMP)
	$(PY) -m ams reproduce

reproduce-all: $(STAMP)
	$(PY) -m ams reproduce --all

scorecard: $(STAMP)
	$(PY) -m ams scorecard

# Speed checks: scripts that print ratios against the goals of the issues.
bench: $(STAMP)
	@for f in bench/bench_*.py; do echo "== $$f"; $(PY) $$f || exit 1; done

# Mutation testing of one sub-package against its fast tests that need no committed result
# (tools/mutate.py): `make mutate PKG=rig [MUTANTS=100 SEED=0]` prints the survivors.
PKG ?= adaptive
MUTANTS ?= 100
SEED ?= 0
mutate: $(STAMP)
	PYTHONPATH=$(CURDIR) nice -n 10 $(PY) tools/mutate.py $(PKG) --n $(MUTANTS) --seed $(SEED)

clean:
	rm -rf book/_build .cache .pytest_cache .ruff_cache .hypothesis
	find . -path ./$(VENV) -prune -o -name __pycache__ -prune -exec rm -rf {} +
