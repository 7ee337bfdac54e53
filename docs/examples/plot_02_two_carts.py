"""
Two carts with an actuator delay inside the state feedback
===========================================================

The paper's second example: two carts coupled by a spring and a damper, stabilised by the
state feedback ``K = [-0.6784, 5.761, -1.75, 7.733]``, with a 0.05 s delay on the actuator
*inside* that feedback. The primary model is the paper's third-order ``Gp``; the filter
``eps = 0.02, N = 4``. The exact verdict counts the roots of the quasi-polynomial by the
argument principle (no Pade model), and the nominal carts track; the paper's perturbed
carts (``k1 = 0.1, k2 = 0.5, b1 = 0.2, b2 = 0.15``) do not, which the second verdict shows
(the reproduction's claim B8: a pair of poles in the right half-plane).
"""

import aodi
from aodi.examples.two_cart.model import PERTURBED, cart_plant
from aodi.report.plotting import plot_loop_responses
from aodi.summary import summarize

Gp = aodi.TransferFunction([0.1089], [1.0, 0.869, 0.3558, 0.04784])
design = aodi.AODIDesign.from_eps(Gp, 0.02, 4)
nominal = cart_plant(delay=0.05)
s = summarize(design, nominal)
print("nominal:", s.stability.reason)

p = PERTURBED
perturbed = cart_plant(m1=p.m1, m2=p.m2, k1=p.k1, k2=p.k2, b1=p.b1, b2=p.b2, delay=0.05)
v = aodi.closed_loop_stability(aodi.ClosedLoop(design, perturbed))
print("perturbed:", v.reason)

# %%
# The nominal carts' responses:

fig = plot_loop_responses(s.step, s.sine)
