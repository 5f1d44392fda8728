"""Open every page of the built book in headless Chromium and fail on what a reader would
see as broken. Usage: ``python book/check_pages.py book/_build/html``.

Chromium (Debian's package, ``/usr/bin/chromium``) is driven through its DevTools protocol
over a websocket; nothing is downloaded. Every page is checked (the opening page, the
index pages and the search page included), and so is any single HTML file given instead
of a directory (the design report of ``python -m ams design``). Per page it fails on: a
JavaScript exception or console error (including resources that fail to load); a MathJax
error, or raw TeX (any ``\\name`` or ``$``) in the text or inside typeset math; inline or
display math wider than the content column; a Markdown table left as pipe text, a table
row with fewer cells than its header, or a source table row with more cells than its
header (text the renderer drops); a figure output that is text (``<Figure size ...>``) or
a figure without an image; an image more than 7 in wide at its own dpi, or missing; any
other element wider than the content column (or a scroll bar inside it); a broken
internal link or anchor; an error or traceback in an output cell. It saves a screenshot
of the top of each page and one of the whole opening page (half scale; every page with
``--full``) under ``screenshots/`` beside the checked directory (``--shots DIR`` to
choose).
"""

from __future__ import annotations

import base64
import json
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import urllib.parse
from pathlib import Path

import websocket

WIDTH, HEIGHT = 1280, 900
TIMEOUT = 30.0
#: The widest figure a page may show (in inches at the image's own dpi).
MAX_FIGURE_INCHES = 7.0
#: The dpi assumed for an image that does not record one (a CSS pixel).
DEFAULT_DPI = 96.0

