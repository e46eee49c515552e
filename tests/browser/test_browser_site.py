"""The course's website (``make site``), built from this checkout and read in Chromium.

The build runs with every Sphinx warning as an error. Then each page, served on 127.0.0.1,
is opened in headless Chromium: no console error or failed request, MathJax done with no error
and no raw ``$...$`` or ``\\begin`` left in the text, every image loaded and described by alt
text, every internal link and anchor leading somewhere (external links are listed, not
fetched); the search finds "gimbal lock" on the lectures that teach it. A screenshot of each
page goes to ``artifacts/browser/site/``.
"""

from __future__ import annotations

import functools
import http.server
import re
import threading
import time
from pathlib import Path
from urllib.parse import unquote, urljoin, urlparse

import pytest

REPO = Path(__file__).resolve().parents[2]

pytestmark = [pytest.mark.browser, pytest.mark.slow]

#: The lectures whose text teaches gimbal lock (the search must find each).
GIMBAL_LOCK_PAGES = ("01-fixed-angles", "02-euler-angles", "03-conventions")

#: Run in the page: wait for MathJax to finish typesetting, then report what the page shows.
INSPECT = """async () => {
  for (let i = 0; i < 300 && !(window.MathJax && MathJax.startup && MathJax.startup.promise); i++) {
    await new Promise(r => setTimeout(r, 100));
  }
  if (window.MathJax && MathJax.startup) { await MathJax.startup.promise; }
  const article = document.querySelector('main') || document.body;
  const clone = article.cloneNode(true);
  clone.querySelectorAll('pre, code, script, style, mjx-container, mjx-assistive-mml')
    .forEach(e => e.remove());
  return {
    text: clone.innerText,
    mathjax: !!(window.MathJax && MathJax.startup),
    mathErrors: document.querySelectorAll('mjx-merror, [data-mjx-error]').length,
    images: [...document.images].map(i => ({
      src: i.currentSrc || i.src, ok: i.complete && i.naturalWidth > 0,
      alt: i.getAttribute('alt') || '', inArticle: !!i.closest('main')})),
    links: [...document.querySelectorAll('a[href]')].map(a => a.href),
    ids: [...document.querySelectorAll('[id]')].map(e => e.id),
  };
}"""


@pytest.fixture(scope="module")
def built_site(chromium_executable):
    """``make site``'s build (website/build.py), into site/; fails on any Sphinx warning."""
    import importlib.util
    import shutil

    from autograder.grading import mathjax

    from .conftest import _unavailable

    spec = importlib.util.spec_from_file_location("site_build", REPO / "website" / "build.py")
    build = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build)
    if not mathjax.installed() and shutil.which("npm") is None:
        _unavailable(mathjax.NEEDS_NPM)
    out = REPO / "site"
    assert build.build(out) == 0, "the site build failed (see the Sphinx messages above)"
    start = time.perf_counter()
    assert build.build(out) == 0
    print(f"second build with nothing changed: {time.perf_counter() - start:.1f} s")
    return out


@pytest.fixture(scope="module")
def site_url(built_site):
    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):  # a failed request shows in the page's report instead
            pass

    handler = functools.partial(Quiet, directory=str(built_site))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/"
    finally:
        server.shutdown()


def pages(site: Path) -> list[str]:
    skip = {"genindex.html", "search.html"}
    return sorted(
        str(p.relative_to(site))
        for p in site.rglob("*.html")
        if not p.relative_to(site).parts[0].startswith("_") and p.name not in skip
    )


def open_page(context, url: str):
    page = context.new_page()
    problems: list[str] = []
    page.on(
        "console",
        lambda m: problems.append(f"console {m.type}: {m.text}") if m.type == "error" else None,
    )
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.on("requestfailed", lambda r: problems.append(f"request failed: {r.url}"))
    page.goto(url, wait_until="load")
    return page, problems


def test_every_page_reads_right(built_site, site_url, browser_context, artifacts_dir):
    shots = artifacts_dir / "site"
    shots.mkdir(exist_ok=True)
    found: list[str] = []
    external: set[str] = set()
    all_ids: dict[str, set[str]] = {}
    links: dict[str, list[str]] = {}
    names = pages(built_site)
    assert len(names) >= 1 + 9 + 9 + 1, names  # home, lectures, exercises, instructors
    for name in names:
        page, problems = open_page(browser_context, site_url + name)
        seen = page.evaluate(INSPECT)
        page.screenshot(path=str(shots / (name.replace("/", "__") + ".png")), full_page=False)
        page.close()
        found += [f"{name}: {p}" for p in problems]
        text = seen["text"]
        for raw in re.findall(r"\$[^$\n]{1,80}\$|\\begin\{[a-z*]+\}", text):
            found.append(f"{name}: raw math left in the text: {raw!r}")
        if seen["mathErrors"]:
            found.append(f"{name}: {seen['mathErrors']} MathJax errors")
        if "$" in text or "\\(" in text:
            assert seen["mathjax"], f"{name}: math on the page but MathJax did not load"
        for img in seen["images"]:
            if not img["ok"]:
                found.append(f"{name}: broken image {img['src']}")
            if img["inArticle"] and not img["alt"].strip():
                found.append(f"{name}: image without alt text {img['src']}")
        all_ids[name] = set(seen["ids"])
        links[name] = seen["links"]
    for name, hrefs in links.items():
        for href in hrefs:
            url = urlparse(href)
            if not href.startswith(site_url):
                if url.scheme in ("http", "https"):
                    external.add(href)
                continue
            target = unquote(url.path[len(urlparse(site_url).path) :]) or "index.html"
            if target.endswith("/"):
                target += "index.html"
            if not (built_site / target).exists():
                found.append(f"{name}: link to a missing page {target}")
            elif url.fragment and target.endswith(".html"):
                ids = all_ids.get(target)
                if ids is None:
                    ids = set(re.findall(r'id="([^"]+)"', (built_site / target).read_text()))
                if unquote(url.fragment) not in ids:
                    found.append(f"{name}: link to a missing anchor {target}#{url.fragment}")
    print("external links (not fetched):\n  " + "\n  ".join(sorted(external)))
    assert not found, "\n".join(found)


def test_search_finds_gimbal_lock(site_url, browser_context, artifacts_dir):
    page, problems = open_page(browser_context, urljoin(site_url, "search.html?q=gimbal+lock"))
    # Sphinx lists the hits one by one, then writes its summary ("Search finished, ...")
    page.wait_for_function(
        "[...document.querySelectorAll('.search-summary')]"
        ".some(e => e.textContent.includes('Search finished'))",
        timeout=60_000,
    )
    hits = page.eval_on_selector_all(
        "#search-results li a, ul.search li a", "els => els.map(a => a.getAttribute('href'))"
    )
    page.screenshot(path=str(artifacts_dir / "site" / "search-gimbal-lock.png"))
    page.close()
    assert not problems, problems
    for lecture in GIMBAL_LOCK_PAGES:
        assert any(lecture in (h or "") for h in hits), (lecture, hits)
