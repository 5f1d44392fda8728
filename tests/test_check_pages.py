"""The browser check of the book (``book/check_pages.py``) on small pages that each have one
defect a reader met: every check must report its defect, and a clean page must pass.

Runs headless Chromium (skipped where it is not installed); the math pages load the local
MathJax of ``make book`` (skipped where it is not built).
"""

import importlib.util
import io
import shutil
import sys
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")  # this test writes PNG files only
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
MATHJAX = ROOT / ".cache" / "book_static" / "mathjax" / "tex-chtml.js"


def _load():
    spec = importlib.util.spec_from_file_location("check_pages", ROOT / "book" / "check_pages.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules["check_pages"] = mod
    spec.loader.exec_module(mod)
    return mod


cp = _load()
needs_chromium = pytest.mark.skipif(
    shutil.which("chromium") is None and shutil.which("chromium-browser") is None,
    reason="chromium not installed (make check-book installs it)")
needs_mathjax = pytest.mark.skipif(not MATHJAX.exists(), reason="MathJax not built (make book)")


def page(body: str, mathjax: bool = False) -> str:
    """A page with a 600 px content column (``<main>``) holding ``body``."""
    head = ""
    if mathjax:
        head = ("<script>window.MathJax = {tex: {inlineMath: [['\\\\(', '\\\\)']]}};</script>"
                f"<script src='{MATHJAX.as_uri()}'></script>")
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'>{head}</head><body>"
            "<style>figure{margin:0} img{max-width:100%}</style>"
            f"<main style='width:600px;margin:0 20px'>{body}</main></body></html>")


def png(width_in: float, dpi: float = 100) -> bytes:
    """A PNG figure ``width_in`` inches wide at ``dpi`` (matplotlib records the dpi)."""
    fig, ax = plt.subplots(figsize=(width_in, 1.0))
    ax.plot([0, 1], [0, 1])
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    return buf.getvalue()


@pytest.fixture(scope="module")
def browser():
    b = cp.Browser()
    yield b
    b.close()


@pytest.fixture
def check(browser, tmp_path):
    """Write ``html`` as a page of a small book in ``tmp_path`` and return its problems."""
    def run(html: str, name: str = "page.html") -> list[str]:
        (tmp_path / "index.html").write_text(page("index"))
        path = tmp_path / name
        path.write_text(html)
        shots = tmp_path / "shots"
        shots.mkdir(exist_ok=True)
        return cp.check_page(browser, path, tmp_path, shots, {})
    return run


def has(problems: list[str], text: str) -> bool:
    return any(text in p for p in problems)


@needs_chromium
def test_a_clean_page_passes(check, tmp_path):
    (tmp_path / "fig.png").write_bytes(png(6.0))
    html = page("<p>A spring of 10 N m.</p><figure><img src='fig.png'/>"
                "<figcaption>Figure 1</figcaption></figure>"
                "<table><thead><tr><th>a</th><th>b</th></tr></thead>"
                "<tbody><tr><td>1</td><td>2</td></tr></tbody></table>")
    assert check(html) == []


@needs_chromium
def test_figure_shown_as_text(check):
    html = page("<div class='cell_output docutils container'><div class='output text_plain'>"
                "<pre>&lt;Figure size 1350x480 with 2 Axes&gt;</pre></div></div>")
    assert has(check(html), "figure shown as text")


@needs_chromium
def test_figure_without_image(check):
    html = page("<figure><figcaption>Figure 1: the torque</figcaption></figure>")
    assert has(check(html), "figure without an image")


@needs_chromium
def test_raw_tex_in_the_text(check):
    # what a display equation whose line starts with "+" became: a list item of raw TeX
    html = page("<p>give $(a_n + i b_n) = A(e^{in\\varphi_1}</p><ul><li>e^{in\\varphi_2})</li>"
                "</ul>")
    problems = check(html)
    assert has(problems, "raw TeX: give $(a_n")
    assert has(problems, "raw TeX: e^{in\\varphi_2}")


@needs_chromium
@needs_mathjax
def test_inline_math_wider_than_the_column(check):
    long = " + ".join(f"x_{{{k}}}" for k in range(120))
    problems = check(page(f"<p>Here \\({long}\\) ends.</p>", mathjax=True))
    assert has(problems, "inline math wider than the column")
    assert check(page("<p>Here \\(x_1 + x_2\\) ends.</p>", mathjax=True)) == []


@needs_chromium
@needs_mathjax
def test_raw_tex_inside_math(check):
    problems = check(page("<p>Here \\(\\text{give $A$ and \\varphi}\\) ends.</p>", mathjax=True))
    assert has(problems, "raw TeX inside inline math")


@needs_chromium
def test_table_row_with_fewer_cells(check):
    html = page("<table><thead><tr><th>paper</th><th>ours</th><th>status</th></tr></thead>"
                "<tbody><tr><td>largest rise of</td><td>φ2 − φ1</td></tr></tbody></table>")
    assert has(check(html), "table row with 2 of the header's 3 cells")


