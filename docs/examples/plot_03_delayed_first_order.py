"""
A delayed first-order plant: the delay margin against its closed form
=======================================================================

``G = Gp e^(-tau s)`` with ``Gp = 2/(s + 4)`` and ``eps = 0.1``: the loop gain is
``L = e^(-tau s)/(0.1 s)``, which crosses 1 at 10 rad/s with phase ``-90 deg - 10 tau``
(radians), so the loop is stable for ``tau < (pi/2) 0.1 = 0.157 s`` and the delay margin is
``0.157 - tau``. aodi's exact margin follows the line; the Pade-free verdict changes at the
closed-form boundary.
"""

import math

import matplotlib.pyplot as plt
import numpy as np

import aodi

Gp = aodi.TransferFunction([2.0], [1.0, 4.0])
design = aodi.AODIDesign.from_eps(Gp, 0.1)
taus = np.linspace(0.0, 0.2, 21)
margins, stable = [], []
for tau in taus:
    loop = aodi.ClosedLoop(design, Gp.with_delay(float(tau)))
    stable.append(aodi.closed_loop_stability(loop).stable)
    margins.append(aodi.stability_margins(loop).delay_margin if stable[-1] else 0.0)

fig, ax = plt.subplots(figsize=(6, 3.5))
ax.plot(taus, np.maximum(math.pi / 2 * 0.1 - taus, 0), "k--", label="closed form (pi/2) eps - tau")
ax.plot(taus, margins, "o", label="aodi: exact delay margin")
ax.set_xlabel("plant delay tau (s)")
ax.set_ylabel("delay margin (s)")
ax.legend()
fig.tight_layout()
first_unstable = taus[np.argmin(stable)]
print(f"first unstable delay on the grid: {first_unstable:.3f} s (closed form: 0.157 s)")
