"""The chapters of the book run as notebooks outside the book build: converted with
jupytext and executed with nbclient on the kernel a reader gets from ``make lab``.

A chapter reads cached results; the kernel runs in the cache's load-only mode, so a missing
or stale result fails the chapter instead of being recomputed. ``make book`` executes every
chapter in the same mode (``AMS_CACHE_LOAD_ONLY=1``, and any output on stderr fails its -W
build), so ``make test`` runs one chapter this way, :data:`QUICK`, and all of them with
``AMS_ALL_CHAPTERS=1``. When the results are missing altogether (a fresh
``data/results``) the test is skipped, and with ``AMS_SKIP_CHAPTERS=1``.
"""

import os
from pathlib import Path

import jupytext
import pytest
import yaml
from nbclient import NotebookClient

BOOK = Path(__file__).resolve().parents[1] / "book"
RESULTS = BOOK.parent / "data" / "results"
#: Result folders the chapters read (each must hold at least one cached result).
NEEDED = ("fixed_spring_ocp", "fixed_spring_case", "fixed_spring_resim", "fem_convergence",
          "fem_exact_comparison", "fem_harmonics", "fem_nonlinear")


#: The chapter ``make test`` runs as a notebook (the others with ``AMS_ALL_CHAPTERS=1``).
QUICK = "springs"


def chapters() -> list[str]:
    """The notebook chapters of ``book/_toc.yml`` (files with a jupytext header)."""
    toc = yaml.safe_load((BOOK / "_toc.yml").read_text())
    names = [toc["root"]] + [c["file"] for part in toc["parts"] for c in part["chapters"]]
    return [n for n in names if (BOOK / f"{n}.md").read_text().startswith("---\njupytext:")]


def results_missing() -> bool:
    """True if a result folder the chapters read is absent or empty."""
    return any(not any((RESULTS / name).glob("*.npz")) for name in NEEDED)


pytestmark = pytest.mark.skipif(
    os.environ.get("AMS_SKIP_CHAPTERS") == "1" or results_missing(),
    reason="cached results missing (run make reproduce) or AMS_SKIP_CHAPTERS=1")


def test_every_toc_chapter_is_a_notebook():
    assert {"intro", "springs", "fourier", "drivetrain", "fixed_spring", "fem"} <= set(chapters())


def test_the_book_build_is_load_only_and_refuses_stderr():
    """What lets ``make test`` run one chapter: the book build runs them all the same way."""
    make = (BOOK.parent / "Makefile").read_text()
    build = [ln for ln in make.splitlines() if "jupyter-book build book" in ln]
    assert build and all("AMS_CACHE_LOAD_ONLY=1" in ln and "-W" in ln for ln in build)
    config = yaml.safe_load((BOOK / "_config.yml").read_text())["sphinx"]["config"]
    assert config["nb_output_stderr"] in ("warn", "error", "severe")
    assert config["nb_execution_raise_on_error"] is True


@pytest.mark.results
@pytest.mark.parametrize("name", [n if n == QUICK or os.environ.get("AMS_ALL_CHAPTERS") == "1"
                                  else pytest.param(n, marks=pytest.mark.skip(
                                      reason="run by make book (AMS_ALL_CHAPTERS=1 runs it here)"))
                                  for n in chapters()])
def test_chapter_runs_as_notebook(name, monkeypatch):
    """The kernel runs in load-only mode too: a chapter never computes a committed result
    here, it fails naming the missing one."""
    monkeypatch.setenv("AMS_CACHE_LOAD_ONLY", "1")
    nb = jupytext.read(BOOK / f"{name}.md")
    env_path = os.environ.get("PYTHONPATH", "")
    assert nb.metadata["kernelspec"]["name"] == "python3"
    client = NotebookClient(nb, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(BOOK)}})
    client.execute()  # raises CellExecutionError on any failing cell
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
              if o.get("output_type") == "error" or o.get("name") == "stderr"]
    assert not errors, f"{name}: error output {errors[:1]} (PYTHONPATH={env_path!r})"
