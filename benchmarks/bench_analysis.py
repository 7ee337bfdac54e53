"""Analysis speed and accuracy against python-control and a dense grid on the same work.

Run:  python benchmarks/bench_analysis.py

* Margins of Rohrs' loop: aodi.stability_margins against control.stability_margins.
* Small-gain peak: aodi.small_gain (grid + bracketed refinement) against a dense
  linear grid of 2e6 points evaluated with numpy.
* Frequency response of the two-cart loop's rational part (11 states, 3 inputs, 4
  outputs) on 10 000 points: aodi's Hessenberg-form evaluation against python-control's
  ``frequency_response`` (a solve per point; Laub's method too when slycot is installed).
* One two-cart campaign sample's verdicts (Theorem 1, small gain, margins), printed.
Printed ratios are time(aodi) / time(other); the differences show the work is the same.
"""

from __future__ import annotations

import sys
from pathlib import Path

import control
import numpy as np
from _timing import best_of

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from aodi.analysis import closed_loop_stability, small_gain, stability_margins
from aodi.controller import AODIDesign
from aodi.delay import DelayedSystem
from aodi.examples.rohrs import plant, primary_model
from aodi.examples.two_cart import model as carts
from aodi.loop import ClosedLoop
from precise import mp_transfer


def main() -> None:
    G = plant()
    design = AODIDesign.from_eps(primary_model(), 0.1)
    loop = ClosedLoop(design, G)
    c = design.equivalent_controller
    L = control.tf(c.num, c.den) * control.tf(G.num, G.den)

    ours = stability_margins(loop)
    gm, pm, _sm, _wpc, _wgc, _ = control.stability_margins(L)
    d_gm, d_pm = abs(ours.gain_margin - gm), abs(ours.phase_margin - pm)
    print(f"margins: |dGM| = {d_gm:.1e}, |dPM| = {d_pm:.1e} deg")
    t_ours = best_of(lambda: stability_margins(loop))
    t_ctrl = best_of(lambda: control.stability_margins(L))
    print(
        f"stability_margins: aodi {t_ours * 1e3:.1f} ms, python-control {t_ctrl * 1e3:.1f} ms, "
        f"ratio {t_ours / t_ctrl:.2f}"
    )

    w = np.linspace(0.0, 200.0, 2_000_001)

    def dense() -> float:
        s = 1j * w
        h = (1 - G.evaluate(s) / design.Gp.evaluate(s)) * design.Q.evaluate(s)
        return float(np.abs(h).max())

    peak = small_gain(loop).peak
    print(f"small gain: aodi {peak:.12f}, dense grid {dense():.12f} (the grid is a lower bound)")
    t_sg = best_of(lambda: small_gain(loop))
    t_dense = best_of(dense)
    print(
        f"small_gain: aodi {t_sg * 1e3:.1f} ms, dense grid {t_dense * 1e3:.1f} ms, "
        f"ratio {t_sg / t_dense:.2f}"
    )

    two_cart()


def two_cart() -> None:
    """The frequency response and the verdicts of the perturbed two-cart loop."""
    design = AODIDesign.from_eps(carts.primary_model(), 0.02, order=4)
    loop = ClosedLoop(design, carts.cart_plant(k2=1.2, b1=0.12))
    sys = loop.system
    assert isinstance(sys, DelayedSystem)
    H = sys.H
    ref = control.ss(H.A, H.B, H.C, H.D)
    w = np.logspace(-3, 4, 10_000)
    t_ours = best_of(lambda: H.freqresp(w))
    t_ctrl = best_of(lambda: ref.frequency_response(w), repeat=2)
    print(
        f"freqresp, {H.n_states} states x 10 000 points: aodi {t_ours * 1e3:.1f} ms, "
        f"python-control {t_ctrl * 1e3:.0f} ms, ratio {t_ctrl / t_ours:.0f}x"
    )
    for x in (1e-3, 1.0, 1e3):  # error against 50 digits, relative to the largest entry
        exact = mp_transfer(H.A, H.B, H.C, H.D, x)
        scale = np.max(np.abs(exact))
        e_ours = np.max(np.abs(H.freqresp(np.array([x]))[0] - exact)) / scale
        their = ref.frequency_response(np.array([x])).frdata[:, :, 0]
        e_ctrl = np.max(np.abs(their - exact)) / scale
        print(f"  at {x:g} rad/s: error aodi {e_ours:.1e}, python-control {e_ctrl:.1e}")

    def verdicts() -> None:
        closed_loop_stability(loop)
        small_gain(loop)
        stability_margins(loop)

    print(f"one two-cart campaign sample's verdicts: {best_of(verdicts) * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