@needs_chromium
def test_source_table_row_whose_text_the_renderer_drops(check, tmp_path):
    (tmp_path / "_sources").mkdir()
    (tmp_path / "_sources" / "page.md").write_text(
        "| paper | ours |\n|---|---|\n| the angle difference grows | largest rise of "
        "|φ2 − φ1| from one speed: -0.042 rad |\n")
    html = page("<table><thead><tr><th>paper</th><th>ours</th></tr></thead><tbody><tr>"
                "<td>the angle difference grows</td><td>largest rise of</td></tr></tbody></table>")
    problems = check(html)
    assert has(problems, "table row with 4 cells under a 2-cell header")
    assert has(problems, "-0.042 rad")


def test_source_tables_split_like_gfm():
    ok = "| a | b |\n|---|---|\n| x \\| y | `z` |\n\n| c |\n|:--:|\n| 1 |\n"
    assert cp.source_table_problems(ok) == []
    bad = "| a | b |\n| --- | --- |\n| 1 | 2 | 3 |\n"
    assert len(cp.source_table_problems(bad)) == 1
    fenced = "```python\n| a | b |\n|---|---|\n| 1 | 2 | 3 |\n```\n"
    assert cp.source_table_problems(fenced) == []


def test_markdown_tables_of_the_package_escape_pipes():
    """The book's table helper escapes ``|`` in a cell, so the checker's GFM split keeps it."""
    from ams.figures.plots import table
    text = table([("largest rise of |φ2 − φ1|", "0.1")], ["paper", "ours"])
    assert cp.source_table_problems(text) == []


@needs_chromium
def test_image_wider_than_7_inches(check, tmp_path):
    (tmp_path / "wide.png").write_bytes(png(8.9, dpi=150))
    problems = check(page("<figure><img src='wide.png' style='max-width:100%'/></figure>"))
    assert has(problems, "image 8.90 in wide at 150 dpi")


@needs_chromium
def test_embedded_image_wider_than_7_inches(check):
    import base64
    data = base64.b64encode(png(9.0, dpi=110)).decode()
    problems = check(page(f"<figure><img src='data:image/png;base64,{data}'/></figure>"))
    assert has(problems, "image 9.00 in wide at 110 dpi")


def test_png_dpi_is_read_back():
    assert cp.png_width_dpi(png(5.0, dpi=80)) == pytest.approx((400, 80.0), rel=1e-3)
    assert cp.png_width_dpi(b"GIF89a") is None


def test_every_page_is_checked(tmp_path):
    for name in ("index.html", "intro.html", "genindex.html", "py-modindex.html",
                 "search.html", "springs.html"):
        (tmp_path / name).write_text(page(name))
    assert [p.name for p in cp.pages(tmp_path)] == sorted(
        ["index.html", "intro.html", "genindex.html", "py-modindex.html", "search.html",
         "springs.html"])


@needs_chromium
def test_a_single_report_file(tmp_path, capsys):
    bad = tmp_path / "report.html"
    bad.write_text(page("<table><tr><th>a</th><th>b</th></tr><tr><td>1</td></tr></table>"))
    assert cp.main([str(bad), "--shots", str(tmp_path / "s")]) == 1
    assert "table row with 1 of the header's 2 cells" in capsys.readouterr().out
    bad.write_text(page("<table><tr><th>a</th><th>b</th></tr><tr><td>1</td><td>2</td></tr>"
                        "</table>"))
    assert cp.main([str(bad), "--shots", str(tmp_path / "s")]) == 0


@needs_chromium
@pytest.mark.results
def test_the_design_report_of_the_shipped_press_passes(tmp_path):
    """The report a user of ``python -m ams design`` gets (here from the cached press
    run): one table row per operating point, headers in words, figures at most 7 in."""
    import re

    from ams.design import report
    from ams.results import your_machine as ym

    result = ym.press()
    paths = report.write_report(ym.machine(), result, tmp_path / "press")
    text = paths["html"].read_text()
    for table in re.findall(r"<table>.*?</table>", text, flags=re.S):
        assert table.count("<tr>") == result.rpm.size + 1  # header + one row per point
    assert "none_rms_Nm" not in text and "RMS, no spring (N m)" in text
    assert cp.main([str(paths["html"]), "--shots", str(tmp_path / "s")]) == 0


def test_a_redirect_page_is_checked_for_its_target(tmp_path):
    """The book's index.html only redirects (a meta refresh): loading it races the
    browser's navigation (a CI run once found "no content column" there); it is checked
    for a target that exists, without a browser."""
    (tmp_path / "intro.html").write_text(page("<p>text</p>"))
    good = tmp_path / "index.html"
    good.write_text('<meta http-equiv="Refresh" content="0; url=intro.html" />')
    bad = tmp_path / "old.html"
    bad.write_text('<meta http-equiv="Refresh" content="0; url=gone.html" />')
    assert cp.redirect_target(good) == "intro.html"
    assert cp.redirect_target(tmp_path / "intro.html") is None
    assert cp.check_page(None, good, tmp_path, tmp_path, {}) == []
    assert cp.check_page(None, bad, tmp_path, tmp_path, {}) == [
        "redirects to a missing page: gone.html"]
