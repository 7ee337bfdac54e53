"""aodi studio in a real browser: Debian's chromium driven by Playwright.

Skipped, with the reason, where chromium or Playwright is missing (``.ci/run``
installs chromium). What the page shows is checked against the library's own
answers for the same design, and against what the user did (the eps the
dragged line stands for, read back from the plot's axis).
"""

from __future__ import annotations

import json
import math
import re
import shutil
import tomllib
from pathlib import Path

import pytest

from aodi.studio import StudioServer, StudioSession

ROOT = Path(__file__).resolve().parents[1]

sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="no chromium on this machine "
                                "(apt-get install chromium)")  # fmt: skip
#: The flags that let chromium start headless, as root, on a machine with no network.
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync"]  # fmt: skip


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield b
        b.close()


@pytest.fixture(scope="module")
def page(browser):
    server = StudioServer(StudioSession()).start()
    try:
        pg = browser.new_page(viewport={"width": 1500, "height": 1300}, accept_downloads=True)
        pg.errors = []  # type: ignore[attr-defined]
        pg.requests = []  # type: ignore[attr-defined]
        pg.on("pageerror", lambda e: pg.errors.append(str(e)))
        pg.on("request", lambda r: pg.requests.append(r.url))
        pg.goto(server.url)
        wait_answer(pg, 0)
        yield pg
        pg.close()
    finally:
        server.stop()


def answers(pg) -> int:
    return int(pg.evaluate("window.__aodiTimings.length"))


def wait_answer(pg, before: int) -> None:
    pg.wait_for_function(f"window.__aodiTimings.length > {before} && window.__aodiIdle",
                         timeout=60_000)  # fmt: skip


def edit(pg, selector: str, value: str) -> None:
    n = answers(pg)
    pg.fill(selector, value)
    wait_answer(pg, n)


def test_the_page_shows_the_librarys_verdicts_and_every_plot(page):
    ref = StudioSession().evaluate(StudioSession().document).payload["verdicts"]
    assert page.inner_text("#v-stable .value") == ("STABLE" if ref["stable"] else "UNSTABLE")
    peak = float(page.inner_text("#v-sg .value").split()[-1])
    assert peak == pytest.approx(ref["small_gain"]["peak"], rel=1e-3)  # shown to 4 digits
    for plot in ("p-bode", "p-nyquist", "p-theorem2", "p-pz", "p-responses"):
        assert page.evaluate(f"document.getElementById('{plot}').aodi.series.length") >= 1
    assert page.errors == []
    assert all(u.startswith("http://127.0.0.1:") or u.startswith("data:") for u in page.requests)


def test_an_invalid_field_says_why_and_keeps_the_last_design(page):
    n = answers(page)
    page.fill("#filter-eps", "-0.5")
    page.wait_for_function("document.getElementById('e-filter').textContent.length > 0")
    assert "filter.eps" in page.inner_text("#e-filter")
    traces = page.evaluate("document.getElementById('p-bode').aodi.series.length")
    assert answers(page) == n and traces >= 4
    page.fill("#primary-den", "1, zero")
    page.wait_for_function("document.getElementById('e-primary').textContent.length > 0")
    assert "not a finite number" in page.inner_text("#e-primary")
    page.fill("#primary-den", "1, 0.8761")
    edit(page, "#filter-eps", "0.1")
    assert page.inner_text("#e-filter") == "" and page.inner_text("#e-primary") == ""


def test_a_delay_beyond_the_margin_shows_unstable_at_once(page):
    margin = float(page.inner_text("#v-dm .value").split()[0])  # 0.06416 s for Rohrs' loop
    edit(page, "#plant-delay", f"{1.25 * margin:.4f}")
    assert page.inner_text("#v-stable .value") == "UNSTABLE"
    assert "bad" in page.get_attribute("#v-stable", "class")
    notes = page.evaluate("document.getElementById('p-responses').aodi.notes")
    assert any("UNSTABLE" in t for t in notes)
    edit(page, "#plant-delay", "0")
    assert page.inner_text("#v-stable .value") == "STABLE"


def test_dragging_the_filter_line_sets_eps(page):
    n = answers(page)
    x0, y, x1 = page.evaluate("""() => { const plot = document.getElementById('p-theorem2').aodi;
        const [x0, y] = plot.toPage(10, null), [x1] = plot.toPage(25, null);
        return [x0, y, x1]; }""")  # w = 10 -> 25 rad/s, in the axis's own units
    page.mouse.move(x0, y)
    page.mouse.down()
    page.mouse.move(x1, y, steps=10)
    page.mouse.up()
    wait_answer(page, n)
    eps = float(page.input_value("#filter-eps"))
    assert eps == pytest.approx(1 / 25, rel=0.05)  # within a few pixels of 25 rad/s
    slider = float(page.input_value("#eps-slider"))
    assert slider == pytest.approx(math.log10(eps), abs=0.01)
    edit(page, "#filter-eps", "0.1")


