"""
The digital controller in C, verified in closed loop
=====================================================

``aodi.deploy.export`` discretises Rohrs' design at 1 ms (the internal-model form, ``Gp`` by
its exact ZOH discretisation), judges the sampled loop exactly, writes C99 and, where a C
compiler is found, runs the compiled code beside the Python runtime controller (to the bit
in double precision). Then the C controller is stepped against the ZOH-sampled plant and its
sine-tracking error is compared with the continuous loop's.
"""

import math
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import aodi
from aodi.deploy import sampled_plant
from aodi.deploy.cexport import CompiledController, compile_c, compiler
from aodi.deploy.export import export
from aodi.signals import filtered_sine, time_grid

G = aodi.TransferFunction.from_zpk([], [-1, -15 + 2j, -15 - 2j], 458.0)
design = aodi.AODIDesign.from_eps(aodi.TransferFunction([1.76], [1.0, 0.8761]), 0.1)
ts = 1e-3
res = export(design, G, ts)
v = res.verdict
print(f"sampled loop: stable = {v.stable}, spectral radius {v.spectral_radius:.6f}")
if res.verification is not None:
    print(f"C against Python: max relative difference {res.verification.max_rel_diff:.1e}")

t = time_grid(30.0, ts)
r = filtered_sine(start=1.0)(t)
cont = aodi.simulate(aodi.ClosedLoop(design, G), t, r)
if compiler() is not None:
    folder = Path(tempfile.mkdtemp())
    ctrl = res.controller
    c = CompiledController(
        compile_c(dict(res.sources), folder, "aodi_ctrl"), "aodi_ctrl", ctrl.n_states, False
    )
    model = sampled_plant(G, ts)
    x = np.zeros(model.n_states)
    y = np.zeros(t.size)
    for k, rk in enumerate(r):
        y[k] = float((model.C @ x)[0])
        x = model.A @ x + model.B[:, 0] * c.step(rk, y[k])
    last = int(2 * math.pi / ts) * 2
    amp = lambda e: (e[-last:].max() - e[-last:].min()) / 2  # noqa: E731
    print(
        f"steady sine error: C in closed loop {amp(r - y):.4f}, continuous loop {amp(cont.e):.4f}"
    )
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(t, cont.e, label="continuous loop")
    ax.plot(t, r - y, "--", label="C controller, ZOH plant")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("e = r - y")
    ax.legend()
    fig.tight_layout()
