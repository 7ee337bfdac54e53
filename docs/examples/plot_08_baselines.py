"""
AOD-DI beside PID, a disturbance observer and ADRC
===================================================

Every linear controller is a ``K`` and every loop is ``aodi.Loop(K, G)``, so AOD-DI and the
baselines get the same exact verdict, margins and simulation. On Rohrs' plant: a SIMC PI
(Skogestad 2003, ``tau_c = eps``), a disturbance observer with AOD-DI's filter (Umeno and
Hori 1991), and linear ADRC at the filter's bandwidth (Gao 2003).
"""

import matplotlib.pyplot as plt

import aodi
from aodi.baselines.linear import adrc, dob
from aodi.baselines.simc import simc
from aodi.signals import filtered_step, time_grid

G = aodi.TransferFunction.from_zpk([], [-1, -15 + 2j, -15 - 2j], 458.0)
Gp = aodi.TransferFunction([1.76], [1.0, 0.8761])
design = aodi.AODIDesign.from_eps(Gp, 0.1)
controllers = {
    "AOD-DI": design.controller,
    "PI (SIMC)": simc(Gp, tau_c=0.1),
    "DOB": dob(design),
    "ADRC": adrc(Gp, omega_c=10.0),
}
t = time_grid(10.0)
fig, ax = plt.subplots(figsize=(6, 3.5))
for name, K in controllers.items():
    loop = aodi.Loop(K, G)
    v = aodi.closed_loop_stability(loop)
    dm = aodi.stability_margins(loop).delay_margin if v.stable else 0.0
    print(f"{name:10s} stable = {v.stable!s:5s} delay margin {dm * 1e3:6.1f} ms")
    if v.stable:
        res = aodi.simulate(loop, t, filtered_step(1.0))
        ax.plot(t, res.y, label=name)
ax.plot(t, filtered_step(1.0)(t), "k:", label="r")
ax.set_xlabel("t (s)")
ax.set_ylabel("y")
ax.legend()
fig.tight_layout()