def test_dragging_a_pole_of_gp_moves_it_and_keeps_the_dc_gain(browser):
    # Gp = 2/((s + 1)(s^2 + 2 s + 5)): DC gain 2/5. Drag the real pole from -1 to -3 and the
    # pair's handle from -1 + 2j to -2 + 1j: Gp = k/((s + 3)((s + 2)^2 + 1)) with the DC gain
    # kept, k = 0.4 * 3 * 5 = 6 (closed form)
    gp = {"zeros": [], "poles": [-1.0, [-1.0, 2.0], [-1.0, -2.0]], "gain": 2.0}
    doc = {"plant": {**gp, "delay": 0.0}, "primary": gp, "filter": {"eps": 0.2}}
    server = StudioServer(StudioSession(doc)).start()
    pg = browser.new_page(viewport={"width": 1500, "height": 1300})
    try:
        pg.goto(server.url)
        wait_answer(pg, 0)
        for (x0, y0), (x1, y1) in (((-1, 0), (-3, 0)), ((-1, 2), (-2, 1))):
            n = answers(pg)
            a, b = pg.evaluate(f"""() => {{ const plot = document.getElementById('p-pz').aodi;
                return [plot.toPage({x0}, {y0}), plot.toPage({x1}, {y1})]; }}""")
            pg.mouse.move(*a)
            pg.mouse.down()
            pg.mouse.move(*b, steps=8)
            pg.mouse.up()
            wait_answer(pg, n)
        assert pg.input_value("#primary-form") == "zpk"
        poles = [complex(t) for t in pg.input_value("#primary-poles").split(", ")]  # -2+1j style
        real = [p.real for p in poles if p.imag == 0]
        pair = [p for p in poles if p.imag > 0]
        assert real == [pytest.approx(-3, abs=0.1)]  # within a few pixels of the axis
        assert len(pair) == 1 and pair[0].real == pytest.approx(-2, abs=0.1)
        assert pair[0].imag == pytest.approx(1, abs=0.1)
        assert sum(p.imag < 0 for p in poles) == 1  # its conjugate followed
        # the DC gain k / prod(-p) kept at 2/5 with the poles where they were dropped
        k = float(pg.input_value("#primary-gain"))
        assert k / (-real[0] * abs(pair[0]) ** 2) == pytest.approx(0.4, rel=1e-6)
    finally:
        pg.close()
        server.stop()


def test_a_drag_on_the_responses_zooms_every_panel_and_a_double_click_undoes_it(page):
    plot = "document.getElementById('p-responses').aodi"
    full = page.evaluate(f"{plot}.xrange(2)")
    a, b = page.evaluate(f"[{plot}.toPage(2, 0.5, 0), {plot}.toPage(6, 0.5, 0)]")
    page.mouse.move(*a)
    page.mouse.down()
    page.mouse.move(*b, steps=6)
    page.mouse.up()
    for panel in range(3):  # the step, the sine and u, from the drag on the first
        lo, hi = page.evaluate(f"{plot}.xrange({panel})")
        assert lo == pytest.approx(2, abs=0.1) and hi == pytest.approx(6, abs=0.1)
    page.mouse.dblclick(*a)
    assert page.evaluate(f"{plot}.xrange(2)") == pytest.approx(full)


def test_a_kept_candidate_is_overlaid_and_a_saved_file_reads_back(page, tmp_path):
    traces = page.evaluate("document.getElementById('p-bode').aodi.series.length")
    page.click("#keep")
    page.wait_for_function(f"document.getElementById('p-bode').aodi.series.length > {traces}")
    assert page.locator("#candidates li").count() == 1
    with page.expect_download() as info:
        page.click("#save")
    path = tmp_path / "saved.toml"
    info.value.save_as(path)
    data = tomllib.loads(path.read_text())
    assert data["filter"]["eps"] == float(page.input_value("#filter-eps"))
    assert data["primary"]["den"] == [1.0, 0.8761]
    # aodi analyze on the saved file: the verdict and the margins the page shows
    from aodi.cli import main

    assert main(["analyze", str(path), "--output", str(tmp_path / "a.json")]) == 0
    summary = json.loads((tmp_path / "a.json").read_text())["summary"]
    assert page.inner_text("#v-stable .value") == ("STABLE" if summary["stability"]["stable"]
                                                   else "UNSTABLE")  # fmt: skip
    shown_pm = float(page.inner_text("#v-pm .value").split()[0])
    assert shown_pm == pytest.approx(summary["margins"]["phase_margin"], rel=1e-3)  # 4 digits
    shown_dm = float(page.inner_text("#v-dm .value").split()[0])
    assert shown_dm == pytest.approx(summary["delay_margin"], rel=1e-3)


def test_the_report_button_downloads_the_command_lines_report(page, tmp_path):
    with page.expect_download(timeout=120_000) as info:
        page.click("#report")
    path = tmp_path / "report.html"
    info.value.save_as(path)
    text = path.read_text()
    assert text.lstrip().lower().startswith("<!doctype html") and "Verdicts" in text
    assert info.value.suggested_filename == "report.html"
    margins = page.evaluate("document.getElementById('p-bode').aodi.notes")
    assert any(t.startswith("max |S| = 1/") for t in margins)


