"""`bottlegym reproduce` writes report.html: loaded in a real headless Chromium, the page has no
console errors, every image decodes, nothing overflows a laptop's width; a screenshot is kept in
target/test-output/."""

from __future__ import annotations

import os
import shutil
import subprocess
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

#: Where the screenshot is kept for a person to look at, under the ignored target/.
OUTPUT = Path(__file__).resolve().parents[2] / "target" / "test-output"


def chromium() -> str:
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        if os.environ.get("CI") == "true":
            pytest.fail(
                "Chromium is missing: scripts/test-all.sh installs it (apt-get install chromium)"
            )
        pytest.skip("no Chromium on this machine (apt-get install chromium)")
    return exe


def record_problems(page: Any, problems: list[str], where: Callable[[], str] = lambda: "") -> None:
    """Appends to ``problems`` what a page reports going wrong: console errors and warnings,
    uncaught errors, failed requests and HTTP errors, each prefixed by ``where()`` (the page)."""

    def note(text: str) -> None:
        problems.append(f"{where()}{text}")

    page.on("console", lambda m: note(f"console {m.type}: {m.text}") if m.type in ("error", "warning") else None)
    page.on("pageerror", lambda e: note(f"page error: {e}"))
    page.on("requestfailed", lambda r: note(f"request failed: {r.url[:80]}"))
    page.on("response", lambda r: note(f"HTTP {r.status}: {r.url[:80]}") if r.status >= 400 else None)


def test_the_reproduction_page_loads_cleanly_in_chromium(
    cli: Path, tmp_path: Path
) -> None:
    playwright = pytest.importorskip("playwright.sync_api")
    exe = chromium()
    out = tmp_path / "reproduce"
    done = subprocess.run(
        [str(cli), "reproduce", "--scale", "smoke", "--out", str(out), "--quiet"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    page_file = out / "report.html"
    html = page_file.read_text()
    # Self-contained: nothing fetched from elsewhere.
    assert (
        'src="http' not in html and 'href="http' not in html and "<script" not in html
    )

    problems: list[str] = []
    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1366, "height": 768})
        record_problems(page, problems)
        page.goto(page_file.as_uri())
        page.wait_for_load_state("load")
        images = page.evaluate(
            "Array.from(document.images).map(i => ({alt: i.alt, ok: i.complete && i.naturalWidth > 0, w: i.naturalWidth}))"
        )
        overflow = page.evaluate(
            "document.documentElement.scrollWidth - window.innerWidth"
        )
        OUTPUT.mkdir(parents=True, exist_ok=True)
        for target in (tmp_path / "report.png", OUTPUT / "report_page.png"):
            page.screenshot(path=str(target), full_page=True)
        browser.close()
    assert not problems, problems
    broken = [i["alt"] for i in images if not i["ok"]]
    assert not broken, f"images that did not decode: {broken}"
    # Figs. 8-11 and a clip of each of the five robot sets.
    assert sum(i["alt"].startswith("Fig. ") for i in images) == 4
    assert sum(i["alt"].startswith("an episode of ") for i in images) == 5
    assert overflow <= 0, f"the page is {overflow} px wider than a 1366 px window"
    assert (OUTPUT / "report_page.png").stat().st_size > 10_000
