"""aodi studio without a browser: the session's numbers, its refusals, and the server's rules.

Expected numbers come from closed forms (``G = Gp = 1/(s + 1)``, ``eps = 0.1``: the
loop gain is ``L = 1/(eps s)``) or from the command line run on the same file
(``aodi analyze``), never from the studio itself.
"""

from __future__ import annotations

import base64
import copy
import io
import json
import math
import re
import signal
import subprocess
import time
import tomllib
import urllib.error
import urllib.request
import zipfile
from pathlib import Path

import numpy as np
import pytest

from aodi.cli import main
from aodi.errors import AodiError, ConfigError
from aodi.studio import StudioServer, StudioSession, document_toml
from aodi.studio.session import ROHRS, _series
from processes import child

ROOT = Path(__file__).resolve().parents[1]
FIRST_ORDER = {
    "plant": {"num": [1.0], "den": [1.0, 1.0]},
    "primary": {"num": [1.0], "den": [1.0, 1.0]},
    "filter": {"eps": 0.1},
    "simulation": {"t_final": 5.0, "dt": 0.001, "reference_start": 1.0},
}


def _samples(text: str) -> np.ndarray:
    """A plotted series as the page reads it: base64 of little-endian float64."""
    return np.frombuffer(base64.b64decode(text), dtype="<f8")


@pytest.fixture
def session():
    s = StudioSession(FIRST_ORDER)
    yield s
    s.close()


def test_the_default_design_is_the_shipped_rohrs_file():
    shipped = tomllib.loads((ROOT / "examples" / "rohrs.toml").read_text())
    assert {k: v for k, v in ROHRS.items() if k != "digital"} == shipped


def test_a_first_order_loop_has_its_closed_form_verdicts(session):
    # G = Gp: L = Q / (1 - Q) = 1 / (eps s); crossover 1/eps = 10 rad/s, PM 90 deg, delay
    # margin (pi/2) / 10; G - Gp = 0, so the small-gain peak is 0; the closed loop is
    # y = Q r, its pole -1/eps = -10 (with Gp's fixed mode at -1 the rightmost is -1)
    out = session.evaluate(FIRST_ORDER).payload
    v = out["verdicts"]
    assert v["stable"] is True
    assert v["margins"]["gain_crossover"] == pytest.approx(10.0, rel=1e-9)
    assert v["margins"]["phase_margin"] == pytest.approx(90.0, rel=1e-9)
    assert v["margins"]["delay_margin"] == pytest.approx(math.pi / 20, rel=1e-9)
    assert v["margins"]["gain_margin_db"] is None  # no phase crossover: infinite
    assert v["small_gain"]["peak"] == pytest.approx(0.0, abs=1e-12)
    assert v["max_real_part"] == pytest.approx(-1.0, rel=1e-9)
    step = out["responses"]["step"]
    t, y, r = (_samples(step[k]) for k in ("t", "y", "r"))
    assert len(t) <= 1000 and np.all(np.diff(t) > 0)
    # y = Q r with r = 1 - e^(-tau), tau = t - 1, and Q = 1/(0.1 s + 1) (b = 10):
    # y = 1 - (b e^(-tau) - e^(-b tau)) / (b - 1)
    tau = np.maximum(t - 1.0, 0.0)
    assert np.allclose(r, -np.expm1(-tau), atol=1e-15)
    exact = 1.0 - (10.0 * np.exp(-tau) - np.exp(-10.0 * tau)) / 9.0
    assert np.max(np.abs(y - exact)) < 1e-6  # the kernel is exact for this smooth input to ~1e-7
    omega, l_db = _samples(out["curves"]["L_w"]), _samples(out["curves"]["L_db"])
    i = np.argmin(np.abs(omega - 10.0))
    assert l_db[i] == pytest.approx(20 * math.log10(10.0 / omega[i]), abs=1e-9)


