"""
Rohrs' example: the paper's loop, its verdicts and responses
=============================================================

Rohrs' plant ``G = 2/(s + 1) * 229/(s^2 + 30 s + 229)`` (an unmodelled fast pair at
``-15 +- 2j``), the paper's primary model ``Gp = 1.76/(s + 0.8761)`` and filter
``Q = 1/(0.1 s + 1)`` (Quan and Cai 2012, Sec. IV.A). ``aodi.summary.summarize`` runs
Theorems 1-3, the margins and the paper's step and sine references once; the report's
figures are views of that one result.
"""

import aodi
from aodi.report.plotting import plot_bode, plot_loop_responses, plot_theorem2
from aodi.summary import summarize

G = aodi.TransferFunction.from_zpk([], [-1, -15 + 2j, -15 - 2j], 458.0)
Gp = aodi.TransferFunction([1.76], [1.0, 0.8761])
design = aodi.AODIDesign.from_eps(Gp, 0.1)
s = summarize(design, G)

print(s.stability.reason)
print(s.small_gain.reason)
print(f"delay margin {s.delay_margin:.4f} s, Theorem 3: ||e|| <= {s.bound.P_L1:.4f} ||r - d||")

# %%
# The Theorem 2 curve stays below 1, so the model error cannot destabilise the loop:

fig = plot_theorem2(s.curves, s.small_gain)

# %%
# The equivalent loop gain ``L = C G`` with its margins:

fig = plot_bode(s.curves, s.margins)

# %%
# The responses to the paper's references, with the control effort:

fig = plot_loop_responses(s.step, s.sine)
