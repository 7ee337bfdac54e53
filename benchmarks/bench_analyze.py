"""A whole ``aodi analyze`` against the code of an earlier commit, in fresh processes.

Run:  python benchmarks/bench_analyze.py [REF]     (default 70776d9, before issue 19)

For each example analysis file (Rohrs' loop, a delayed first-order plant, a FOPDT with
its dead time in Gp), ``aodi analyze FILE -o OUT.json`` runs in a new process with this
checkout and with a temporary ``git worktree`` of REF (its own ``src`` first on the
path, the same virtual environment), warm numba cache, the best of three runs each.
Printed: the times, their ratio, and whether the two JSON files hold the same verdicts
(``stable``, the count of unstable poles) and the same numbers to 1e-9 relative, except
for the fields that describe how a verdict was reached (reasons, grids).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FILES = ("rohrs.toml", "delayed_first_order.toml", "fopdt_dead_time.toml")
#: JSON fields that say how, not what (they may differ between versions).
HOW = {"reason", "min_abs", "method", "max_real_part_error", "rightmost_certified", "seconds"}


def _run(src: Path, config: Path, out: Path) -> float:
    env = dict(os.environ, PYTHONPATH=str(src))
    cmd = [sys.executable, "-m", "aodi.cli", "analyze", str(config), "-o", str(out)]
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True, env=env)
        best = min(best, time.perf_counter() - t0)
    return best


def _differences(a: object, b: object, path: str = "") -> list[str]:
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            if k in HOW:
                continue
            if k not in a or k not in b:
                out.append(f"{path}/{k}: only in one")
            else:
                out += _differences(a[k], b[k], f"{path}/{k}")
        return out
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{path}: lengths {len(a)} and {len(b)}"]
        return [d for x, y in zip(a, b, strict=True) for d in _differences(x, y, path)]
    if isinstance(a, float) and isinstance(b, float):
        same = a == b or abs(a - b) <= 1e-9 * max(abs(a), abs(b))
        return [] if same else [f"{path}: {a!r} != {b!r}"]
    return [] if a == b else [f"{path}: {a!r} != {b!r}"]


def main(ref: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        old = Path(tmp) / "old"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "-q", "--detach", str(old), ref],
                       check=True)  # fmt: skip
        try:
            print(f"| file | this checkout | {ref} | ratio | same numbers |")
            print("|---|---|---|---|---|")
            for name in FILES:
                config = ROOT / "examples" / name
                new_out, old_out = Path(tmp) / f"new-{name}.json", Path(tmp) / f"old-{name}.json"
                t_new = _run(ROOT / "src", config, new_out)
                t_old = _run(old / "src", config, old_out)
                diff = _differences(
                    json.loads(old_out.read_text()), json.loads(new_out.read_text())
                )
                same = "yes" if not diff else f"no: {'; '.join(diff[:3])}"
                print(f"| {name} | {t_new:.2f} s | {t_old:.2f} s | {t_old / t_new:.2f}x | {same} |")
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)],
                           check=True)  # fmt: skip


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "70776d9")
