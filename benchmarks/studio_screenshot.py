"""The studio screenshot of the README and the studio guide (``docs/_static/studio.png``).

Run:  python benchmarks/studio_screenshot.py [PATH]      (default docs/_static/studio.png)

Opens ``aodi studio`` on Rohrs' example in Debian's chromium (as ``bench_studio.py`` does),
keeps the design at eps = 0.1 as a candidate (overlaid dashed), moves eps to 0.05 and
saves the page. Not a benchmark: it sits here beside the one that drives the same page.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

from bench_studio import ARGS, ROOT
from playwright.sync_api import sync_playwright

from aodi.studio import StudioServer, StudioSession


def main(path: Path) -> None:
    server = StudioServer(StudioSession()).start()
    chromium = shutil.which("chromium")
    if chromium is None:
        sys.exit("studio_screenshot: no chromium (apt-get install chromium)")
    idle = "window.__aodiTimings.length > {} && window.__aodiIdle"
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, args=ARGS)
        page = browser.new_page(viewport={"width": 1500, "height": 1300})
        page.goto(server.url)
        page.wait_for_function(idle.format(0), timeout=120_000)
        page.click("#keep")  # eps = 0.1, overlaid dashed
        n = page.evaluate("window.__aodiTimings.length")
        page.fill("#filter-eps", "0.05")
        page.wait_for_function(idle.format(n), timeout=60_000)
        page.wait_for_timeout(1500)  # the slow verdicts' cards
        page.screenshot(path=str(path), full_page=True)
        browser.close()
    server.stop()
    print(f"wrote {path}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "_static" / "studio.png")
