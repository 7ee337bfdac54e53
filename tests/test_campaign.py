"""Campaigns: verdicts per row, determinism across workers and chunks, resume after SIGKILL,
a real Dask cluster, a closed-form stability region, bad specifications."""

from __future__ import annotations

import json
import math
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from aodi.analysis import closed_loop_stability
from aodi.campaign import load_campaign, read_table, run_campaign
from aodi.campaign.summary import wilson
from aodi.cli import main
from aodi.loop import ClosedLoop
from processes import ends

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

# G = e^(-tau s)/(s + 1) with Gp = 1/(s + 1), Q = 1/(0.1 s + 1): L = C G = e^(-tau s)/(0.1 s),
# an integrator with a delay, stable exactly when tau / 0.1 < pi / 2 (closed form).
DELAY_FILE = """
[plant]
num = [1.0]
den = [1.0, 1.0]
[primary]
num = [1.0]
den = [1.0, 1.0]
[filter]
eps = 0.1
[simulation]
t_final = 2.0
dt = 0.001
[campaign]
samples = {samples}
seed = 7
chunk = 4
[uncertain.delay]
uniform = [0.0, 0.3]
"""


def _file(tmp_path: Path, text: str, name: str = "c.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _rows(out: Path) -> list[dict]:
    return read_table(out).to_pylist()


def test_rows_match_the_closed_form_and_the_exact_verdict(tmp_path):
    spec = load_campaign(_file(tmp_path, DELAY_FILE.format(samples=24)))
    run_campaign(spec, tmp_path / "out", workers=1)
    rows = _rows(tmp_path / "out")
    assert [r["sample"] for r in rows] == list(range(24))
    design = spec.analysis.design
    for r in rows:
        boundary = math.pi / 2 * 0.1
        if abs(r["delay"] - boundary) > 1e-6:
            assert r["stable"] == (r["delay"] < boundary)
        G = spec.plant({"delay": r["delay"]})
        assert r["stable"] == closed_loop_stability(ClosedLoop(design, G)).stable
        if not r["stable"]:
            assert r["delay_margin"] is None and r["sine_error_amplitude"] is None
    k = sum(r["stable"] for r in rows)
    lo, hi = wilson(k, len(rows))
    assert lo <= math.pi / 2 * 0.1 / 0.3 <= hi  # P(tau < pi eps / 2) = 0.5236


def test_same_table_for_any_workers_and_chunks(tmp_path):
    f = _file(tmp_path, DELAY_FILE.format(samples=12))
    one = load_campaign(f).with_options(chunk=12)
    run_campaign(one, tmp_path / "a", workers=1)
    run_campaign(load_campaign(f).with_options(chunk=3), tmp_path / "b", workers=2)  # Dask
    assert _rows(tmp_path / "a") == _rows(tmp_path / "b")


def test_resume_after_sigkill_gives_the_uninterrupted_table(tmp_path):
    f = _file(tmp_path, DELAY_FILE.format(samples=30))
    run_campaign(load_campaign(f).with_options(chunk=3), tmp_path / "ref", workers=1)
    cmd = [sys.executable, "-m", "aodi.cli", "campaign", str(f), "--out", str(tmp_path / "k"),
           "--chunk", "3", "--workers", "1"]  # fmt: skip
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    parts = tmp_path / "k" / "parts"
    deadline = time.time() + 120
    while time.time() < deadline and not (
        parts.exists() and len(list(parts.glob("*.parquet"))) >= 2
    ):
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert len(list(parts.glob("*.parquet"))) < 10  # killed midway
    assert main(["campaign", str(f), "--out", str(tmp_path / "k"), "--chunk", "3",
                 "--workers", "1", "--json"]) == 0  # fmt: skip
    assert _rows(tmp_path / "k") == _rows(tmp_path / "ref")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_a_real_dask_cluster_gives_the_local_table(tmp_path):
    f = _file(tmp_path, DELAY_FILE.format(samples=12))
    run_campaign(load_campaign(f), tmp_path / "local", workers=1)
    dask = str(Path(sys.executable).parent / "dask")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "DASK_DISTRIBUTED__WORKER__DAEMON": "False"}
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, env=env)]  # fmt: skip
    try:
        time.sleep(2.0)
        for _ in range(2):
            procs.append(subprocess.Popen([dask, "worker", address, "--nthreads", "1",
                                           "--no-dashboard"], stdout=subprocess.DEVNULL,
                                          stderr=subprocess.DEVNULL, env=env))  # fmt: skip
        info = run_campaign(load_campaign(f).with_options(chunk=3), tmp_path / "remote",
                            scheduler=address)  # fmt: skip
        assert info.scheduler == address
        assert _rows(tmp_path / "remote") == _rows(tmp_path / "local")
    finally:
        ends(procs)  # terminated, killed if they do not stop: no scheduler or worker is left