#: Runs in the page; returns a list of problems (strings).
PAGE_CHECKS = r"""
(() => {
  const out = [];
  const col = document.querySelector('article.bd-article') || document.querySelector('main');
  if (!col) { return ['no content column (article.bd-article)']; }
  const c = col.getBoundingClientRect();
  const visible = el => {
    const r = el.getBoundingClientRect();
    return r.width > 0 && r.height > 0;
  };
  const name = el => el.tagName.toLowerCase() + (el.id ? '#' + el.id : '') +
      (el.className && typeof el.className === 'string' ? '.' + el.className.split(' ')[0] : '');
  const snippet = el => (el.textContent || '').trim().replace(/\s+/g, ' ').slice(0, 80);
  // MathJax errors and raw TeX
  col.querySelectorAll('mjx-merror, [data-mjx-error], .MathJax_Error').forEach(
      el => out.push('MathJax error: ' + snippet(el)));
  const skip = 'pre, code, script, style, mjx-container, .cell_input, .highlight, textarea';
  const walker = document.createTreeWalker(col, NodeFilter.SHOW_TEXT);
  const tex = /\\[A-Za-z]+|\\[()[\]{}]|\$/;
  const pipe = /\|\s*-{3,}\s*\||^\s*\|.*\|.*\|\s*$/m;
  for (let n = walker.nextNode(); n; n = walker.nextNode()) {
    const p = n.parentElement;
    if (!p || p.closest(skip)) continue;
    const t = n.textContent;
    if (tex.test(t)) out.push('raw TeX: ' + t.trim().slice(0, 80));
    if (pipe.test(t)) out.push('pipe-text table: ' + t.trim().slice(0, 80));
  }
  // typeset math: wider than the column, or raw TeX inside it (an \\name or a $ that
  // MathJax showed as text)
  col.querySelectorAll('mjx-container').forEach(el => {
    if (!visible(el)) return;
    const r = el.getBoundingClientRect();
    const kind = el.getAttribute('display') === 'true' ? 'display' : 'inline';
    if (r.right > c.right + 2 || r.left < c.left - 2) {
      out.push(`${kind} math wider than the column (right edge ${Math.round(r.right)} > ` +
               `${Math.round(c.right)} px): ` +
               snippet(el.querySelector("mjx-assistive-mml") || el));
    }
    const mml = el.querySelector('mjx-assistive-mml');
    const text = (mml || el).textContent || '';
    if (/\\[A-Za-z]+|\$/.test(text)) {
      out.push(`raw TeX inside ${kind} math: ` + text.trim().slice(0, 80));
    }
  });
  // figures: an output that is the text of a figure object, or a figure with no image
  col.querySelectorAll('.cell_output .output, .cell_output pre').forEach(el => {
    const t = (el.textContent || '').trim();
    if (/^<(Figure size [\d.]+x[\d.]+ with \d+ Axes|matplotlib\.[\w.]+ object at|Axes: )/.test(t)) {
      out.push('figure shown as text: ' + t.slice(0, 80));
    }
  });
  col.querySelectorAll('figure').forEach(el => {
    if (!el.querySelector('img, svg, canvas, object, video')) {
      out.push('figure without an image: ' + snippet(el));
    }
  });
  // tables: every body row has as many cells as the header
  col.querySelectorAll('table').forEach(t => {
    const rows = Array.from(t.rows);
    if (!rows.length) return;
    const span = tr => Array.from(tr.cells).reduce((n, td) => n + (td.colSpan || 1), 0);
    const head = t.tHead && t.tHead.rows.length ? t.tHead.rows[t.tHead.rows.length - 1] : rows[0];
    const n = span(head);
    rows.forEach(tr => {
      if (tr !== head && tr.parentElement !== t.tHead && span(tr) < n) {
        out.push(`table row with ${span(tr)} of the header's ${n} cells: ` + snippet(tr));
      }
    });
  });
  // wider than the column, or scrolling inside it
  col.querySelectorAll('table, img, mjx-container[display="true"], pre, .cell_output, ' +
                       '.pst-scrollable-table-container, figure, .admonition').forEach(el => {
    if (!visible(el) || el.closest('.cell_input')) return;
    const r = el.getBoundingClientRect();
    if (r.right > c.right + 2 || r.left < c.left - 2) {
      out.push(`wider than the column (${Math.round(r.width)} > ${Math.round(c.width)} px): ` +
               name(el) + ' ' + snippet(el));
    } else if (el.scrollWidth > el.clientWidth + 2 &&
               getComputedStyle(el).overflowX !== 'visible') {
      out.push(`scrolls sideways (${el.scrollWidth} > ${el.clientWidth} px): ` + name(el) +
               ' ' + snippet(el));
    }
  });
  // images
  const images = [];
  col.querySelectorAll('img').forEach(el => {
    if (!el.complete || el.naturalWidth === 0) out.push('missing image: ' + el.getAttribute('src'));
    else images.push({src: el.currentSrc || el.src, width: el.naturalWidth});
  });
  // error outputs
  col.querySelectorAll('.output.error, .output.traceback, .output.stderr, .cell_output .stderr')
      .forEach(el => out.push('error output: ' + snippet(el)));
  col.querySelectorAll('.cell_output').forEach(el => {
    if (/Traceback \(most recent call last\)|Error: /.test(el.textContent)) {
      out.push('error text in an output: ' + snippet(el));
    }
  });
  const links = Array.from(document.querySelectorAll('a[href]')).map(a => a.href);
  return {problems: out, links: links, images: images,
          height: document.documentElement.scrollHeight};
})()
"""


