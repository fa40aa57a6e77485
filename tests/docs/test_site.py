"""The documentation site (mkdocs.yml, docs/): `mkdocs build --strict` succeeds (broken links and
anchors are errors), and every page, opened in a real headless Chromium, has no console errors,
loads every image and resource, links only to pages and anchors that exist, and the environment
pages show their action, observation and arguments tables; the generated references are filled.

Needs mkdocs (docs/requirements.txt) and the installed package (the generated pages come from
it); skipped without mkdocs outside CI, failed in CI (CI=true). Chromium the way the report
page's test drives it (tests/render/test_report_page.py).
"""

from __future__ import annotations

import functools
import http.server
import importlib.util
import os
import re
import subprocess
import sys
import threading
import time
import urllib.parse
import warnings
from collections.abc import Iterator
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests" / "render"))

from test_report_page import OUTPUT, chromium, record_problems

#: Each environment page and the ids whose spaces it shows.
ENV_PAGES = {
    "envs/peg-in-hole/": "bottlegym/PegInHole-v1",
    "envs/pick-up/": "bottlegym/PickUp-v1",
    "envs/peg-in-hole-control/": "bottlegym/PegInHoleControl-v0",
    "envs/pick-up-control/": "bottlegym/PickUpControl-v0",
}


def _need_mkdocs() -> None:
    if importlib.util.find_spec("mkdocs") is None or importlib.util.find_spec("mkdocstrings") is None:
        if os.environ.get("CI") == "true":
            pytest.fail("mkdocs is missing: tests/requirements.txt installs docs/requirements.txt")
        pytest.skip("mkdocs is not installed (pip install -r docs/requirements.txt)")


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The site, built with `mkdocs build --strict` into a temporary folder."""
    _need_mkdocs()
    out = tmp_path_factory.mktemp("site")
    started = time.monotonic()
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "NO_MKDOCS_2_WARNING": "1"},
        check=False,
    )
    assert done.returncode == 0, f"mkdocs build --strict failed:\n{done.stdout}\n{done.stderr}"
    print(f"mkdocs build --strict: {time.monotonic() - started:.1f} s")
    return out


@pytest.fixture(scope="module")
def server(site: Path) -> Iterator[str]:
    """The built site over HTTP on a free local port (directory URLs need a server)."""

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, format: str, *args: object) -> None:
            pass

    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(Quiet, directory=str(site)))
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{httpd.server_address[1]}/"
    finally:
        httpd.shutdown()
        httpd.server_close()


def pages(site: Path) -> list[str]:
    """Every page of the site, as a path relative to its root (`""` is the home page)."""
    found = []
    for index in sorted(site.rglob("index.html")):
        rel = index.parent.relative_to(site).as_posix()
        if rel.startswith(("assets", "search")):
            continue
        found.append("" if rel == "." else rel + "/")
    return found


@functools.cache
def _ids(html_file: Path) -> frozenset[str]:
    return frozenset(re.findall(r'\bid="([^"]+)"', html_file.read_text()))


def link_problems(site: Path, server: str, href: str) -> list[str]:
    """What is wrong with the internal link ``href``: a missing page, file or anchor."""
    target, _, anchor = href.partition("#")
    path = urllib.parse.unquote(urllib.parse.urlparse(target).path).lstrip("/")
    file = site / path
    if path == "" or path.endswith("/"):
        file = file / "index.html"
    if not file.is_file():
        return [f"broken link {href}"]
    anchor = urllib.parse.unquote(anchor)
    if anchor and file.suffix == ".html" and anchor not in _ids(file):
        return [f"link to a missing anchor {href}"]
    return []


def test_the_site_builds_strictly_with_every_page(site: Path) -> None:
    names = set(pages(site))
    expected = {
        "",
        "getting-started/",
        "envs/",
        *ENV_PAGES,
        "envs/bottle-deposit/",
        "envs/bottle-deposit-control/",
        "envs/arm/",
        "envs/scene/",
        "reproduction/",
        "benchmarks/",
        "ray/",
        "reference/configuration/",
        "reference/python-api/",
        "reference/cli/",
        "reference/rust/",
    }
    assert expected <= names, f"missing pages: {sorted(expected - names)}"
    # The markers of the generated pages were all replaced.
    for page in names:
        assert "<!-- generated:" not in (site / page / "index.html").read_text(), page


def test_every_page_loads_cleanly_in_chromium(site: Path, server: str) -> None:
    playwright = pytest.importorskip("playwright.sync_api")
    exe = chromium()
    problems: list[str] = []
    links: dict[str, str] = {}
    tables: dict[str, dict[str, list[list[str]]]] = {}
    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1366, "height": 768})
        current = {"url": ""}
        record_problems(page, problems, lambda: f"{current['url']}: ")
        for rel in pages(site):
            url = server + rel
            current["url"] = rel or "/"
            page.goto(url)
            page.wait_for_load_state("networkidle")
            images = page.evaluate(
                "Array.from(document.images).map(i => ({src: i.currentSrc || i.src, ok: i.complete && i.naturalWidth > 0}))"
            )
            problems.extend(f"{rel}: image did not load: {i['src']}" for i in images if not i["ok"])
            for href in page.evaluate("Array.from(document.querySelectorAll('a[href]')).map(a => a.href)"):
                if href.startswith(server):
                    links.setdefault(href, rel)
            if rel in ENV_PAGES or rel == "reference/configuration/":
                tables[rel] = page.evaluate(
                    """() => {
                        const out = {};
                        for (const h of document.querySelectorAll('article h2, article h3')) {
                            let el = h.nextElementSibling;
                            while (el && !/^H[1-3]$/.test(el.tagName)) {
                                const t = el.tagName === 'TABLE' ? el : el.querySelector('table');
                                if (t && t.offsetHeight > 0) {
                                    out[h.id] = Array.from(t.querySelectorAll('tbody tr')).map(
                                        r => Array.from(r.cells).map(c => c.innerText.trim()));
                                    break;
                                }
                                el = el.nextElementSibling;
                            }
                        }
                        return out;
                    }"""
                )
        OUTPUT.mkdir(parents=True, exist_ok=True)
        page.goto(server + "envs/peg-in-hole/")
        page.wait_for_load_state("networkidle")
        page.screenshot(path=str(OUTPUT / "docs_peg_in_hole.png"), full_page=True)
        browser.close()
    # Every internal link the browser saw: its page exists in the build and so does its anchor.
    for href, source in sorted(links.items()):
        problems.extend(f"{source}: {p}" for p in link_problems(site, server, href))
    assert not problems, "\n".join(problems)

    import bottlegym  # noqa: F401
    import gymnasium as gym

    for rel, env_id in ENV_PAGES.items():
        found = tables[rel]
        for section in ("action-space", "observation-space", "arguments"):
            assert found.get(section), f"{rel}: no table under #{section}: {sorted(found)}"
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            env = gym.make(env_id)
        shown = [row[1] for row in found["action-space"]]
        assert shown == list(env.unwrapped.action_names), (rel, shown)
        shown = [row[1] for row in found["observation-space"]]
        assert shown == list(env.unwrapped.observation_names), (rel, shown)
        env.close()
        assert any(row[0] == "preset" for row in found["arguments"]), rel
    config = tables["reference/configuration/"]
    rows = {row[0]: row for rows in config.values() for row in rows}
    assert len(rows) > 60, f"the configuration reference shows {len(rows)} distinct fields"
    approach = rows["approach_height_m"]
    assert approach[2] == "m" and approach[4] == "[0, 0.3]", approach


def test_every_registered_environment_has_its_page(site: Path) -> None:
    import bottlegym
    from bottlegym._bottlegym import env_names

    index = (site / "envs" / "index.html").read_text()
    missing = [env_id for env_id in bottlegym.ENV_IDS if f"<code>{env_id}</code>" not in index]
    assert not missing, f"ids without a row on docs/envs/index.md: {missing}"
    linked = set(re.findall(r'href="([a-z-]+)/(?:#[^"]*)?"', index))
    for name in env_names():
        assert any(name.lower() == page.replace("-", "") for page in linked), f"no page for {name}"


def test_the_command_line_reference_has_every_command(site: Path) -> None:
    html = (site / "reference" / "cli" / "index.html").read_text()
    for command in ("bottlegym episode peg-in-hole", "bottlegym episode pick-up", "bottlegym reproduce", "bottlegym demo"):
        assert f"<code>{command}</code>" in html, command
