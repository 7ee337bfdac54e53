"""The compiled time-domain kernel against python-control and against aodi's former code.

Run:  python benchmarks/bench_kernel.py

Prints one table (times are the best of several runs, in this process):

1. Two-cart loop, 0.05 s delay inside the state feedback, coloured noise force
   xi = 0.1/(s+0.1) eps on cart 2, step reference, 60 s at 1 ms: aodi builds the
   loop and simulates it with the exact delay; python-control simulates the same
   loop with a Pade-5 delay (``control.forced_response``, system built beforehand,
   in its favour). The outputs are compared (they differ by the Pade error).
   The compiled floor is aodi's recursion alone on its prepared matrices.
2. Rohrs' loop, delay-free, 20 s at 1 ms, against ``control.forced_response``
   and ``scipy.signal.lsim`` on aodi's state-space form of the same loop: aodi on its
   pre-built loop, then from the models (``G``, ``Gp``, ``eps``: design, loop and
   realisation built inside the timing) against python-control's pre-built loop.
3. Certification of the delayed two-cart loop (Theorem 1, Theorem 2, margins,
   Theorem 3's L1 bound) against the same with the former delayed L1 routine
   (``_legacy.py``: per-step numpy loop, restarted at every doubling, rerun at dt/2).
4. The former per-step simulation loop on item 1's work.

``aodi reproduce all`` and the first-call compilation are timed in fresh
processes (``--cli``): cold (numba cache removed) and warm.
"""

from __future__ import annotations

import copy
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import control
import numpy as np
import scipy.signal
from _legacy import legacy_l1_norm_delayed, legacy_run
from _timing import best_of

from aodi.analysis import closed_loop_stability, small_gain, stability_margins, tracking_error_bound
from aodi.controller import AODIDesign, lowpass
from aodi.examples import rohrs
from aodi.examples.two_cart import primary_model
from aodi.examples.two_cart.model import NOMINAL, TAU, plant
from aodi.loop import ClosedLoop
from aodi.models import TransferFunction
from aodi.noise import first_order_noise
from aodi.signals import filtered_step, time_grid
from aodi.simulation import recursion, simulate

ROOT = Path(__file__).resolve().parents[1]


def _row(name: str, ours: float, other: float, other_name: str) -> None:
    print(f"{name:<46} {ours * 1e3:9.1f} ms  {other_name:<28} {other * 1e3:9.1f} ms  "
          f"{other / ours:7.1f}x")  # fmt: skip


def two_cart_with_noise() -> None:
    design = AODIDesign(primary_model(), lowpass(0.02, 4))
    t = time_grid(60.0)
    r = filtered_step()(t)
    xi = first_order_noise(t, gain=0.1, pole=0.1, seed=1)

    def ours() -> np.ndarray:
        loop = ClosedLoop(design, plant(NOMINAL, tau=TAU, with_load=True))
        return simulate(loop, t, r, load=xi).y

    pade = ClosedLoop(design, plant(NOMINAL, tau=TAU, with_load=True).pade(5)).state_space
    ct = control.ss(pade.A, pade.B, pade.C[2:3], pade.D[2:3])  # inputs [r, d, xi] -> y
    u = np.vstack([r, np.zeros_like(t), xi])
    y_ctrl = control.forced_response(ct, t, u).outputs
    print(f"two carts: max |y_aodi (exact delay) - y_control (Pade-5)| = "
          f"{np.max(np.abs(ours() - y_ctrl)):.1e}")  # fmt: skip
    t_ours = best_of(ours)
    t_ctrl = best_of(lambda: control.forced_response(ct, t, u), repeat=3)
    _row("two carts, delay, noise, 60 s at 1 ms", t_ours, t_ctrl, "python-control, Pade-5")
    loop = ClosedLoop(design, plant(NOMINAL, tau=TAU, with_load=True))
    w = np.column_stack([r, np.zeros_like(t), xi])
    rec = recursion(loop.system, 1e-3)  # prepared once; each run from a fresh copy at rest
    t_floor = best_of(lambda: copy.deepcopy(rec).advance(w))
    print(f"{'  compiled floor (the recursion alone)':<46} {t_floor * 1e3:9.1f} ms  "
          f"(aodi.simulate spends {t_ours / t_floor:.1f}x that)")  # fmt: skip
    t_old = best_of(lambda: legacy_run(loop.system, 1e-3, w), repeat=2)
    _row("  the former per-step loop, same work", t_floor, t_old, "former aodi loop")