def test_a_folder_of_another_campaign_is_refused(tmp_path, capsys):
    f = _file(tmp_path, DELAY_FILE.format(samples=4))
    assert main(["campaign", str(f), "--out", str(tmp_path / "o"), "--workers", "1"]) == 0
    capsys.readouterr()
    code = main(["campaign", str(f), "--out", str(tmp_path / "o"), "--seed", "8"])
    assert code == 2 and "different specification" in capsys.readouterr().err


def test_cli_json_summary(tmp_path, capsys):
    f = _file(tmp_path, DELAY_FILE.format(samples=8))
    assert main(["campaign", str(f), "--out", str(tmp_path / "o"), "--workers", "1",
                 "--json"]) == 0  # fmt: skip
    data = json.loads(capsys.readouterr().out)
    assert {"n_samples", "n_done", "p_stable", "p_stable_ci95", "plant_steps_per_second",
            "worst"} <= set(data)  # fmt: skip
    assert data["n_done"] == 8 and 0 <= data["p_stable_ci95"][0] <= data["p_stable_ci95"][1] <= 1
    worst = tmp_path / "o" / "worst.toml"
    assert main(["analyze", str(worst), "--json"]) == 0  # aodi analyze reproduces it
    again = json.loads(capsys.readouterr().out)["summary"]["stability"]["stable"]
    assert again == data["worst"]["stable"]


BAD = [
    ("[uncertain.delay]\nbeta = [0.0, 1.0]\n", "uncertain.delay.beta: unknown key"),
    ("[uncertain.delay]\n", "exactly one distribution"),
    ("[uncertain.delay]\nuniform = [0.3, 0.1]\n", "lo <= hi"),
    ("[uncertain.gain2]\nuniform = [1.0, 2.0]\n", "unknown uncertain target"),
    ('[uncertain.pole]\ntarget = "poles[4]"\nuniform = [1.0, 2.0]\n', "no poles[4]"),
]


@pytest.mark.parametrize("table, what", BAD)
def test_bad_specifications(tmp_path, capsys, table, what):
    text = DELAY_FILE.format(samples=4).split("[uncertain.delay]")[0] + table
    text = text.replace("num = [1.0]\nden = [1.0, 1.0]\n[primary]",
                        "poles = [-1.0]\ngain = 1.0\n[primary]", 1)  # fmt: skip
    code = main(["campaign", str(_file(tmp_path, text)), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and what in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(
    "plant, what",
    [
        ('factory = "aodi.examples.two_cart.model:cart_plant"\n', "no parameter 'spring'"),
        ('factory = "no_such_module:f"\n', "cannot be imported"),
    ],
)
def test_bad_factories(tmp_path, capsys, plant, what):
    text = (
        "[plant]\n" + plant + "[primary]\nnum = [0.1089]\nden = [1.0, 0.869, 0.3558, 0.04784]"
        "\n[filter]\neps = 0.02\nN = 4\n[uncertain.spring]\nuniform = [0.1, 0.2]\n"
    )
    code = main(["campaign", str(_file(tmp_path, text)), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and what in err and len(err.strip().splitlines()) == 1


def test_zero_samples_is_refused(tmp_path, capsys):
    f = _file(tmp_path, DELAY_FILE.format(samples=4))
    code = main(["campaign", str(f), "--out", str(tmp_path / "o"), "--samples", "0"])
    err = capsys.readouterr().err
    assert code == 2 and "samples" in err and len(err.strip().splitlines()) == 1


def test_limits_table_holds_for_every_sample_on_a_local_cluster(tmp_path, capsys):
    # [limits] used to be ignored while samples were judged. Every sample runs 2001 time
    # points (2 s at 1 ms); a delay shorter than the 1 ms step is stepped with at least two
    # kernel steps per step (aodi.simulation.substeps_for), more than max_samples = 4001
    # allows: its row names the limit, in the workers of a local Dask cluster too, and the
    # samples with a delay of at least one step are judged in full.
    text = DELAY_FILE.format(samples=12).replace("uniform = [0.0, 0.3]", "uniform = [0.0, 0.002]")
    f = _file(tmp_path, text + "\n[limits]\nmax_samples = 4001\n")
    spec = load_campaign(f).with_options(chunk=3)
    run_campaign(spec, tmp_path / "o", workers=2)  # four chunks: a local Dask cluster
    rows = _rows(tmp_path / "o")
    for r in rows:
        if r["delay"] < 1e-3:  # judged stable, its simulations refused
            assert r["stable"] and "max_samples" in r["error"], r
            assert r["step_max_error"] is None, r
        else:
            assert r["error"] is None, r
    assert any(r["error"] for r in rows) and not all(r["error"] for r in rows)
    # a limit that the nominal loop itself exceeds is refused before any work: one line, exit 2
    g = _file(tmp_path, DELAY_FILE.format(samples=4) + "\n[limits]\nmax_samples = 100\n", "g.toml")
    assert main(["campaign", str(g), "--out", str(tmp_path / "p")]) == 2
    err = capsys.readouterr().err
    assert "max_samples" in err and err.count("\n") == 1