def test_the_studio_plots_the_reports_views_of_a_dead_time_loop():
    # issue 28: on examples/fopdt_dead_time.toml the studio's phase ran to -800 000 deg and
    # its Theorem 2 curve was a solid band; its plots are now aodi.report.frequency's views,
    # the ones the report's figures draw
    from aodi.report.frequency import bode_view, nyquist_view, theorem2_view

    s = StudioSession.from_file(ROOT / "examples" / "fopdt_dead_time.toml")
    try:
        ev = s.evaluate(s.document)
        c = ev.payload["curves"]
        summary = ev.summary
    finally:
        s.close()
    bode = bode_view(summary.curves, summary.margins)
    for name in ("L", "S", "T"):
        w, db = bode.magnitudes[name]
        assert np.array_equal(_samples(c[f"{name}_w"]), w)
        assert np.array_equal(_samples(c[f"{name}_db"]), db)
    phase = _samples(c["L_phase"])
    assert c["phase_wrapped"] and np.nanmin(phase) > -360.0 - 1e-9 and np.isnan(phase).any()
    assert np.array_equal(_samples(c["L_re"]), nyquist_view(summary.curves, summary.margins).L.real)
    t2 = theorem2_view(summary.curves, summary.small_gain)
    assert np.array_equal(_samples(c["theorem2"]), t2.curves["|(1 - G/Gp) Q|"])
    assert _samples(c["t2_w"]).size <= 300  # an envelope, not the 20 000 grid samples


