"""
Choosing eps for a set of plants
=================================

``aodi.tune`` finds the widest filter bandwidth (smallest ``eps``) for which every plant of
a set keeps a stable loop with a required delay margin, here Rohrs' plant with its gain
between 300 and 600 and the unmodelled pair moved. The figure shows each plant's delay
margin against ``eps`` and the choice.
"""

import matplotlib.pyplot as plt
import numpy as np

import aodi

Gp = aodi.TransferFunction([1.76], [1.0, 0.8761])
plants = [
    aodi.TransferFunction.from_zpk([], [-1, complex(-a, 2), complex(-a, -2)], k)
    for k in (300.0, 458.0, 600.0)
    for a in (10.0, 15.0)
]
result = aodi.tune(Gp, plants, margin="delay", required=0.02)
print(
    f"eps = {result.eps:.4g} (bandwidth {result.bandwidth:.3g} rad/s), "
    f"worst delay margin {result.worst_margin:.3g} s"
)

eps = np.logspace(-1.6, 0, 30)
fig, ax = plt.subplots(figsize=(6, 3.5))
for G in plants:
    dm = []
    for e in eps:
        loop = aodi.ClosedLoop(aodi.AODIDesign.from_eps(Gp, float(e)), G)
        ok = aodi.closed_loop_stability(loop).stable
        dm.append(aodi.stability_margins(loop).delay_margin if ok else 0.0)
    ax.semilogx(eps, dm, lw=1)
ax.axhline(0.02, color="k", ls=":", label="required 0.02 s")
ax.axvline(result.eps, color="C3", label=f"chosen eps = {result.eps:.3g}")
ax.set_xlabel("eps")
ax.set_ylabel("delay margin (s)")
ax.legend()
fig.tight_layout()
