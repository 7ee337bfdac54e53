"""aodi studio in a real browser: the time from an edit to every verdict and plot drawn.

Run:  python benchmarks/bench_studio.py [EDITS]      (default 60 edits a design)

Debian's chromium (``apt-get install chromium``), driven by Playwright, opens the page of
``aodi studio`` for Rohrs' example and for the two carts with their 0.05 s delay
(``examples/two_cart_campaign.toml``; its uncertainty box off), and makes EDITS edits one
after the other, each when the previous one is drawn: the eps slider moved (two edits in
three) and the plant's delay (or a cart parameter) typed. The page times each edit
(``performance.now()``, from the input event to the last plot drawn) and splits it into
the request (of which the library's own time, measured by the server) and the drawing
(uPlot). Printed: the distribution (median, 90th and 95th percentiles, max) of each part,
and, over 8 more edits each left alone, the time of the slow verdicts that the page asks
for once an edit is drawn (the largest stable Ts; a delayed loop's Theorem 3 bound).
Targets (issue 20): the 95th percentile at most 150 ms for Rohrs and 300 ms for the carts.
"""

from __future__ import annotations

import math
import shutil
import sys
from pathlib import Path

import numpy as np
from playwright.sync_api import sync_playwright

from aodi.studio import StudioServer, StudioSession

ROOT = Path(__file__).resolve().parents[1]
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update",
        "--disable-sync"]  # fmt: skip


def _edits(page, n: int, base: float, delay_field: str, delays: list[str]) -> None:
    """*n* edits: eps = base * 10^(0.15 sin(1.7 k)) (within 0.71-1.41 base) or a delay."""
    for k in range(n):
        before = page.evaluate("window.__aodiTimings.length")
        if k % 3 == 2:
            page.fill(delay_field, delays[(k // 3) % len(delays)])
        else:
            factor = 10 ** (0.15 * math.sin(1.7 * k))
            page.eval_on_selector("#eps-slider", "(el, v) => { el.value = v; "
                                  "el.dispatchEvent(new Event('input')); }",
                                  math.log10(base * factor))  # fmt: skip
        page.wait_for_function(f"window.__aodiTimings.length > {before} && window.__aodiIdle",
                               timeout=60_000)  # fmt: skip


def _row(name: str, values: list[float]) -> str:
    v = np.asarray(values)
    q = np.percentile(v, [50, 90, 95])
    return f"| {name} | {q[0]:.0f} | {q[1]:.0f} | {q[2]:.0f} | {v.max():.0f} |"


def run(label: str, session: StudioSession, n: int, delay_field: str, delays: list[str]) -> None:
    server = StudioServer(session).start()
    chromium = shutil.which("chromium")
    if chromium is None:
        sys.exit("bench_studio: no chromium (apt-get install chromium)")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, args=ARGS)
        page = browser.new_page(viewport={"width": 1500, "height": 1300})
        page.goto(server.url)
        page.wait_for_function("window.__aodiTimings.length >= 1 && window.__aodiIdle",
                               timeout=120_000)  # fmt: skip
        page.uncheck("#uncertain-run")
        base = float(page.input_value("#filter-eps"))  # the file's eps
        _edits(page, 3 * len(delays), base, delay_field, delays)  # warm: compiled code, caches
        start = page.evaluate("window.__aodiTimings.length")
        _edits(page, n, base, delay_field, delays)
        timings = page.evaluate("window.__aodiTimings")[start:]
        # the slow verdicts, each after an edit left alone (a new edit supersedes them)
        done = page.evaluate("window.__aodiSlowTimings.length")
        for k in range(8):
            _edits(page, 1, base, delay_field, delays)
            page.wait_for_function(f"window.__aodiSlowTimings.length > {done + k}",
                                   timeout=60_000)  # fmt: skip
        slow = page.evaluate("window.__aodiSlowTimings")[done:]
        browser.close()
    server.stop()
    print(f"\n{label}: {len(timings)} edits (ms)\n")
    print("| part | median | p90 | p95 | max |\n| --- | --- | --- | --- | --- |")
    print(_row("edit to all plots drawn", [t["ms"] for t in timings]))
    print(_row("  request (library and transfer)", [t["request_ms"] for t in timings]))
    print(_row("    the library, in the server", [t["server_ms"] for t in timings]))
    print(_row("  drawing (uPlot)", [t["draw_ms"] for t in timings]))
    if slow:
        print(_row("slow verdicts, asked after (largest stable Ts, delayed Theorem 3)", slow))


def main(n: int) -> None:
    run("Rohrs' example", StudioSession(), n, "#plant-delay", ["0", "0.01", "0.02", "0"])
    carts = StudioSession.from_file(ROOT / "examples" / "two_cart_campaign.toml")
    run("two carts, 0.05 s delay", carts, n, "#plant-delay", ["0.05", "0.04", "0.06", "0.05"])


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 60)