class Browser:
    """A headless Chromium with one DevTools websocket per page."""

    def __init__(self) -> None:
        exe = shutil.which("chromium") or shutil.which("chromium-browser")
        if exe is None:
            raise SystemExit("chromium not found: apt-get install -y chromium")
        self.profile = tempfile.mkdtemp(prefix="check-pages-")
        self.proc = subprocess.Popen(
            [exe, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--disable-extensions", "--allow-file-access-from-files",
             f"--window-size={WIDTH},{HEIGHT}", "--remote-debugging-port=0",
             f"--user-data-dir={self.profile}", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        port_file = Path(self.profile) / "DevToolsActivePort"
        t0 = time.time()
        while not port_file.exists() or len(port_file.read_text().split()) < 2:
            if time.time() - t0 > TIMEOUT:
                raise SystemExit("chromium did not start")
            time.sleep(0.1)
        port, path = port_file.read_text().split()[:2]
        self.ws = websocket.create_connection(f"ws://127.0.0.1:{port}{path}", timeout=TIMEOUT)
        self.next_id = 0
        self.events: list[dict] = []

    def call(self, method: str, session: str | None = None, **params) -> dict:
        """Send one DevTools command and wait for its reply (events are kept)."""
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params}
        if session:
            msg["sessionId"] = session
        self.ws.send(json.dumps(msg))
        while True:
            reply = json.loads(self.ws.recv())
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def close(self) -> None:
        """Stop the browser (only the process started here)."""
        try:
            self.ws.close()
        finally:
            self.proc.terminate()
            self.proc.wait(timeout=10)
            shutil.rmtree(self.profile, ignore_errors=True)


def console_errors(events: list[dict]) -> list[str]:
    """JavaScript exceptions, console errors and failed loads among DevTools events."""
    out = []
    for e in events:
        m, p = e.get("method"), e.get("params", {})
        if m == "Runtime.exceptionThrown":
            d = p["exceptionDetails"]
            text = d.get("exception", {}).get("description", d["text"])
            out.append("JS exception: " + text[:200])
        elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            out.append("console error: " + " ".join(str(a.get("value", a.get("description", "")))
                                                   for a in p.get("args", []))[:200])
        elif m == "Log.entryAdded" and p["entry"]["level"] == "error":
            entry = p["entry"]
            out.append("console error: " + entry["text"][:200] + " " + entry.get("url", ""))
    return out


def check_link(url: str, root: Path, ids: dict[Path, set[str]]) -> str | None:
    """None if an internal link resolves (file and anchor), else the problem."""
    parts = urllib.parse.urlsplit(url)
    if parts.scheme != "file":
        return None
    path = Path(urllib.parse.unquote(parts.path))
    if path.is_dir():
        path = path / "index.html"
    if not path.exists():
        return f"broken link: {path.relative_to(root) if root in path.parents else path}"
    if parts.fragment and path.suffix == ".html":
        if path not in ids:
            ids[path] = set(re.findall(r'\sid="([^"]+)"', path.read_text(errors="replace")))
        if urllib.parse.unquote(parts.fragment) not in ids[path]:
            return f"broken anchor: {path.name}#{parts.fragment}"
    return None


def png_width_dpi(data: bytes) -> tuple[int, float] | None:
    """Pixel width and dpi of a PNG (dpi from its ``pHYs`` chunk, else
    :data:`DEFAULT_DPI`); None if ``data`` is not a PNG."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        return None
    width = struct.unpack(">I", data[16:20])[0]
    pos = data.find(b"pHYs", 8)
    if pos > 0:
        ppu_x, _, unit = struct.unpack(">IIB", data[pos + 4:pos + 13])
        if unit == 1 and ppu_x:  # pixels per metre
            return width, ppu_x * 0.0254
    return width, DEFAULT_DPI


def image_bytes(src: str) -> bytes | None:
    """The bytes of an image ``src`` (a ``file:`` URL or a base64 ``data:`` URL)."""
    parts = urllib.parse.urlsplit(src)
    if parts.scheme == "file":
        path = Path(urllib.parse.unquote(parts.path))
        return path.read_bytes() if path.is_file() else None
    if parts.scheme == "data" and ";base64," in src:
        return base64.b64decode(src.split(";base64,", 1)[1])
    return None


def wide_images(images: list[dict]) -> list[str]:
    """Images wider than :data:`MAX_FIGURE_INCHES` at their own dpi (their fonts shrink
    on the page)."""
    out = []
    for im in images:
        data = image_bytes(im["src"])
        size = png_width_dpi(data) if data else None
        if size and size[0] / size[1] > MAX_FIGURE_INCHES + 0.01:
            name = im["src"][:60] if im["src"].startswith("data:") else Path(
                urllib.parse.unquote(urllib.parse.urlsplit(im["src"]).path)).name
            out.append(f"image {size[0] / size[1]:.2f} in wide at {size[1]:.0f} dpi "
                       f"(at most {MAX_FIGURE_INCHES:g} in): {name}")
    return out


_DELIMITER = re.compile(r"^\s*\|?\s*:?-{3,}:?\s*(\|\s*:?-{3,}:?\s*)*\|?\s*$")


def _cells(line: str) -> list[str]:
    """The cells of a Markdown table row, split the way GFM tables split them: at every
    ``|`` not escaped by a backslash (also inside code spans and math)."""
    line = line.strip()
    line = line[1:] if line.startswith("|") else line
    line = line[:-1] if line.endswith("|") and not line.endswith("\\|") else line
    return [c.strip() for c in re.split(r"(?<!\\)\|", line)]


def source_table_problems(markdown: str) -> list[str]:
    """Rows of the Markdown tables in ``markdown`` (outside code fences) that have more
    cells than their header: the renderer drops the extra cells, and their text with
    them (an unescaped ``|`` inside a cell, such as ``|φ2 − φ1|``)."""
    out, fence = [], ""
    lines = markdown.splitlines()
    n_head = 0
    for i, line in enumerate(lines):
        stripped = line.strip()
        if stripped.startswith(("```", "~~~")):
            mark = stripped[:3]
            fence = "" if fence == mark else (fence or mark)
            n_head = 0
            continue
        if fence:
            continue
        if i + 1 < len(lines) and "|" in line and _DELIMITER.match(lines[i + 1]) \
                and not _DELIMITER.match(line):
            n_head = len(_cells(line))
        elif n_head and _DELIMITER.match(line):
            continue
        elif n_head and stripped.startswith("|"):
            cells = _cells(line)
            if len(cells) > n_head:
                lost = " | ".join(c for c in cells[n_head:] if c)
                out.append(f"table row with {len(cells)} cells under a {n_head}-cell header "
                           f"(dropped: {lost[:60]!r}): {stripped[:80]}")
        else:
            n_head = 0
    return out


def page_sources(page: Path, root: Path) -> list[str]:
    """The Markdown behind a built page: its source (``_sources/<page>.md``) and the
    Markdown outputs of its executed notebook (``../jupyter_execute/<page>.ipynb``)."""
    stem = page.relative_to(root).with_suffix("")
    texts = []
    src = root / "_sources" / f"{stem}.md"
    if src.is_file():
        texts.append(src.read_text(errors="replace"))
    nb = root.parent / "jupyter_execute" / f"{stem}.ipynb"
    if nb.is_file():
        for cell in json.loads(nb.read_text()).get("cells", []):
            for output in cell.get("outputs", []):
                text = output.get("data", {}).get("text/markdown")
                if text:
                    texts.append("".join(text) if isinstance(text, list) else text)
    return texts


_REFRESH = re.compile(r'<meta\s+http-equiv="refresh"\s+content="\d+;\s*url=([^"]+)"', re.I)


def redirect_target(page: Path) -> str | None:
    """The page a pure redirect page (a meta refresh, e.g. the book's ``index.html``)
    sends the reader to, else None."""
    text = page.read_text(errors="replace")
    match = _REFRESH.search(text)
    return match.group(1) if match and len(text) < 2000 else None


def check_page(browser: Browser, page: Path, root: Path, shots: Path,
               ids: dict[Path, set[str]], full_page: bool = False) -> list[str]:
    """Load one page, wait for MathJax, run the checks, take the screenshot of its top
    (and, with ``full_page``, of the whole page at half scale). A redirect page is checked
    for its target only (the target is a page of its own; loading the redirect would race
    the browser's navigation)."""
    target_url = redirect_target(page)
    if target_url is not None:
        goal = page.parent / urllib.parse.urlsplit(target_url).path
        return [] if goal.is_file() else [f"redirects to a missing page: {target_url}"]
    target = browser.call("Target.createTarget", url="about:blank")["targetId"]
    session = browser.call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
    for domain in ("Page", "Runtime", "Log"):
        browser.call(f"{domain}.enable", session)
    browser.call("Emulation.setDeviceMetricsOverride", session, width=WIDTH, height=HEIGHT,
                 deviceScaleFactor=1, mobile=False)
    browser.events.clear()
    browser.call("Page.navigate", session, url=page.resolve().as_uri())
    t0 = time.time()
    while time.time() - t0 < TIMEOUT:
        state = browser.call("Runtime.evaluate", session, returnByValue=True,
                             expression="document.readyState === 'complete'")
        if state.get("result", {}).get("value"):
            break
        time.sleep(0.1)
    else:
        return ["page did not finish loading"]
    # load every image now (not lazily) and wait for them and for MathJax's typesetting
    browser.call("Runtime.evaluate", session, awaitPromise=True, expression=(
        "Promise.all([window.MathJax && MathJax.startup ? MathJax.startup.promise : null,"
        " ...Array.from(document.images).map(i => { i.loading = 'eager';"
        " return i.complete ? null : new Promise(r => { i.onload = i.onerror = r; }); })])"))
    time.sleep(0.2)
    res = browser.call("Runtime.evaluate", session, expression=PAGE_CHECKS, returnByValue=True)
    value = res["result"]["value"]
    problems = list(value["problems"]) if isinstance(value, dict) else list(value)
    problems += console_errors([e for e in browser.events if e.get("sessionId") == session])
    for link in sorted(set(value.get("links", []))) if isinstance(value, dict) else []:
        bad = check_link(link, root, ids)
        if bad:
            problems.append(bad)
    problems += wide_images(value.get("images", []) if isinstance(value, dict) else [])
    for text in page_sources(page, root):
        problems += source_table_problems(text)
    name = page.relative_to(root).with_suffix("").as_posix().replace("/", "_")
    top = browser.call("Page.captureScreenshot", session, format="png")
    (shots / f"{name}.png").write_bytes(base64.b64decode(top["data"]))
    if full_page:
        height = min(int(value.get("height", HEIGHT)) if isinstance(value, dict) else HEIGHT,
                     16000)
        full = browser.call("Page.captureScreenshot", session, format="png",
                            captureBeyondViewport=True,
                            clip={"x": 0, "y": 0, "width": WIDTH, "height": height, "scale": 0.5})
        (shots / f"{name}-full.png").write_bytes(base64.b64decode(full["data"]))
    browser.call("Target.closeTarget", targetId=target)
    return problems


def pages(root: Path) -> list[Path]:
    """Every page of the built book: the chapters, the opening page, the redirecting
    ``index.html``, the index pages and the search page."""
    return sorted(root.glob("*.html"))


def main(argv: list[str]) -> int:
    """Check every page under ``argv[0]`` (the built HTML, or one HTML file); 1 if any
    problem. ``--full``: whole-page screenshots of every page (by default only of the
    opening page and of a single file); ``--shots DIR``: where screenshots go."""
    full = "--full" in argv
    argv = [a for a in argv if a != "--full"]
    shots_dir = None
    if "--shots" in argv:
        k = argv.index("--shots")
        shots_dir = Path(argv[k + 1])
        del argv[k:k + 2]
    target = Path(argv[0] if argv else "book/_build/html").resolve()
    if target.is_file():
        root, todo = target.parent, [target]
    elif (target / "index.html").exists():
        root, todo = target, pages(target)
    else:
        raise SystemExit(f"no built book at {target}: run make book")
    shots = shots_dir or (root.parent / "screenshots" if target.is_dir() else root / "screenshots")
    shots.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    browser = Browser()
    ids: dict[Path, set[str]] = {}
    failed = 0
    try:
        for page in todo:
            t1 = time.time()
            problems = check_page(browser, page, root, shots, ids,
                                  full_page=full or page.name == "intro.html" or len(todo) == 1)
            status = "ok" if not problems else f"{len(problems)} problem(s)"
            print(f"{page.name:28s} {status:14s} {time.time() - t1:5.1f} s")
            for p in problems:
                print(f"    {p}")
            failed += bool(problems)
    finally:
        browser.close()
    print(f"{len(todo)} page(s) in {time.time() - t0:.1f} s; {failed} with problems; "
          f"screenshots in {shots}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
