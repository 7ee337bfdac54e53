"""
Gp identified from data (SRIVC)
================================

A primary model from a step-rich experiment on the plant: a random binary input, the
output with measurement noise, and ``aodi.SRIVC`` (simplified refined instrumental
variables) for a first-order model, as the paper's Remark 4 suggests. The identified model
then serves as ``Gp`` and its loop is judged exactly against the true plant.
"""

import matplotlib.pyplot as plt
import numpy as np

import aodi
from aodi.simulation import simulate_system

G = aodi.TransferFunction.from_zpk([], [-1, -15 + 2j, -15 - 2j], 458.0)  # Rohrs' plant
rng = np.random.default_rng(1)
t = np.arange(0.0, 60.0, 0.01)
u = np.repeat(rng.choice([-1.0, 1.0], 120), 50)
y = simulate_system(G, t, u)[:, 0] + 0.02 * rng.standard_normal(t.size)

est = aodi.SRIVC(1, 0, hold="foh").fit(t, u, y)
Gp = est.model_
print("identified Gp =", Gp, f"(fit {est.fit_percent_:.1f} %)")
loop = aodi.ClosedLoop(aodi.AODIDesign.from_eps(Gp, 0.1), G)
print(aodi.closed_loop_stability(loop).reason)

w = np.logspace(-2, 2, 300)
fig, ax = plt.subplots(figsize=(6, 3.5))
ax.loglog(w, np.abs(G(1j * w)), label="true plant G")
ax.loglog(w, np.abs(Gp(1j * w)), "--", label="identified Gp")
ax.set_xlabel("w (rad/s)")
ax.set_ylabel("|.|")
ax.legend()
fig.tight_layout()
