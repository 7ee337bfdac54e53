"""The command line: verdicts, JSON, and one-line errors with exit code 2."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from aodi.cli import main
from documents import assert_round_trip

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

GOOD = """
[plant]
num = [458.0]
den = [1.0, 31.0, 259.0, 229.0]
[primary]
num = [1.76]
den = [1.0, 0.8761]
[filter]
eps = 0.1
[simulation]
t_final = 5.0
"""


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "case.toml"
    p.write_text(text)
    return p


def test_analyze_prints_verdicts_and_writes_json(tmp_path, capsys):
    cfg = _write(tmp_path, GOOD)
    assert main(["analyze", str(cfg)]) == 0
    out = capsys.readouterr().out
    assert "Theorem 2" in out and "STABLE" in out and "Theorem 3" in out
    data = json.loads((tmp_path / "case.analysis.json").read_text())
    s = data["summary"]
    assert set(s) >= {"small_gain", "stability", "margins", "bound", "step", "sine"}
    # Rohrs: the small-gain peak is below 1 near 10 rad/s (paper, Sec. IV.A)
    assert s["small_gain"]["holds"] and 5 < s["small_gain"]["omega"] < 20
    assert s["stability"]["stable"]


def test_analyze_json_on_stdout_for_the_shipped_examples(tmp_path, capsys):
    for name in ("rohrs.toml", "delayed_first_order.toml"):
        out_file = tmp_path / (name + ".json")
        assert main(["analyze", str(EXAMPLES / name), "-o", str(out_file), "--json"]) == 0
        data = json.loads(capsys.readouterr().out)
        assert data == json.loads(out_file.read_text())
    # delayed_first_order: L = e^{-0.1 s}/(0.1 s), delay margin pi/2 * 0.1 - 0.1 (closed form)
    assert data["summary"]["delay_margin"] == pytest.approx(0.05707963267948966, rel=1e-9)
    assert data["summary"]["margins"]["delay_margin"] == data["summary"]["delay_margin"]
    assert data["summary"]["stability"]["method"] == "argument-principle"


BAD = [
    ("missing.toml", None, "no such file"),
    ("bad.toml", "[plant\nnum = 1", "malformed TOML"),
    ("unknown.toml", GOOD + "\n[extra]\nx = 1\n", "unknown key"),
    ("typo.toml", GOOD.replace("eps = 0.1", "eps = 0.1\nepsilon = 2"), "unknown key"),
    ("neg_eps.toml", GOOD.replace("eps = 0.1", "eps = -0.1"), "greater than 0"),
    ("nan.toml", GOOD.replace("num = [458.0]", "num = [nan]"), "NaN"),
    ("improper.toml", GOOD.replace("num = [458.0]", "num = [1.0, 2.0, 3.0, 4.0, 5.0]"), "improper"),
    (
        "zero_den.toml",
        GOOD.replace("den = [1.0, 31.0, 259.0, 229.0]", "den = [0.0]"),
        "denominator is zero",
    ),
    ("neg_delay.toml", GOOD.replace("[primary]", "delay = -1.0\n[primary]"), "delay must be"),
    ("axis_zero.toml", GOOD.replace("num = [1.76]", "num = [1.0, 0.0]"), "imaginary axis"),
    (
        "unstable.toml",
        GOOD.replace("den = [1.0, 0.8761]", "den = [1.0, -0.8761]"),
        "must be stable",
    ),
    (
        "low_N.toml",
        GOOD.replace("den = [1.0, 0.8761]", "den = [1.0, 2.0, 1.0]").replace(
            "eps = 0.1", "eps = 0.1\nN = 1"
        ),
        "relative degree",
    ),
    ("missing_key.toml", GOOD.replace("eps = 0.1", ""), "eps"),
    (
        "delay_tiny.toml",
        GOOD.replace("[primary]", "delay = 1e-12\n[primary]"),
        "kernel steps",
    ),
    ("string.toml", GOOD.replace("eps = 0.1", 'eps = "0.1"'), "eps"),
]


@pytest.mark.parametrize(("name", "text", "match"), BAD)
def test_bad_input_is_one_line_exit_2(tmp_path, capsys, name, text, match):
    path = tmp_path / name
    if text is not None:
        path.write_text(text)
    assert main(["analyze", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("aodi: error: ")
    assert match in err
    assert "Traceback" not in err


def test_bad_options_are_one_line_exit_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["reproduce", "nosuch", "--out", "x"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "invalid choice" in err


def test_help_documents_the_file_format():
    out = subprocess.run(
        [sys.executable, "-m", "aodi.cli", "analyze", "--help"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    assert "[plant]" in out and "[filter]" in out and "eps" in out


def test_reproduce_rohrs_writes_everything(tmp_path, capsys):
    out = tmp_path / "rohrs"
    assert main(["reproduce", "rohrs", "--out", str(out)]) == 0
    for f in ("fig2.png", "fig3.png", "metrics.json", "report.md"):
        assert (out / f).stat().st_size > 0
    data = json.loads((out / "metrics.json").read_text())
    assert data["example"] == "rohrs" and data["settings"]["EPS"] == 0.1
    rep = assert_round_trip((out / "metrics.json").read_text(), "reproduction")
    assert rep.results.summary.stability.stable  # the typed tree, read back
    assert {c["verdict"] for c in data["claims"]} <= {"confirmed", "contradicted", "not-checkable"}
    assert "claims:" in capsys.readouterr().out


def test_reproduce_all_uses_one_folder_per_example(tmp_path, capsys, monkeypatch):
    # the layout is what is tested; the two-cart run itself is tested in its own module
    monkeypatch.setattr("aodi.cli.example_names", lambda: ["rohrs"])
    assert main(["reproduce", "all", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "rohrs" / "metrics.json").is_file()


def test_dead_time_and_rhp_zero_in_gp_are_analysed(tmp_path, capsys):
    # [primary] delay and a right-half-plane zero: the IMC factorisation, reported
    text = GOOD.replace("num = [1.76]", "num = [-1.76, 1.76]\ndelay = 0.05").replace(
        "den = [1.0, 31.0, 259.0, 229.0]", "den = [1.0, 31.0, 259.0, 229.0]\ndelay = 0.05"
    )
    cfg = _write(tmp_path, text)
    assert main(["analyze", str(cfg)]) == 0
    out = capsys.readouterr().out
    assert "Gp_i = " in out and "theta = 0.05 s" in out and "right-half-plane zeros 1" in out
    data = json.loads((tmp_path / "case.analysis.json").read_text())
    f = data["summary"]["loop"]["factorisation"]
    assert f["delay"] == 0.05 and f["zeros"] == [[1.0, 0.0]]
    assert data["summary"]["stability"]["stable"]


def test_unstable_loop_is_reported_not_hidden(tmp_path, capsys):
    # eps = 0.01 destabilises Rohrs' loop (test_analysis: eigenvalue verdict)
    cfg = _write(tmp_path, GOOD.replace("eps = 0.1", "eps = 0.01"))
    assert main(["analyze", str(cfg)]) == 0
    out = capsys.readouterr().out
    assert "UNSTABLE" in out and "DIVERGED" in out and "no bound" in out
    data = json.loads((tmp_path / "case.analysis.json").read_text())
    s = data["summary"]
    assert s["bound"] is None and s["bound_holds"] is None
    assert s["delay_margin"] == 0.0
    assert s["step"]["diverged"] is True and s["step"]["max_abs_error"] is None
    assert s["t_final"] == 5.0


MARGINAL = """
[plant]
num = [1.0]
den = {den}
[primary]
num = [1.0]
den = {gp}
[filter]
eps = 0.1
[simulation]
t_final = 5.0
"""


@pytest.mark.parametrize(
    ("den", "gp", "omega"),
    [("[1.0, 0.0]", "[1.0, 1.0]", 0.0), ("[1.0, 0.0, 1.0]", "[1.0, 2.0, 1.0]", 1.0)],
    ids=["integrator", "undamped"],
)
def test_plants_with_poles_on_the_axis_get_answers(tmp_path, capsys, den, gp, omega):
    # issue 7: G = 1/s and G = 1/(s^2 + 1) used to end in a traceback (NaN, ValueError)
    cfg = _write(tmp_path, MARGINAL.format(den=den, gp=gp))
    assert main(["analyze", str(cfg), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    sg = data["summary"]["small_gain"]
    assert sg["peak"] is None and not sg["bounded"] and sg["omega"] == omega
    assert not sg["applicable"] and "imaginary axis" in sg["reason"]
    # both loops are stable (test_verdicts gives the closed-form poles of the integrator)
    st = data["summary"]["stability"]
    assert st["stable"] and st["max_real_part"] < 0


def test_strongly_unstable_delayed_loop_is_an_answer(tmp_path, capsys):
    # issue 7: poles far in the right half-plane used to give an error and exit 2
    text = (
        MARGINAL.format(den="[1.0, 1.0]", gp="[1.0, 1.0]")
        .replace(
            "num = [1.0]\nden = [1.0, 1.0]\n[primary]",
            "num = [2e5]\nden = [1.0, 1.0]\ndelay = 0.01\n[primary]",
            1,
        )
        .replace("eps = 0.1", "eps = 0.01")
    )
    cfg = _write(tmp_path, text)
    assert main(["analyze", str(cfg)]) == 0
    out = capsys.readouterr().out
    assert "UNSTABLE" in out and "at least" in out
    data = json.loads((tmp_path / "case.analysis.json").read_text())
    st = data["summary"]["stability"]
    assert st["count_exact"] is False
    assert st["unstable_poles"] >= 1 and st["rightmost"][0] > 0


def test_limits_table_raises_a_limit_for_the_file(tmp_path, capsys):
    # a 1000 s delay needs more frequency points than the default limit: exit 2 naming the
    # knob; the [limits] table of the same file raises it and the analysis goes further
    # (the simulation then needs a longer horizon than t_final: refused as whole steps)
    text = GOOD.replace("[primary]", "delay = 1000.0\n[primary]")
    cfg = _write(tmp_path, text)
    assert main(["analyze", str(cfg)]) == 2
    err = capsys.readouterr().err
    assert "max_frequency_points" in err and "[limits]" in err and err.count("\n") == 1
    cfg.write_text(text + "\n[limits]\nmax_frequency_points = 1\n")
    assert main(["analyze", str(cfg)]) == 2
    assert "max_frequency_points is 1" in capsys.readouterr().err
    cfg.write_text(text + "\n[limits]\nmax_widgets = 1\n")
    assert main(["analyze", str(cfg)]) == 2
    assert "unknown key" in capsys.readouterr().err
