"""
Certified robust stability over Rohrs' uncertainty box
=======================================================

A campaign samples a box; ``aodi.robust`` certifies it. Over the box of
``examples/rohrs_campaign.toml`` (the plant's gain, the fast pole pair's two parts and a
delay), the robust stability margin is the smallest scaling of the box that holds an
unstable plant: bracketed from below by interval arithmetic (every plant of the box
scaled by ``lower`` is stable) and from above by a plant the exact verdict finds unstable.
Below 1, the box as given holds unstable plants, as the campaign's samples show. The
figure is the certified stability boundary over the two parameters whose own axis turns
the loop unstable soonest (the others nominal), ray by ray from the nominal plant.
"""

from pathlib import Path

from aodi.report.plotting import plot_robust_boundary
from aodi.robust import Family, stability_margin, worst_small_gain
from aodi.robust.boundary import stability_boundary

here = Path.cwd()
root = next(p for p in [here, *here.parents] if (p / "examples" / "rohrs_campaign.toml").exists())
family = Family.from_campaign(root / "examples" / "rohrs_campaign.toml")
m = stability_margin(family, rtol=1e-3)
print(f"margin in [{m.lower:.5f}, {m.upper:.5f}], the critical frequency {m.omega:.4g} rad/s")
print("destabilising plant:", {k: round(v, 4) for k, v in m.worst.items()})

# %%
# Theorem 2 over the same box: its peak is far above 1 on this box, so the paper's
# sufficient condition proves nothing here; only the exact margin decides. (With four
# parameters the bracket stops at its budget of sub-boxes before its tolerance; both ends
# still hold, and say the same.)
peak = worst_small_gain(family, rtol=1e-2)
print(
    f"sup over the box of |(1 - G/Gp) Q| in [{peak.lower:.4g}, {peak.upper:.4g}]"
    f" (to rtol: {peak.certified})"
)

# %%
# The certified boundary (12 rays here; ``aodi robust --out`` draws 24).
boundary = stability_boundary(family, rays=12)
fig = plot_robust_boundary(boundary, family.box.ranges, m)
