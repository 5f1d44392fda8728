"""What a reader gets outside the book: ``make lab`` opens a chapter as a notebook on a
double click (jupytext's default-viewer setting in the venv's JupyterLab), and a chapter
notebook downloaded from its page runs from outside the repository, as its page says."""

import importlib.util
import json
import os
import shutil
import subprocess
from pathlib import Path

import jupytext
import pytest

ROOT = Path(__file__).resolve().parents[1]
MAKE = shutil.which("make")
needs_make = pytest.mark.skipif(MAKE is None, reason="make not installed")


def make_variable(name: str) -> str:
    """The value of a Makefile variable, as make computes it."""
    out = subprocess.run([MAKE, "-s", "--no-print-directory", "-f", "Makefile",
                          "--eval", f"print-var: ; @echo $({name})", "print-var"],
                         cwd=ROOT, capture_output=True, text=True, check=True)
    return out.stdout.strip()


@needs_make
def test_make_lab_sets_the_notebook_as_the_default_viewer(tmp_path):
    """The rule of ``make lab`` writes the setting; reading it back gives jupytext's
    notebook for Markdown and MyST files, and the file is where the venv's JupyterLab
    reads its settings overrides."""
    from jupyterlab.commands import get_app_dir

    default = Path(make_variable("LAB_SETTINGS"))
    venv_lab = Path(make_variable("VENV")) / "share" / "jupyter" / "lab"
    assert default == venv_lab / "settings" / "overrides.json"
    assert (ROOT / venv_lab).resolve() == Path(get_app_dir()).resolve()
    target = tmp_path / "overrides.json"
    subprocess.run([MAKE, "-s", f"LAB_SETTINGS={target}", str(target)], cwd=ROOT,
                   check=True, capture_output=True)
    viewers = json.loads(target.read_text())["@jupyterlab/docmanager-extension:plugin"][
        "defaultViewers"]
    assert viewers["markdown"] == "Jupytext Notebook"
    assert viewers["myst"] == "Jupytext Notebook"


def test_every_chapter_page_offers_its_notebook():
    spec = importlib.util.spec_from_file_location("notebook_line",
                                                  ROOT / "book" / "_ext" / "notebook_line.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    text = (ROOT / "book" / "fourier.md").read_text()
    source = [text]
    mod.add_line(None, "fourier", source)
    head, _, rest = source[0].partition("\n# ")
    title, _, after = rest.partition("\n")
    first = after.strip().split("\n\n")[0]  # the paragraph right under the title
    assert first.startswith("*Run this page as a notebook:*")
    assert "{download}`fourier.ipynb <../.cache/ipynb/fourier.ipynb>`" in first
    assert "make venv" in source[0] and "pip install -e" in source[0]
    api = [(ROOT / "book" / "api.md").read_text()]
    mod.add_line(None, "api", api)
    assert "download" not in api[0]


@pytest.mark.results
def test_a_downloaded_notebook_runs_outside_the_repository(tmp_path):
    """The chapter as its page offers it (jupytext's .ipynb, as ``make notebooks`` writes
    it), saved in a folder outside the repository and run there on the venv's kernel
    that imports ``ams`` (load-only: a missing result fails instead of recomputing)."""
    from nbclient import NotebookClient

    nb = jupytext.read(ROOT / "book" / "fourier.md")
    path = tmp_path / "downloads" / "fourier.ipynb"
    path.parent.mkdir()
    jupytext.write(nb, path)
    assert ROOT not in path.resolve().parents
    nb = jupytext.read(path)
    env = {"AMS_CACHE_LOAD_ONLY": "1"}  # and no MPLBACKEND: the kernel shows figures inline
    old = os.environ.copy()
    os.environ.update(env)
    try:
        NotebookClient(nb, timeout=600, kernel_name="python3",
                       resources={"metadata": {"path": str(path.parent)}}).execute()
    finally:
        os.environ.clear()
        os.environ.update(old)
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    assert any("image/png" in o.get("data", {}) for o in outputs)
