"""The property checks of tests/test_random_loops.py on many more seeded random loops.

Run:  python benchmarks/bench_properties.py [N_SEEDS]      (default 2000; seeds 0 .. N-1)

For every case (orders 1-4, stable and unstable G, delays 0-0.1 s, eps over two
decades; see tests/random_loops.py):

* Theorem 1 against python-control alone (its own ``feedback`` of ``ss(C) ss(G)``, with
  a 12th-order Pade delay where there is one), plus the poles of ``Gp``;
* small gain holds => the exact verdict says stable;
* the verdict unchanged with G and Gp times 1e3 and with time scaled by 10.

It prints the counts, every disagreement with its seed, and the time per verdict
against python-control's pole computation on the same loops, delay-free and delayed
apart (ratio aodi / python-control, both from the models, the faster of three runs; aodi's
verdict decides delayed loops exactly, python-control only approximates them), as the
ratio of the mean times and as percentiles of the per-loop ratio: a few strongly unstable
delayed loops have hundreds to thousands of poles in the right half-plane, which aodi
counts exactly on a grid of up to millions of points (seconds) and a Pade-12 model cannot
hold, and they dominate the mean).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from _timing import best_of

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
    times = {"delay-free": [0.0, 0.0], "delayed": [0.0, 0.0]}  # aodi, python-control
    ratios: dict[str, list[float]] = {"delay-free": [], "delayed": []}  # per loop
    counts = {"cases": 0, "delayed": 0, "stable": 0, "small_gain_proofs": 0}
    problems: list[str] = []
    for seed in range(n_seeds):
        case = random_case(seed)
        # both timed from the models (loop construction included, as python-control's
        # interconnection is), the faster of three runs each
        v = closed_loop_stability(ClosedLoop(case.design, case.G))
        ref = python_control_max_real(case)
        name = "delayed" if case.delay else "delay-free"
        ours = best_of(lambda c=case: closed_loop_stability(ClosedLoop(c.design, c.G)), 3)
        theirs = best_of(lambda c=case: python_control_max_real(c), 3)
        times[name][0] += ours
        times[name][1] += theirs
        ratios[name].append(ours / theirs)
        loop = ClosedLoop(case.design, case.G)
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
    for name, (ours, theirs) in times.items():
        n = counts["delayed"] if name == "delayed" else counts["cases"] - counts["delayed"]
        if n:
            print(f"| {name}: aodi exact verdict, mean | {1e3 * ours / n:.2f} ms |")
            print(f"| {name}: python-control Pade-{PADE_ORDER} poles, mean | "
                  f"{1e3 * theirs / n:.2f} ms |")  # fmt: skip
            print(f"| {name}: ratio aodi / python-control (of the mean times) | "
                  f"{ours / theirs:.2f} |")  # fmt: skip
            q = np.percentile(ratios[name], [50, 90, 99])
            print(f"| {name}: per-loop ratio, median / 90th / 99th percentile | "
                  f"{q[0]:.2f} / {q[1]:.2f} / {q[2]:.1f} |")  # fmt: skip
    for p in problems:
        print(p)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 2000)