def test_no_console_error_and_the_page_is_not_blank(browser, tmp_path):
    import numpy as np
    from PIL import Image

    server = StudioServer(StudioSession()).start()
    pg = browser.new_page(viewport={"width": 1500, "height": 1300})
    try:
        console: list[str] = []
        pg.on("console", lambda m: console.append(m.text) if m.type == "error" else None)
        refused = pg.goto(server.url.split("?")[0])  # without the token
        assert refused is not None and refused.status == 403
        pg.goto(server.url)
        wait_answer(pg, 0)
        pg.wait_for_timeout(500)
        shot = tmp_path / "page.png"
        pg.screenshot(path=str(shot))
    finally:
        pg.close()
        server.stop()
    assert [c for c in console if "403" not in c] == []  # the refused load above logs one
    pixels = np.asarray(Image.open(shot).convert("L"), dtype=float)
    assert pixels.std() > 20  # plots, text and cards, not a blank page


def test_the_eps_slider_flips_the_verdict_at_the_closed_form_boundary(browser):
    # G = Gp e^(-tau s), Gp = 1/(s + 1), tau = 0.1: L = e^(-0.1 s)/(eps s) is stable iff
    # eps > 2 tau / pi = 0.0637, with the delay margin pi eps / 2 - tau
    gp = {"num": [1.0], "den": [1.0, 1.0]}
    doc = {"plant": {**gp, "delay": 0.1}, "primary": gp, "filter": {"eps": 0.2},
           "simulation": {"t_final": 5.0, "dt": 0.001, "reference_start": 1.0}}  # fmt: skip
    server = StudioServer(StudioSession(doc)).start()
    pg = browser.new_page(viewport={"width": 1500, "height": 1300})
    try:
        pg.goto(server.url)
        wait_answer(pg, 0)
        seen = set()
        for eps in (0.07, 0.065, 0.0625, 0.06):  # the slider moves in steps of 10^0.01
            n = answers(pg)
            pg.eval_on_selector(
                "#eps-slider",
                "(el, v) => { el.value = v; el.dispatchEvent(new Event('input')); }",
                math.log10(eps),
            )
            wait_answer(pg, n)
            shown = float(pg.input_value("#filter-eps"))
            assert shown == pytest.approx(eps, rel=0.012)  # within half a slider step
            stable = shown > 2 * 0.1 / math.pi
            seen.add(stable)
            word = pg.inner_text("#v-stable .value")
            assert word == ("STABLE" if stable else "UNSTABLE"), (shown, word)
            if stable:
                margin = float(pg.inner_text("#v-dm .value").split()[0])
                assert margin == pytest.approx(math.pi * shown / 2 - 0.1, rel=2e-3)
        assert seen == {True, False}  # both sides of the boundary
    finally:
        pg.close()
        server.stop()


BAD_FIELDS = [  # (field, bad value, the fieldset whose message says why)
    ("#plant-poles", "-1, x", "plant"), ("#plant-gain", "", "plant"),
    ("#plant-delay", "-0.5", "plant"), ("#primary-num", "0", "primary"),
    ("#primary-den", "1, -0.8761", "primary"), ("#filter-eps", "0", "filter"),
    ("#filter-N", "0", "filter"), ("#digital-ts", "-1", "digital"),
    ("#simulation-t_final", "-3", "simulation"), ("#simulation-dt", "0", "simulation"),
]  # fmt: skip


def test_bad_input_in_each_field_says_why_and_the_server_answers_the_next_edit(page):
    for field, bad, table in BAD_FIELDS:
        good = page.input_value(field)
        page.fill(field, bad)
        page.wait_for_function(f"document.getElementById('e-{table}').textContent.length > 0",
                               timeout=30_000)  # fmt: skip
        assert page.inner_text(f"#e-{table}"), field
        assert page.evaluate("document.getElementById('p-bode').aodi.series.length") >= 4
        edit(page, field, good)  # the server answers the next, valid edit
        assert page.inner_text(f"#e-{table}") == "", field
        assert page.inner_text("#v-stable .value") == "STABLE"


def test_the_certify_button_shows_the_certified_margin_of_the_box(browser):
    # Rohrs' campaign box (its [uncertain] tables fill the page's box): the page shows the
    # bracket that aodi robust gives for the same file (tests/test_robust.py checks it
    # against the campaign's unstable samples), and no console error
    server = StudioServer(StudioSession.from_file(ROOT / "examples" / "rohrs_campaign.toml"))
    server.start()
    pg = browser.new_page(viewport={"width": 1500, "height": 1300})
    try:
        errors: list[str] = []
        pg.on("pageerror", lambda e: errors.append(str(e)))
        pg.goto(server.url)
        wait_answer(pg, 0)
        pg.click("#btn-certify")
        pg.wait_for_function("document.getElementById('certify-result').textContent"
                             ".startsWith('certified margin')", timeout=60_000)  # fmt: skip
        text = pg.text_content("#certify-result")
        lo, hi = (float(v) for v in re.search(r"\[([\d.]+), ([\d.]+)\]", text).groups())
        assert 0.31 < lo <= hi < 0.33 and "holds unstable plants" in text and not errors
    finally:
        pg.close()
        server.stop()
