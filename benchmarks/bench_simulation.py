"""Simulation speed against scipy.signal.lsim and python-control on the same work.

Run:  python benchmarks/bench_simulation.py

The work: Rohrs' closed loop (delay-free, 5 states), 20 s at dt = 1e-3 with the
paper's filtered step. All three use an exact discretisation; the printed
ratio is time(aodi) / time(other) (below 1: aodi is faster). The maximum
difference between the responses is printed as a check that the work is the
same.
"""

from __future__ import annotations

import control
import numpy as np
import scipy.signal
from _timing import best_of

from aodi.controller import AODIDesign
from aodi.examples.rohrs import plant, primary_model
from aodi.loop import ClosedLoop
from aodi.signals import filtered_step, time_grid
from aodi.simulation import simulate


def main() -> None:
    loop = ClosedLoop(AODIDesign.from_eps(primary_model(), 0.1), plant())
    t = time_grid(20.0)
    r = filtered_step()(t)
    ss = loop.state_space
    y_sys = (ss.A, ss.B[:, :1], ss.C[2:3], ss.D[2:3, :1])
    ours = simulate(loop, t, r)
    _, y_scipy, _ = scipy.signal.lsim(y_sys, r, t, interp=True)
    ct = control.ss(*y_sys)
    y_ctrl = control.forced_response(ct, t, r).outputs
    print(f"max |y_aodi - y_scipy| = {np.max(np.abs(ours.y - y_scipy)):.2e}")
    print(f"max |y_aodi - y_control| = {np.max(np.abs(ours.y - y_ctrl)):.2e}")
    t_ours = best_of(lambda: simulate(loop, t, r))
    t_scipy = best_of(lambda: scipy.signal.lsim(y_sys, r, t, interp=True))
    t_ctrl = best_of(lambda: control.forced_response(ct, t, r))
    print(f"aodi.simulate (4 outputs)      {t_ours * 1e3:8.1f} ms")
    print(f"scipy.signal.lsim (1 output)   {t_scipy * 1e3:8.1f} ms   ratio {t_ours / t_scipy:.2f}")
    print(f"control.forced_response        {t_ctrl * 1e3:8.1f} ms   ratio {t_ours / t_ctrl:.2f}")
    delayed = ClosedLoop(loop.design, plant().with_delay(0.05))
    t_delay = best_of(lambda: simulate(delayed, t, r))
    print(
        f"aodi.simulate, 0.05 s delay    {t_delay * 1e3:8.1f} ms   (no delay support in the others)"
    )


if __name__ == "__main__":
    main()
