"""Analysis speed and accuracy against python-control and a dense grid on the same work.

Run:  python benchmarks/bench_analysis.py

* Margins of Rohrs' loop: aodi.stability_margins against control.stability_margins.
* Small-gain peak: aodi.small_gain (grid + bracketed refinement) against a dense
  linear grid of 2e6 points evaluated with numpy.
Printed ratios are time(aodi) / time(other); the differences show the work is the same.
"""

from __future__ import annotations

import control
import numpy as np
from _timing import best_of

from aodi.analysis import small_gain, stability_margins
from aodi.controller import AODIDesign
from aodi.examples.rohrs import plant, primary_model
from aodi.loop import ClosedLoop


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


if __name__ == "__main__":
    main()