def _cli_message(tmp_path: Path, document: dict, capsys) -> str:
    path = tmp_path / "case.toml"
    path.write_text(document_toml(document))
    assert main(["analyze", str(path), "--output", str(tmp_path / "out.json")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("aodi: error: ")
    return err.removeprefix("aodi: error: ").replace(str(path), "SOURCE")


@pytest.mark.parametrize(
    "change",
    [
        lambda d: d["filter"].update(eps=-0.5),  # eps <= 0
        lambda d: d["primary"].update(den=[1.0, -1.0]),  # an unstable Gp
        lambda d: d["plant"].update(num=["x"]),  # a malformed coefficient
        lambda d: d["filter"].update(N=0),
        lambda d: d["plant"].update(delay=-1.0),
    ],
)
def test_bad_designs_get_the_command_lines_message(tmp_path, capsys, change):
    document = copy.deepcopy(FIRST_ORDER)
    change(document)
    expected = _cli_message(tmp_path, document, capsys)
    s = StudioSession(FIRST_ORDER, source="SOURCE")
    with pytest.raises(AodiError) as info:
        s.evaluate(document)
    assert " ".join(str(info.value).split()) == expected
    s.close()


def test_a_saved_design_analyses_to_the_same_digits(tmp_path, session):
    document = copy.deepcopy(FIRST_ORDER)
    document["plant"] = {"poles": [-1.0, [-15.0, 2.0], [-15.0, -2.0]], "gain": 458, "delay": 0.02}
    document["primary"] = {"num": [1.76], "den": [1, 0.8761]}  # Rohrs' Gp: stable with 0.02 s
    document["digital"] = {"ts": 0.01, "method": "imc"}
    payload = session.evaluate(document).payload["verdicts"]
    path = tmp_path / "saved.toml"
    path.write_text(document_toml(document))
    assert main(["analyze", str(path), "--output", str(tmp_path / "a.json")]) == 0
    summary = json.loads((tmp_path / "a.json").read_text())["summary"]
    assert summary["stability"]["stable"] == payload["stable"]
    assert summary["stability"]["max_real_part"] == payload["max_real_part"]  # to the digit
    assert summary["small_gain"]["peak"] == payload["small_gain"]["peak"]
    assert payload["stable"] is True
    assert summary["delay_margin"] == payload["margins"]["delay_margin"]
    # a delayed loop's bound comes with the slow verdicts, after the page has drawn the rest
    assert payload["bound"] is None and payload["bound_deferred"] is True
    assert summary["bound"]["P_L1"] == session.slow_verdicts(document)["bound"]["P_L1"]


def test_a_factory_is_run_only_from_the_starting_file(tmp_path):
    path = tmp_path / "carts.toml"
    path.write_text(
        '[plant]\nfactory = "aodi.examples.two_cart.model:cart_plant"\ndelay = 0.05\n'
        "[plant.parameters]\nk1 = 1.0\n"
        "[primary]\nzeros = []\npoles = [-1.0, -2.0, -3.0, -4.0]\ngain = 24.0\n"
        "[filter]\neps = 0.5\nN = 4\n[simulation]\nt_final = 5.0\n"
    )
    s = StudioSession.from_file(path)  # cart_plant(m1, m2, k1, k2, b1, b2, delay)
    document = copy.deepcopy(s.document)
    document["plant"]["parameters"]["k1"] = 1.2  # the file's own factory: allowed
    assert s.evaluate(document).payload["verdicts"]["stable"] in (True, False)
    document["plant"]["factory"] = "os:system"
    with pytest.raises(ConfigError, match="plant factory imports code"):
        s.evaluate(document)
    s.close()
    fresh = StudioSession(FIRST_ORDER)
    with pytest.raises(ConfigError, match="plant factory imports code"):
        fresh.evaluate(document)
    fresh.close()


def test_report_and_export_are_those_of_the_command_line(tmp_path, session):
    html = session.report_html(FIRST_ORDER).decode()
    assert html.lstrip().lower().startswith("<!doctype html") and "Verdicts" in html
    with pytest.raises(ConfigError, match=r"digital\.ts"):
        session.export_zip(FIRST_ORDER)
    document = {**FIRST_ORDER, "digital": {"ts": 0.01, "method": "imc"}}
    names = zipfile.ZipFile(io.BytesIO(session.export_zip(document))).namelist()
    assert sorted(names) == ["aodi_ctrl.c", "aodi_ctrl.h"]


def test_the_sampled_verdict_and_the_largest_stable_ts(session):
    document = {**FIRST_ORDER, "digital": {"ts": 0.01, "method": "imc"}}
    d = session.evaluate(document).payload["verdicts"]["digital"]
    assert d["stable"] is True and 0 < d["spectral_radius"] < 1
    out = session.slow_verdicts(document)
    lo, hi = out["ts_range"]
    assert out["note"] is None and lo <= out["max_stable_ts"] <= hi
    with pytest.raises(ConfigError, match=r"digital\.ts"):
        session.evaluate({**FIRST_ORDER, "digital": {"ts": 0.0}})
    with pytest.raises(ConfigError, match=r"digital\.method"):
        session.evaluate({**FIRST_ORDER, "digital": {"ts": 0.01, "method": "euler"}})


def test_gp_identified_from_an_uploaded_csv(session):
    # data of 2/(s + 0.5) under a PRBS-like input, sampled exactly (ZOH): SRIVC recovers it
    from scipy.signal import cont2discrete, dlsim

    rng = np.random.default_rng(5)
    dt, n = 0.01, 4000
    u = np.repeat(rng.choice([-1.0, 1.0], n // 50), 50)
    ad, bd, cd, dd, _ = cont2discrete(
        tuple(np.array([[v]]) for v in (-0.5, 1.0, 2.0, 0.0)), dt, method="zoh"
    )
    _, y, _ = dlsim((ad, bd, cd, dd, dt), u)
    t = np.arange(n) * dt
    text = "t,u,y\n" + "\n".join(
        f"{a:.17g},{b:.17g},{c:.17g}" for a, b, c in zip(t, u, y[:, 0], strict=True)
    )
    ref = session.save_upload("run 1.csv", text.encode())
    assert ref == "upload:run1.csv"
    document = copy.deepcopy(FIRST_ORDER)
    document["primary"] = {"identify": {"data": ref, "order": [1, 0]}}
    gp = session.evaluate(document).payload["primary"]
    assert gp["poles"][0][0] == pytest.approx(-0.5, rel=1e-3)
    document["primary"]["identify"]["data"] = "upload:../../etc/passwd"
    with pytest.raises(ConfigError, match="uploaded file"):
        session.evaluate(document)
    document["primary"]["identify"]["data"] = "/etc/passwd"  # any other file of the disk
    with pytest.raises(ConfigError, match="reads only an uploaded CSV"):
        session.evaluate(document)
    with pytest.raises(ConfigError, match="CSV"):
        session.save_upload("data.exe", b"1")


def test_nan_never_reaches_the_page():
    with pytest.raises(AodiError, match="NaN"):
        _series(np.array([1.0, np.nan]))
    with pytest.raises(AodiError, match="infinite"):
        _series(np.array([1.0, np.inf]))
    assert _samples(_series(np.array([1.0, -2.5e-300]))).tolist() == [1.0, -2.5e-300]


# -- the server --------------------------------------------------------------------------------


@pytest.fixture
def server():
    srv = StudioServer(StudioSession(FIRST_ORDER)).start()
    yield srv
    srv.stop()


def _get(url: str, headers: dict[str, str] | None = None) -> tuple[int, bytes]:
    req = urllib.request.Request(url, headers=headers or {})
    try:
        with urllib.request.urlopen(req, timeout=30) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.read()


def _post(server: StudioServer, path: str, body: object) -> tuple[int, dict]:
    req = urllib.request.Request(
        f"http://127.0.0.1:{server.port}{path}", data=json.dumps(body).encode(),
        headers={"X-Aodi-Token": server.token, "Content-Type": "application/json"},
    )  # fmt: skip
    try:
        with urllib.request.urlopen(req, timeout=60) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


def test_the_server_listens_on_loopback_only_and_wants_its_token(server):
    assert server._httpd.server_address[0] == "127.0.0.1"
    base = f"http://127.0.0.1:{server.port}"
    assert _get(server.url)[0] == 200
    assert _get(base + "/")[0] == 403
    assert _get(base + "/?token=wrong")[0] == 403
    assert _get(f"{base}/static/studio.js?token={server.token}")[0] == 200
    assert _get(f"{base}/static/../server.py?token={server.token}")[0] == 404
    # a page of another site that rebinds its name to 127.0.0.1 sends its own Host
    assert _get(server.url, {"Host": f"evil.example:{server.port}"})[0] == 403


def test_every_file_of_the_page_is_served_by_the_package(server):
    _, page = _get(server.url)
    html = page.decode()
    sources = re.findall(r'(?:src|href)="([^"]+)"', html)
    assert sources and all(s.startswith("/static/") or s.startswith("data:") for s in sources)
    for src in sources:
        if src.startswith("/static/"):
            code, body = _get(f"http://127.0.0.1:{server.port}{src}")
            assert code == 200 and len(body) > 100
    for name in ("studio.js", "studio.css", "index.html"):
        text = (ROOT / "src" / "aodi" / "studio" / "static" / name).read_text()
        assert not re.search(r"https?://", text), f"{name} refers to the network"


#: The vendored uPlot 1.6.16 files and their sha256 (static/vendor/README.md says where
#: they come from); a changed file must be a deliberate update of both.
VENDORED = {
    "uPlot.iife.js": "655bc8aa33781e8721c5af6b59f1699c03c9bda951aa74a6ab518ac20cc4326d",
    "uPlot.min.css": "3f121cd4a997b634e07a887658850018e475c26f0bddd874109a8d382c19de87",
}


def test_the_vendored_plot_library_is_the_pinned_release():
    import hashlib

    folder = ROOT / "src" / "aodi" / "studio" / "static" / "vendor"
    readme = (folder / "README.md").read_text()
    for name, digest in VENDORED.items():
        data = (folder / name).read_bytes()
        assert hashlib.sha256(data).hexdigest() == digest, name
        assert digest in readme, f"vendor/README.md does not list {name}'s hash"
    assert b"uPlot.js" in (folder / "uPlot.iife.js").read_bytes()[:400]  # the MIT header
    assert b"v1.6.16" in (folder / "uPlot.iife.js").read_bytes()[:400]


def test_a_refused_design_leaves_the_server_running(server):
    code, body = _post(server, "/api/evaluate", {**FIRST_ORDER, "filter": {"eps": 0}})
    assert code == 400 and "filter.eps" in body["error"]
    code, body = _post(server, "/api/evaluate", FIRST_ORDER)
    assert code == 200 and body["result"]["verdicts"]["stable"] is True
    code, body = _post(server, "/api/nothing", FIRST_ORDER)
    assert code == 404


def test_the_command_refuses_bad_options_in_one_line(capsys, tmp_path):
    assert main(["studio", "--port", "70000", "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--port" in err
    assert main(["studio", str(tmp_path / "missing.toml"), "--no-browser"]) == 2
    assert "no such file" in capsys.readouterr().err


def test_the_command_serves_until_ctrl_c(tmp_path):
    # the child gets SIGINT's default handler even where this suite runs with SIGINT ignored
    # (pytest &), and is killed if it does not stop: no studio is left serving (issue 28)
    with child("aodi.cli", "studio", str(ROOT / "examples" / "rohrs.toml"), "--no-browser",
               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) as proc:  # fmt: skip
        try:
            line = proc.stdout.readline()
            url = re.search(r"http://127\.0\.0\.1:\d+/\?token=\S+", line)
            assert url, line
            assert _get(url.group(0))[0] == 200
        finally:
            proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    assert "stopped" in out and "Traceback" not in err


def test_ctrl_c_stops_the_studio_even_when_sigint_was_ignored(tmp_path):
    # the situation of issue 28: this suite started as a background job, SIGINT ignored and
    # inherited by its children; the child's handler is installed regardless
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with child("aodi.cli", "studio", str(ROOT / "examples" / "rohrs.toml"), "--no-browser",
                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) as proc:  # fmt: skip
            assert "token=" in proc.stdout.readline()
            proc.send_signal(signal.SIGINT)
            out, _ = proc.communicate(timeout=30)
    finally:
        signal.signal(signal.SIGINT, old)
    assert proc.returncode == 0 and "stopped" in out


@pytest.mark.parametrize("name", ["rohrs", "delayed_first_order", "fopdt_dead_time",
                                  "rohrs_campaign", "two_cart_campaign"])  # fmt: skip
def test_every_shipped_analysis_and_campaign_file_opens(name):
    from aodi.analysis import closed_loop_stability
    from aodi.campaign import load_campaign
    from aodi.config import load_config
    from aodi.loop import ClosedLoop

    path = ROOT / "examples" / f"{name}.toml"
    analysis = load_campaign(path).analysis if name.endswith("campaign") else load_config(path)
    expected = closed_loop_stability(ClosedLoop(analysis.design, analysis.G))
    s = StudioSession.from_file(path)
    try:
        v = s.evaluate(s.document).payload["verdicts"]
        assert v["stable"] == expected.stable
        assert v["max_real_part"] == expected.max_real_part
        assert (s.uncertain is not None) == name.endswith("campaign")
    finally:
        s.close()


def test_the_quick_campaign_is_the_campaigns_first_samples_and_stops_for_a_new_design():
    import threading

    from aodi.campaign import load_campaign
    from aodi.campaign.evaluate import evaluate_chunk

    path = ROOT / "examples" / "rohrs_campaign.toml"
    s = StudioSession.from_file(path)
    try:
        out = s.quick_campaign(s.document, s.uncertain, samples=30)
        spec = load_campaign(path).with_options(seed=0, samples=30)
        rows = evaluate_chunk(spec, list(range(30)))  # aodi campaign's own rows, seed 0
        assert out["stable"] == sum(bool(r.stable) for r in rows)
        assert out["samples"] == 30 and out["failed"] == 0
        lo, hi = out["ci95"]
        assert lo <= out["p_stable"] <= hi
        result: dict = {}
        worker = threading.Thread(
            target=lambda: result.update(s.quick_campaign(s.document, s.uncertain, 2000))
        )
        worker.start()
        time.sleep(0.5)
        s.evaluate(s.document)  # a new design on the page
        worker.join(timeout=60)
        assert result == {"cancelled": True}
        with pytest.raises(ConfigError, match="uncertain"):
            s.quick_campaign(s.document, {"gain": {"uniform": [1.0]}}, 10)
    finally:
        s.close()


def test_the_certify_button_brackets_the_closed_form_margin():
    # G = g/(s + 1) e^(-tau s) around Gp = 1/(s + 1), eps = 0.1: L = g e^(-tau s)/(eps s),
    # stable iff g tau < (pi/2) eps. The page's box "num[0] 0.8 1.3" and "delay 0.04 0.08"
    # around the nominal g = 1, tau = 0.05: the corner reaches the boundary at
    # (1 + 0.3 a)(0.05 + 0.03 a) = 0.05 pi
    doc = copy.deepcopy(FIRST_ORDER)
    doc["plant"]["delay"] = 0.05
    s = StudioSession(doc)
    try:
        box = {"num_0_": {"target": "num[0]", "uniform": [0.8, 1.3]},
               "delay": {"target": "delay", "uniform": [0.04, 0.08]}}  # fmt: skip
        out = s.certify_box(s.document, box, rtol=1e-3)
    finally:
        s.close()
    exact = max(np.roots([0.3 * 0.03, 0.3 * 0.05 + 0.03, 0.05 - math.pi / 2 * 0.1]).real)
    assert out["lower"] <= exact <= out["upper"] * (1 + 1e-7) and out["certified"]
    assert out["robustly_stable"] and out["omega"] == pytest.approx(
        out["worst"]["num_0_"] / 0.1, rel=1e-3
    )
    json.dumps(out, allow_nan=False)  # the page's JSON


def test_the_certify_endpoint_answers_and_refuses_bad_input(server):
    # L = g/(eps s) is stable for every g > 0: g's low side (1 - 0.5 a) reaches 0 at a = 2,
    # where the integrator's mode stays at s = 0
    status, body = _post(
        server,
        "/api/certify",
        {"document": FIRST_ORDER, "uncertain": {"g": {"target": "num[0]", "uniform": [0.5, 2]}}},
    )
    assert status == 200 and body["robustly_stable"]
    assert body["upper"] == pytest.approx(2.0, rel=1e-2) and body["omega"] == pytest.approx(0.0)
    status, body = _post(server, "/api/certify", {"document": FIRST_ORDER, "uncertain": 3})
    assert status == 400 and "uncertain" in body["error"]
