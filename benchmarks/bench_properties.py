"""The property checks of tests/test_random_loops.py on many more seeded random loops.

Run:  python benchmarks/bench_properties.py [N_SEEDS]      (default 2000; seeds 0 .. N-1)

For every case (orders 1-4, stable and unstable G, delays 0-0.1 s, eps over two
decades; see tests/random_loops.py):

* Theorem 1 against python-control alone (its own ``feedback`` of ``ss(C) ss(G)``, with
  a 12th-order Pade delay where there is one), plus the poles of ``Gp``;
* small gain holds => the exact verdict says stable;
* the verdict unchanged with G and Gp times 1e3 and with time scaled by 10.

It prints the counts, every disagreement with its seed, and the time per verdict
against python-control's pole computation on the same loops (ratio aodi / python-control;
aodi's verdict also decides delayed loops exactly, python-control only approximates them).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from aodi.analysis import closed_loop_stability, small_gain
from aodi.loop import ClosedLoop
from random_loops import (
    PADE_ORDER,
    python_control_poles,
    random_case,
    scaled_gain,
    scaled_time,
)


def python_control_max_real(case) -> float:
    return float(np.max(python_control_poles(case).real))


def main(n_seeds: int) -> None:
    t_ours = t_ref = 0.0
    counts = {"cases": 0, "delayed": 0, "stable": 0, "small_gain_proofs": 0}
    problems: list[str] = []
    for seed in range(n_seeds):
        case = random_case(seed)
        loop = ClosedLoop(case.design, case.G)
        t0 = time.perf_counter()
        v = closed_loop_stability(loop)
        t1 = time.perf_counter()
        ref = python_control_max_real(case)
        t2 = time.perf_counter()
        t_ours, t_ref = t_ours + (t1 - t0), t_ref + (t2 - t1)
        counts["cases"] += 1
        counts["delayed"] += bool(case.delay)
        counts["stable"] += v.stable
        if v.stable != (ref < 0):
            problems.append(f"seed {seed}: aodi stable={v.stable}, python-control max Re {ref:.6g}")
        if small_gain(loop).proves_stability:
            counts["small_gain_proofs"] += 1
            if not v.stable:
                problems.append(f"seed {seed}: small gain holds but the verdict is unstable")
        for name, other in (
            ("gain x1e3", scaled_gain(case, 1e3)),
            ("time x10", scaled_time(case, 10)),
        ):
            w = closed_loop_stability(ClosedLoop(other.design, other.G))
            if (w.stable, w.unstable_poles) != (v.stable, v.unstable_poles):
                problems.append(f"seed {seed}: verdict changed under {name}")
        if (seed + 1) % 200 == 0:
            print(f"  {seed + 1} cases, {len(problems)} problems so far", flush=True)
    print()
    print("| what | value |")
    print("|---|---|")
    for k, val in counts.items():
        print(f"| {k} | {val} |")
    print(f"| disagreements and changes | {len(problems)} |")
    print(f"| aodi verdict, mean time | {1e3 * t_ours / n_seeds:.2f} ms |")
    print(
        f"| python-control poles (Pade-{PADE_ORDER}), mean time | {1e3 * t_ref / n_seeds:.2f} ms |"
    )
    print(f"| ratio aodi / python-control | {t_ours / t_ref:.2f} |")
    for p in problems:
        print(p)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 2000)
