"""The README, the front page: its library example runs, and its links lead somewhere."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"


def test_readme_python_blocks_run(tmp_path, monkeypatch, capsys):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
    assert len(blocks) == 2 and len(blocks[0].strip().splitlines()) <= 12  # "ten lines"
    monkeypatch.chdir(tmp_path)
    exec(compile(blocks[0], "README.md (python block 1)", "exec"), {})
    printed = capsys.readouterr().out.splitlines()
    assert printed[0].startswith("True")  # Rohrs' loop with a 0.02 s delay is stable
    # below the delay-free loop's 0.0642 s by the 0.02 s added: a margin of 0.0442 s
    assert abs(float(printed[2]) - (0.0641572901 - 0.02)) < 1e-6
    from aodi.cli import main  # the FMU of the README's command, then its FMPy example

    rohrs = str(ROOT / "examples" / "rohrs.toml")
    assert main(["export", rohrs, "--ts", "0.001", "--fmu", "--out", "build/fmu"]) == 0
    capsys.readouterr()
    exec(compile(blocks[1], "README.md (python block 2)", "exec"), {})
    assert capsys.readouterr().out.strip().splitlines()[-1] == "0.0"  # r = y = 0: u = 0


def test_readme_keeps_the_two_commands_and_its_links_resolve():
    text = README.read_text()
    assert ".venv/bin/aodi reproduce all --out results" in text
    assert ".venv/bin/python -m pytest" in text
    links = re.findall(r"\]\(([^)#]+)\)", text)
    assert len(links) >= 10
    for link in links:
        assert (ROOT / link).exists(), f"README links to a missing file: {link}"