def rohrs_loop() -> None:
    loop = ClosedLoop(AODIDesign.from_eps(rohrs.primary_model(), 0.1), rohrs.plant())
    t = time_grid(20.0)
    r = filtered_step()(t)
    ss = loop.state_space
    sys_y = (ss.A, ss.B[:, :1], ss.C[2:3], ss.D[2:3, :1])
    ct = control.ss(*sys_y)
    y_ctrl = control.forced_response(ct, t, r).outputs
    diff = np.max(np.abs(simulate(loop, t, r).y - y_ctrl))
    print(f"Rohrs: max |y_aodi - y_control| = {diff:.1e}")
    t_ours = best_of(lambda: simulate(loop, t, r))
    t_ctrl = best_of(lambda: control.forced_response(ct, t, r))
    t_scipy = best_of(lambda: scipy.signal.lsim(sys_y, r, t, interp=True))
    _row("Rohrs, 20 s at 1 ms", t_ours, t_ctrl, "python-control")
    _row("", t_ours, t_scipy, "scipy.signal.lsim")

    def from_models() -> object:  # new plant and Gp objects: nothing cached on them
        G, Gp = (
            TransferFunction(m.num, m.den, m.delay) for m in (rohrs.plant(), rohrs.primary_model())
        )
        return simulate(ClosedLoop(AODIDesign.from_eps(Gp, 0.1), G), t, r)

    _row("Rohrs from (G, Gp, eps), loop built", best_of(from_models), t_ctrl, "python-control")


def certification() -> None:
    loop = ClosedLoop(AODIDesign(primary_model(), lowpass(0.02, 4)), plant(NOMINAL, tau=TAU))

    def verdicts() -> None:
        closed_loop_stability(loop)
        small_gain(loop)
        stability_margins(loop)

    def ours() -> float:
        verdicts()
        return tracking_error_bound(loop).P_L1

    def former() -> float:
        verdicts()
        return legacy_l1_norm_delayed(loop)[0]

    print(f"two carts ||P||_L1: {ours():.6f} (kernel), {former():.6f} (former)")
    _row("certify the delayed two-cart loop", best_of(ours, 3), best_of(former, 1), "former L1")


def _timed(cmd: list[str], env: dict[str, str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, env=env)
    return time.perf_counter() - t0


def cli() -> None:
    """``aodi reproduce all`` and ``aodi analyze`` in fresh processes, cold and warm cache."""
    cache = Path(tempfile.mkdtemp(prefix="aodi-numba-"))
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    aodi = [sys.executable, "-m", "aodi.cli"]
    out = Path(tempfile.mkdtemp())
    analyze = [*aodi, "analyze", str(ROOT / "examples" / "rohrs.toml"), "-o",
               str(out / "rohrs.analysis.json")]  # not next to the example  # fmt: skip
    cold = _timed(analyze, env)
    warm = _timed(analyze, env)
    shutil.rmtree(cache)
    rep_cold = _timed([*aodi, "reproduce", "all", "--out", str(out / "a")], env)
    rep_warm = _timed([*aodi, "reproduce", "all", "--out", str(out / "b")], env)
    shutil.rmtree(cache, ignore_errors=True)
    print(f"aodi analyze examples/rohrs.toml: {cold:.2f} s cold cache, {warm:.2f} s warm "
          f"(compilation about {cold - warm:.2f} s)")  # fmt: skip
    print(f"aodi reproduce all: {rep_cold:.1f} s cold cache (first run), {rep_warm:.1f} s warm")


def main() -> None:
    if "--cli" in sys.argv:
        cli()
        return
    # compile (or load from the cache) before timing
    simulate(ClosedLoop(AODIDesign.from_eps(TransferFunction([1.0], [1.0, 1.0]), 0.1),
                        TransferFunction([1.0], [1.0, 1.0])), time_grid(0.01), 1.0)  # fmt: skip
    print(f"{'work':<46} {'aodi':>12}  {'against':<28} {'time':>12}  {'ratio':>7}")
    two_cart_with_noise()
    rohrs_loop()
    certification()


if __name__ == "__main__":
    main()
